//! The simulated detector's output statistics match its parameters: pixel noise, dropout as
//! a function of occlusion, outlier rate, scores, and the joint distributions' modes.
//! Tolerances are about five standard errors of each estimate at the sample sizes used.

use crate::fixtures::{constant_view, grid_truth, grid_truth_with, kuka};
use detector::{Detector, DetectorFrame, FrameKey, SimulatedDetector, SimulatedDetectorParams};
use track_api::Detections;

fn run(
    params: SimulatedDetectorParams,
    truth: &detector::DetectorTruth,
    frames: usize,
) -> Vec<Detections> {
    let model = kuka();
    let views = vec![constant_view(1.1)];
    let detector = SimulatedDetector::new(params).unwrap_or_else(|e| panic!("{e}"));
    (0..frames)
        .map(|frame| {
            let input = DetectorFrame {
                key: FrameKey {
                    seed: 5,
                    scenario: "statistics",
                    frame,
                },
                model: &model,
                views: &views,
                truth: Some(truth),
            };
            detector.detect(&input).unwrap_or_else(|e| panic!("{e}"))
        })
        .collect()
}

#[test]
fn pixel_noise_has_the_configured_sigma() {
    let model = kuka();
    let truth = grid_truth(&model, |_| 0.0, Vec::new());
    let mut params = SimulatedDetectorParams::default();
    params.keypoints.dropout_visible = 0.0;
    params.keypoints.outlier_rate = 0.0;
    params.keypoints.pixel_sigma_px = 2.0;
    let detections = run(params, &truth, 400);
    let (mut sum, mut sum_sq, mut n) = (0.0, 0.0, 0.0);
    for d in &detections {
        assert_eq!(d.keypoints[0].len(), 22, "no dropout was asked for");
        for k in &d.keypoints[0] {
            let t = truth.cameras[0].keypoints[k.keypoint].view.pixel;
            for (measured, truth) in k.pixel.iter().zip(t) {
                let e = measured - truth;
                sum += e;
                sum_sq += e * e;
                n += 1.0;
            }
            // the depth reading is the observed image's (1.1 m), not the truth's (1.2 m)
            assert_eq!(k.depth_m, Some(f64::from(1.1f32)));
        }
    }
    let mean = sum / n;
    let sigma = (sum_sq / n - mean * mean).sqrt();
    // n = 17600: standard error of sigma about 0.011 px, of the mean about 0.015 px
    assert!((sigma - 2.0).abs() < 0.06, "measured sigma {sigma} px");
    assert!(mean.abs() < 0.08, "measured bias {mean} px");
}

#[test]
fn dropout_grows_linearly_with_occlusion() {
    let model = kuka();
    // (by objects, by the body) per group
    let fractions = [(0.0, 0.0), (0.5, 0.0), (1.0, 0.0), (0.0, 1.0)];
    let truth = grid_truth_with(&model, |k| fractions[k % 4], Vec::new());
    let mut params = SimulatedDetectorParams::default();
    params.keypoints.dropout_visible = 0.05;
    params.keypoints.dropout_occluded = 0.85;
    params.keypoints.dropout_self_occluded = 0.25;
    let frames = 800;
    let detections = run(params, &truth, frames);
    let mut reported = [0usize; 4];
    let mut offered = [0usize; 4];
    for k in 0..22 {
        offered[k % 4] += frames;
    }
    for d in &detections {
        for k in &d.keypoints[0] {
            reported[k.keypoint % 4] += 1;
        }
    }
    for (i, (objects, body)) in fractions.iter().enumerate() {
        let expected = 0.05 + objects * (0.85 - 0.05) + body * (0.25 - 0.05);
        let measured = 1.0 - reported[i] as f64 / offered[i] as f64;
        // about 4000 keypoints per group: standard error at most 0.008
        assert!(
            (measured - expected).abs() < 0.04,
            "occluded fractions ({objects}, {body}): dropout {measured}, expected {expected}"
        );
    }
}

#[test]
fn outliers_land_on_distractors_at_the_configured_rate() {
    let model = kuka();
    // a distractor block far from every true keypoint
    let distractors: Vec<[u32; 2]> = (500..540)
        .flat_map(|x| (300..340).map(move |y| [x, y]))
        .collect();
    let truth = grid_truth(&model, |_| 0.0, distractors);
    let mut params = SimulatedDetectorParams::default();
    params.keypoints.dropout_visible = 0.0;
    params.keypoints.outlier_rate = 0.1;
    let detections = run(params, &truth, 400);
    let (mut outliers, mut total) = (0usize, 0usize);
    for d in &detections {
        for k in &d.keypoints[0] {
            total += 1;
            let on_distractor =
                (500.0..540.0).contains(&k.pixel[0]) && (300.0..340.0).contains(&k.pixel[1]);
            let t = truth.cameras[0].keypoints[k.keypoint].view.pixel;
            let near_truth = (k.pixel[0] - t[0]).hypot(k.pixel[1] - t[1]) < 15.0;
            assert!(
                on_distractor != near_truth,
                "{k:?} is neither an inlier nor an outlier"
            );
            if on_distractor {
                outliers += 1;
                assert!((0.5..=0.9).contains(&k.score));
            }
        }
    }
    let rate = outliers as f64 / total as f64;
    // 8800 reports: standard error 0.0032
    assert!((rate - 0.1).abs() < 0.016, "outlier rate {rate}");
}

#[test]
fn scores_fall_with_occlusion() {
    let model = kuka();
    let truth = grid_truth(&model, |k| if k % 2 == 0 { 0.0 } else { 1.0 }, Vec::new());
    let mut params = SimulatedDetectorParams::default();
    params.keypoints.dropout_visible = 0.0;
    params.keypoints.dropout_occluded = 0.0;
    params.keypoints.outlier_rate = 0.0;
    let detections = run(params, &truth, 200);
    let mut mean = [0.0; 2];
    let mut n = [0.0; 2];
    for d in &detections {
        for k in &d.keypoints[0] {
            mean[k.keypoint % 2] += k.score;
            n[k.keypoint % 2] += 1.0;
        }
    }
    let (visible, occluded) = (mean[0] / n[0], mean[1] / n[1]);
    assert!((visible - 0.9).abs() < 0.01, "unoccluded score {visible}");
    assert!((occluded - 0.3).abs() < 0.01, "occluded score {occluded}");
}

#[test]
fn joint_distributions_peak_at_the_truth_or_its_half_turn() {
    let model = kuka();
    let mut truth = grid_truth(&model, |_| 0.0, Vec::new());
    truth.state = vec![
        0.7, -0.4, 1.1, -1.3, 0.2, 0.9, -2.0, 0.5, -0.3, 0.4, 0.6, -0.2, 0.1, 0.3,
    ];
    let mut params = SimulatedDetectorParams::default();
    params.joints.half_turn_swap_rate = 0.25;
    let frames = 400;
    let detections = run(params, &truth, frames);
    let mut swapped = 0usize;
    let mut half_turn_rows = 0usize;
    for d in &detections {
        assert!(d.detector.contains("simulated"));
        let Some(j) = &d.joint_distributions else {
            panic!("distributions were asked for")
        };
        assert_eq!(
            j.params.len(),
            14,
            "one row per joint-angle state parameter (no mimic row)"
        );
        assert!(!j.params.iter().any(|p| p == "sdh2_finger_21_joint"));
        for (row, (name, scores)) in j.params.iter().zip(&j.scores).enumerate() {
            assert_eq!(scores.len(), 60);
            let best = scores
                .iter()
                .enumerate()
                .fold((0, f64::MIN), |b, (i, &s)| if s > b.1 { (i, s) } else { b })
                .0;
            let centre = -std::f64::consts::PI + (best as f64 + 0.5) * std::f64::consts::TAU / 60.0;
            let err = detector::joints::wrap_angle(centre - truth.state[row]).abs();
            if err > std::f64::consts::FRAC_PI_2 {
                swapped += 1;
                assert!(
                    name.starts_with("lwr_a") && (err - std::f64::consts::PI).abs() < 0.35,
                    "{name}: {err}"
                );
            } else {
                // bin half-width 0.052 plus 5 sigma of the 0.05 rad centre noise
                assert!(err < 0.31, "{name}: peak {err} rad from the truth");
            }
            if detector::params::JointDistributionParams::default()
                .half_turn_joints
                .contains(name)
            {
                half_turn_rows += 1;
            }
        }
    }
    let rate = swapped as f64 / half_turn_rows as f64;
    // 1600 half-turn rows: standard error 0.011
    assert!((rate - 0.25).abs() < 0.055, "swap rate {rate}");
}

#[test]
fn same_key_same_detections_other_frame_other_noise() {
    let model = kuka();
    let truth = grid_truth(&model, |_| 0.2, Vec::new());
    let a = run(SimulatedDetectorParams::default(), &truth, 3);
    let b = run(SimulatedDetectorParams::default(), &truth, 3);
    assert_eq!(a, b);
    assert_ne!(a[0].keypoints, a[1].keypoints);
}

#[test]
fn missing_truth_and_mismatched_truth_are_errors() {
    let model = kuka();
    let views = vec![constant_view(1.0)];
    let detector = SimulatedDetector::new(SimulatedDetectorParams::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let key = FrameKey {
        seed: 0,
        scenario: "errors",
        frame: 0,
    };
    let frame = DetectorFrame {
        key,
        model: &model,
        views: &views,
        truth: None,
    };
    assert_eq!(
        detector.detect(&frame),
        Err(detector::DetectorError::MissingTruth)
    );
    let mut truth = grid_truth(&model, |_| 0.0, Vec::new());
    truth.cameras[0].keypoints.pop();
    let frame = DetectorFrame {
        truth: Some(&truth),
        ..frame
    };
    assert!(matches!(
        detector.detect(&frame),
        Err(detector::DetectorError::TruthShape { .. })
    ));
}

#[test]
fn parameters_read_from_toml_with_defaults_and_refuse_typos() {
    let p: SimulatedDetectorParams =
        toml::from_str("[keypoints]\npixel_sigma_px = 2.5\n[joints]\nhalf_turn_confusion = 0.9\n")
            .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.keypoints.pixel_sigma_px, 2.5);
    assert_eq!(p.keypoints.outlier_rate, 0.02);
    assert_eq!(p.joints.half_turn_confusion, 0.9);
    assert_eq!(p.joints.bins, 60);
    assert!(toml::from_str::<SimulatedDetectorParams>("[keypoints]\npixel_sigma = 2.5\n").is_err());
}
