//! The Cramér-Rao floor against a finite-difference Fisher matrix, its scaling with the noise,
//! rank deficiency, and the efficient-estimator draws the oracle uses.

use crate::fixtures::*;
use eval::crlb::{FisherInformation, palm_floor_m};
use eval::truth::{DepthNoise, ObservationNoise, SequenceTruth};
use kinematics::{Poses, Wrt};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn kuka(seed: u64, noise: ObservationNoise) -> SequenceTruth {
    let model = model("kuka_lwr4_sdh2.urdf");
    let state = random_state(&model, seed);
    sequence(
        model,
        kuka_cameras(),
        &[state],
        &[0.0],
        "sdh2_palm_link",
        None,
        noise,
    )
}

/// Stacked observations (pixels of visible keypoints, then their depth where modelled) and
/// their sigmas, at state `q`.
fn observe(truth: &SequenceTruth, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let model = &truth.model;
    let poses = model.forward(q).unwrap_or_else(|e| panic!("{e}"));
    let (mut z, mut sigma) = (Vec::new(), Vec::new());
    for (c, camera) in truth.cameras.iter().enumerate() {
        for (k, kp) in model.keypoints().iter().enumerate() {
            if !truth.frames[0].keypoints_px[c][k].visible {
                continue;
            }
            let p = camera.point_in_camera(&poses.point_in_world(kp.link, &kp.point_in_link));
            let px = camera.project_camera_point(&p);
            if let Some(s) = truth.noise.keypoint_sigma_px {
                z.extend([px.x, px.y]);
                sigma.extend([s, s]);
            }
            // the depth sigma is evaluated at the true state (constant in the derivative)
            let p_true = camera.point_in_camera(&truth.frames[0].keypoints_world[k]);
            if let Some(s) = truth.noise.depth_of(c).sigma_m(p_true.z) {
                z.push(p.z);
                sigma.push(s);
            }
        }
    }
    (z, sigma)
}

/// The palm floor from central finite differences of `observe` and of the palm position.
fn finite_difference_floor(truth: &SequenceTruth) -> Option<f64> {
    let layout = truth.model.layout();
    let q = &truth.frames[0].state;
    let n = layout.tangent_len();
    let h = 1e-6;
    let palm = truth.palm_link?;
    let palm_at = |q: &[f64]| {
        truth
            .model
            .forward(q)
            .map(|p| p.world_from_link(palm).translation.vector)
            .unwrap_or_default()
    };
    let (_, sigma) = observe(truth, q);
    let mut j = DMatrix::<f64>::zeros(sigma.len(), n);
    let mut g = DMatrix::<f64>::zeros(3, n);
    for i in 0..n {
        let mut e = vec![0.0; n];
        e[i] = 1.0;
        let plus = layout.integrate(q, &e, h);
        let minus = layout.integrate(q, &e, -h);
        let (zp, _) = observe(truth, &plus);
        let (zm, _) = observe(truth, &minus);
        for r in 0..sigma.len() {
            j[(r, i)] = (zp[r] - zm[r]) / (2.0 * h) / sigma[r];
        }
        let d = (palm_at(&plus) - palm_at(&minus)) / (2.0 * h);
        for r in 0..3 {
            g[(r, i)] = d[r];
        }
    }
    let fisher = FisherInformation::from_matrix(j.transpose() * j);
    fisher.bound_trace(&g).map(f64::sqrt)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn the_floor_matches_finite_differences(seed in 0u64..1000, depth in any::<bool>()) {
        let noise = if depth { kinect_noise(2) } else { ObservationNoise { keypoint_sigma_px: Some(1.0), depth: vec![] } };
        let truth = kuka(seed, noise);
        let analytic = palm_floor_m(&truth)[0];
        let numeric = finite_difference_floor(&truth);
        // both sides must agree on observability as well as on the value: 3 states of seeds
        // 0..1000 fold the hand out of both images (see `a_hand_out_of_view_has_no_floor`)
        match (analytic, numeric) {
            (Some(a), Some(b)) => prop_assert!((a - b).abs() <= 1e-4 * b, "{} vs {}", a, b),
            (None, None) => {}
            (a, b) => prop_assert!(false, "analytic {:?}, finite differences {:?}", a, b),
        }
    }

    #[test]
    fn the_floor_scales_with_the_pixel_noise(seed in 0u64..1000, scale in 0.5f64..4.0) {
        let at = |sigma: f64| {
            palm_floor_m(&kuka(seed, ObservationNoise { keypoint_sigma_px: Some(sigma), depth: vec![] }))[0]
        };
        // the noise scale changes the floor, never whether the palm is observable
        match (at(1.0), at(scale)) {
            (Some(a), Some(b)) => {
                let ratio = b / a;
                prop_assert!((ratio - scale).abs() < 1e-6 * scale, "{} vs {}", ratio, scale);
            }
            (None, None) => {}
            (a, b) => prop_assert!(false, "sigma 1: {:?}, sigma {}: {:?}", a, scale, b),
        }
    }
}

#[test]
fn depth_readings_lower_the_floor() {
    let pixels = ObservationNoise {
        keypoint_sigma_px: Some(1.5),
        depth: vec![],
    };
    let a = palm_floor_m(&kuka(11, pixels))[0].unwrap_or(0.0);
    let b = palm_floor_m(&kuka(11, kinect_noise(2)))[0].unwrap_or(f64::INFINITY);
    assert!(a > 0.0 && b < a, "pixels only {a}, with depth {b}");
    // at 2 m a 1.5 px error is about 3 mm laterally: the floor is millimetres, not metres
    assert!(a < 0.01, "{a}");
}

/// Random in-limit states nearly always show the hand to the two cameras: of seeds 0..1000
/// only 367, 469 and 532 fold it out of both images, and then the palm has no floor.
#[test]
fn a_hand_out_of_view_has_no_floor() {
    let pixels = || ObservationNoise {
        keypoint_sigma_px: Some(1.0),
        depth: vec![],
    };
    let unobservable: Vec<u64> = (0..1000)
        .filter(|&seed| palm_floor_m(&kuka(seed, pixels()))[0].is_none())
        .collect();
    assert_eq!(unobservable, [367, 469, 532]);
    let truth = kuka(469, pixels());
    let palm = truth.palm_link.unwrap_or(truth.model.root());
    let model = &truth.model;
    let in_hand = |link| {
        let (chain, palm_chain) = (model.ancestors(link), model.ancestors(palm));
        link == palm || (chain.len() > palm_chain.len() && chain.starts_with(palm_chain))
    };
    for (c, row) in truth.frames[0].keypoints_px.iter().enumerate() {
        for (k, keypoint) in model.keypoints().iter().enumerate() {
            if in_hand(keypoint.link) {
                assert!(!row[k].visible, "camera {c} sees hand keypoint {k}");
            }
        }
    }
}

#[test]
fn an_unobservable_palm_has_no_floor() {
    let mut truth = kuka(
        3,
        ObservationNoise {
            keypoint_sigma_px: Some(1.0),
            depth: vec![],
        },
    );
    // keep a single visible keypoint: 2 rows cannot pin 7 arm joints
    for row in &mut truth.frames[0].keypoints_px {
        for (k, kp) in row.iter_mut().enumerate() {
            kp.visible &= k == 0;
        }
    }
    truth.frames[0].keypoints_px[1]
        .iter_mut()
        .for_each(|kp| kp.visible = false);
    assert_eq!(palm_floor_m(&truth)[0], None);
    // no noise model at all: no floor
    let silent = kuka(
        3,
        ObservationNoise {
            keypoint_sigma_px: None,
            depth: vec![DepthNoise::Unused; 2],
        },
    );
    assert_eq!(palm_floor_m(&silent)[0], None);
}

#[test]
fn efficient_draws_reach_the_floor() {
    let truth = kuka(21, kinect_noise(2));
    let floor = palm_floor_m(&truth)[0].unwrap_or(0.0);
    let mut poses = Poses::for_model(&truth.model);
    let fisher = FisherInformation::at_frame(&truth, 0, &mut poses);
    let Some(fisher) = fisher else {
        panic!("no information")
    };
    let palm = truth.palm_link.unwrap_or(truth.model.root());
    let origin = poses.world_from_link(palm).translation.vector.into();
    let g = truth
        .model
        .point_jacobian(&poses, palm, &origin, Wrt::Tangent);
    let mut rng = seeded::Stream::new(1, "efficient-draws");
    let n = 4000;
    let mean_sq: f64 = (0..n)
        .map(|_| (&g * DVector::from_vec(fisher.sample_offset(&mut rng))).norm_squared())
        .sum::<f64>()
        / n as f64;
    let rmse = mean_sq.sqrt();
    assert!(
        (rmse / floor - 1.0).abs() < 0.05,
        "rmse {rmse} floor {floor}"
    );
}
