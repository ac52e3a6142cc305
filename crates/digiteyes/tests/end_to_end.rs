//! End to end: short noise-free sequences rendered with the render crate, tracked from the
//! known start. The targets for the whole hand: joint angles under 2 degrees mean and
//! palm position under 5 mm.

use crate::support::{joint_error_deg, model, palm_error_mm};
use digiteyes::DigitEyes;
use digiteyes::DigitEyesFamily;
use digiteyes::mouse::{MouseConfig, MouseMapping};
use digiteyes::synthetic::{SyntheticRig, hand27_rig, hand27_start, mouse_rig};
use kinematics::{Model, Projection, Wrt};
use std::sync::Arc;
use track_api::Family;
use track_api::Tracker;

/// Frame `f` of a slow whole-hand motion: the palm drifts 1.5 mm and turns 0.4 degrees per
/// frame while the fingers flex by up to 1.2 degrees per frame.
fn hand_motion(model: &Model, start: &[f64], f: usize) -> Vec<f64> {
    let layout = model.layout();
    let t = f as f64;
    let mut delta = vec![0.0; layout.tangent_len()];
    delta[0] = 0.0015 * t;
    delta[1] = -0.001 * t;
    delta[5] = 0.4f64.to_radians() * t;
    let mut q = layout.integrate(start, &delta, 1.0);
    for (name, deg_per_frame) in [
        ("index_mcp", 1.2),
        ("middle_pip", 1.0),
        ("ring_mcp", -0.8),
        ("little_pip", 0.8),
        ("index_dip", 0.6),
        ("thumb_cmc_flex", 0.8),
        ("thumb_ip", 1.0),
        ("middle_abd", 0.3),
    ] {
        let i = layout.index_of(name).expect("param");
        q[i] += f64::to_radians(deg_per_frame) * t;
    }
    layout.project(&mut q);
    q
}

/// Tracks `frames` frames with `tracker`; returns per-frame (joint error deg, palm error mm).
fn track_hand(rig: &mut SyntheticRig, tracker: &mut dyn Tracker, frames: usize) -> Vec<(f64, f64)> {
    let model = Arc::clone(&rig.model);
    let start = hand27_start(&model);
    tracker.init(&rig.tracker_init(&start, 15.0)).expect("init");
    (0..frames)
        .map(|f| {
            let truth = hand_motion(&model, &start, f);
            let observation = rig.observe(f, f as f64 / 15.0, &truth).expect("render");
            let estimate = tracker.track(&observation).expect("track");
            let q = estimate.state.expect("state");
            (
                joint_error_deg(&model, &q, &truth),
                palm_error_mm(&q, &truth),
            )
        })
        .collect()
}

#[test]
fn whole_hand_two_cameras_meets_the_accuracy_targets() {
    let hand = model("hand27.dh.toml");
    for projection in [Projection::Pinhole, Projection::Orthographic] {
        let mut rig = hand27_rig(Arc::clone(&hand), projection).expect("rig");
        for variant in DigitEyesFamily.variants() {
            let mut tracker = DigitEyes::new(variant.params).expect("config");
            let errors = track_hand(&mut rig, &mut tracker, 8);
            let mean_joint = errors.iter().map(|e| e.0).sum::<f64>() / errors.len() as f64;
            let worst_palm = errors.iter().map(|e| e.1).fold(0.0, f64::max);
            eprintln!(
                "{projection:?} {}: joint error per frame {:?} deg; palm {:?} mm",
                variant.id,
                errors
                    .iter()
                    .map(|e| (e.0 * 100.0).round() / 100.0)
                    .collect::<Vec<_>>(),
                errors
                    .iter()
                    .map(|e| (e.1 * 100.0).round() / 100.0)
                    .collect::<Vec<_>>()
            );
            let report = tracker.last_report().expect("report");
            assert!(
                !report.lost,
                "{projection:?} {}: lost ({report:?})",
                variant.id
            );
            if variant.params.cameras == digiteyes::CameraUse::All {
                assert!(
                    mean_joint < 2.0,
                    "{projection:?} {}: mean joint error {mean_joint:.2} deg",
                    variant.id
                );
                assert!(
                    worst_palm < 5.0,
                    "{projection:?} {}: palm error {worst_palm:.2} mm",
                    variant.id
                );
            }
        }
    }
}

#[test]
fn raw_and_tangent_steps_agree_on_noise_free_frames() {
    let hand = model("hand27.dh.toml");
    let mut rig = hand27_rig(Arc::clone(&hand), Projection::Pinhole).expect("rig");
    let mut finals = Vec::new();
    for wrt in [Wrt::Raw, Wrt::Tangent] {
        let config = digiteyes::Config {
            wrt,
            ..digiteyes::Config::default()
        };
        let mut tracker = DigitEyes::new(config).expect("config");
        let errors = track_hand(&mut rig, &mut tracker, 4);
        finals.push((tracker.state().expect("state").to_vec(), errors));
    }
    let diff = finals[0]
        .0
        .iter()
        .zip(&finals[1].0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!("raw vs tangent: largest state difference after 4 frames {diff:.2e}");
    assert!(diff < 0.01, "raw and tangent estimates differ by {diff}");
}

#[test]
fn mouse_hand_height_is_tracked_from_one_camera() {
    let mouse = model("mouse_hand.dh.toml");
    let mut rig = mouse_rig(Arc::clone(&mouse), Projection::Pinhole).expect("rig");
    let mapping = MouseMapping::new(&mouse, MouseConfig::default()).expect("mapping");
    let layout = mouse.layout();
    let param = |name: &str| layout.index_of(name).expect("param");
    let (mcp, pip, thumb) = (param("index_mcp"), param("index_pip"), param("thumb_abd"));
    let mut start = layout.neutral();
    start[mcp] = 5f64.to_radians();
    let mut tracker = DigitEyes::new(digiteyes::Config::default()).expect("config");
    tracker.init(&rig.tracker_init(&start, 10.0)).expect("init");
    let mut worst_height_mm: f64 = 0.0;
    let mut sum_sq_height_mm = 0.0;
    for f in 0..10 {
        let mut truth = start.clone();
        truth[mcp] += f64::to_radians(1.5) * f as f64;
        truth[pip] -= f64::to_radians(1.0) * f as f64;
        truth[thumb] += f64::to_radians(2.0) * f as f64;
        truth[0] += 0.001 * f as f64;
        layout.project(&mut truth);
        let observation = rig.observe(f, f as f64 / 10.0, &truth).expect("render");
        let estimate = tracker.track(&observation).expect("track");
        let q = estimate.state.expect("state");
        let (est, tru) = (
            mapping.map(&mouse, &q).expect("est"),
            mapping.map(&mouse, &truth).expect("truth"),
        );
        let height_mm = (est.height_m - tru.height_m) * 1e3;
        worst_height_mm = worst_height_mm.max(height_mm.abs());
        sum_sq_height_mm += height_mm * height_mm;
        assert!(!estimate.lost, "frame {f} lost");
    }
    let rms_height_mm = (sum_sq_height_mm / 10.0).sqrt();
    eprintln!("mouse: pole height error {rms_height_mm:.2} mm RMS, worst {worst_height_mm:.2} mm");
    // One camera sees the tip's height at about 45 degrees: a single slightly mismeasured
    // feature moves it by millimetres on one frame (3.0 mm on frame 7 here), while a drift
    // shows in the RMS.
    assert!(
        rms_height_mm < 1.5 && worst_height_mm < 4.0,
        "pole height off by {rms_height_mm:.2} mm RMS, {worst_height_mm:.2} mm worst"
    );
}
