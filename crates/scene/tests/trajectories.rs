//! Trajectories hit their keyframes and are as smooth as claimed: minimum-jerk tracks are C2
//! everywhere and never overshoot, cubic splines are C2 between their end keyframes, rotation
//! tracks hit their keyframes with continuous angular velocity, script windows are C2, and
//! whole motions have no velocity jumps.

use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use scene::trajectory::{Interpolation, Profile, RotationTrack, ScalarTrack, Window};

fn knots() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (2usize..7).prop_flat_map(|n| {
        (
            proptest::collection::vec(0.1f64..2.0, n),
            proptest::collection::vec(-2.0f64..2.0, n),
        )
            .prop_map(|(gaps, values)| {
                let mut t = 0.0;
                let times = gaps
                    .iter()
                    .map(|g| {
                        t += g;
                        t
                    })
                    .collect();
                (times, values)
            })
    })
}

fn interpolation() -> impl Strategy<Value = Interpolation> {
    prop_oneof![
        Just(Interpolation::MinimumJerk),
        Just(Interpolation::CubicSpline)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn scalar_tracks_hit_their_keyframes((times, values) in knots(), kind in interpolation()) {
        let track = ScalarTrack::new(times.clone(), values.clone(), kind);
        for (t, v) in times.iter().zip(&values) {
            prop_assert!((track.value(*t) - v).abs() < 1e-9, "at t = {t}: {} vs {v}", track.value(*t));
        }
    }

    #[test]
    fn scalar_tracks_are_c2_at_interior_keyframes((times, values) in knots(), kind in interpolation()) {
        let track = ScalarTrack::new(times.clone(), values, kind);
        // Left and right limits of value, velocity and acceleration agree: their differences
        // vanish as the offset shrinks (a jump would stay).
        for &t in &times[1..times.len() - 1] {
            let jump = |eps: f64| {
                let (l, r) = (track.evaluate(t - eps), track.evaluate(t + eps));
                [(l[0] - r[0]).abs(), (l[1] - r[1]).abs(), (l[2] - r[2]).abs()]
            };
            let (coarse, fine) = (jump(1e-4), jump(1e-6));
            for k in 0..3 {
                prop_assert!(fine[k] <= 0.05 * coarse[k] + 1e-7, "derivative {k} jumps at {t}: {} then {}", coarse[k], fine[k]);
            }
        }
    }

    #[test]
    fn analytic_derivatives_match_finite_differences((times, values) in knots(), kind in interpolation(), u in 0.0f64..1.0) {
        let track = ScalarTrack::new(times.clone(), values, kind);
        let t = times[0] + u * (times[times.len() - 1] - times[0]);
        let h = 1e-5;
        let [_, rate, acc] = track.evaluate(t);
        let fd_rate = (track.value(t + h) - track.value(t - h)) / (2.0 * h);
        let fd_acc = (track.evaluate(t + h)[1] - track.evaluate(t - h)[1]) / (2.0 * h);
        prop_assert!((rate - fd_rate).abs() < 1e-4 * (1.0 + rate.abs()), "{rate} vs {fd_rate}");
        prop_assert!((acc - fd_acc).abs() < 1e-3 * (1.0 + acc.abs()), "{acc} vs {fd_acc}");
    }

    #[test]
    fn minimum_jerk_rests_at_keyframes_and_never_overshoots((times, values) in knots(), u in 0.0f64..1.0) {
        let track = ScalarTrack::new(times.clone(), values.clone(), Interpolation::MinimumJerk);
        for &t in &times {
            let [_, r, a] = track.evaluate(t);
            prop_assert!(r.abs() < 1e-9 && a.abs() < 1e-9);
        }
        for k in 0..times.len() - 1 {
            let t = times[k] + u * (times[k + 1] - times[k]);
            let (lo, hi) = (values[k].min(values[k + 1]), values[k].max(values[k + 1]));
            let v = track.value(t);
            prop_assert!(v >= lo - 1e-12 && v <= hi + 1e-12, "{v} outside [{lo}, {hi}]");
        }
    }

    #[test]
    fn clamped_splines_start_and_end_at_rest((times, values) in knots()) {
        let track = ScalarTrack::new(times.clone(), values, Interpolation::CubicSpline);
        prop_assert!(track.evaluate(times[0] + 1e-12)[1].abs() < 1e-6);
        prop_assert!(track.evaluate(times[times.len() - 1] - 1e-12)[1].abs() < 1e-6);
    }

    #[test]
    fn rotation_tracks_hit_keyframes_with_continuous_angular_velocity(
        (times, _) in knots(),
        axes in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0, 0.2f64..1.0, -1.2f64..1.2), 7),
        kind in interpolation(),
    ) {
        let rotations: Vec<Rotation3<f64>> = times
            .iter()
            .zip(&axes)
            .map(|(_, &(x, y, z, angle))| Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::new(x, y, z)), angle))
            .collect();
        // Splines need every keyframe within 175 degrees of the first; the generator's angles
        // are below 1.2 rad each, so within 2.4 rad of each other.
        let track = RotationTrack::new(times.clone(), rotations.clone(), kind).expect("keyframes within range");
        for (t, r) in times.iter().zip(&rotations) {
            let got = track.rotation(*t);
            let want = UnitQuaternion::from_rotation_matrix(r);
            prop_assert!(got.angle_to(&want) < 1e-9, "at t = {t}: {}", got.angle_to(&want));
        }
        let h = 1e-7;
        let omega = |t: f64| (track.rotation(t + h) * track.rotation(t - h).inverse()).scaled_axis() / (2.0 * h);
        // Angular velocity on both sides of a keyframe converges as the offset shrinks.
        for &t in &times[1..times.len() - 1] {
            let jump = |eps: f64| (omega(t - eps) - omega(t + eps)).norm();
            let (coarse, fine) = (jump(1e-3), jump(1e-4));
            prop_assert!(fine <= 0.2 * coarse + 1e-3, "angular velocity jumps at {t}: {coarse} then {fine}");
        }
    }

    #[test]
    fn window_weights_are_c2_and_return_where_claimed(start in 0.0f64..2.0, duration in 0.2f64..3.0, cycles in 1u32..4, u in -0.2f64..1.2) {
        for profile in [Profile::Ramp, Profile::ThereAndBack { cycles }] {
            let w = Window { start_s: start, duration_s: duration, profile };
            let t = start + u * duration;
            let h = 1e-5;
            let second = (w.weight(t + h) - 2.0 * w.weight(t) + w.weight(t - h)) / (h * h);
            // |s''| <= 5.78 per unit time squared for minimum jerk; half-cycles shorten time.
            let half = duration / (2.0 * cycles as f64);
            prop_assert!(second.abs() < 6.0 / (half * half) + 1e-2, "{profile:?}: {second}");
            let v = w.weight(t);
            prop_assert!((0.0..=1.0).contains(&v));
        }
        let back = Window { start_s: start, duration_s: duration, profile: Profile::ThereAndBack { cycles } };
        prop_assert!(back.weight(start + duration + 1e-9) == 0.0 && back.weight(start - 1e-9) == 0.0);
        let ramp = Window { start_s: start, duration_s: duration, profile: Profile::Ramp };
        prop_assert!(ramp.weight(start + duration + 1e-9) == 1.0);
    }
}

/// Whole shipped motions (keyframes plus layered scripts, one with a base rotation and one on
/// a planar base) have no velocity jumps: second differences stay bounded everywhere.
#[test]
fn shipped_motions_have_no_velocity_jumps() {
    for file in [
        "hand20_palm_rotation_top.toml",
        "mouse_hand_3d_mouse.toml",
        "kuka_grasp_box.toml",
    ] {
        let s = scene::Scenario::load(crate::common::scenarios_dir().join(file))
            .expect("shipped scenario");
        let motion = s.motion();
        let end = s.time_of(s.frames() - 1);
        let h = 1e-4;
        let mut worst: f64 = 0.0;
        let mut t = h;
        while t < end {
            let (a, b, c) = (
                motion.state_at(t - h),
                motion.state_at(t),
                motion.state_at(t + h),
            );
            for k in 0..a.len() {
                worst = worst.max(((a[k] - 2.0 * b[k] + c[k]) / (h * h)).abs());
            }
            t += 0.0137;
        }
        // A velocity jump of 0.1 rad/s would show as 1000 rad/s^2 at this step.
        assert!(
            worst < 300.0,
            "{file}: second difference {worst} suggests a velocity jump"
        );
    }
}
