//! Bad inputs and bad frames: errors name the problem, bad frames give `lost` estimates
//! with finite states, and tracking resumes on the next good frame.

use crate::support::model;
use digiteyes::synthetic::{hand27_rig, hand27_start};
use digiteyes::{Config, DigitEyes};
use kinematics::Projection;
use std::sync::Arc;
use track_api::{TrackError, Tracker};
use vision::GrayF32;

#[test]
fn blank_and_corrupt_frames_are_lost_not_nan() {
    let hand = model("hand27.dh.toml");
    let mut rig = hand27_rig(Arc::clone(&hand), Projection::Pinhole).expect("rig");
    let start = hand27_start(&hand);
    let mut tracker = DigitEyes::new("digiteyes", Config::default()).expect("config");
    tracker.init(&rig.tracker_init(&start, 15.0)).expect("init");
    let good = rig.observe(0, 0.0, &start).expect("render");
    assert!(!tracker.track(&good).expect("track").lost);
    for fill in [0.0f32, f32::NAN] {
        let mut bad = good.clone();
        for view in &mut bad.views {
            view.grey = Arc::new(GrayF32::new(view.grey.width(), view.grey.height(), fill));
        }
        let estimate = tracker.track(&bad).expect("a bad frame is not an error");
        assert!(estimate.lost, "fill {fill}: not reported lost");
        assert_eq!(estimate.confidence, 0.0);
        let state = estimate.state.expect("state");
        assert!(state.iter().all(|v| v.is_finite()));
    }
    let resumed = tracker.track(&good).expect("track");
    assert!(!resumed.lost);
}

#[test]
fn inputs_that_do_not_fit_are_refused_with_a_reason() {
    let hand = model("hand27.dh.toml");
    let mut rig = hand27_rig(Arc::clone(&hand), Projection::Pinhole).expect("rig");
    let start = hand27_start(&hand);
    let mut tracker = DigitEyes::new("digiteyes", Config::default()).expect("config");
    let mut init = rig.tracker_init(&start, 15.0);
    init.initial_state = None;
    match tracker.init(&init) {
        Err(TrackError::Unsupported(m)) => assert!(m.contains("initial_state"), "{m}"),
        other => panic!("expected Unsupported, got {other:?}"),
    }
    init.initial_state = Some(vec![0.0; 3]);
    assert!(matches!(
        tracker.init(&init),
        Err(TrackError::Unsupported(_))
    ));
    tracker.init(&rig.tracker_init(&start, 15.0)).expect("init");
    let mut one_view = rig.observe(0, 0.0, &start).expect("render");
    one_view.views.truncate(1);
    match tracker.track(&one_view) {
        Err(TrackError::Unsupported(m)) => assert!(m.contains("1 views"), "{m}"),
        other => panic!("expected Unsupported, got {other:?}"),
    }
    let bad = Config {
        iterations: 0,
        ..Config::default()
    };
    assert!(DigitEyes::new("bad", bad).is_err());
}

#[test]
fn every_variant_is_valid_and_labelled() {
    let ids: Vec<String> = digiteyes::variants()
        .iter()
        .map(|make| make().info().id)
        .collect();
    assert_eq!(ids, ["digiteyes", "digiteyes_1cam", "digiteyes_tangent"]);
    for v in digiteyes::tracker::variant_list() {
        v.config.validate().expect("valid configuration");
        let info = DigitEyes::new(v.id, v.config).expect("config").info();
        assert_eq!(info.init, track_api::InitProtocol::GroundTruthStart);
        assert!(info.parameters.iter().any(|(k, _)| k == "search_window_px"));
    }
}
