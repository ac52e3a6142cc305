//! One frame as every CPMC variant reads it: the depth-band foreground and largest blob
//! (Algorithm 1 [G] / 4.1 [S]), a lazily filled cache of each pixel's colour bin, and the
//! box histograms of the likelihood.
//!
//! [C] the likelihood histograms count the skin pixels of a box only (skin ratio at least the
//! threshold, [`SkinGate`]): the papers' histograms are of the target region, and a box
//! around a hand holds the shirt, armrest and background behind it, whose share changes as
//! the hand moves; counting skin alone keeps a hand's histogram its own under motion and
//! leaves face and hands alike in colour, which is the confusion the interaction model is
//! for. Without a gate every foreground pixel counts.
//!
//! [C] for speed, the foreground blob is labelled on a grid of every `stride`-th pixel and the
//! box histograms sample the same grid (the papers label every pixel); a pixel belongs to
//! the blob when its grid cell does.

use crate::skin::SkinModel;
use std::cell::RefCell;
use vision::convert::hsv_of;
use vision::histogram::HsvBins;
use vision::{DepthImage, Mask, Rgb8};

/// Bins of the likelihood histograms of [`Frame::new`] ([C] 8 x 8 x 4 HSV; the tracker sets
/// its own with [`Frame::with_histograms`], 8 x 8 x 1 by default).
pub fn likelihood_bins() -> HsvBins {
    HsvBins::new(8, 8, 4)
}

/// A box (u_min, v_min, u_max, v_max) in pixels.
pub type PixelBox = [f64; 4];

/// The box of size `size` centred on `centre`.
pub fn box_at(centre: [f64; 2], size: [f64; 2]) -> PixelBox {
    [
        centre[0] - size[0] / 2.0,
        centre[1] - size[1] / 2.0,
        centre[0] + size[0] / 2.0,
        centre[1] + size[1] / 2.0,
    ]
}

/// Which pixels are skin: the model and the ratio threshold.
#[derive(Clone, Copy)]
pub struct SkinGate<'m> {
    /// The skin model.
    pub model: &'m SkinModel,
    /// Skin where the ratio is at least this.
    pub threshold: f64,
}

/// Cache slot of a pixel not yet binned.
const UNBINNED: u16 = u16::MAX;
/// The slot bit that marks a skin pixel (likelihood bins stay below it).
const SKIN_BIT: u16 = 1 << 14;

/// A frame's images, foreground and colour-bin cache.
pub struct Frame<'a> {
    /// The colour image.
    pub colour: &'a Rgb8,
    /// The z-depth image (m, 0 = no return).
    pub depth: &'a DepthImage,
    /// Grid step of the foreground and of histogram sampling.
    pub stride: usize,
    /// Foreground on the grid (`grid[(v / stride) * grid_w + u / stride]`).
    grid: Vec<bool>,
    grid_w: usize,
    grid_h: usize,
    /// Colour bin per grid pixel (with [`SKIN_BIT`]), [`UNBINNED`] until computed.
    bins: RefCell<Vec<u16>>,
    bin_of: HsvBins,
    skin: Option<SkinGate<'a>>,
    background_bin: bool,
}

/// [C] Pixels a hand's histogram leaves out: those inside another target's box (the face's)
/// that are not clearly in front of it. The papers delete the face box before they look for
/// the hands; we keep deleting it while tracking, except where something nearer than the
/// face by `in_front_m` (a hand passing in front of it) is seen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exclusion {
    /// The box (px).
    pub bbox: PixelBox,
    /// Pixels nearer than this (m) are kept.
    pub nearer_than_m: f64,
}

impl Exclusion {
    /// Whether the pixel at (u, v) with depth `d` is left out.
    #[inline]
    pub fn excludes(&self, u: f64, v: f64, d: Option<f64>) -> bool {
        let b = &self.bbox;
        u >= b[0]
            && u <= b[2]
            && v >= b[1]
            && v <= b[3]
            && d.is_none_or(|d| d >= self.nearer_than_m)
    }
}

/// Which grid cells a histogram counts: depth within `gate_m` of `z_m` (no gate when it is
/// `None`), not in `exclude`.
struct CountRule<'e> {
    z_m: Option<f64>,
    gate_m: f64,
    exclude: Option<&'e Exclusion>,
}

/// A summed-area table over a region of the frame's grid ([`Frame::count_table`]), with the
/// counting rule it was made with, so that a box reaching outside the region is counted cell
/// by cell by the same rule (the same count, only slower).
#[derive(Clone, Debug)]
pub struct CountTable {
    /// The grid range covered, `(gx0, gx1, gy0, gy1)` inclusive; `None`: no cell.
    range: Option<(usize, usize, usize, usize)>,
    /// Row length (columns covered + 1).
    w: usize,
    /// `sums[(gy - gy0 + 1) * w + gx - gx0 + 1]`: counted cells of rows `gy0..=gy`, columns
    /// `gx0..=gx`.
    sums: Vec<u32>,
    z_m: Option<f64>,
    gate_m: f64,
    exclude: Option<Exclusion>,
}

impl CountTable {
    /// Whether the table covers the grid range `r`.
    fn covers(&self, r: (usize, usize, usize, usize)) -> bool {
        self.range
            .is_some_and(|(x0, x1, y0, y1)| x0 <= r.0 && r.1 <= x1 && y0 <= r.2 && r.3 <= y1)
    }
}

impl<'a> Frame<'a> {
    /// The frame with the foreground `near_m..=far_m`, keeping only the largest 8-connected
    /// blob of the depth band (on the grid).
    ///
    /// [C] pixels with no depth return join the band for connectivity only (they are never
    /// foreground themselves): an RGB-D sensor's shadow at a depth edge (the chin over the
    /// neck) would otherwise cut the head off the body's blob, and the face would be lost.
    pub fn new(
        colour: &'a Rgb8,
        depth: &'a DepthImage,
        stride: usize,
        near_m: f64,
        far_m: f64,
        skin: Option<SkinGate<'a>>,
    ) -> Self {
        let stride = stride.max(1);
        let (w, h) = (depth.width(), depth.height());
        let (grid_w, grid_h) = (w.div_ceil(stride), h.div_ceil(stride));
        let mut band = Mask::new(grid_w, grid_h, false);
        let mut in_band = vec![false; grid_w * grid_h];
        for gy in 0..grid_h {
            let row = depth.row(gy * stride);
            let out = band.row_mut(gy);
            for (gx, m) in out.iter_mut().enumerate() {
                let z = f64::from(row[gx * stride]);
                let returned = z.is_finite() && z > 0.0;
                let inside = returned && z >= near_m && z <= far_m;
                in_band[gy * grid_w + gx] = inside;
                *m = !returned || inside;
            }
        }
        let components =
            vision::components::label_mask(&band, vision::components::Connectivity::Eight);
        let grid = match components.largest() {
            Some(c) => components
                .labels()
                .as_slice()
                .iter()
                .zip(&in_band)
                .map(|(&l, &inside)| l == c.label && inside)
                .collect(),
            None => vec![false; grid_w * grid_h],
        };
        Self {
            colour,
            depth,
            stride,
            grid,
            grid_w,
            grid_h,
            bins: RefCell::new(vec![UNBINNED; grid_w * grid_h]),
            bin_of: likelihood_bins(),
            skin,
            background_bin: false,
        }
    }

    /// The frame with `bins` as its likelihood bins and, when `background_bin`, histograms
    /// that count the box's uncounted pixels in a last bin ([`Frame::histogram_and_depth`]).
    pub fn with_histograms(mut self, bins: HsvBins, background_bin: bool) -> Self {
        self.bin_of = bins;
        self.background_bin = background_bin;
        self
    }

    /// Image width and height.
    pub fn size(&self) -> (usize, usize) {
        (self.depth.width(), self.depth.height())
    }

    /// Whether pixel (u, v) lies in the foreground blob.
    #[inline]
    pub fn foreground(&self, u: usize, v: usize) -> bool {
        let (gx, gy) = (u / self.stride, v / self.stride);
        gx < self.grid_w && gy < self.grid_h && self.grid[gy * self.grid_w + gx]
    }

    /// The grid pixels inside `b` (clipped), as (u, v).
    pub fn grid_pixels(&self, b: &PixelBox) -> impl Iterator<Item = (usize, usize)> + '_ {
        let (w, h) = self.size();
        let s = self.stride;
        let lo = |x: f64| ((x.max(0.0) / s as f64).ceil() as usize) * s;
        let (u0, v0) = (lo(b[0]), lo(b[1]));
        let u1 = (b[2].min(w as f64 - 1.0)).max(-1.0);
        let v1 = (b[3].min(h as f64 - 1.0)).max(-1.0);
        let (u1, v1) = (u1.floor() as i64, v1.floor() as i64);
        (v0 as i64..=v1).step_by(s).flat_map(move |v| {
            (u0 as i64..=u1)
                .step_by(s)
                .map(move |u| (u as usize, v as usize))
        })
    }

    /// The grid cells whose pixels lie inside `b` (clipped to the image): columns
    /// `gx0..=gx1`, rows `gy0..=gy1`; the same pixels as [`Frame::grid_pixels`].
    fn grid_range(&self, b: &PixelBox) -> Option<(usize, usize, usize, usize)> {
        let (w, h) = self.size();
        let s = self.stride as f64;
        let lo = |x: f64| (x.max(0.0) / s).ceil() as usize;
        let hi = |x: f64, n: usize| {
            let x = x.min(n as f64 - 1.0);
            (x >= 0.0).then(|| (x.floor() / s).floor() as usize)
        };
        let (gx0, gy0) = (lo(b[0]), lo(b[1]));
        let (gx1, gy1) = (hi(b[2], w)?, hi(b[3], h)?);
        (gx0 <= gx1 && gy0 <= gy1).then_some((gx0, gx1, gy0, gy1))
    }

    /// The cache slot of grid pixel (u, v) (both multiples of the stride): its likelihood
    /// bin and skin bit, computed once per frame.
    #[inline]
    fn slot(&self, u: usize, v: usize) -> u16 {
        let mut bins = self.bins.borrow_mut();
        let slot = &mut bins[(v / self.stride) * self.grid_w + u / self.stride];
        if *slot == UNBINNED {
            *slot = self.compute_slot(u, v);
        }
        *slot
    }

    /// The colour bin and skin bit of pixel (u, v).
    #[inline]
    fn compute_slot(&self, u: usize, v: usize) -> u16 {
        let hsv = hsv_of(*self.colour.at(u, v));
        let skin = self
            .skin
            .is_some_and(|g| f64::from(g.model.ratio(hsv)) >= g.threshold);
        self.bin_of.index(hsv) as u16 | if skin { SKIN_BIT } else { 0 }
    }

    /// The likelihood bin of grid pixel (u, v) (both multiples of the stride).
    #[inline]
    pub fn bin(&self, u: usize, v: usize) -> usize {
        usize::from(self.slot(u, v) & !SKIN_BIT)
    }

    /// Whether grid pixel (u, v) is skin (the gate's model and threshold).
    #[inline]
    pub fn is_skin(&self, u: usize, v: usize) -> bool {
        self.slot(u, v) & SKIN_BIT != 0
    }

    /// Whether a likelihood histogram counts pixel (u, v): foreground, and skin when the
    /// frame has a gate.
    #[inline]
    pub fn counts(&self, u: usize, v: usize) -> bool {
        self.foreground(u, v) && (self.skin.is_none() || self.is_skin(u, v))
    }

    /// The depth at (u, v) when it is a valid reading (m).
    #[inline]
    pub fn depth_at(&self, u: usize, v: usize) -> Option<f64> {
        let z = f64::from(*self.depth.at(u, v));
        (z.is_finite() && z > 0.0).then_some(z)
    }

    /// The normalised histogram of the counted grid pixels of `b` ([`Frame::counts`]) whose depth is within
    /// `gate_m` of `z_m` (no gate when `z_m` is `None`), and the pixels it counted.
    pub fn histogram(
        &self,
        b: &PixelBox,
        z_m: Option<f64>,
        gate_m: f64,
        out: &mut Vec<f32>,
    ) -> usize {
        self.histogram_and_depth(b, z_m, gate_m, None, out).0
    }

    /// Bins of a likelihood histogram: the colour bins, then [`Frame::histogram_and_depth`]'s
    /// background bin.
    pub fn histogram_len(&self) -> usize {
        self.bin_of.len() + 1
    }

    /// [`Frame::histogram`], and the mean depth of the counted pixels that have one (m).
    ///
    /// [C] The last bin (index `bin_of.len()`) counts the box's grid pixels that are not
    /// counted (not skin, outside the blob or the depth gate, or in `exclude`) when the frame
    /// was made with `background_bin`: the papers' histogram is of every pixel of the box, and
    /// a box that slides half off a hand then scores worse than one on it, which a histogram
    /// of the skin pixels alone cannot tell apart. The histogram is normalised over every
    /// binned pixel.
    pub fn histogram_and_depth(
        &self,
        b: &PixelBox,
        z_m: Option<f64>,
        gate_m: f64,
        exclude: Option<&Exclusion>,
        out: &mut Vec<f32>,
    ) -> (usize, Option<f64>) {
        let colours = self.bin_of.len();
        out.clear();
        out.resize(colours + 1, 0.0);
        let (mut n, mut other, mut with_depth, mut z_sum) = (0usize, 0usize, 0usize, 0.0);
        let Some((gx0, gx1, gy0, gy1)) = self.grid_range(b) else {
            return (0, None);
        };
        let rule = CountRule {
            z_m,
            gate_m,
            exclude,
        };
        let mut bins = self.bins.borrow_mut();
        for gy in gy0..=gy1 {
            let depth_row = self.depth.row(gy * self.stride);
            for gx in gx0..=gx1 {
                let Some((slot, d)) = self.counted(&mut bins, gx, gy, depth_row, &rule) else {
                    other += 1;
                    continue;
                };
                if let Some(d) = d {
                    with_depth += 1;
                    z_sum += d;
                }
                out[usize::from(slot & !SKIN_BIT)] += 1.0;
                n += 1;
            }
        }
        drop(bins);
        if self.background_bin {
            out[colours] = other as f32;
        }
        let total = n + if self.background_bin { other } else { 0 };
        if total > 0 {
            let inv = 1.0 / total as f32;
            out.iter_mut().for_each(|c| *c *= inv);
        }
        (n, (with_depth > 0).then(|| z_sum / with_depth as f64))
    }

    /// Whether grid cell (gx, gy) is counted by a histogram with `rule` ([`Frame::counts`],
    /// the depth gate, the exclusion): its cache slot and depth when it is. `depth_row` is
    /// the depth image's row of the cell.
    #[inline]
    fn counted(
        &self,
        bins: &mut [u16],
        gx: usize,
        gy: usize,
        depth_row: &[f32],
        rule: &CountRule<'_>,
    ) -> Option<(u16, Option<f64>)> {
        let cell = gy * self.grid_w + gx;
        if !self.grid[cell] {
            return None;
        }
        let (u, v) = (gx * self.stride, gy * self.stride);
        let slot = {
            let slot = &mut bins[cell];
            if *slot == UNBINNED {
                *slot = self.compute_slot(u, v);
            }
            *slot
        };
        if self.skin.is_some() && slot & SKIN_BIT == 0 {
            return None;
        }
        let z_px = f64::from(depth_row[u]);
        let d = (z_px.is_finite() && z_px > 0.0).then_some(z_px);
        if let (Some(z), Some(d)) = (rule.z_m, d)
            && (d - z).abs() > rule.gate_m
        {
            return None;
        }
        if rule
            .exclude
            .is_some_and(|e| e.excludes(u as f64, v as f64, d))
        {
            return None;
        }
        Some((slot, d))
    }

    /// [C] The summed-area table of the grid cells a histogram centred on depth `z_m` counts
    /// ([`Frame::histogram_and_depth`]'s rule with the target's predicted depth in place of
    /// each particle's), for [`Frame::centre_surround`], over the cells of `region` (the
    /// whole grid when `None`). Boxes inside the region cost four look-ups; a box reaching
    /// outside it is counted cell by cell, so the region changes the cost, never the count.
    pub fn count_table(
        &self,
        z_m: Option<f64>,
        gate_m: f64,
        exclude: Option<&Exclusion>,
        region: Option<&PixelBox>,
    ) -> CountTable {
        let whole =
            (self.grid_w > 0 && self.grid_h > 0).then(|| (0, self.grid_w - 1, 0, self.grid_h - 1));
        let range = region.map_or(whole, |r| self.grid_range(r));
        let rule = CountRule {
            z_m,
            gate_m,
            exclude,
        };
        let (w, sums) = match range {
            Some((gx0, gx1, gy0, gy1)) => {
                let w = gx1 - gx0 + 2;
                let mut sums = vec![0u32; w * (gy1 - gy0 + 2)];
                let mut bins = self.bins.borrow_mut();
                for (row, gy) in (gy0..=gy1).enumerate() {
                    let depth_row = self.depth.row(gy * self.stride);
                    let mut row_sum = 0u32;
                    for (col, gx) in (gx0..=gx1).enumerate() {
                        let hit = self.counted(&mut bins, gx, gy, depth_row, &rule);
                        row_sum += u32::from(hit.is_some());
                        sums[(row + 1) * w + col + 1] = sums[row * w + col + 1] + row_sum;
                    }
                }
                (w, sums)
            }
            None => (1, Vec::new()),
        };
        CountTable {
            range,
            w,
            sums,
            z_m,
            gate_m,
            exclude: exclude.copied(),
        }
    }

    /// [C] The centre-surround fit of box `b` in `table`: the share of its grid cells that
    /// are counted minus the share of the ring around it (the box grown by `ring` of its size
    /// on every side) that are, in [-1, 1]. A box the size of the hand and on it scores
    /// highest; one inside a larger skin region, or half off the hand, scores lower (a
    /// histogram alone cannot tell these apart, [`CpmcTracker`](crate::CpmcTracker)'s docs).
    pub fn centre_surround(&self, table: &CountTable, b: &PixelBox, ring: f64) -> f64 {
        let (bw, bh) = (b[2] - b[0], b[3] - b[1]);
        let outer = [
            b[0] - ring * bw,
            b[1] - ring * bh,
            b[2] + ring * bw,
            b[3] + ring * bh,
        ];
        let (inner_n, inner_area) = self.table_count(table, b);
        let (outer_n, outer_area) = self.table_count(table, &outer);
        if inner_area == 0 {
            return -1.0;
        }
        let inside = inner_n as f64 / inner_area as f64;
        let ring_area = outer_area.saturating_sub(inner_area);
        let around = if ring_area == 0 {
            0.0
        } else {
            outer_n.saturating_sub(inner_n) as f64 / ring_area as f64
        };
        inside - around
    }

    /// Counted cells and cells of the grid range of `b` by `table`'s rule: from the table
    /// when it covers the range, else cell by cell.
    fn table_count(&self, table: &CountTable, b: &PixelBox) -> (u32, u32) {
        let Some(r) = self.grid_range(b) else {
            return (0, 0);
        };
        let (gx0, gx1, gy0, gy1) = r;
        let area = ((gx1 - gx0 + 1) * (gy1 - gy0 + 1)) as u32;
        let n = match table.range {
            Some((tx0, _, ty0, _)) if table.covers(r) => {
                let at = |gx: usize, gy: usize| table.sums[(gy - ty0) * table.w + gx - tx0];
                at(gx1 + 1, gy1 + 1) + at(gx0, gy0) - at(gx0, gy1 + 1) - at(gx1 + 1, gy0)
            }
            _ => self.count_cells(table, r),
        };
        (n, area)
    }

    /// The cells of grid range `r` that `table`'s rule counts, one by one.
    fn count_cells(
        &self,
        table: &CountTable,
        (gx0, gx1, gy0, gy1): (usize, usize, usize, usize),
    ) -> u32 {
        let rule = CountRule {
            z_m: table.z_m,
            gate_m: table.gate_m,
            exclude: table.exclude.as_ref(),
        };
        let mut bins = self.bins.borrow_mut();
        let mut n = 0;
        for gy in gy0..=gy1 {
            let depth_row = self.depth.row(gy * self.stride);
            for gx in gx0..=gx1 {
                n += u32::from(self.counted(&mut bins, gx, gy, depth_row, &rule).is_some());
            }
        }
        n
    }

    /// The median valid foreground depth of the grid pixels in `b` (m).
    pub fn median_depth(&self, b: &PixelBox) -> Option<f64> {
        let mut zs: Vec<f64> = self
            .grid_pixels(b)
            .filter(|&(u, v)| self.foreground(u, v))
            .filter_map(|(u, v)| self.depth_at(u, v))
            .collect();
        if zs.is_empty() {
            return None;
        }
        let mid = zs.len() / 2;
        zs.select_nth_unstable_by(mid, f64::total_cmp);
        Some(zs[mid])
    }
}

/// Bhattacharyya distance `D = sqrt(1 - sum_u sqrt(p_u q_u))` of two normalised histograms
/// ([G] eq. 4); 1 when either is empty.
pub fn bhattacharyya(p: &[f32], q: &[f32]) -> f64 {
    f64::from(vision::histogram::bhattacharyya_distance(p, q))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bhattacharyya_against_hand_values() {
        // p = (0.5, 0.5, 0), q = (0.25, 0.25, 0.5): BC = 2 sqrt(0.125) = 0.70711, D = 0.54120
        let d = bhattacharyya(&[0.5, 0.5, 0.0], &[0.25, 0.25, 0.5]);
        assert!(
            (d - (1.0 - 2.0 * 0.125f64.sqrt()).sqrt()).abs() < 1e-6,
            "{d}"
        );
        assert!((d - 0.541_196).abs() < 1e-5);
        assert!(bhattacharyya(&[1.0, 0.0], &[1.0, 0.0]).abs() < 1e-6);
        assert!((bhattacharyya(&[1.0, 0.0], &[0.0, 1.0]) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn foreground_keeps_the_largest_band_blob() {
        let mut depth = DepthImage::new(12, 6, 3.0);
        for v in 0..6 {
            for u in 0..5 {
                *depth.at_mut(u, v) = 1.0; // big near blob
            }
        }
        *depth.at_mut(10, 2) = 1.0; // a small one
        let colour = Rgb8::new(12, 6, [200, 150, 120]);
        let f = Frame::new(&colour, &depth, 1, 0.4, 2.0, None);
        assert!(f.foreground(0, 0) && f.foreground(4, 5));
        assert!(!f.foreground(10, 2) && !f.foreground(7, 2));
        let mut h = Vec::new();
        let n = f.histogram(&[0.0, 0.0, 11.0, 5.0], None, 0.15, &mut h);
        assert_eq!(n, 30);
        assert!((h.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert_eq!(f.median_depth(&[0.0, 0.0, 11.0, 5.0]), Some(1.0));
    }

    #[test]
    fn no_return_pixels_join_blobs_without_becoming_foreground() {
        // Two near blobs parted by a column of no-return pixels (a depth shadow), beside a
        // far background: one foreground blob; the shadow itself is not foreground.
        let mut depth = DepthImage::new(9, 4, 3.0);
        for v in 0..4 {
            for u in 0..3 {
                *depth.at_mut(u, v) = 1.0;
                *depth.at_mut(u + 4, v) = 1.1;
            }
            *depth.at_mut(3, v) = 0.0;
        }
        let colour = Rgb8::new(9, 4, [200, 150, 120]);
        let f = Frame::new(&colour, &depth, 1, 0.4, 2.0, None);
        assert!(
            f.foreground(0, 0) && f.foreground(6, 3),
            "both halves are one blob"
        );
        assert!(
            !f.foreground(3, 1),
            "a pixel without depth is never foreground"
        );
        assert!(!f.foreground(8, 0), "the background is out of the band");
    }

    #[test]
    fn centre_surround_peaks_on_a_box_the_size_of_the_skin_patch() {
        // a 20 x 20 skin square at (40..60, 30..50) on blue, 100 x 80, stride 1
        let (skin, blue) = ([220, 160, 130], [40, 60, 160]);
        let model = crate::skin::two_colour_model(skin, blue);
        let depth = DepthImage::new(100, 80, 1.0);
        let mut colour = Rgb8::new(100, 80, blue);
        for v in 30..50 {
            for u in 40..60 {
                *colour.at_mut(u, v) = skin;
            }
        }
        let gate = SkinGate {
            model: &model,
            threshold: 1.0,
        };
        let f = Frame::new(&colour, &depth, 1, 0.4, 2.0, Some(gate));
        let table = f.count_table(Some(1.0), 0.15, None, None);
        let fit =
            |c: [f64; 2], size: f64| f.centre_surround(&table, &box_at(c, [size, size]), 0.25);
        let on = fit([49.5, 39.5], 19.0);
        assert!((on - 1.0).abs() < 1e-12, "box = square, empty ring: {on}");
        assert!(fit([59.5, 39.5], 19.0) < 0.6, "half off the square");
        assert!(
            fit([49.5, 39.5], 9.0) < 0.5,
            "inside a larger skin region: the ring is skin"
        );
        assert!(fit([49.5, 39.5], 39.0) < 0.4, "far larger than the square");
        assert_eq!(fit([10.0, 10.0], 10.0), 0.0, "no skin at all");
        // the table counts exactly what a histogram counts
        let mut h = Vec::new();
        for b in [
            [35.0, 25.0, 52.0, 44.0],
            [0.0, 0.0, 99.0, 79.0],
            [55.0, 45.0, 70.0, 70.0],
            [40.0, 30.0, 50.0, 45.0],
        ] {
            let n = f.histogram(&b, Some(1.0), 0.15, &mut h);
            assert_eq!(f.table_count(&table, &b).0 as usize, n, "{b:?}");
            // a table over a smaller region counts the same, inside it and beyond it
            let part = f.count_table(Some(1.0), 0.15, None, Some(&[38.0, 28.0, 56.0, 47.0]));
            assert_eq!(f.table_count(&part, &b), f.table_count(&table, &b), "{b:?}");
        }
        let behind = f.count_table(Some(1.5), 0.15, None, None);
        assert_eq!(
            f.table_count(&behind, &[0.0, 0.0, 99.0, 79.0]).0,
            0,
            "depth gate"
        );
    }

    #[test]
    fn a_skin_gate_counts_skin_pixels_only() {
        let model = crate::skin::two_colour_model([220, 160, 130], [40, 60, 160]);
        let depth = DepthImage::new(4, 2, 1.0);
        let mut colour = Rgb8::new(4, 2, [40, 60, 160]);
        *colour.at_mut(1, 0) = [220, 160, 130];
        *colour.at_mut(2, 1) = [220, 160, 130];
        let gate = SkinGate {
            model: &model,
            threshold: 1.0,
        };
        let f = Frame::new(&colour, &depth, 1, 0.4, 2.0, Some(gate));
        assert!(f.is_skin(1, 0) && !f.is_skin(0, 0));
        let mut h = Vec::new();
        assert_eq!(f.histogram(&[0.0, 0.0, 3.0, 1.0], None, 0.15, &mut h), 2);
        let skin_bin = f.bin(1, 0);
        assert!(
            (h[skin_bin] - 1.0).abs() < 1e-6,
            "both counted pixels share one bin"
        );
        let ungated = Frame::new(&colour, &depth, 1, 0.4, 2.0, None);
        assert_eq!(
            ungated.histogram(&[0.0, 0.0, 3.0, 1.0], None, 0.15, &mut h),
            8
        );
        assert_eq!(
            ungated.bin(1, 0),
            skin_bin,
            "the skin bit is not part of the bin"
        );
        // The depth of the counted pixels: the two skin pixels at 0.9 m and 1.0 m.
        let mut depth = DepthImage::new(4, 2, 1.6);
        *depth.at_mut(1, 0) = 0.9;
        *depth.at_mut(2, 1) = 1.0;
        let f = Frame::new(&colour, &depth, 1, 0.4, 2.0, Some(gate));
        let (n, z) = f.histogram_and_depth(&[0.0, 0.0, 3.0, 1.0], Some(0.95), 0.15, None, &mut h);
        assert_eq!(n, 2);
        assert!(z.is_some_and(|z| (z - 0.95).abs() < 1e-6), "{z:?}");
        let (n, _) = f.histogram_and_depth(&[0.0, 0.0, 3.0, 1.0], Some(1.4), 0.15, None, &mut h);
        assert_eq!(n, 0, "skin pixels outside the depth gate are not counted");
    }
}
