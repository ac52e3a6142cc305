//! HSV colour histograms and the Bhattacharyya distance between them.
//!
//! The CPMC particle filters score a hypothesis by comparing the colour histogram of the
//! image region it predicts with a reference histogram (skin, face):
//! likelihood = exp(-lambda D^2) with the Bhattacharyya distance
//! D = sqrt(1 - sum_i sqrt(p_i q_i)) of the two normalised histograms (MATH.md).
//!
//! * Bins split hue (radians, [0, 2 pi)), saturation and value ([0, 1]) into equal intervals;
//!   see [`HsvBins`] for the layout. A single value bin gives the common hue-saturation
//!   histogram, which ignores brightness.
//! * Counts are `f32` weights (one per pixel unless [`Histogram::add`] is used with other
//!   weights); [`bhattacharyya_coefficient`] normalises on the fly, so histograms need not be
//!   normalised beforehand.
//! * For many regions of one frame (one per particle), convert the frame once with
//!   [`HsvBins::index_image`] and accumulate with [`Histogram::accumulate_indices`].

use std::f32::consts::TAU;

use crate::convert::Hsv;
use crate::image::{Image, Mask, Rect};

/// How an HSV histogram splits its axes; the bin of (h, s, v) is
/// `(h_bin * saturation_bins + s_bin) * value_bins + v_bin`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct HsvBins {
    hue: usize,
    saturation: usize,
    value: usize,
}

impl Default for HsvBins {
    /// 8 x 8 x 4 bins.
    fn default() -> Self {
        Self::new(8, 8, 4)
    }
}

impl HsvBins {
    /// Bins per axis (each at least 1; 0 is taken as 1).
    pub fn new(hue: usize, saturation: usize, value: usize) -> Self {
        Self {
            hue: hue.max(1),
            saturation: saturation.max(1),
            value: value.max(1),
        }
    }

    /// Bins along hue, saturation and value.
    pub fn per_axis(&self) -> (usize, usize, usize) {
        (self.hue, self.saturation, self.value)
    }

    /// Total number of bins.
    pub fn len(&self) -> usize {
        self.hue * self.saturation * self.value
    }

    /// Always false: every axis has at least one bin.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The bin of a colour. Values outside their range go to the nearest end bin; hue wraps.
    #[inline]
    pub fn index(&self, hsv: Hsv) -> usize {
        let h = axis_bin(hsv.hue_rad.rem_euclid(TAU) / TAU, self.hue);
        let s = axis_bin(hsv.saturation, self.saturation);
        let v = axis_bin(hsv.value, self.value);
        (h * self.saturation + s) * self.value + v
    }

    /// The bin of every pixel, for repeated histograms over regions of one image.
    ///
    /// # Panics
    /// If there are more than 65 536 bins (the index image is `u16`).
    pub fn index_image(&self, hsv: &Image<Hsv>) -> Image<u16> {
        assert!(
            self.len() <= usize::from(u16::MAX) + 1,
            "too many bins for a u16 index image"
        );
        hsv.map(|&p| self.index(p) as u16)
    }
}

/// Bin of `unit` in [0, 1] among `bins` equal intervals (clamped; NaN goes to bin 0).
#[inline]
fn axis_bin(unit: f32, bins: usize) -> usize {
    ((unit * bins as f32) as usize).min(bins - 1)
}

/// Which pixels of an image a histogram counts.
#[derive(Clone, Copy, Debug)]
pub enum Region<'a> {
    /// Every pixel.
    Whole,
    /// The pixels of a rectangle (clipped to the image).
    Rect(Rect),
    /// The pixels where the mask is true.
    Mask(&'a Mask),
    /// The pixels of a rectangle (clipped) where the mask is true.
    MaskedRect(&'a Mask, Rect),
}

impl Region<'_> {
    /// Calls `f` with every selected pixel of `image`.
    ///
    /// # Panics
    /// If the mask and the image differ in size.
    fn for_each<T>(&self, image: &Image<T>, mut f: impl FnMut(&T)) {
        let (rect, mask) = match *self {
            Region::Whole => (image.rect(), None),
            Region::Rect(rect) => (rect, None),
            Region::Mask(mask) => (image.rect(), Some(mask)),
            Region::MaskedRect(mask, rect) => (rect, Some(mask)),
        };
        if let Some(mask) = mask {
            assert!(
                mask.same_size(image),
                "region mask and image must have the same size"
            );
        }
        let rect = rect.clipped(image.width(), image.height());
        for y in rect.y..rect.y_end() {
            let pixels = &image.row(y)[rect.x..rect.x_end()];
            match mask {
                None => pixels.iter().for_each(&mut f),
                Some(mask) => {
                    let selected = &mask.row(y)[rect.x..rect.x_end()];
                    pixels
                        .iter()
                        .zip(selected)
                        .filter(|(_, m)| **m)
                        .for_each(|(p, _)| f(p));
                }
            }
        }
    }
}

/// A histogram over [`HsvBins`].
#[derive(Clone, Debug, PartialEq)]
pub struct Histogram {
    bins: HsvBins,
    counts: Vec<f32>,
}

impl Histogram {
    /// An empty histogram (all counts zero).
    pub fn new(bins: HsvBins) -> Self {
        Self {
            bins,
            counts: vec![0.0; bins.len()],
        }
    }

    /// The histogram of `region` of an HSV image.
    pub fn of_region(hsv: &Image<Hsv>, region: Region<'_>, bins: HsvBins) -> Self {
        let mut histogram = Self::new(bins);
        histogram.accumulate(hsv, region);
        histogram
    }

    /// The bin layout.
    pub fn bins(&self) -> HsvBins {
        self.bins
    }

    /// The counts, in the bin order of [`HsvBins`].
    pub fn counts(&self) -> &[f32] {
        &self.counts
    }

    /// Sum of all counts.
    pub fn total(&self) -> f32 {
        self.counts.iter().sum()
    }

    /// Sets every count to zero, keeping the allocation.
    pub fn clear(&mut self) {
        self.counts.fill(0.0);
    }

    /// Adds `weight` to the bin of `hsv`.
    #[inline]
    pub fn add(&mut self, hsv: Hsv, weight: f32) {
        self.counts[self.bins.index(hsv)] += weight;
    }

    /// Adds one count per selected pixel of an HSV image.
    pub fn accumulate(&mut self, hsv: &Image<Hsv>, region: Region<'_>) {
        let (bins, counts) = (self.bins, &mut self.counts);
        region.for_each(hsv, |&p| counts[bins.index(p)] += 1.0);
    }

    /// Adds one count per selected pixel of a bin-index image made by
    /// [`HsvBins::index_image`] with this histogram's bins.
    ///
    /// # Panics
    /// If an index is out of range (the index image was made with other bins).
    pub fn accumulate_indices(&mut self, indices: &Image<u16>, region: Region<'_>) {
        let counts = &mut self.counts;
        region.for_each(indices, |&i| counts[usize::from(i)] += 1.0);
    }

    /// Scales the counts to sum 1; returns false (and leaves the counts) if they sum to 0.
    pub fn normalize(&mut self) -> bool {
        let total = self.total();
        if total > 0.0 {
            self.counts.iter_mut().for_each(|c| *c /= total);
        }
        total > 0.0
    }

    /// Bhattacharyya distance to `other`, in [0, 1]; see [`bhattacharyya_distance`].
    pub fn bhattacharyya_distance(&self, other: &Self) -> f32 {
        bhattacharyya_distance(&self.counts, &other.counts)
    }
}

/// Bhattacharyya coefficient `sum_i sqrt(p_i q_i)` of the two histograms after normalising
/// each to sum 1, in [0, 1]: 1 for identical shapes, 0 for disjoint support or when either
/// histogram is empty. Counts must be non-negative.
///
/// # Panics
/// If the histograms have different lengths.
pub fn bhattacharyya_coefficient(p: &[f32], q: &[f32]) -> f32 {
    assert_eq!(p.len(), q.len(), "histograms must have the same bins");
    let (mut overlap, mut p_total, mut q_total) = (0.0f64, 0.0f64, 0.0f64);
    for (&a, &b) in p.iter().zip(q) {
        let (a, b) = (f64::from(a), f64::from(b));
        overlap += (a * b).sqrt();
        p_total += a;
        q_total += b;
    }
    if p_total <= 0.0 || q_total <= 0.0 {
        return 0.0;
    }
    (overlap / (p_total * q_total).sqrt()).clamp(0.0, 1.0) as f32
}

/// Bhattacharyya distance `D = sqrt(1 - BC)` (MATH.md), in [0, 1]: 0 for histograms of the
/// same shape, 1 for disjoint ones or when either is empty. Symmetric.
///
/// # Panics
/// If the histograms have different lengths.
pub fn bhattacharyya_distance(p: &[f32], q: &[f32]) -> f32 {
    (1.0 - bhattacharyya_coefficient(p, q)).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convert::{hsv_of, rgb_to_hsv};
    use crate::image::Rgb8;
    use proptest::prelude::*;

    fn histogram_strategy() -> impl Strategy<Value = (Vec<f32>, Vec<f32>)> {
        (1usize..40).prop_flat_map(|n| {
            let counts = || prop::collection::vec(prop_oneof![Just(0.0f32), 0.0f32..100.0], n);
            (counts(), counts())
        })
    }

    #[test]
    fn bins_are_laid_out_hue_major() {
        let bins = HsvBins::new(4, 3, 2);
        assert_eq!(bins.len(), 24);
        let hsv = |h: f32, s, v| Hsv {
            hue_rad: h,
            saturation: s,
            value: v,
        };
        assert_eq!(bins.index(hsv(0.0, 0.0, 0.0)), 0);
        assert_eq!(bins.index(hsv(TAU - 1e-4, 1.0, 1.0)), 23);
        assert_eq!(bins.index(hsv(TAU / 4.0, 0.5, 0.2)), (3 + 1) * 2);
        assert_eq!(
            bins.index(hsv(-0.1, 2.0, -1.0)),
            (3 * 3 + 2) * 2,
            "hue wraps, others clamp"
        );
        assert_eq!(HsvBins::new(0, 0, 0).len(), 1);
    }

    #[test]
    fn regions_select_the_right_pixels() {
        // Left half red, right half green.
        let rgb = Rgb8::from_fn(6, 4, |x, _| if x < 3 { [255, 0, 0] } else { [0, 255, 0] });
        let hsv = rgb_to_hsv(&rgb);
        let bins = HsvBins::new(6, 1, 1);
        let red = bins.index(hsv_of([255, 0, 0]));
        let green = bins.index(hsv_of([0, 255, 0]));
        let whole = Histogram::of_region(&hsv, Region::Whole, bins);
        assert_eq!((whole.counts()[red], whole.counts()[green]), (12.0, 12.0));
        let rect = Histogram::of_region(&hsv, Region::Rect(Rect::new(2, 1, 10, 10)), bins);
        assert_eq!(
            (rect.counts()[red], rect.counts()[green]),
            (3.0, 9.0),
            "clipped rectangle"
        );
        let mask = Mask::from_fn(6, 4, |x, y| x == y);
        let masked = Histogram::of_region(&hsv, Region::Mask(&mask), bins);
        assert_eq!((masked.counts()[red], masked.counts()[green]), (3.0, 1.0));
        let both =
            Histogram::of_region(&hsv, Region::MaskedRect(&mask, Rect::new(1, 0, 2, 4)), bins);
        assert_eq!(both.total(), 2.0);

        let mut from_indices = Histogram::new(bins);
        from_indices.accumulate_indices(
            &bins.index_image(&hsv),
            Region::Rect(Rect::new(2, 1, 10, 10)),
        );
        assert_eq!(from_indices, rect);
    }

    #[test]
    fn normalisation_and_distance_of_known_histograms() {
        let mut h = Histogram::new(HsvBins::new(2, 1, 1));
        assert!(!h.normalize());
        h.add(Hsv::default(), 3.0);
        h.add(
            Hsv {
                hue_rad: 4.0,
                ..Hsv::default()
            },
            1.0,
        );
        assert!(h.normalize());
        assert_eq!(h.counts(), &[0.75, 0.25]);
        // p = (0.75, 0.25), q = (0, 1): BC = 0.5, D = sqrt(0.5).
        let d = bhattacharyya_distance(h.counts(), &[0.0, 1.0]);
        assert!((d - 0.5f32.sqrt()).abs() < 1e-6);
        assert_eq!(bhattacharyya_distance(&[1.0, 0.0], &[0.0, 1.0]), 1.0);
        assert_eq!(bhattacharyya_distance(&[0.0, 0.0], &[0.0, 1.0]), 1.0);
    }

    proptest! {
        #[test]
        fn bhattacharyya_distance_is_a_bounded_symmetric_dissimilarity((p, q) in histogram_strategy(), scale in 0.01f32..100.0) {
            let d = bhattacharyya_distance(&p, &q);
            prop_assert!((0.0..=1.0).contains(&d));
            prop_assert_eq!(d, bhattacharyya_distance(&q, &p));
            if p.iter().any(|&c| c > 0.0) {
                prop_assert_eq!(bhattacharyya_distance(&p, &p), 0.0);
                // Scale-invariant: normalisation happens inside.
                let scaled: Vec<f32> = p.iter().map(|c| c * scale).collect();
                prop_assert!(bhattacharyya_distance(&p, &scaled) < 1e-3);
            }
        }
    }
}
