//! Bad inputs and bad frames: errors name the problem, bad frames give `lost` estimates
//! with finite states, and tracking resumes on the next good frame.

use crate::support::model;
use digiteyes::synthetic::{hand27_rig, hand27_start};
use digiteyes::{Config, DigitEyes};
use kinematics::Projection;
use std::sync::Arc;
use track_api::{Inputs, TrackError, Tracker, Variant};
use vision::GrayF32;

#[test]
fn blank_and_corrupt_frames_are_lost_not_nan() {
    let hand = model("hand27.dh.toml");
    let mut rig = hand27_rig(Arc::clone(&hand), Projection::Pinhole).expect("rig");
    let start = hand27_start(&hand);
    let mut tracker = DigitEyes::new(Config::default()).expect("config");
    tracker.init(&rig.tracker_init(&start, 15.0)).expect("init");
    let good = rig.observe(0, 0.0, &start).expect("render");
    assert!(!tracker.track(&good).expect("track").lost);
    for fill in [0.0f32, f32::NAN] {
        let mut bad = good.clone();
        for view in &mut bad.views {
            let (w, h) = view.camera.size();
            view.grey = Some(Arc::new(GrayF32::new(w as usize, h as usize, fill)));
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
    let mut tracker = DigitEyes::new(Config::default()).expect("config");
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
    let err = DigitEyes::new(bad).err().map(|e| e.to_string());
    assert!(
        err.as_deref().is_some_and(|e| e.contains("`iterations`")),
        "{err:?}"
    );
}

#[test]
fn every_variant_is_valid_and_labelled() {
    let variants = registered();
    let ids: Vec<&str> = variants.iter().map(Variant::id).collect();
    assert_eq!(ids, ["digiteyes", "digiteyes_1cam", "digiteyes_tangent"]);
    for v in &variants {
        let card = v.card();
        assert_eq!(card.init, track_api::InitProtocol::GroundTruthStart);
        assert_eq!(card.inputs, Inputs::GREY);
        assert_eq!(card.parameters["measure"]["search_window_px"], 10.0);
        assert!(
            card.parameter_list()
                .iter()
                .any(|(k, v)| k == "huber_px" && v == "1.0")
        );
    }
    let patch = serde_json::json!({"measure": {"slices_per_link": 1}});
    let err = variants[0].with_parameters("digiteyes_bad", &patch).err();
    assert!(
        err.as_ref()
            .is_some_and(|e| e.to_string().contains("`measure.slices_per_link`")),
        "{err:?}"
    );
    let least_squares =
        variants[0].with_parameters("digiteyes_ls", &serde_json::json!({"huber_px": null}));
    assert!(least_squares.is_ok_and(|v| v.card().parameters["huber_px"].is_null()));
}

/// The registered variants, validated.
pub fn registered() -> Vec<Variant> {
    Variant::all_of(digiteyes::DigitEyesFamily).unwrap_or_else(|e| panic!("{e}"))
}
