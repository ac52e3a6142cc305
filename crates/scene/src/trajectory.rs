//! Smooth interpolation of keyframes: scalars (joint values, positions) and rotations.
//!
//! Two schemes, chosen per scenario (`motion.interpolation`):
//!
//! - **Minimum jerk** (default): between keyframes `i` and `i+1` the value follows
//!   `v_i + (v_{i+1} - v_i) s(tau)` with `s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`, `tau` the
//!   normalised time in the segment. Velocity and acceleration are zero at every keyframe, so
//!   the track is C2 everywhere (also where it holds before the first and after the last
//!   keyframe) and never overshoots: it stays between neighbouring keyframe values, so a
//!   motion whose keyframes respect the joint limits respects them at every instant.
//!   Rotations are slerped with the same `s(tau)`: the angular velocity is parallel to the
//!   segment's axis and vanishes at keyframes, so rotations are C2 too.
//! - **Cubic spline**: the C2 cubic spline through the keyframes with zero velocity at the
//!   first and last keyframe (clamped ends). It passes through keyframes with non-zero
//!   velocity (smoother-looking, faster motion) but can overshoot between them. It is C2 on
//!   `[t_first, t_last]`; holding the end values outside that interval makes it C1 there.
//!   Rotations use `R(t) = R_0 Exp(phi(t))`, a cubic spline of the rotation vectors
//!   `phi_k = Log(R_0^T R_k)` relative to the first keyframe (C2 on the manifold since `Exp`
//!   is smooth); every keyframe must then be less than 180 degrees from the first.

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

/// How keyframes are interpolated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Quintic minimum-jerk segments (C2, at rest at every keyframe, no overshoot).
    #[default]
    MinimumJerk,
    /// Clamped C2 cubic spline (moves through keyframes, may overshoot).
    CubicSpline,
}

/// The minimum-jerk time scaling `s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`, clamped to [0, 1].
#[inline]
pub fn minimum_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

/// `ds/dtau` of [`minimum_jerk`] (zero outside [0, 1]).
#[inline]
pub fn minimum_jerk_rate(tau: f64) -> f64 {
    if !(0.0..=1.0).contains(&tau) {
        return 0.0;
    }
    30.0 * tau * tau * (1.0 - tau) * (1.0 - tau)
}

/// `d2s/dtau2` of [`minimum_jerk`] (zero outside [0, 1]).
#[inline]
pub fn minimum_jerk_acceleration(tau: f64) -> f64 {
    if !(0.0..=1.0).contains(&tau) {
        return 0.0;
    }
    60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
}

/// A scalar track through keyframes `(t_k, v_k)`, `t_k` strictly increasing.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarTrack {
    times: Vec<f64>,
    values: Vec<f64>,
    /// Cubic spline only: second derivatives at the knots.
    moments: Vec<f64>,
    interpolation: Interpolation,
}

impl ScalarTrack {
    /// A track through the keyframes. `times` must be strictly increasing and as long as
    /// `values` (the scenario validator guarantees it); an empty track is constant zero.
    pub fn new(times: Vec<f64>, values: Vec<f64>, interpolation: Interpolation) -> Self {
        debug_assert_eq!(times.len(), values.len());
        debug_assert!(times.windows(2).all(|w| w[0] < w[1]));
        let moments = match interpolation {
            Interpolation::CubicSpline => clamped_spline_moments(&times, &values),
            Interpolation::MinimumJerk => Vec::new(),
        };
        Self {
            times,
            values,
            moments,
            interpolation,
        }
    }

    /// A constant track.
    pub fn constant(value: f64) -> Self {
        Self::new(vec![0.0], vec![value], Interpolation::MinimumJerk)
    }

    /// The keyframe times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Value, first and second time derivative at `t`.
    pub fn evaluate(&self, t: f64) -> [f64; 3] {
        let n = self.times.len();
        match n {
            0 => return [0.0; 3],
            1 => return [self.values[0], 0.0, 0.0],
            _ => {}
        }
        if t <= self.times[0] {
            return [self.values[0], 0.0, 0.0];
        }
        if t >= self.times[n - 1] {
            return [self.values[n - 1], 0.0, 0.0];
        }
        let i = segment_of(&self.times, t);
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let (v0, v1) = (self.values[i], self.values[i + 1]);
        let h = t1 - t0;
        match self.interpolation {
            Interpolation::MinimumJerk => {
                let tau = (t - t0) / h;
                let dv = v1 - v0;
                [
                    v0 + dv * minimum_jerk(tau),
                    dv * minimum_jerk_rate(tau) / h,
                    dv * minimum_jerk_acceleration(tau) / (h * h),
                ]
            }
            Interpolation::CubicSpline => {
                let (m0, m1) = (self.moments[i], self.moments[i + 1]);
                let (a, b) = ((t1 - t) / h, (t - t0) / h);
                let value =
                    a * v0 + b * v1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
                let rate = (v1 - v0) / h - (3.0 * a * a - 1.0) * h / 6.0 * m0
                    + (3.0 * b * b - 1.0) * h / 6.0 * m1;
                let acc = a * m0 + b * m1;
                [value, rate, acc]
            }
        }
    }

    /// The value at `t`.
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        self.evaluate(t)[0]
    }
}

/// Index `i` of the segment `[times[i], times[i+1])` containing `t` (times[0] < t < last).
fn segment_of(times: &[f64], t: f64) -> usize {
    let upper = times.partition_point(|&k| k <= t);
    upper.saturating_sub(1).min(times.len() - 2)
}

/// Second derivatives of the clamped cubic spline (first derivative zero at both ends),
/// by the tridiagonal (Thomas) algorithm.
fn clamped_spline_moments(times: &[f64], values: &[f64]) -> Vec<f64> {
    let n = times.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n - 1)
        .map(|i| (values[i + 1] - values[i]) / h[i])
        .collect();
    // Rows: sub[i] M_{i-1} + diag[i] M_i + sup[i] M_{i+1} = rhs[i].
    let mut sub = vec![0.0; n];
    let mut diag = vec![0.0; n];
    let mut sup = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    diag[0] = h[0] / 3.0;
    sup[0] = h[0] / 6.0;
    rhs[0] = slope[0];
    for i in 1..n - 1 {
        sub[i] = h[i - 1] / 6.0;
        diag[i] = (h[i - 1] + h[i]) / 3.0;
        sup[i] = h[i] / 6.0;
        rhs[i] = slope[i] - slope[i - 1];
    }
    sub[n - 1] = h[n - 2] / 6.0;
    diag[n - 1] = h[n - 2] / 3.0;
    rhs[n - 1] = -slope[n - 2];
    for i in 1..n {
        let w = sub[i] / diag[i - 1];
        diag[i] -= w * sup[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    let mut m = vec![0.0; n];
    m[n - 1] = rhs[n - 1] / diag[n - 1];
    for i in (0..n - 1).rev() {
        m[i] = (rhs[i] - sup[i] * m[i + 1]) / diag[i];
    }
    m
}

/// A rotation track through keyframe rotations.
#[derive(Clone, Debug, PartialEq)]
pub struct RotationTrack {
    times: Vec<f64>,
    rotations: Vec<UnitQuaternion<f64>>,
    /// Cubic spline only: the rotation-vector components relative to the first keyframe.
    relative: Option<[ScalarTrack; 3]>,
    interpolation: Interpolation,
}

/// Keyframes of a cubic-spline rotation track are too far apart for the `R_0 Exp(phi)` scheme.
#[derive(Clone, Debug, PartialEq)]
pub struct RotationTooFar {
    /// Index of the keyframe.
    pub keyframe: usize,
    /// Its angle from the first keyframe (degrees).
    pub angle_deg: f64,
}

/// Largest angle between a cubic-spline rotation keyframe and the first one (radians):
/// `Log` is ambiguous at 180 degrees.
pub const MAX_SPLINE_ROTATION_RAD: f64 = 175.0 * std::f64::consts::PI / 180.0;

impl RotationTrack {
    /// A rotation track; for cubic splines every keyframe must be within
    /// [`MAX_SPLINE_ROTATION_RAD`] of the first.
    pub fn new(
        times: Vec<f64>,
        rotations: Vec<Rotation3<f64>>,
        interpolation: Interpolation,
    ) -> Result<Self, RotationTooFar> {
        let mut quats: Vec<UnitQuaternion<f64>> = rotations
            .iter()
            .map(UnitQuaternion::from_rotation_matrix)
            .collect();
        // Keep consecutive quaternions in one hemisphere so that slerp takes the short way.
        for i in 1..quats.len() {
            if quats[i].coords.dot(&quats[i - 1].coords) < 0.0 {
                quats[i] = UnitQuaternion::new_unchecked(-quats[i].into_inner());
            }
        }
        let relative = match interpolation {
            Interpolation::MinimumJerk => None,
            Interpolation::CubicSpline => {
                let first = quats
                    .first()
                    .copied()
                    .unwrap_or_else(UnitQuaternion::identity);
                let mut phis = Vec::with_capacity(quats.len());
                for (k, q) in quats.iter().enumerate() {
                    let rel = first.inverse() * q;
                    if rel.angle() > MAX_SPLINE_ROTATION_RAD {
                        return Err(RotationTooFar {
                            keyframe: k,
                            angle_deg: rel.angle().to_degrees(),
                        });
                    }
                    phis.push(rel.scaled_axis());
                }
                let component = |c: usize| {
                    ScalarTrack::new(
                        times.clone(),
                        phis.iter().map(|p| p[c]).collect(),
                        Interpolation::CubicSpline,
                    )
                };
                Some([component(0), component(1), component(2)])
            }
        };
        Ok(Self {
            times,
            rotations: quats,
            relative,
            interpolation,
        })
    }

    /// A constant rotation.
    pub fn constant(rotation: Rotation3<f64>) -> Self {
        Self {
            times: vec![0.0],
            rotations: vec![UnitQuaternion::from_rotation_matrix(&rotation)],
            relative: None,
            interpolation: Interpolation::MinimumJerk,
        }
    }

    /// The rotation at `t`.
    pub fn rotation(&self, t: f64) -> UnitQuaternion<f64> {
        let n = self.rotations.len();
        if n == 0 {
            return UnitQuaternion::identity();
        }
        if let (Interpolation::CubicSpline, Some(rel)) = (self.interpolation, &self.relative) {
            let phi = Vector3::new(rel[0].value(t), rel[1].value(t), rel[2].value(t));
            return self.rotations[0] * UnitQuaternion::from_scaled_axis(phi);
        }
        if n == 1 || t <= self.times[0] {
            return self.rotations[0];
        }
        if t >= self.times[n - 1] {
            return self.rotations[n - 1];
        }
        let i = segment_of(&self.times, t);
        let tau = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
        slerp(
            &self.rotations[i],
            &self.rotations[i + 1],
            minimum_jerk(tau),
        )
    }
}

/// Spherical linear interpolation `a -> b` at fraction `s` (`a` at 0, `b` at 1), along the
/// shorter arc.
pub fn slerp(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, s: f64) -> UnitQuaternion<f64> {
    let rel = a.inverse() * b;
    *a * UnitQuaternion::from_scaled_axis(rel.scaled_axis() * s)
}

/// A blend weight over a time window: how much of a scripted motion is applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Profile {
    /// 0 -> 1 by minimum jerk over the window, then 1 (close a grasp and hold it).
    Ramp,
    /// 0 -> 1 -> 0, `cycles` times over the window (each half a minimum-jerk segment), 0
    /// outside (flex a finger and straighten it again).
    ThereAndBack {
        /// Number of flex-and-return cycles (>= 1).
        cycles: u32,
    },
}

/// A time window `[start_s, start_s + duration_s]` with a profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Start (s).
    pub start_s: f64,
    /// Duration (s, > 0).
    pub duration_s: f64,
    /// The weight's shape.
    pub profile: Profile,
}

impl Window {
    /// Weight in [0, 1] at time `t`; C2 in `t`.
    pub fn weight(&self, t: f64) -> f64 {
        let tau = (t - self.start_s) / self.duration_s;
        match self.profile {
            Profile::Ramp => minimum_jerk(tau),
            Profile::ThereAndBack { cycles } => {
                if !(0.0..1.0).contains(&tau) {
                    return 0.0;
                }
                let phase = tau * 2.0 * cycles as f64;
                let half = phase.floor();
                let frac = phase - half;
                if (half as u64).is_multiple_of(2) {
                    minimum_jerk(frac)
                } else {
                    1.0 - minimum_jerk(frac)
                }
            }
        }
    }

    /// The end of the window (s).
    pub fn end_s(&self) -> f64 {
        self.start_s + self.duration_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_jerk_endpoints() {
        assert_eq!(minimum_jerk(0.0), 0.0);
        assert_eq!(minimum_jerk(1.0), 1.0);
        assert!((minimum_jerk(0.5) - 0.5).abs() < 1e-15);
        assert_eq!(minimum_jerk_rate(0.0), 0.0);
        assert_eq!(minimum_jerk_rate(1.0), 0.0);
        assert_eq!(minimum_jerk_acceleration(0.0), 0.0);
        assert_eq!(minimum_jerk_acceleration(1.0), 0.0);
    }

    #[test]
    fn spline_through_two_points_is_smooth_step() {
        let t = ScalarTrack::new(vec![0.0, 1.0], vec![0.0, 1.0], Interpolation::CubicSpline);
        // Clamped cubic through two points is 3t^2 - 2t^3.
        for k in 0..=10 {
            let x = k as f64 / 10.0;
            assert!((t.value(x) - (3.0 * x * x - 2.0 * x * x * x)).abs() < 1e-12);
        }
    }

    #[test]
    fn profile_weights() {
        let w = Window {
            start_s: 1.0,
            duration_s: 2.0,
            profile: Profile::ThereAndBack { cycles: 2 },
        };
        assert_eq!(w.weight(0.5), 0.0);
        assert!((w.weight(1.5) - 1.0).abs() < 1e-12);
        assert!(w.weight(2.0).abs() < 1e-12);
        assert!((w.weight(2.5) - 1.0).abs() < 1e-12);
        assert_eq!(w.weight(3.5), 0.0);
        let r = Window {
            profile: Profile::Ramp,
            ..w
        };
        assert_eq!(r.weight(0.0), 0.0);
        assert_eq!(r.weight(5.0), 1.0);
    }

    #[test]
    fn spline_rotation_refuses_half_turns() {
        let r = RotationTrack::new(
            vec![0.0, 1.0],
            vec![
                Rotation3::identity(),
                Rotation3::from_axis_angle(&Vector3::z_axis(), 3.1),
            ],
            Interpolation::CubicSpline,
        );
        assert!(matches!(r, Err(RotationTooFar { keyframe: 1, .. })));
    }
}
