//! Articulated metric invariants: perfect estimates, frame order, wrapping, known offsets.

use crate::fixtures::*;
use eval::{ScoreConfig, Scorer};
use proptest::prelude::*;
use std::f64::consts::PI;
use std::sync::Arc;
use track_api::Estimate;

fn estimate(state: Vec<f64>) -> Estimate {
    Estimate {
        state: Some(state),
        confidence: 1.0,
        iterations: 3,
        ..Default::default()
    }
}

fn kuka_truth(seed: u64, frames: usize) -> eval::SequenceTruth {
    let model = model("kuka_lwr4_sdh2.urdf");
    let states: Vec<Vec<f64>> = (0..frames)
        .map(|f| random_state(&model, seed * 100 + f as u64))
        .collect();
    let occluded: Vec<f64> = (0..frames).map(|f| (f as f64 * 0.37).fract()).collect();
    sequence(
        model,
        kuka_cameras(),
        &states,
        &occluded,
        "sdh2_palm_link",
        Some("lwr_arm_4_link"),
        kinect_noise(2),
    )
}

fn hand_truth(seed: u64, frames: usize) -> eval::SequenceTruth {
    let model = model("hand27.dh.toml");
    let states: Vec<Vec<f64>> = (0..frames)
        .map(|f| random_state(&model, seed * 100 + f as u64))
        .collect();
    let occluded = vec![0.0; frames];
    sequence(
        model,
        hand_cameras(),
        &states,
        &occluded,
        "palm",
        None,
        kinect_noise(2),
    )
}

fn scorer(truth: eval::SequenceTruth) -> Scorer {
    match Scorer::new(Arc::new(truth), ScoreConfig::default()) {
        Ok(s) => s,
        Err(e) => panic!("scorer: {e}"),
    }
}

fn close(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0),
        (None, None) => true,
        _ => false,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn a_perfect_estimate_scores_zero_error_and_full_pck(seed in 0u64..1000, frames in 2usize..6, hand in any::<bool>()) {
        let truth = if hand { hand_truth(seed, frames) } else { kuka_truth(seed, frames) };
        let estimates: Vec<Estimate> = truth.frames.iter().map(|f| estimate(f.state.clone())).collect();
        let s = scorer(truth);
        let score = s.score(&estimates, None).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let m = &score.metrics;
        for (name, v) in [
            ("joint", m.joint_err_deg_mean),
            ("keypoint", m.keypoint_err_mm_mean),
            ("palm", m.palm_err_cm_mean),
            ("reproj", m.reproj_err_px_mean),
        ] {
            prop_assert_eq!(v, Some(0.0), "{} error", name);
        }
        prop_assert!(m.joint_err_deg.iter().all(|j| j.err_deg_mean == 0.0));
        prop_assert_eq!(m.pck_auc_50mm, Some(1.0));
        prop_assert!(m.pck_curve.iter().all(|p| p.fraction == 1.0));
        prop_assert_eq!(m.frames_under_1cm, Some(1.0));
        prop_assert_eq!(m.lost_frames, Some(0));
        if hand {
            prop_assert_eq!(m.base_translation_err_mm_mean, Some(0.0));
            prop_assert!(m.base_rotation_err_deg_mean.unwrap_or(1.0) < 1e-6);
        } else {
            prop_assert_eq!(m.forearm_err_cm_mean, Some(0.0));
        }
        // every scalar written is in the catalogue (names are a stable interface)
        for (name, _) in m.scalars() {
            prop_assert!(eval::metric_spec(&name).is_some(), "{} is not catalogued", name);
        }
    }

    #[test]
    fn errors_do_not_depend_on_frame_order(seed in 0u64..1000, frames in 3usize..7, rotate in 1usize..6) {
        let truth = kuka_truth(seed, frames);
        // estimates: the truth of other random states (large, varied errors)
        let estimates: Vec<Estimate> = (0..frames)
            .map(|f| estimate(random_state(&truth.model, seed * 100 + 50 + f as u64)))
            .collect();
        let mut shuffled_truth = truth.clone();
        let mut shuffled_estimates = estimates.clone();
        let k = rotate % frames;
        shuffled_truth.frames.rotate_left(k);
        shuffled_estimates.rotate_left(k);
        shuffled_truth.frames.swap(0, frames - 1);
        shuffled_estimates.swap(0, frames - 1);
        let a = scorer(truth).score(&estimates, None).map_err(|e| TestCaseError::fail(e.to_string()))?.metrics;
        let b = scorer(shuffled_truth).score(&shuffled_estimates, None).map_err(|e| TestCaseError::fail(e.to_string()))?.metrics;
        for (x, y) in [
            (a.joint_err_deg_mean, b.joint_err_deg_mean),
            (a.joint_err_deg_p95, b.joint_err_deg_p95),
            (a.keypoint_err_mm_mean, b.keypoint_err_mm_mean),
            (a.palm_err_cm_mean, b.palm_err_cm_mean),
            (a.palm_err_cm_rmse, b.palm_err_cm_rmse),
            (a.forearm_err_cm_mean, b.forearm_err_cm_mean),
            (a.reproj_err_px_mean, b.reproj_err_px_mean),
            (a.pck_auc_50mm, b.pck_auc_50mm),
            (a.frames_under_5cm, b.frames_under_5cm),
            (a.crlb_ratio, b.crlb_ratio),
            (a.palm_err_cm_occluded_mean, b.palm_err_cm_occluded_mean),
        ] {
            prop_assert!(close(x, y), "{:?} vs {:?}", x, y);
        }
        prop_assert_eq!(a.lost_frames, b.lost_frames);
        for (p, q) in a.error_by_occlusion.iter().zip(&b.error_by_occlusion) {
            prop_assert_eq!(p.frames, q.frames);
            prop_assert!(close(p.palm_err_cm_mean, q.palm_err_cm_mean));
        }
    }

    #[test]
    fn joint_errors_wrap(seed in 0u64..1000, turns in -3i32..4, joint in 0usize..7, delta in -3.0f64..3.0) {
        let truth = kuka_truth(seed, 1);
        let mut state = truth.frames[0].state.clone();
        state[joint] += delta + 2.0 * PI * f64::from(turns);
        let m = scorer(truth).score(&[estimate(state)], None).map_err(|e| TestCaseError::fail(e.to_string()))?.metrics;
        let err = m.joint_err_deg[joint].err_deg_mean;
        prop_assert!((err - delta.abs().to_degrees()).abs() < 1e-6, "{} vs {}", err, delta.to_degrees());
        prop_assert!(m.joint_err_deg.iter().all(|j| j.err_deg_mean <= 180.0));
    }
}

#[test]
fn a_translated_palm_is_off_by_the_translation() {
    let truth = hand_truth(3, 2);
    let estimates: Vec<Estimate> = truth
        .frames
        .iter()
        .map(|f| {
            let mut s = f.state.clone();
            s[1] += 0.0155; // 1.55 cm along world y
            estimate(s)
        })
        .collect();
    let m = scorer(truth)
        .score(&estimates, None)
        .map(|s| s.metrics)
        .unwrap_or_default();
    assert!((m.palm_err_cm_mean.unwrap_or(0.0) - 1.55).abs() < 1e-9);
    assert!((m.base_translation_err_mm_mean.unwrap_or(0.0) - 15.5).abs() < 1e-9);
    assert!((m.keypoint_err_mm_mean.unwrap_or(0.0) - 15.5).abs() < 1e-9);
    assert_eq!(m.joint_err_deg_mean, Some(0.0));
    assert_eq!(m.frames_under_1cm, Some(0.0));
    assert_eq!(m.frames_under_2cm, Some(1.0));
    // PCK: every keypoint is 15.5 mm off: 0 up to 15 mm, 1 from 16 mm (trapezoids: 0.5 + 34)
    let auc = m.pck_auc_50mm.unwrap_or(0.0);
    assert!((auc - 34.5 / 50.0).abs() < 1e-9, "{auc}");
}

#[test]
fn frames_without_a_state_are_lost_and_count_against_pck() {
    let truth = kuka_truth(5, 4);
    let mut estimates: Vec<Estimate> = truth
        .frames
        .iter()
        .map(|f| estimate(f.state.clone()))
        .collect();
    estimates[1] = Estimate {
        lost: true,
        ..Default::default()
    };
    estimates[2] = Estimate::default();
    let m = scorer(truth)
        .score(&estimates, None)
        .map(|s| s.metrics)
        .unwrap_or_default();
    assert_eq!(m.frames_scored, Some(2));
    assert_eq!(m.lost_frames, Some(2));
    assert_eq!(m.track_losses, Some(1));
    assert_eq!(m.reacquire_frames_mean, Some(2.0));
    assert!((m.reacquire_s_mean.unwrap_or(0.0) - 2.0 / 30.0).abs() < 1e-12);
    assert_eq!(m.flagged_lost_frames, Some(1));
    assert_eq!(m.pck_auc_50mm, Some(0.5));
    assert_eq!(m.frames_under_2cm, Some(0.5));
    assert_eq!(m.palm_err_cm_mean, Some(0.0));
}

#[test]
fn bad_estimates_and_counts_are_errors_not_panics() {
    let truth = kuka_truth(1, 2);
    let s = scorer(truth);
    let short = vec![estimate(vec![0.0; 3]), estimate(vec![0.0; 3])];
    assert!(matches!(
        s.score(&short, None),
        Err(eval::EvalError::BadEstimate { frame: 0, .. })
    ));
    let nan = vec![estimate(vec![f64::NAN; 14]), estimate(vec![0.0; 14])];
    assert!(s.score(&nan, None).is_err());
    assert!(matches!(
        s.score(&[estimate(vec![0.0; 14])], None),
        Err(eval::EvalError::FrameCount {
            expected: 2,
            got: 1,
            ..
        })
    ));
    let ok = vec![estimate(vec![0.0; 14]), estimate(vec![0.0; 14])];
    assert!(s.score(&ok, Some(eval::FrameTimes::wall(&[1.0]))).is_err());
    assert!(
        s.score(
            &ok,
            Some(eval::FrameTimes::wall_and_cpu(&[1.0, 3.0], &[1.0]))
        )
        .is_err()
    );
    let timed = s
        .score(
            &ok,
            Some(eval::FrameTimes::wall_and_cpu(&[1.0, 3.0], &[0.5, 1.5])),
        )
        .map(|r| r.metrics)
        .unwrap_or_default();
    assert_eq!(timed.ms_per_frame_median, Some(2.0));
    assert_eq!(timed.ms_cpu_median, Some(1.0));
    assert_eq!(timed.fps, Some(500.0));
    assert_eq!(timed.iterations_per_frame, Some(3.0));
}
