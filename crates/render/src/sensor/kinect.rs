//! The Kinect-v1 depth model (steps 1 to 7 of the module docs of [`super`]) in two passes over
//! the image, each parallel over rows:
//!
//! 1. [`Returns`]: which pixels have a return (range, grazing angle, projector shadow: all
//!    decided within a row), the lateral and axial standard deviations of those that do
//!    (both depend only on the pixel's own depth and incidence), and which of them sit at a
//!    depth discontinuity. No randomness; the per-pixel work is branch-free `f32` code that
//!    the compiler vectorises (the `f64` methods of [`KinectV1Params`] are the reference it
//!    is tested against).
//! 2. [`noisy_row`]: discontinuity dropouts, lateral and axial noise and disparity
//!    quantisation, row y drawing from its own stream. It reads only the returns (lateral
//!    noise picks a neighbour's depth and that neighbour's axial noise), so it writes the
//!    output in place.

use super::{KinectV1Params, NormalSampler, for_each_row_with_noise, round_to_i32};
use kinematics::Camera;
use rayon::prelude::*;
use seeded::Stream;
use vision::{DepthImage, NormalImage};

/// Applies the model to `depth` in place (see [`super::apply_depth`]).
pub(super) fn apply(
    p: &KinectV1Params,
    depth: &mut DepthImage,
    normals: &NormalImage,
    camera: &Camera,
    rng: &mut Stream,
) {
    let (width, height) = depth.size();
    let normals = (normals.size() == (width, height)).then_some(normals);
    let sight = LinesOfSight::new(camera, width, height);
    let mut returns = Returns::take_scratch();
    returns.compute(p, depth, normals, &sight, camera.intrinsics().fx);
    let image = Neighbourhood {
        returns: &returns,
        quantiser: Quantiser::new(p),
        width,
        height,
    };
    for_each_row_with_noise(
        depth.as_mut_slice(),
        width,
        rng,
        "kinect",
        |y, row, sampler| {
            noisy_row(p, &image, y, row, sampler);
        },
    );
    returns.give_back();
}

/// The largest incidence the noise formulas use (they diverge at pi/2), as in
/// [`super::angle_term`].
const MAX_NOISE_INCIDENCE_RAD: f32 = (std::f64::consts::FRAC_PI_2 - 1e-3) as f32;

/// Lines of sight through the pixel centres, unnormalised: `(column[x], row[y], 1)`.
///
/// Both projections of `kinematics::Camera` have separable lines of sight with z component
/// 1 (`((u - cx) / fx, (v - cy) / fy, 1)` for a pinhole camera, `(0, 0, 1)` for an
/// orthographic one), so two short tables replace a call per pixel.
struct LinesOfSight {
    column: Vec<f32>,
    row: Vec<f32>,
}

impl LinesOfSight {
    fn new(camera: &Camera, width: usize, height: usize) -> Self {
        Self {
            column: (0..width)
                .map(|x| camera.ray_in_camera(x as f64, 0.0).1.x as f32)
                .collect(),
            row: (0..height)
                .map(|y| camera.ray_in_camera(0.0, y as f64).1.y as f32)
                .collect(),
        }
    }
}

/// Incidence angle (radians, 0..=pi/2) between the unnormalised line of sight `(dx, dy, 1)`
/// and the unit normal `n`. Written without branches (selects only) for vectorisation.
#[inline(always)]
fn incidence(dx: f32, dy: f32, n: [f32; 3]) -> f32 {
    let dot = n[0] * dx + n[1] * dy + n[2];
    let cos = dot.abs() / (dx * dx + dy * dy + 1.0).sqrt();
    // A select rather than f32::min, which the NaN rules make branchy; NaN gives 1 (as min).
    acos_unit(if cos < 1.0 { cos } else { 1.0 })
}

/// `acos(c)` for `c` in [0, 1], within 2e-8 rad before rounding to `f32` (Abramowitz and
/// Stegun 4.4.46).
#[inline(always)]
fn acos_unit(c: f32) -> f32 {
    // A&S's first coefficient, 1.5707963050, is pi/2 once rounded to f32.
    const A: [f32; 8] = [
        std::f32::consts::FRAC_PI_2,
        -0.214_598_8,
        0.088_978_99,
        -0.050_174_304,
        0.030_891_88,
        -0.017_088_126,
        0.006_670_09,
        -0.001_262_491_1,
    ];
    let poly = A.iter().rev().fold(0.0, |acc, &a| acc * c + a);
    let one_minus = 1.0 - c;
    (if one_minus > 0.0 { one_minus } else { 0.0 }).sqrt() * poly
}

/// The range and incidence limits of a return in `f32`, rounded inwards so that testing an
/// `f32` depth against them is the same as testing it in `f64` against the parameters.
struct ReturnLimits {
    /// Smallest depth with a return (positive).
    near_m: f32,
    /// Largest depth with a return.
    far_m: f32,
    max_incidence_rad: f32,
}

impl ReturnLimits {
    fn new(p: &KinectV1Params) -> Self {
        let near_m = f32_at_least(p.min_range_m);
        Self {
            // z > 0 as well: the smallest positive f32 is the least depth that passes.
            near_m: if near_m > 0.0 {
                near_m
            } else {
                f32::from_bits(1)
            },
            far_m: f32_at_most(p.max_range_m),
            max_incidence_rad: p.max_incidence_rad as f32,
        }
    }

    /// Whether a pixel at depth `z` and incidence `theta` has a return (range and
    /// grazing-angle tests, steps 1 and 3).
    #[inline(always)]
    fn returned(&self, z: f32, theta: f32) -> bool {
        (z >= self.near_m) & (z <= self.far_m) & (theta <= self.max_incidence_rad)
    }
}

/// The smallest `f32` not below `t` (so that `z >= t` in `f64` iff `z >= result` for every
/// `f32` z); NaN gives +inf, which nothing passes.
fn f32_at_least(t: f64) -> f32 {
    if t.is_nan() {
        return f32::INFINITY;
    }
    let r = t as f32;
    if f64::from(r) < t { r.next_up() } else { r }
}

/// The largest `f32` not above `t`; NaN gives -inf.
fn f32_at_most(t: f64) -> f32 {
    if t.is_nan() {
        return f32::NEG_INFINITY;
    }
    let r = t as f32;
    if f64::from(r) > t { r.next_down() } else { r }
}

/// The noise formulas of [`KinectV1Params`] in `f32`, with the lateral deviation in this
/// camera's pixels, for the vectorised pass 1.
struct Deviations {
    lateral_base_px: f32,
    lateral_angle_px: f32,
    axial_base_m: f32,
    axial_quadratic: f32,
    axial_angle: f32,
}

impl Deviations {
    /// `lateral_scale`: this camera's pixels per physical sensor pixel.
    fn new(p: &KinectV1Params, lateral_scale: f64) -> Self {
        Self {
            lateral_base_px: (p.lateral_base_px * lateral_scale) as f32,
            lateral_angle_px: (p.lateral_angle_px * lateral_scale) as f32,
            axial_base_m: p.axial_base_m as f32,
            axial_quadratic: p.axial_quadratic as f32,
            axial_angle: p.axial_angle as f32,
        }
    }

    /// Lateral (this camera's pixels) and axial (m) standard deviations at depth `z` and
    /// incidence `theta` (at least 0): `lateral_sigma_px` times the lateral scale and
    /// `axial_sigma_m`; and `1 / z` (for the projector shadow). Selects only, no branches,
    /// and one division: with `a = pi/2 - theta` and `s = sqrt(z)`, `r = 1 / (a s)` gives
    /// both `g = theta / a = theta s r` and `1 / sqrt(z) = a r`. (Depths below 1 mm are
    /// taken as 1 mm, as in [`KinectV1Params::axial_sigma_m`].)
    #[inline(always)]
    fn at(&self, z: f32, theta: f32) -> PixelDeviations {
        let theta = if theta < MAX_NOISE_INCIDENCE_RAD {
            theta
        } else {
            MAX_NOISE_INCIDENCE_RAD
        };
        let z_for_root = if z > 1e-3 { z } else { 1e-3 };
        let (a, s) = (std::f32::consts::FRAC_PI_2 - theta, z_for_root.sqrt());
        let r = 1.0 / (a * s);
        let (g, inverse_root) = (theta * s * r, a * r);
        let dz = z - 0.4;
        PixelDeviations {
            lateral_sigma_px: self.lateral_base_px + self.lateral_angle_px * g,
            axial_sigma_m: self.axial_base_m
                + self.axial_quadratic * dz * dz
                + self.axial_angle * (g * g) * inverse_root,
            inverse_depth: inverse_root * inverse_root,
        }
    }
}

/// What [`Deviations::at`] gives for one pixel.
struct PixelDeviations {
    lateral_sigma_px: f32,
    axial_sigma_m: f32,
    inverse_depth: f32,
}

/// Pass 1, per pixel: the depth where there is a return (0 elsewhere), the lateral and axial
/// standard deviations (meaningful only with a return) and whether the pixel sits at a
/// depth discontinuity (only computed when dropouts are on, and only read then); and, within
/// pass 1, the inverse depth for the projector shadow.
///
/// The buffers (about 13 bytes a pixel) are kept per thread between calls: allocating and
/// freeing them every frame made the allocator return the memory to the system and fault
/// it back in, which cost more than a tenth of the model's time. Every value read is
/// rewritten by [`Returns::compute`], so what a previous call left changes nothing.
#[derive(Default)]
struct Returns {
    depth_m: Vec<f32>,
    lateral_sigma_px: Vec<f32>,
    axial_sigma_m: Vec<f32>,
    at_discontinuity: Vec<bool>,
    inverse_depth: Vec<f32>,
}

thread_local! {
    /// This thread's spare pass-1 buffers (empty while a call on this thread uses them).
    static SCRATCH: std::cell::Cell<Returns> = std::cell::Cell::new(Returns::default());
}

impl Returns {
    /// This thread's buffers (empty ones if a call on this thread already holds them, as
    /// when rayon runs another view's model while this one waits).
    fn take_scratch() -> Self {
        SCRATCH.with(std::cell::Cell::take)
    }

    /// Returns the buffers for the next call on this thread.
    fn give_back(self) {
        SCRATCH.with(|scratch| scratch.set(self));
    }

    /// Fills the buffers for `truth` (see [`Returns`]).
    fn compute(
        &mut self,
        p: &KinectV1Params,
        truth: &DepthImage,
        normals: Option<&NormalImage>,
        sight: &LinesOfSight,
        fx: f64,
    ) {
        let (width, height) = truth.size();
        let pixels = width * height;
        self.depth_m.resize(pixels, 0.0);
        self.lateral_sigma_px.resize(pixels, 0.0);
        self.axial_sigma_m.resize(pixels, 0.0);
        self.at_discontinuity.resize(pixels, false);
        self.inverse_depth.resize(pixels, 0.0);
        if width == 0 {
            return;
        }
        let limits = ReturnLimits::new(p);
        let deviations = Deviations::new(p, fx / p.focal_px);
        let fraction = p.discontinuity_fraction as f32;
        self.depth_m
            .par_chunks_mut(width)
            .zip(self.lateral_sigma_px.par_chunks_mut(width))
            .zip(self.axial_sigma_m.par_chunks_mut(width))
            .zip(self.at_discontinuity.par_chunks_mut(width))
            .zip(self.inverse_depth.par_chunks_mut(width))
            .enumerate()
            .for_each(
                |(y, ((((depth_out, lateral), axial), edges), inverse_depth))| {
                    let depth = truth.row(y);
                    let row = RowIn {
                        y,
                        depth_m: depth,
                        normals: normals.map(|n| n.row(y)),
                    };
                    let out = RowOut {
                        depth_m: &mut *depth_out,
                        lateral_sigma_px: lateral,
                        axial_sigma_m: axial,
                        inverse_depth: &mut *inverse_depth,
                    };
                    row_returns(&limits, &deviations, sight, &row, out);
                    if p.projector_shadow && p.baseline_m > 0.0 {
                        let fb_px = fx * p.baseline_m;
                        remove_projector_shadow(fb_px, depth, inverse_depth, depth_out);
                    }
                    if p.discontinuity_dropout > 0.0 {
                        let above = y.checked_sub(1).map(|a| truth.row(a));
                        let below = (y + 1 < height).then(|| truth.row(y + 1));
                        mark_discontinuities(fraction, depth, [above, below], edges);
                    }
                },
            );
    }
}

/// One row of pass 1's input.
struct RowIn<'a> {
    y: usize,
    depth_m: &'a [f32],
    normals: Option<&'a [[f32; 3]]>,
}

/// One row of pass 1's per-pixel output.
struct RowOut<'a> {
    depth_m: &'a mut [f32],
    lateral_sigma_px: &'a mut [f32],
    axial_sigma_m: &'a mut [f32],
    inverse_depth: &'a mut [f32],
}

/// Range and grazing-angle tests (steps 1 and 3) and noise deviations of one row. Without
/// normals every incidence is 0.
fn row_returns(
    limits: &ReturnLimits,
    deviations: &Deviations,
    sight: &LinesOfSight,
    row: &RowIn,
    out: RowOut,
) {
    let outputs = out
        .depth_m
        .iter_mut()
        .zip(out.lateral_sigma_px.iter_mut())
        .zip(
            out.axial_sigma_m
                .iter_mut()
                .zip(out.inverse_depth.iter_mut()),
        );
    type Outputs<'b> = ((&'b mut f32, &'b mut f32), (&'b mut f32, &'b mut f32));
    let write = |((depth, lateral), (axial, inverse_depth)): Outputs, z: f32, theta: f32| {
        let d = deviations.at(z, theta);
        *depth = if limits.returned(z, theta) { z } else { 0.0 };
        *lateral = d.lateral_sigma_px;
        *axial = d.axial_sigma_m;
        *inverse_depth = d.inverse_depth;
    };
    match row.normals {
        Some(normals) => {
            let dy = sight.row[row.y];
            let inputs = row.depth_m.iter().zip(normals).zip(&sight.column);
            for (out, ((&z, &n), &dx)) in outputs.zip(inputs) {
                write(out, z, incidence(dx, dy, n));
            }
        }
        None => {
            for (out, &z) in outputs.zip(row.depth_m) {
                write(out, z, 0.0);
            }
        }
    }
}

/// Step 2 on one row: scanning from right to left, a pixel whose projector column
/// `u_p = x - f b / z` is not smaller than the smallest one to its right is hidden from the
/// projector and loses its return (`returned_depth` set to 0). `fb_px` is the camera's focal
/// length times the baseline; `inverse_depth` is `1 / z` in `f32` (computed with the noise
/// deviations, so that this scan has no division: `u_p` is within 1e-4 px of its `f64`
/// value).
fn remove_projector_shadow(
    fb_px: f64,
    depth: &[f32],
    inverse_depth: &[f32],
    returned_depth: &mut [f32],
) {
    let mut min_up = f64::INFINITY;
    for x in (0..depth.len()).rev() {
        if depth[x] <= 0.0 {
            continue;
        }
        let up = x as f64 - fb_px * f64::from(inverse_depth[x]);
        if up >= min_up {
            returned_depth[x] = 0.0;
        } else {
            min_up = up;
        }
    }
}

/// Step 4's test on one row: a pixel is at a discontinuity when a 4-neighbour has no depth
/// or differs from it by more than `fraction` of its depth (in `f32`). `vertical` holds the
/// rows above and below, where they exist (a missing neighbour is replaced by the pixel
/// itself, which never counts as a jump from a pixel with depth).
fn mark_discontinuities(
    fraction: f32,
    depth: &[f32],
    vertical: [Option<&[f32]>; 2],
    out: &mut [bool],
) {
    let [above, below] = vertical.map(|row| row.unwrap_or(depth));
    let w = depth.len();
    let jump = |n: f32, z: f32| (n <= 0.0) | ((n - z).abs() > fraction * z);
    let at = |x: usize, left: f32, right: f32| {
        let z = depth[x];
        jump(left, z) | jump(right, z) | jump(above[x], z) | jump(below[x], z)
    };
    if w < 3 {
        for x in 0..w {
            out[x] = at(x, depth[x.saturating_sub(1)], depth[(x + 1).min(w - 1)]);
        }
        return;
    }
    out[0] = at(0, depth[0], depth[1]);
    out[w - 1] = at(w - 1, depth[w - 2], depth[w - 1]);
    // The interior as one zipped loop over shifted slices, which vectorises.
    let interior = out[1..w - 1]
        .iter_mut()
        .zip(&depth[1..w - 1])
        .zip(depth[..w - 2].iter().zip(&depth[2..]))
        .zip(above[1..w - 1].iter().zip(&below[1..w - 1]));
    for (((out, &z), (&left, &right)), (&up, &down)) in interior {
        *out = jump(left, z) | jump(right, z) | jump(up, z) | jump(down, z);
    }
}

/// Disparity quantisation (step 7) with the depth of every disparity step tabulated: the
/// same values as [`KinectV1Params::quantise`] with one division instead of two.
struct Quantiser {
    /// Disparity steps per inverse metre; 0 when quantisation is off.
    steps_per_inverse_m: f64,
    /// Depth (m) at k steps, for k below the table's length (entry 0 unused).
    depth_of_steps: Vec<f64>,
}

impl Quantiser {
    /// Steps tabulated at most (the default sensor needs about 900).
    const MAX_TABLE: usize = 1 << 14;

    fn new(p: &KinectV1Params) -> Self {
        if p.disparity_step_px <= 0.0 {
            return Self {
                steps_per_inverse_m: 0.0,
                depth_of_steps: Vec::new(),
            };
        }
        let steps_per_inverse_m = p.disparity_steps_per_inverse_m();
        // Enough steps for depths down to half the nearest range.
        let needed = 2.0 * steps_per_inverse_m / p.min_range_m.max(1e-3) + 2.0;
        let len = if needed.is_finite() {
            (needed as usize).min(Self::MAX_TABLE)
        } else {
            Self::MAX_TABLE
        };
        Self {
            steps_per_inverse_m,
            depth_of_steps: (0..len)
                .map(|k| p.depth_of_disparity_steps(k as f64))
                .collect(),
        }
    }

    /// `p.quantise(z_m)`, bit for bit (`p` must be the parameters the table was built from).
    #[inline]
    fn quantise(&self, p: &KinectV1Params, z_m: f64) -> f64 {
        if self.steps_per_inverse_m > 0.0 && z_m > 0.0 {
            // The same rounding as round_nearest below 2^30 steps.
            let steps = round_to_i32(self.steps_per_inverse_m / z_m);
            if let Some(&depth) = usize::try_from(steps)
                .ok()
                .filter(|&k| k >= 1)
                .and_then(|k| self.depth_of_steps.get(k))
            {
                return depth;
            }
        }
        p.quantise(z_m)
    }
}

/// What pass 2 reads: the returns of the whole image and the quantiser.
struct Neighbourhood<'a> {
    returns: &'a Returns,
    quantiser: Quantiser,
    width: usize,
    height: usize,
}

impl Neighbourhood<'_> {
    /// Index of pixel (x, y) if it lies in the image and has a return.
    #[inline]
    fn return_at(&self, x: i64, y: i64) -> Option<usize> {
        // Negative coordinates wrap to huge unsigned values: one compare per axis.
        let (x, y) = (x as u64, y as u64);
        if x >= self.width as u64 || y >= self.height as u64 {
            return None;
        }
        let i = y as usize * self.width + x as usize;
        (self.returns.depth_m[i] > 0.0).then_some(i)
    }
}

/// Pixels per block of normal draws in pass 2 (three draws per pixel with a return).
const PIXELS_PER_BLOCK: usize = 256;

/// Pass 2 on row y (steps 4 to 7): `out` receives the noisy depth (0 without a return).
/// Each block of pixels first draws three normals per pixel with a return (lateral x,
/// lateral y, axial), then the dropout draws as needed; the noisy depths of the block are
/// quantised in a second loop, whose iterations (a division each) do not wait on each other.
fn noisy_row(
    p: &KinectV1Params,
    image: &Neighbourhood,
    y: usize,
    out: &mut [f32],
    sampler: &mut NormalSampler,
) {
    let (width, returns) = (image.width, image.returns);
    let row = y * width..(y + 1) * width;
    let depth = &returns.depth_m[row.clone()];
    let lateral = &returns.lateral_sigma_px[row.clone()];
    let edges = &returns.at_discontinuity[row.clone()];
    let mut normals = [0.0f32; 3 * PIXELS_PER_BLOCK];
    for (x0, out) in (0..width)
        .step_by(PIXELS_PER_BLOCK)
        .zip(out.chunks_mut(PIXELS_PER_BLOCK))
    {
        let x1 = x0 + out.len();
        let with_return = depth[x0..x1].iter().filter(|&&z| z > 0.0).count();
        let normals = &mut normals[..3 * with_return];
        sampler.fill_standard(normals);
        let mut normals = normals.chunks_exact(3);
        let mut noisy = [0.0f64; PIXELS_PER_BLOCK];
        for (x, noisy) in (x0..x1).zip(noisy.iter_mut()) {
            if depth[x] <= 0.0 {
                continue;
            }
            let Some(&[lateral_x, lateral_y, axial]) = normals.next() else {
                continue;
            };
            if p.discontinuity_dropout > 0.0
                && edges[x]
                && sampler.bernoulli(p.discontinuity_dropout)
            {
                continue;
            }
            let sigma_px = f64::from(lateral[x]);
            let sx = x as i64 + i64::from(round_to_i32(sigma_px * f64::from(lateral_x)));
            let sy = y as i64 + i64::from(round_to_i32(sigma_px * f64::from(lateral_y)));
            let source = image.return_at(sx, sy).unwrap_or(row.start + x);
            let z = f64::from(returns.depth_m[source]);
            let sigma_m = f64::from(returns.axial_sigma_m[source]);
            *noisy = z + sigma_m * f64::from(axial);
        }
        for (out, &z) in out.iter_mut().zip(&noisy) {
            *out = if z > 0.0 {
                image.quantiser.quantise(p, z) as f32
            } else {
                0.0
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::{Intrinsics, Pose, Projection};

    #[test]
    fn the_polynomial_arccosine_is_within_f32_rounding() {
        for k in 0..=10_000 {
            let c = (f64::from(k) / 10_000.0) as f32;
            let err = f64::from(acos_unit(c)) - f64::from(c).acos();
            assert!(err.abs() < 2.5e-7, "acos({c}): error {err}");
        }
    }

    #[test]
    fn separable_lines_of_sight_match_the_camera() {
        for projection in [Projection::Pinhole, Projection::Orthographic] {
            let camera = Camera::new(
                "t",
                Intrinsics::from_fov(40, 30, 70.0),
                projection,
                Pose::identity(),
            )
            .expect("valid camera");
            let sight = LinesOfSight::new(&camera, 40, 30);
            for y in 0..30 {
                for x in 0..40 {
                    let ray = camera.ray_in_camera(x as f64, y as f64).1;
                    let expected = [ray.x as f32, ray.y as f32, ray.z as f32];
                    assert_eq!([sight.column[x], sight.row[y], 1.0], expected);
                }
            }
        }
    }

    #[test]
    fn incidence_is_the_angle_to_the_line_of_sight() {
        let camera = Camera::new(
            "t",
            Intrinsics::from_fov(64, 48, 60.0),
            Projection::Pinhole,
            Pose::identity(),
        )
        .expect("valid camera");
        let sight = LinesOfSight::new(&camera, 64, 48);
        let ray = camera.ray_in_camera(5.0, 40.0).1.normalize();
        let facing = [-ray.x as f32, -ray.y as f32, -ray.z as f32];
        let (dx, dy) = (sight.column[5], sight.row[40]);
        assert!(incidence(dx, dy, facing) < 1e-3);
        let frontal = f64::from(incidence(dx, dy, [0.0, 0.0, -1.0]));
        assert!((frontal - ray.z.acos()).abs() < 1e-6);
    }

    #[test]
    fn f32_limits_test_like_the_f64_parameters() {
        for t in [0.4, 4.0, 0.1, 1.0 / 3.0, 1e-30, 1e300] {
            let (lo, hi) = (f32_at_least(t), f32_at_most(t));
            for z in [
                lo.next_down(),
                lo,
                lo.next_up(),
                hi.next_down(),
                hi,
                hi.next_up(),
            ] {
                assert_eq!(z >= lo, f64::from(z) >= t, "{z} vs {t}");
                assert_eq!(z <= hi, f64::from(z) <= t, "{z} vs {t}");
            }
        }
        assert_eq!(f32_at_least(f64::NAN), f32::INFINITY);
        assert_eq!(f32_at_most(f64::NAN), f32::NEG_INFINITY);
    }

    proptest::proptest! {
        /// The f32 deviations of pass 1 follow the f64 reference formulas.
        #[test]
        fn f32_deviations_follow_the_reference(z in 0.2f64..6.0, theta in 0.0f64..1.5) {
            let p = KinectV1Params::default();
            let scale = 1.3;
            let d = Deviations::new(&p, scale).at(z as f32, theta as f32);
            let (lateral, axial) = (p.lateral_sigma_px(theta) * scale, p.axial_sigma_m(z, theta));
            proptest::prop_assert!((f64::from(d.lateral_sigma_px) / lateral - 1.0).abs() < 2e-5);
            proptest::prop_assert!((f64::from(d.axial_sigma_m) / axial - 1.0).abs() < 2e-5);
            proptest::prop_assert!((f64::from(d.inverse_depth) * z - 1.0).abs() < 1e-6);
        }

        /// The tabulated quantiser gives `KinectV1Params::quantise` bit for bit.
        #[test]
        fn the_quantiser_table_is_exact(z in 0.05f64..20.0, step in 0.05f64..0.5) {
            let p = KinectV1Params { disparity_step_px: step, ..KinectV1Params::default() };
            let q = Quantiser::new(&p);
            proptest::prop_assert_eq!(q.quantise(&p, z).to_bits(), p.quantise(z).to_bits());
        }
    }

    #[test]
    fn discontinuities_are_marked_on_both_sides_of_a_jump_and_at_holes() {
        let row = [1.0, 1.0, 1.0, 2.0, 2.0, 0.0, 2.0];
        let mut out = [false; 7];
        mark_discontinuities(0.05, &row[..2], [None, None], &mut out[..2]);
        assert_eq!(out[..2], [false, false]);
        mark_discontinuities(0.05, &[1.0, 2.0], [None, None], &mut out[..2]);
        assert_eq!(out[..2], [true, true]);
        mark_discontinuities(0.05, &row, [None, None], &mut out);
        assert_eq!(out, [false, false, true, true, true, true, true]);
        let above = [1.0, 1.0, 1.2, 1.0, 2.0, 2.0, 2.0];
        mark_discontinuities(0.05, &row, [Some(&above), None], &mut out);
        assert_eq!(out, [false, false, true, true, true, true, true]);
        mark_discontinuities(0.05, &[1.0; 7], [Some(&above), None], &mut out);
        assert_eq!(out, [false, false, true, false, true, true, true]);
    }
}
