//! Lucas-Kanade optical flow: pyramidal, iterative, at given points or densely over a mask.
//!
//! For a point p of the previous image I, [`track_points`] finds the displacement d such that
//! the square window around p in I matches the window around p + d in the next image J, in the
//! least-squares sense (Lucas and Kanade 1981), coarse to fine over Gaussian pyramids
//! ([`Pyramid`]) as in Bouguet's "Pyramidal implementation of the Lucas Kanade feature
//! tracker" (2000):
//!
//! * at each level, the template I and its gradient (central differences) are sampled once
//!   around p / 2^l with bilinear interpolation; the structure tensor
//!   G = sum [Ix^2, IxIy; IxIy, Iy^2] is fixed, and each iteration solves G eta = b with
//!   b = sum (I - J(x + d)) [Ix, Iy] (inverse-compositional form);
//! * the estimate at level l seeds level l - 1 as 2 d;
//! * positions are continuous with pixel centres at integers; samples beyond the image repeat
//!   its border pixels.
//!
//! Quality: [`PointFlow::min_eigenvalue`] is the smaller eigenvalue of G divided by the number
//! of window pixels, in (grey units per pixel)^2, the mean squared gradient along the
//! window's weakest direction. Windows below [`LkParams::min_eigenvalue`] at any level are
//! reported as [`FlowStatus::LowTexture`] (the aperture problem).
//!
//! Points are independent and run in parallel; results are bit-identical for any thread count.

use rayon::prelude::*;

use crate::filter::Pyramid;
use crate::image::{GrayF32, Image, Mask};

/// Parameters of the tracker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LkParams {
    /// The window is (2 r + 1) x (2 r + 1) pixels at every level.
    pub window_radius: usize,
    /// Pyramid levels used (at most the number both pyramids have; 1 = no pyramid).
    pub levels: usize,
    /// Iterations per level at most.
    pub max_iterations: usize,
    /// Stop iterating at a level when the update is shorter than this, pixels of that level.
    pub epsilon_px: f32,
    /// Reject windows whose normalised smaller eigenvalue is below this,
    /// (grey units per pixel)^2.
    pub min_eigenvalue: f32,
}

impl Default for LkParams {
    /// 15 x 15 window, 3 levels, 20 iterations, 0.01 px, 1e-5 (grey/px)^2 (an RMS gradient of
    /// about 0.003 grey per pixel, under one 8-bit grey level per pixel).
    fn default() -> Self {
        Self {
            window_radius: 7,
            levels: 3,
            max_iterations: 20,
            epsilon_px: 0.01,
            min_eigenvalue: 1e-5,
        }
    }
}

/// How tracking a point ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FlowStatus {
    /// The update fell below `epsilon_px` at the finest level.
    Converged,
    /// Still moving after `max_iterations` at the finest level; the flow is the last estimate.
    MaxIterations,
    /// The window has too little texture (see [`LkParams::min_eigenvalue`]); the flow is zero.
    LowTexture,
    /// The point, or its tracked position, lies outside the image.
    LeftImage,
}

/// The flow found for one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointFlow {
    /// Displacement (dx, dy) in pixels from the previous to the next image.
    pub flow: [f32; 2],
    /// How tracking ended.
    pub status: FlowStatus,
    /// Normalised smaller eigenvalue of the structure tensor at the finest level,
    /// (grey units per pixel)^2; 0 if the point was never inside the image.
    pub min_eigenvalue: f32,
    /// Iterations spent at the finest level.
    pub iterations: usize,
}

impl PointFlow {
    /// Whether `flow` can be used ([`FlowStatus::Converged`] or [`FlowStatus::MaxIterations`]).
    pub fn is_valid(&self) -> bool {
        matches!(
            self.status,
            FlowStatus::Converged | FlowStatus::MaxIterations
        )
    }

    fn failed(status: FlowStatus, min_eigenvalue: f32) -> Self {
        Self {
            flow: [0.0; 2],
            status,
            min_eigenvalue,
            iterations: 0,
        }
    }
}

/// Tracks `points` (pixel coordinates in the previous image) from `prev` to `next`, starting
/// from zero displacement.
pub fn track_points(
    prev: &Pyramid,
    next: &Pyramid,
    points: &[[f32; 2]],
    params: &LkParams,
) -> Vec<PointFlow> {
    points
        .par_iter()
        .map_init(Window::default, |window, &p| {
            window.track(prev, next, p, [0.0; 2], params)
        })
        .collect()
}

/// Like [`track_points`] with an initial displacement per point (e.g. a motion prediction).
///
/// # Panics
/// If `guesses` and `points` differ in length.
pub fn track_points_with_guesses(
    prev: &Pyramid,
    next: &Pyramid,
    points: &[[f32; 2]],
    guesses: &[[f32; 2]],
    params: &LkParams,
) -> Vec<PointFlow> {
    assert_eq!(points.len(), guesses.len(), "one guess per point");
    points
        .par_iter()
        .zip(guesses)
        .map_init(Window::default, |window, (&p, &g)| {
            window.track(prev, next, p, g, params)
        })
        .collect()
}

/// Dense flow: the flow of every pixel where `mask` is true.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseFlow {
    /// Displacement (dx, dy) in pixels; zero where not valid.
    pub flow: Image<[f32; 2]>,
    /// Normalised smaller eigenvalue per pixel, (grey units per pixel)^2; 0 outside the mask.
    pub min_eigenvalue: GrayF32,
    /// Where `flow` is valid (inside the mask and [`PointFlow::is_valid`]).
    pub valid: Mask,
}

/// Runs [`track_points`] at every `true` pixel of `mask` (same size as the base level of
/// `prev`). Costs one point track per masked pixel: restrict the mask to the foreground.
///
/// # Panics
/// If `mask` and `prev`'s base level differ in size.
pub fn dense_flow(prev: &Pyramid, next: &Pyramid, mask: &Mask, params: &LkParams) -> DenseFlow {
    assert!(
        mask.same_size(prev.level(0)),
        "mask and image must have the same size"
    );
    let (width, height) = mask.size();
    let mut flows = Image::new(width, height, None);
    flows.par_rows_mut_with(Window::default, |window, y, row| {
        for (x, out) in row.iter_mut().enumerate().filter(|(x, _)| *mask.at(*x, y)) {
            *out = Some(window.track(prev, next, [x as f32, y as f32], [0.0; 2], params));
        }
    });
    DenseFlow {
        flow: flows.map(|f| f.filter(PointFlow::is_valid).map_or([0.0; 2], |f| f.flow)),
        min_eigenvalue: flows.map(|f| f.map_or(0.0, |f| f.min_eigenvalue)),
        valid: flows.map(|f| f.is_some_and(|f| f.is_valid())),
    }
}

/// Per-thread scratch: the template, its gradient and the warped next window.
#[derive(Clone, Debug, Default)]
struct Window {
    /// Previous image on a grid one pixel wider than the window on every side.
    grid: Vec<f32>,
    template: Vec<f32>,
    gx: Vec<f32>,
    gy: Vec<f32>,
    /// Next image over the window at the current displacement.
    warped: Vec<f32>,
    /// Clamped column pairs for [`sample_grid`].
    columns: Vec<[usize; 2]>,
}

/// The 2 x 2 structure tensor [a b; b c] of a window.
#[derive(Clone, Copy, Debug)]
struct Tensor {
    a: f64,
    b: f64,
    c: f64,
}

impl Tensor {
    fn determinant(&self) -> f64 {
        self.a * self.c - self.b * self.b
    }

    fn min_eigenvalue(&self) -> f64 {
        0.5 * ((self.a + self.c) - ((self.a - self.c).powi(2) + 4.0 * self.b * self.b).sqrt())
    }

    /// G^-1 r.
    fn solve(&self, r: [f64; 2]) -> [f64; 2] {
        let det = self.determinant();
        [
            (self.c * r[0] - self.b * r[1]) / det,
            (self.a * r[1] - self.b * r[0]) / det,
        ]
    }
}

impl Window {
    /// Tracks one point coarse to fine.
    fn track(
        &mut self,
        prev: &Pyramid,
        next: &Pyramid,
        point: [f32; 2],
        guess: [f32; 2],
        params: &LkParams,
    ) -> PointFlow {
        let base = prev.level(0);
        if base.bilinear(point[0], point[1]).is_none() || !next.level(0).same_size(base) {
            return PointFlow::failed(FlowStatus::LeftImage, 0.0);
        }
        let levels = params.levels.clamp(1, prev.len().min(next.len()));
        let coarsest_scale = (1u32 << (levels - 1)) as f32;
        let mut d = guess.map(|g| g / coarsest_scale);
        let mut finest = PointFlow::failed(FlowStatus::LeftImage, 0.0);
        for level in (0..levels).rev() {
            let scale = (1u32 << level) as f32;
            let at = point.map(|p| p / scale);
            let tensor = self.sample_template(prev.level(level), at, params.window_radius);
            let min_eigenvalue = (tensor.min_eigenvalue() / self.template.len() as f64) as f32;
            if min_eigenvalue < params.min_eigenvalue || tensor.determinant() <= f64::EPSILON {
                return PointFlow::failed(FlowStatus::LowTexture, min_eigenvalue);
            }
            let (refined, iterations, converged) =
                self.refine(next.level(level), at, d, &tensor, params);
            finest = PointFlow {
                flow: refined,
                status: if converged {
                    FlowStatus::Converged
                } else {
                    FlowStatus::MaxIterations
                },
                min_eigenvalue,
                iterations,
            };
            d = refined.map(|v| 2.0 * v);
        }
        let tracked = [point[0] + finest.flow[0], point[1] + finest.flow[1]];
        if next.level(0).bilinear(tracked[0], tracked[1]).is_none() {
            finest.status = FlowStatus::LeftImage;
        }
        finest
    }

    /// Samples the template and its central-difference gradient around `at`; returns the
    /// structure tensor.
    fn sample_template(&mut self, image: &GrayF32, at: [f32; 2], radius: usize) -> Tensor {
        let side = 2 * radius + 3;
        sample_grid(image, at, radius + 1, &mut self.columns, &mut self.grid);
        self.template.clear();
        self.gx.clear();
        self.gy.clear();
        let mut tensor = Tensor {
            a: 0.0,
            b: 0.0,
            c: 0.0,
        };
        for y in 1..side - 1 {
            let (above, row, below) = (
                &self.grid[(y - 1) * side..],
                &self.grid[y * side..],
                &self.grid[(y + 1) * side..],
            );
            for x in 1..side - 1 {
                let gx = 0.5 * (row[x + 1] - row[x - 1]);
                let gy = 0.5 * (below[x] - above[x]);
                self.template.push(row[x]);
                self.gx.push(gx);
                self.gy.push(gy);
                let (gx, gy) = (f64::from(gx), f64::from(gy));
                tensor.a += gx * gx;
                tensor.b += gx * gy;
                tensor.c += gy * gy;
            }
        }
        tensor
    }

    /// Gauss-Newton iterations at one level from displacement `d`; returns the displacement,
    /// the iterations used and whether the update fell below epsilon.
    fn refine(
        &mut self,
        image: &GrayF32,
        at: [f32; 2],
        mut d: [f32; 2],
        tensor: &Tensor,
        params: &LkParams,
    ) -> ([f32; 2], usize, bool) {
        let epsilon_sq = f64::from(params.epsilon_px).powi(2);
        for iteration in 1..=params.max_iterations {
            sample_grid(
                image,
                [at[0] + d[0], at[1] + d[1]],
                params.window_radius,
                &mut self.columns,
                &mut self.warped,
            );
            let mut mismatch = [0.0f64; 2];
            for (((&t, &j), &gx), &gy) in self
                .template
                .iter()
                .zip(&self.warped)
                .zip(&self.gx)
                .zip(&self.gy)
            {
                let residual = f64::from(t - j);
                mismatch[0] += residual * f64::from(gx);
                mismatch[1] += residual * f64::from(gy);
            }
            let step = tensor.solve(mismatch);
            d = [d[0] + step[0] as f32, d[1] + step[1] as f32];
            if !d.iter().all(|v| v.is_finite()) {
                return ([0.0; 2], iteration, false);
            }
            if step[0] * step[0] + step[1] * step[1] < epsilon_sq {
                return (d, iteration, true);
            }
        }
        (d, params.max_iterations, false)
    }
}

/// Bilinear samples of `image` on the (2 r + 1)^2 integer-spaced grid centred on `centre`, row
/// by row, into `out`; samples beyond the image repeat its border (same values as
/// [`GrayF32::bilinear_clamped`]). All samples share one pair of fractional offsets, so the
/// weights are computed once per window.
fn sample_grid(
    image: &GrayF32,
    centre: [f32; 2],
    radius: usize,
    columns: &mut Vec<[usize; 2]>,
    out: &mut Vec<f32>,
) {
    out.clear();
    if image.as_slice().is_empty() {
        return;
    }
    let r = radius as i64;
    let (x_floor, y_floor) = (centre[0].floor(), centre[1].floor());
    let (fx, fy) = (centre[0] - x_floor, centre[1] - y_floor);
    let clamp_to = |v: i64, n: usize| v.clamp(0, n as i64 - 1) as usize;
    // Far outside the image every tap clamps to the border; `as i64` saturates, no overflow.
    let (x0, y0) = (x_floor as i64, y_floor as i64);
    columns.clear();
    columns.extend(
        (x0 - r..=x0 + r).map(|x| [clamp_to(x, image.width()), clamp_to(x + 1, image.width())]),
    );
    let weights = [
        (1.0 - fx) * (1.0 - fy),
        fx * (1.0 - fy),
        (1.0 - fx) * fy,
        fx * fy,
    ];
    for y in y0 - r..=y0 + r {
        let (top, bottom) = (
            image.row(clamp_to(y, image.height())),
            image.row(clamp_to(y + 1, image.height())),
        );
        out.extend(columns.iter().map(|&[a, b]| {
            weights[0] * top[a]
                + weights[1] * top[b]
                + weights[2] * bottom[a]
                + weights[3] * bottom[b]
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::smooth_test_image;
    use proptest::prelude::*;

    fn pyramids(shift: (f32, f32), levels: usize) -> (Pyramid, Pyramid) {
        let prev = smooth_test_image(64, 64, (0.0, 0.0));
        let next = smooth_test_image(64, 64, shift);
        (Pyramid::new(&prev, levels), Pyramid::new(&next, levels))
    }

    #[test]
    fn flat_window_is_low_texture() {
        let flat = Pyramid::new(&GrayF32::new(40, 40, 0.5), 2);
        let result = track_points(&flat, &flat, &[[20.0, 20.0]], &LkParams::default());
        assert_eq!(result[0].status, FlowStatus::LowTexture);
        assert!(!result[0].is_valid());
    }

    #[test]
    fn points_outside_the_image_are_reported() {
        let (prev, next) = pyramids((0.0, 0.0), 2);
        let result = track_points(
            &prev,
            &next,
            &[[-1.0, 5.0], [64.0, 3.0], [f32::NAN, 1.0]],
            &LkParams::default(),
        );
        assert!(result.iter().all(|r| r.status == FlowStatus::LeftImage));
    }

    #[test]
    fn guesses_seed_the_search() {
        let (prev, next) = pyramids((6.0, -5.0), 1);
        let params = LkParams {
            levels: 1,
            ..LkParams::default()
        };
        let point = [[30.0, 30.0]];
        let guessed = track_points_with_guesses(&prev, &next, &point, &[[5.5, -4.5]], &params);
        assert!(guessed[0].is_valid());
        assert!((guessed[0].flow[0] - 6.0).abs() < 0.02 && (guessed[0].flow[1] + 5.0).abs() < 0.02);
    }

    #[test]
    fn dense_flow_fills_only_the_mask() {
        let (prev, next) = pyramids((0.4, 0.3), 2);
        let mask = Mask::from_fn(64, 64, |x, y| {
            (24..40).contains(&x) && (24..40).contains(&y)
        });
        let dense = dense_flow(&prev, &next, &mask, &LkParams::default());
        assert!(!*dense.valid.at(5, 5) && *dense.valid.at(30, 30));
        let [dx, dy] = *dense.flow.at(30, 30);
        assert!(
            (dx - 0.4).abs() < 0.02 && (dy - 0.3).abs() < 0.02,
            "{dx} {dy}"
        );
        assert_eq!(
            dense.valid.as_slice().iter().filter(|&&v| v).count(),
            16 * 16
        );
    }

    #[test]
    fn grid_sampling_matches_pointwise_bilinear() {
        let img = smooth_test_image(20, 16, (0.0, 0.0));
        let (mut columns, mut out) = (Vec::new(), Vec::new());
        for centre in [[7.3, 5.8], [0.2, 0.9], [18.7, 15.4], [-3.5, 20.25]] {
            sample_grid(&img, centre, 3, &mut columns, &mut out);
            let mut i = 0;
            for dy in -3..=3 {
                for dx in -3..=3 {
                    let expected =
                        img.bilinear_clamped(centre[0] + dx as f32, centre[1] + dy as f32);
                    assert!((out[i] - expected).abs() < 1e-6, "{centre:?} {dx} {dy}");
                    i += 1;
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn recovers_a_known_subpixel_translation(dx in -3.5f32..3.5, dy in -3.5f32..3.5, px in 22.0f32..42.0, py in 22.0f32..42.0) {
            let (prev, next) = pyramids((dx, dy), 3);
            let result = track_points(&prev, &next, &[[px, py]], &LkParams::default());
            let r = result[0];
            prop_assert!(r.is_valid(), "{:?}", r);
            prop_assert!((r.flow[0] - dx).abs() < 0.03 && (r.flow[1] - dy).abs() < 0.03, "found {:?}, true ({}, {})", r.flow, dx, dy);
            prop_assert!(r.min_eigenvalue > 1e-4);
        }
    }
}
