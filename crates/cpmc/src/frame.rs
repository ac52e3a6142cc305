//! One frame as every CPMC variant reads it: the depth-band foreground and largest blob
//! (Algorithm 1 [G] / 4.1 [S]), a lazily filled cache of each pixel's colour bin, and the
//! box histograms of the likelihood.
//!
//! [C] for speed, the foreground blob is labelled on a grid of every `stride`-th pixel and the
//! box histograms sample the same grid (the papers label every pixel); a pixel belongs to
//! the blob when its grid cell does.

use std::cell::RefCell;
use vision::convert::hsv_of;
use vision::histogram::HsvBins;
use vision::{DepthImage, Mask, Rgb8};

/// Bins of the likelihood histograms ([C] 8 x 8 x 4 HSV).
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
    /// Colour bin per pixel, `u16::MAX` until computed.
    bins: RefCell<Vec<u16>>,
    bin_of: HsvBins,
}

impl<'a> Frame<'a> {
    /// The frame with the foreground `near_m..=far_m`, keeping only the largest 8-connected
    /// blob of the depth band (on the grid).
    pub fn new(
        colour: &'a Rgb8,
        depth: &'a DepthImage,
        stride: usize,
        near_m: f64,
        far_m: f64,
    ) -> Self {
        let stride = stride.max(1);
        let (w, h) = (depth.width(), depth.height());
        let (grid_w, grid_h) = (w.div_ceil(stride), h.div_ceil(stride));
        let mut band = Mask::new(grid_w, grid_h, false);
        for gy in 0..grid_h {
            let row = depth.row(gy * stride);
            let out = band.row_mut(gy);
            for (gx, m) in out.iter_mut().enumerate() {
                let z = f64::from(row[gx * stride]);
                *m = z.is_finite() && z >= near_m && z <= far_m;
            }
        }
        let components =
            vision::components::label_mask(&band, vision::components::Connectivity::Eight);
        let grid = match components.largest() {
            Some(c) => components
                .labels()
                .as_slice()
                .iter()
                .map(|&l| l == c.label)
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
            bins: RefCell::new(vec![u16::MAX; w * h]),
            bin_of: likelihood_bins(),
        }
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

    /// The likelihood bin of pixel (u, v), computed once per frame.
    #[inline]
    pub fn bin(&self, u: usize, v: usize) -> usize {
        let w = self.depth.width();
        let mut bins = self.bins.borrow_mut();
        let slot = &mut bins[v * w + u];
        if *slot == u16::MAX {
            *slot = self.bin_of.index(hsv_of(*self.colour.at(u, v))) as u16;
        }
        usize::from(*slot)
    }

    /// The depth at (u, v) when it is a valid reading (m).
    #[inline]
    pub fn depth_at(&self, u: usize, v: usize) -> Option<f64> {
        let z = f64::from(*self.depth.at(u, v));
        (z.is_finite() && z > 0.0).then_some(z)
    }

    /// The normalised histogram of the foreground grid pixels of `b` whose depth is within
    /// `gate_m` of `z_m` (no gate when `z_m` is `None`), and the pixels it counted.
    pub fn histogram(
        &self,
        b: &PixelBox,
        z_m: Option<f64>,
        gate_m: f64,
        out: &mut Vec<f32>,
    ) -> usize {
        out.clear();
        out.resize(self.bin_of.len(), 0.0);
        let mut n = 0usize;
        for (u, v) in self.grid_pixels(b) {
            if !self.foreground(u, v) {
                continue;
            }
            if let Some(z) = z_m
                && self.depth_at(u, v).is_some_and(|d| (d - z).abs() > gate_m)
            {
                continue;
            }
            out[self.bin(u, v)] += 1.0;
            n += 1;
        }
        if n > 0 {
            let inv = 1.0 / n as f32;
            out.iter_mut().for_each(|c| *c *= inv);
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
        let f = Frame::new(&colour, &depth, 1, 0.4, 2.0);
        assert!(f.foreground(0, 0) && f.foreground(4, 5));
        assert!(!f.foreground(10, 2) && !f.foreground(7, 2));
        let mut h = Vec::new();
        let n = f.histogram(&[0.0, 0.0, 11.0, 5.0], None, 0.15, &mut h);
        assert_eq!(n, 30);
        assert!((h.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert_eq!(f.median_depth(&[0.0, 0.0, 11.0, 5.0]), Some(1.0));
    }
}
