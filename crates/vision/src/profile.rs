//! Intensity profiles along line segments and sub-pixel search for edges in them.
//!
//! DigitEyes (Rehg and Kanade 1993) measures each link by sampling the grey image along short
//! slices perpendicular to the projected cylinder axis and taking the derivative peak of the
//! expected sign as the link's occluding edge. This module provides those pieces:
//!
//! * [`Segment`]: a slice in image coordinates (pixel centres at integers), with
//!   [`Segment::perpendicular`] to build one across a projected axis;
//! * [`sample_segment`]: `n` bilinear samples, evenly spaced from start to end inclusive;
//! * [`derivative`]: central differences of a profile, per sample;
//! * [`find_peak`]: the strongest (or nearest) local extremum of the derivative with the
//!   requested [`Polarity`], located to sub-sample precision by a parabola through the peak
//!   sample and its two neighbours;
//! * [`EdgeSearch`]: all three with owned buffers, returning the edge in pixels.
//!
//! Nothing here allocates once the caller's buffers exist: it runs for many slices per frame.

use crate::image::GrayF32;

/// A line segment in image coordinates, pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// First sample position (x, y).
    pub start: [f32; 2],
    /// Last sample position (x, y).
    pub end: [f32; 2],
}

impl Segment {
    /// The segment from `start` to `end`.
    pub const fn new(start: [f32; 2], end: [f32; 2]) -> Self {
        Self { start, end }
    }

    /// The slice through `centre` perpendicular to `direction` (e.g. a projected cylinder
    /// axis), extending `half_length_px` either side. It runs along the normal
    /// `n = (-dy, dx) / |d|`, i.e. `direction` turned 90 degrees clockwise on screen (y points
    /// down): from `centre - half_length n` to `centre + half_length n`, so a
    /// [`Polarity::Rising`] edge brightens in the direction of `n`. `None` if `direction` is
    /// zero or not finite.
    pub fn perpendicular(
        centre: [f32; 2],
        direction: [f32; 2],
        half_length_px: f32,
    ) -> Option<Self> {
        let length = direction[0].hypot(direction[1]);
        if !(length.is_finite() && length > 0.0) {
            return None;
        }
        let normal = [-direction[1] / length, direction[0] / length];
        let offset = normal.map(|n| n * half_length_px);
        Some(Self::new(
            [centre[0] - offset[0], centre[1] - offset[1]],
            [centre[0] + offset[0], centre[1] + offset[1]],
        ))
    }

    /// Length in pixels.
    pub fn length(&self) -> f32 {
        (self.end[0] - self.start[0]).hypot(self.end[1] - self.start[1])
    }

    /// The point at fraction `t` of the way from start (0) to end (1).
    pub fn point_at(&self, t: f32) -> [f32; 2] {
        [
            self.start[0] + t * (self.end[0] - self.start[0]),
            self.start[1] + t * (self.end[1] - self.start[1]),
        ]
    }

    /// The fraction along the segment of (possibly fractional) sample `index` among `samples`
    /// evenly spaced samples, start and end included (a single sample sits at the midpoint).
    pub fn fraction_of_sample(index: f32, samples: usize) -> f32 {
        if samples < 2 {
            0.5
        } else {
            index / (samples - 1) as f32
        }
    }

    /// Distance in pixels between consecutive samples when taking `samples` samples.
    pub fn sample_spacing_px(&self, samples: usize) -> f32 {
        if samples < 2 {
            0.0
        } else {
            self.length() / (samples - 1) as f32
        }
    }
}

/// A profile sample fell outside the image (the slice should be skipped or shortened).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("profile segment leaves the image")]
pub struct OutsideImage;

/// Fills `out` with bilinear samples of `image` evenly spaced along `segment`, start and end
/// included (`out.len()` samples). Fails if any sample lies outside
/// [0, width - 1] x [0, height - 1]; `out` is then partly written.
pub fn sample_segment(
    image: &GrayF32,
    segment: &Segment,
    out: &mut [f32],
) -> Result<(), OutsideImage> {
    let samples = out.len();
    for (i, value) in out.iter_mut().enumerate() {
        let [x, y] = segment.point_at(Segment::fraction_of_sample(i as f32, samples));
        *value = image.bilinear(x, y).ok_or(OutsideImage)?;
    }
    Ok(())
}

/// Central differences of `profile` into `out`, per sample: `(p[i + 1] - p[i - 1]) / 2`, and
/// one-sided differences at the two ends (0 for a single sample). Divide by the sample spacing
/// for grey units per pixel.
///
/// # Panics
/// If `out` and `profile` differ in length.
pub fn derivative(profile: &[f32], out: &mut [f32]) {
    assert_eq!(
        profile.len(),
        out.len(),
        "derivative needs one output per sample"
    );
    let n = profile.len();
    if n < 2 {
        out.fill(0.0);
        return;
    }
    out[0] = profile[1] - profile[0];
    out[n - 1] = profile[n - 1] - profile[n - 2];
    for (o, window) in out[1..n - 1].iter_mut().zip(profile.windows(3)) {
        *o = 0.5 * (window[2] - window[0]);
    }
}

/// Which sign of derivative peak is wanted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Polarity {
    /// Positive derivative: the profile gets brighter from start to end.
    Rising,
    /// Negative derivative: the profile gets darker from start to end.
    Falling,
    /// Either sign (largest magnitude).
    Either,
}

impl Polarity {
    /// The derivative as seen by this polarity: a peak is a local maximum of this.
    #[inline]
    fn oriented(self, d: f32) -> f32 {
        match self {
            Self::Rising => d,
            Self::Falling => -d,
            Self::Either => d.abs(),
        }
    }
}

/// Which of several peaks [`find_peak`] returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PeakChoice {
    /// The one of greatest magnitude (the first one on ties).
    Strongest,
    /// The one nearest to this (fractional) sample index (the first one on ties).
    NearestTo(f32),
}

/// A derivative peak.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// Sub-sample position: sample index plus the parabolic offset, in (i - 0.5, i + 0.5).
    pub position: f32,
    /// Interpolated derivative at the peak, signed, per sample.
    pub value: f32,
}

/// Finds the derivative peak of `polarity` whose magnitude is at least `min_magnitude` (per
/// sample), choosing among several with `choice`; `None` if there is none.
///
/// A peak is a sample strictly above its left neighbour and at least its right one (as
/// oriented by the polarity), so the first and last samples never are; a two-sample plateau
/// gives one peak between them. The parabola through the peak and its neighbours places it
/// to sub-sample precision.
pub fn find_peak(
    derivative: &[f32],
    polarity: Polarity,
    min_magnitude: f32,
    choice: PeakChoice,
) -> Option<Peak> {
    let peaks = derivative.windows(3).enumerate().filter_map(|(i, w)| {
        let [left, centre, right] = [w[0], w[1], w[2]].map(|d| polarity.oriented(d));
        (centre > left && centre >= right && centre >= min_magnitude).then(|| {
            let (offset, height) = parabolic_peak(left, centre, right);
            Peak {
                position: (i + 1) as f32 + offset,
                value: height * w[1].signum(),
            }
        })
    });
    match choice {
        PeakChoice::Strongest => peaks.reduce(|best, p| {
            if p.value.abs() > best.value.abs() {
                p
            } else {
                best
            }
        }),
        PeakChoice::NearestTo(target) => peaks.reduce(|best, p| {
            if (p.position - target).abs() < (best.position - target).abs() {
                p
            } else {
                best
            }
        }),
    }
}

/// Offset in [-0.5, 0.5] and height of the vertex of the parabola through (-1, left),
/// (0, centre), (1, right), for a centre at least as high as its neighbours.
#[inline]
fn parabolic_peak(left: f32, centre: f32, right: f32) -> (f32, f32) {
    let curvature = left - 2.0 * centre + right;
    if curvature >= 0.0 {
        return (0.0, centre);
    }
    let offset = (0.5 * (left - right) / curvature).clamp(-0.5, 0.5);
    (offset, centre - 0.25 * (left - right) * offset)
}

/// An edge found by [`EdgeSearch::search`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeHit {
    /// Image position (x, y) of the edge, pixels.
    pub point: [f32; 2],
    /// Signed distance from the segment's midpoint to the edge, pixels, positive towards the
    /// end: for a slice centred on a prediction, the measured edge displacement along the
    /// slice.
    pub offset_from_centre_px: f32,
    /// Interpolated derivative at the edge, grey units per pixel, signed.
    pub gradient: f32,
}

/// Samples, differentiates and searches slices with owned buffers of a fixed sample count.
///
/// Choose the sample count for a spacing of about one pixel: bilinear interpolation is linear
/// between pixel centres, so finer sampling adds no information and pulls sub-pixel peaks
/// towards the middle of the steepest pixel interval (by up to about 0.1 px on sharp edges).
#[derive(Clone, Debug)]
pub struct EdgeSearch {
    samples: Vec<f32>,
    derivative: Vec<f32>,
}

impl EdgeSearch {
    /// Buffers for slices of `samples` samples (at least 3 are needed to find a peak).
    pub fn new(samples: usize) -> Self {
        Self {
            samples: vec![0.0; samples],
            derivative: vec![0.0; samples],
        }
    }

    /// The profile of the last searched slice.
    pub fn profile(&self) -> &[f32] {
        &self.samples
    }

    /// The derivative of the last searched slice, per sample.
    pub fn derivative(&self) -> &[f32] {
        &self.derivative
    }

    /// Finds the edge of `polarity` along `segment` with a gradient of at least
    /// `min_gradient` grey units per pixel. [`PeakChoice::NearestTo`] takes a sample index.
    pub fn search(
        &mut self,
        image: &GrayF32,
        segment: &Segment,
        polarity: Polarity,
        min_gradient: f32,
        choice: PeakChoice,
    ) -> Result<Option<EdgeHit>, OutsideImage> {
        sample_segment(image, segment, &mut self.samples)?;
        derivative(&self.samples, &mut self.derivative);
        let n = self.samples.len();
        let spacing = segment.sample_spacing_px(n);
        if spacing <= 0.0 {
            return Ok(None);
        }
        let peak = find_peak(&self.derivative, polarity, min_gradient * spacing, choice);
        Ok(peak.map(|peak| {
            let fraction = Segment::fraction_of_sample(peak.position, n);
            EdgeHit {
                point: segment.point_at(fraction),
                offset_from_centre_px: (fraction - 0.5) * segment.length(),
                gradient: peak.value / spacing,
            }
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A smooth step rising (or falling) through sample position `at`.
    fn step_profile(n: usize, at: f32, width: f32, rising: bool) -> Vec<f32> {
        let sign = if rising { 1.0 } else { -1.0 };
        (0..n)
            .map(|i| 0.5 + 0.3 * sign * ((i as f32 - at) / width).tanh())
            .collect()
    }

    #[test]
    fn derivative_of_a_ramp_is_its_slope() {
        let ramp: Vec<f32> = (0..6).map(|i| 2.0 * i as f32).collect();
        let mut d = vec![0.0; 6];
        derivative(&ramp, &mut d);
        assert_eq!(d, vec![2.0; 6]);
        let mut one = [5.0];
        derivative(&[3.0], &mut one);
        assert_eq!(one, [0.0]);
    }

    #[test]
    fn parabola_vertex_is_exact_for_a_sampled_parabola() {
        // y = 4 - (x - 0.3)^2 sampled at -1, 0, 1.
        let y = |x: f32| 4.0 - (x - 0.3) * (x - 0.3);
        let (offset, height) = parabolic_peak(y(-1.0), y(0.0), y(1.0));
        assert!((offset - 0.3).abs() < 1e-6 && (height - 4.0).abs() < 1e-6);
    }

    #[test]
    fn peaks_respect_polarity_threshold_and_choice() {
        let d = [0.0, 1.0, 0.0, -3.0, 0.0, 2.0, 0.0, 0.5, 0.0];
        let at = |p: Option<Peak>| p.map(|p| p.position);
        assert_eq!(
            at(find_peak(&d, Polarity::Rising, 0.1, PeakChoice::Strongest)),
            Some(5.0)
        );
        assert_eq!(
            at(find_peak(&d, Polarity::Falling, 0.1, PeakChoice::Strongest)),
            Some(3.0)
        );
        assert_eq!(
            at(find_peak(&d, Polarity::Either, 0.1, PeakChoice::Strongest)),
            Some(3.0)
        );
        assert_eq!(
            find_peak(&d, Polarity::Either, 0.1, PeakChoice::Strongest).map(|p| p.value),
            Some(-3.0)
        );
        assert_eq!(
            at(find_peak(
                &d,
                Polarity::Rising,
                0.1,
                PeakChoice::NearestTo(6.9)
            )),
            Some(7.0)
        );
        assert_eq!(
            at(find_peak(
                &d,
                Polarity::Rising,
                0.6,
                PeakChoice::NearestTo(6.9)
            )),
            Some(5.0)
        );
        assert_eq!(
            find_peak(&d, Polarity::Rising, 2.5, PeakChoice::Strongest),
            None
        );
        // A two-sample plateau is one peak half-way between.
        assert_eq!(
            at(find_peak(
                &[0.0, 2.0, 2.0, 0.0],
                Polarity::Rising,
                0.0,
                PeakChoice::Strongest
            )),
            Some(1.5)
        );
        // The end samples are never peaks.
        assert_eq!(
            find_peak(
                &[3.0, 1.0, 0.0, 1.0, 3.0],
                Polarity::Rising,
                0.0,
                PeakChoice::Strongest
            ),
            None
        );
    }

    #[test]
    fn perpendicular_slice_is_centred_and_normal_to_the_axis() {
        let slice = Segment::perpendicular([10.0, 5.0], [3.0, 0.0], 4.0).expect("non-zero axis");
        assert_eq!(slice, Segment::new([10.0, 1.0], [10.0, 9.0]));
        assert_eq!(slice.point_at(0.5), [10.0, 5.0]);
        assert_eq!(slice.sample_spacing_px(9), 1.0);
        assert!(Segment::perpendicular([0.0, 0.0], [0.0, 0.0], 1.0).is_none());
        assert!(Segment::perpendicular([0.0, 0.0], [f32::NAN, 1.0], 1.0).is_none());
    }

    #[test]
    fn slices_leaving_the_image_are_refused() {
        let image = GrayF32::new(10, 10, 0.5);
        let mut out = [0.0; 5];
        assert_eq!(
            sample_segment(&image, &Segment::new([1.0, 1.0], [9.0, 9.0]), &mut out),
            Ok(())
        );
        assert_eq!(
            sample_segment(&image, &Segment::new([1.0, 1.0], [9.5, 9.0]), &mut out),
            Err(OutsideImage)
        );
    }

    #[test]
    fn edge_search_reports_pixels_and_gradient_per_pixel() {
        // A vertical edge at x = 12.4 (brightening to the right), sampled every pixel.
        let image = GrayF32::from_fn(30, 10, |x, _| 0.5 + 0.3 * ((x as f32 - 12.4) / 2.0).tanh());
        let mut search = EdgeSearch::new(9);
        let slice = Segment::new([8.0, 5.0], [16.0, 5.0]);
        let hit = search
            .search(
                &image,
                &slice,
                Polarity::Rising,
                0.05,
                PeakChoice::Strongest,
            )
            .expect("inside");
        let hit = hit.expect("edge found");
        assert!(
            (hit.point[0] - 12.4).abs() < 0.03 && hit.point[1] == 5.0,
            "{hit:?}"
        );
        assert!((hit.offset_from_centre_px - 0.4).abs() < 0.03);
        // The central difference over +-1 px of 0.3 tanh(x / 2) peaks at 0.3 tanh(0.5) grey per
        // pixel (the continuous slope, 0.15, is slightly higher).
        assert!(
            (hit.gradient - 0.3 * 0.5f32.tanh()).abs() < 0.003,
            "{}",
            hit.gradient
        );
        let falling = search
            .search(
                &image,
                &slice,
                Polarity::Falling,
                0.05,
                PeakChoice::Strongest,
            )
            .expect("inside");
        assert_eq!(falling, None);
    }

    proptest! {
        #[test]
        fn recovers_a_subpixel_step_location(at in 4.0f32..26.0, width in 0.7f32..3.0, rising in any::<bool>()) {
            let profile = step_profile(31, at, width, rising);
            let mut d = vec![0.0; profile.len()];
            derivative(&profile, &mut d);
            let polarity = if rising { Polarity::Rising } else { Polarity::Falling };
            let peak = find_peak(&d, polarity, 0.01, PeakChoice::Strongest);
            prop_assert!(peak.is_some());
            let peak = peak.unwrap_or(Peak { position: f32::NAN, value: 0.0 });
            prop_assert!((peak.position - at).abs() < 0.1, "found {} for a step at {}", peak.position, at);
            prop_assert_eq!(peak.value > 0.0, rising);
            let wrong = if rising { Polarity::Falling } else { Polarity::Rising };
            prop_assert_eq!(find_peak(&d, wrong, 0.01, PeakChoice::Strongest), None);
        }
    }
}
