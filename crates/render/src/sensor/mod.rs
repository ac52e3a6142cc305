//! Seeded sensor models applied to perfect renders: a Kinect-v1-like structured-light depth
//! camera and additive colour noise. "Perfect" stays available for both.
//!
//! # Kinect v1 depth ([`KinectV1Params`], MATH.md "Kinect-v1 depth noise")
//!
//! Applied per pixel, in this order, to a perfect z-depth image and its normal image:
//!
//! 1. **Range**: true depths outside `[min_range_m, max_range_m]` (0.4 to 4 m, the working
//!    range of the sensor, Nguyen, Izadi and Lovell 2012 and Khoshelham and Elberink 2012)
//!    give no return.
//! 2. **Projector shadow**: the IR projector sits `baseline_m` (0.075 m) to the camera's +x
//!    side. A pixel whose projector ray is blocked by a nearer surface gets no return. With the
//!    projector on +x, a projector-column coordinate `u_p = u - f b / z` grows along a row of a
//!    surface the projector sees; scanning each row from right to left, a pixel is shadowed
//!    when its `u_p` is not smaller than the smallest `u_p` to its right (the ordering
//!    constraint of a rectified camera-projector pair). The shadows fall on the background
//!    just left of foreground objects, as on the real sensor.
//! 3. **Grazing angles**: the incidence angle theta between the line of sight and the surface
//!    normal; beyond `max_incidence_rad` (80 degrees, where Nguyen et al.'s measurements stop
//!    and the speckle pattern is too stretched to match) no return.
//! 4. **Depth discontinuities**: a pixel whose 4-neighbour differs in depth by more than
//!    `discontinuity_fraction` of its depth (or has no return) loses its return with
//!    probability `discontinuity_dropout` (block matching mixes foreground and background
//!    there). A modelling choice of artrack, not a published fit.
//! 5. **Lateral noise**: the depth is taken from a neighbouring pixel offset by a Gaussian
//!    of `sigma_L(theta) = 0.8 + 0.035 theta / (pi/2 - theta)` Kinect pixels per axis
//!    (Nguyen et al., fig. 6), converted to this camera's pixels by `fx / focal_px`.
//! 6. **Axial noise**: Gaussian with `sigma_z(z, theta) = 0.0012 + 0.0019 (z - 0.4)^2
//!    + 0.0001 / sqrt(z) theta^2 / (pi/2 - theta)^2` m (Nguyen et al., eq. 5).
//! 7. **Disparity quantisation**: the disparity `d = focal_px baseline_m / z` is rounded to
//!    `disparity_step_px` (1/8 px; Khoshelham and Elberink 2012), so depth steps grow as z^2:
//!    about 2.9 mm at 1 m, 11.5 mm at 2 m. The physical sensor's focal length (580 px for the
//!    640 x 480 IR image) is used, so the steps do not depend on the rendered resolution.
//!
//! # Colour
//!
//! [`ColourSensor::Noisy`] adds independent Gaussian noise to every channel of every pixel in
//! 8-bit levels: variance `sigma^2 + shot * level` (read noise plus a shot-noise term that
//! grows with the signal), rounded and clamped to 0..=255.
//!
//! # Randomness and speed
//!
//! All randomness comes from the caller's `seeded::Stream`: each model draws one 64-bit key
//! from it, and image row y then draws from its own stream, named `"kinect/row"` or
//! `"colour/row"` under the seed `key + y`. Rows are processed in parallel (rayon) and the result
//! depends only on the stream and the images, never on the thread count. Normal variates
//! come from [`NormalSampler`], an exact ziggurat sampler that takes 32 random bits per
//! variate in most cases (see [`normal`]); pixels without a return draw nothing. The
//! per-pixel incidence needs `acos`, which is evaluated with a polynomial accurate to 2e-8
//! rad (Abramowitz and Stegun 4.4.46).

mod colour_noise;
mod kinect;
pub mod normal;

pub use normal::NormalSampler;

use kinematics::Camera;
use rayon::prelude::*;
use seeded::Stream;
use std::f64::consts::FRAC_PI_2;
use vision::{DepthImage, NormalImage, Rgb8};

/// Parameters of the Kinect-v1-like depth model (defaults from the sources in the module
/// docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinectV1Params {
    /// Nearest valid depth (m). Default 0.4.
    pub min_range_m: f64,
    /// Farthest valid depth (m). Default 4.0.
    pub max_range_m: f64,
    /// Projector-to-camera baseline along the camera's +x axis (m). Default 0.075.
    pub baseline_m: f64,
    /// Focal length of the physical IR camera (px), for disparities and lateral noise.
    /// Default 580.
    pub focal_px: f64,
    /// Disparity quantisation step (px of the physical sensor); 0 disables it. Default 1/8.
    pub disparity_step_px: f64,
    /// Axial noise at 0.4 m (m). Default 0.0012.
    pub axial_base_m: f64,
    /// Quadratic growth of the axial noise (m per m^2 beyond 0.4 m). Default 0.0019.
    pub axial_quadratic: f64,
    /// Angle term coefficient of the axial noise (m sqrt(m)). Default 0.0001.
    pub axial_angle: f64,
    /// Lateral noise at normal incidence (physical sensor px). Default 0.8.
    pub lateral_base_px: f64,
    /// Angle coefficient of the lateral noise (px). Default 0.035.
    pub lateral_angle_px: f64,
    /// Largest incidence angle with a return (radians). Default 80 degrees.
    pub max_incidence_rad: f64,
    /// Whether the projector's shadow removes returns.
    pub projector_shadow: bool,
    /// Relative depth jump to a 4-neighbour that counts as a discontinuity. Default 0.05.
    pub discontinuity_fraction: f64,
    /// Probability of losing a return at a discontinuity. Default 0.5.
    pub discontinuity_dropout: f64,
}

impl Default for KinectV1Params {
    fn default() -> Self {
        Self {
            min_range_m: 0.4,
            max_range_m: 4.0,
            baseline_m: 0.075,
            focal_px: 580.0,
            disparity_step_px: 0.125,
            axial_base_m: 0.0012,
            axial_quadratic: 0.0019,
            axial_angle: 0.0001,
            lateral_base_px: 0.8,
            lateral_angle_px: 0.035,
            max_incidence_rad: 80f64.to_radians(),
            projector_shadow: true,
            discontinuity_fraction: 0.05,
            discontinuity_dropout: 0.5,
        }
    }
}

impl KinectV1Params {
    /// Axial standard deviation (m) at depth `z_m` and incidence angle `theta` (radians).
    pub fn axial_sigma_m(&self, z_m: f64, theta: f64) -> f64 {
        self.axial_sigma_at(z_m, angle_term(theta))
    }

    /// Lateral standard deviation in the physical sensor's pixels at incidence `theta`.
    pub fn lateral_sigma_px(&self, theta: f64) -> f64 {
        self.lateral_sigma_at(angle_term(theta))
    }

    /// [`Self::axial_sigma_m`] from the angle term `g = theta / (pi/2 - theta)` (see
    /// [`angle_term`]).
    #[inline]
    fn axial_sigma_at(&self, z_m: f64, g: f64) -> f64 {
        let dz = z_m - 0.4;
        self.axial_base_m
            + self.axial_quadratic * dz * dz
            + self.axial_angle / z_m.max(1e-3).sqrt() * (g * g)
    }

    /// [`Self::lateral_sigma_px`] from the angle term `g`.
    #[inline]
    fn lateral_sigma_at(&self, g: f64) -> f64 {
        self.lateral_base_px + self.lateral_angle_px * g
    }

    /// The depth (m) after disparity quantisation (unchanged when the step is 0).
    #[inline]
    pub fn quantise(&self, z_m: f64) -> f64 {
        if self.disparity_step_px <= 0.0 || z_m <= 0.0 {
            return z_m;
        }
        let steps = round_nearest(self.disparity_steps_per_inverse_m() / z_m).max(1.0);
        self.depth_of_disparity_steps(steps)
    }

    /// `focal_px * baseline_m / disparity_step_px`: the disparity in steps is this over z.
    #[inline]
    fn disparity_steps_per_inverse_m(&self) -> f64 {
        self.focal_px * self.baseline_m / self.disparity_step_px
    }

    /// The depth (m) at a disparity of `steps` quantisation steps.
    #[inline]
    fn depth_of_disparity_steps(&self, steps: f64) -> f64 {
        self.focal_px * self.baseline_m / (steps * self.disparity_step_px)
    }
}

/// The angle term `g = theta / (pi/2 - theta)` shared by the lateral (`g`) and axial (`g^2`)
/// noise, with `theta` clamped to `[0, pi/2 - 1e-3]` so that it stays finite.
#[inline]
fn angle_term(theta: f64) -> f64 {
    let theta = theta.clamp(0.0, FRAC_PI_2 - 1e-3);
    theta / (FRAC_PI_2 - theta)
}

/// 1.5 * 2^52: for |v| < 2^51, `v + ROUNDING_BIAS` lies in [2^52, 2^53), where the unit in
/// the last place is 1, so the addition itself rounds v to an integer (halves to even) and
/// the low mantissa bits hold that integer.
const ROUNDING_BIAS: f64 = 6_755_399_441_055_744.0;

/// `v` rounded to the nearest integer (halves to even), for |v| < 2^51 (larger values come
/// back unchanged or off by the rounding of the sum). Two additions, where `f64::round` is a
/// library call on x86-64 without SSE 4.1.
#[inline]
fn round_nearest(v: f64) -> f64 {
    (v + ROUNDING_BIAS) - ROUNDING_BIAS
}

/// `v` rounded to the nearest integer (halves to even) as an `i32`, with `v` clamped to
/// +-2^30 first (NaN gives 0). Cheaper than a saturating float to integer cast.
#[inline]
fn round_to_i32(v: f64) -> i32 {
    const LIMIT: f64 = (1u32 << 30) as f64;
    let v = if v > LIMIT { LIMIT } else { v };
    let v = if v < -LIMIT { -LIMIT } else { v };
    // The low 32 mantissa bits of the biased sum are the rounded value in two's complement.
    (v + ROUNDING_BIAS).to_bits() as u32 as i32
}

/// A depth camera model.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum DepthSensor {
    /// The rendered depth, unchanged.
    #[default]
    Perfect,
    /// Kinect-v1-like structured light.
    KinectV1(KinectV1Params),
}

/// A colour camera model.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum ColourSensor {
    /// The rendered colour, unchanged.
    #[default]
    Perfect,
    /// Additive Gaussian noise per channel (see the module docs).
    Noisy {
        /// Signal-independent standard deviation (8-bit levels).
        sigma: f32,
        /// Shot-noise variance per level of signal (levels); 0 for pure read noise.
        shot: f32,
    },
}

/// Applies a depth model in place. `normals` (unit camera-frame normals of the same render)
/// gives incidence angles; `camera` the intrinsics and lines of sight. When `normals` is not
/// the size of `depth` (normals were not rendered) every incidence is taken as 0, which turns
/// off the grazing-angle dropouts and the angle terms of the noise. Draws one 64-bit key from
/// `rng` (see the module docs), whatever the sensor but `Perfect`.
pub fn apply_depth(
    sensor: &DepthSensor,
    depth: &mut DepthImage,
    normals: &NormalImage,
    camera: &Camera,
    rng: &mut Stream,
) {
    match sensor {
        DepthSensor::Perfect => {}
        DepthSensor::KinectV1(params) => kinect::apply(params, depth, normals, camera, rng),
    }
}

/// Applies a colour model in place. Draws one 64-bit key from `rng` for a noisy sensor (see
/// the module docs).
pub fn apply_colour(sensor: &ColourSensor, colour: &mut Rgb8, rng: &mut Stream) {
    if let ColourSensor::Noisy { sigma, shot } = *sensor {
        colour_noise::apply(sigma, shot, colour, rng);
    }
}

/// Runs `draw(y, row, sampler)` on every row of the row-major image `pixels` (rows of
/// `width` values), rows in parallel, row y drawing from its own stream: the stream named
/// `"{image}/row"` under the seed `key + y`, where `key` is one 64-bit word drawn from `rng`
/// (`seeded` mixes the seed through a hash, so neighbouring seeds give independent streams).
/// The result is the same bytes whatever the number of threads and whichever thread draws
/// which row.
fn for_each_row_with_noise<T: Send>(
    pixels: &mut [T],
    width: usize,
    rng: &mut Stream,
    image: &str,
    draw: impl Fn(usize, &mut [T], &mut NormalSampler) + Sync,
) {
    let key = rng.next_u64();
    if width == 0 {
        return;
    }
    let name = format!("{image}/row");
    pixels
        .par_chunks_mut(width)
        .enumerate()
        .for_each(|(y, row)| {
            let mut sampler = NormalSampler::new(Stream::new(key.wrapping_add(y as u64), &name));
            draw(y, row, &mut sampler);
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axial_sigma_matches_the_published_fit() {
        let p = KinectV1Params::default();
        assert!((p.axial_sigma_m(0.4, 0.0) - 0.0012).abs() < 1e-12);
        assert!((p.axial_sigma_m(2.4, 0.0) - (0.0012 + 0.0019 * 4.0)).abs() < 1e-12);
        assert!(p.axial_sigma_m(1.0, 1.3) > p.axial_sigma_m(1.0, 0.5));
        assert!((p.lateral_sigma_px(0.0) - 0.8).abs() < 1e-12);
    }

    #[test]
    fn rounding_by_bias_matches_round_away_from_halves() {
        for k in -2000..=2000 {
            let v = f64::from(k) * 0.37 + 0.013;
            assert_eq!(round_nearest(v), v.round(), "{v}");
            assert_eq!(round_to_i32(v), v.round() as i32, "{v}");
        }
        assert_eq!(round_nearest(2.5), 2.0);
        assert_eq!(round_nearest(-3.5), -4.0);
        assert_eq!(round_to_i32(f64::NAN), 0);
        assert_eq!(round_to_i32(1e300), 1 << 30);
        assert_eq!(round_to_i32(-1e300), -(1 << 30));
    }

    #[test]
    fn quantisation_lands_on_the_disparity_grid() {
        let p = KinectV1Params::default();
        for z in [0.5, 1.0, 1.7, 3.2] {
            let q = p.quantise(z);
            let d = p.focal_px * p.baseline_m / q / p.disparity_step_px;
            assert!((d - d.round()).abs() < 1e-9);
            let step = z * z / (p.focal_px * p.baseline_m) * p.disparity_step_px;
            assert!((q - z).abs() <= step / 2.0 + 1e-9, "z = {z}");
        }
    }
}
