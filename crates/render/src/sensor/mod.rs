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
//! All randomness comes from the caller's `seeded::Stream`, drawn in row-major order, so the
//! result depends only on the stream and the images.

use kinematics::Camera;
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
        let theta = theta.clamp(0.0, FRAC_PI_2 - 1e-3);
        let angle = theta * theta / (FRAC_PI_2 - theta).powi(2);
        self.axial_base_m
            + self.axial_quadratic * (z_m - 0.4).powi(2)
            + self.axial_angle / z_m.max(1e-3).sqrt() * angle
    }

    /// Lateral standard deviation in the physical sensor's pixels at incidence `theta`.
    pub fn lateral_sigma_px(&self, theta: f64) -> f64 {
        let theta = theta.clamp(0.0, FRAC_PI_2 - 1e-3);
        self.lateral_base_px + self.lateral_angle_px * theta / (FRAC_PI_2 - theta)
    }

    /// The depth (m) after disparity quantisation (unchanged when the step is 0).
    pub fn quantise(&self, z_m: f64) -> f64 {
        if self.disparity_step_px <= 0.0 || z_m <= 0.0 {
            return z_m;
        }
        let fb = self.focal_px * self.baseline_m;
        let steps = (fb / z_m / self.disparity_step_px).round().max(1.0);
        fb / (steps * self.disparity_step_px)
    }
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
/// off the grazing-angle dropouts and the angle terms of the noise.
pub fn apply_depth(
    sensor: &DepthSensor,
    depth: &mut DepthImage,
    normals: &NormalImage,
    camera: &Camera,
    rng: &mut Stream,
) {
    match sensor {
        DepthSensor::Perfect => {}
        DepthSensor::KinectV1(params) => kinect_v1(params, depth, normals, camera, rng),
    }
}

/// Applies a colour model in place.
pub fn apply_colour(sensor: &ColourSensor, colour: &mut Rgb8, rng: &mut Stream) {
    let ColourSensor::Noisy { sigma, shot } = *sensor else {
        return;
    };
    let (sigma, shot) = (f64::from(sigma.max(0.0)), f64::from(shot.max(0.0)));
    for px in colour.as_mut_slice() {
        for c in px.iter_mut() {
            let level = f64::from(*c);
            let sd = (sigma * sigma + shot * level).sqrt();
            *c = rng.gaussian(level, sd).round().clamp(0.0, 255.0) as u8;
        }
    }
}

fn kinect_v1(
    p: &KinectV1Params,
    depth: &mut DepthImage,
    normals: &NormalImage,
    camera: &Camera,
    rng: &mut Stream,
) {
    let (w, h) = depth.size();
    let k = camera.intrinsics();
    let has_normals = normals.size() == (w, h);
    let truth = depth.clone();
    let incidence = |x: usize, y: usize| -> f64 {
        if !has_normals {
            return 0.0;
        }
        let n = normals.at(x, y);
        let (_, ray) = camera.ray_in_camera(x as f64, y as f64);
        let ray = ray.normalize();
        let cos = (f64::from(n[0]) * ray.x + f64::from(n[1]) * ray.y + f64::from(n[2]) * ray.z)
            .abs()
            .min(1.0);
        cos.acos()
    };
    let valid = valid_returns(p, &truth, k.fx, &incidence);
    let px_scale = k.fx / p.focal_px;
    for y in 0..h {
        for x in 0..w {
            let out = depth.at_mut(x, y);
            if !valid.at(x, y).to_owned() {
                *out = 0.0;
                continue;
            }
            if p.discontinuity_dropout > 0.0
                && at_discontinuity(&truth, x, y, p.discontinuity_fraction)
                && rng.bernoulli(p.discontinuity_dropout)
            {
                *out = 0.0;
                continue;
            }
            let theta = incidence(x, y);
            let sigma_l = p.lateral_sigma_px(theta) * px_scale;
            let sx = (x as f64 + rng.gaussian(0.0, sigma_l)).round() as i64;
            let sy = (y as f64 + rng.gaussian(0.0, sigma_l)).round() as i64;
            let (sx, sy) = if valid.get(sx, sy).copied().unwrap_or(false) {
                (sx as usize, sy as usize)
            } else {
                (x, y)
            };
            let z = f64::from(*truth.at(sx, sy));
            let theta = if (sx, sy) == (x, y) {
                theta
            } else {
                incidence(sx, sy)
            };
            let noisy = rng.gaussian(z, p.axial_sigma_m(z, theta));
            *out = p.quantise(noisy) as f32;
        }
    }
}

/// Pixels with a return after range, grazing-angle and projector-shadow tests.
fn valid_returns(
    p: &KinectV1Params,
    truth: &DepthImage,
    fx: f64,
    incidence: &impl Fn(usize, usize) -> f64,
) -> vision::Mask {
    let (w, h) = truth.size();
    let mut valid = vision::Mask::from_fn(w, h, |x, y| {
        let z = f64::from(*truth.at(x, y));
        z > 0.0
            && (p.min_range_m..=p.max_range_m).contains(&z)
            && incidence(x, y) <= p.max_incidence_rad
    });
    if p.projector_shadow && p.baseline_m > 0.0 {
        let fb = fx * p.baseline_m;
        for y in 0..h {
            let mut min_up = f64::INFINITY;
            for x in (0..w).rev() {
                let z = f64::from(*truth.at(x, y));
                if z <= 0.0 {
                    continue;
                }
                let up = x as f64 - fb / z;
                if up >= min_up {
                    *valid.at_mut(x, y) = false;
                } else {
                    min_up = up;
                }
            }
        }
    }
    valid
}

fn at_discontinuity(depth: &DepthImage, x: usize, y: usize, fraction: f64) -> bool {
    let z = f64::from(*depth.at(x, y));
    let (x, y) = (x as i64, y as i64);
    [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|(dx, dy)| {
        depth
            .get(x + dx, y + dy)
            .is_some_and(|&n| n <= 0.0 || (f64::from(n) - z).abs() > fraction * z)
    })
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
