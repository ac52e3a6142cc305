//! The tracker's contract: identity and protocol, refusals with a reason, the same sampled
//! start for both variants, determinism, and `lost` (never NaN) on bad frames.

use crate::fixtures::{observation, scene, single_bin_distributions, tracker_init};
use coarse_to_fine::{CoarseToFine, CoarseToFineFamily};
use track_api::{Family, InitProtocol, Inputs, KeypointDetection, TrackError, Tracker, Variant};

pub fn registered() -> Vec<Variant> {
    Variant::all_of(CoarseToFineFamily).unwrap_or_else(|e| panic!("{e}"))
}

fn by_id(id: &str) -> Box<dyn Tracker> {
    registered()
        .into_iter()
        .find(|v| v.id() == id)
        .unwrap_or_else(|| panic!("variant {id}"))
        .build()
}

#[test]
fn variants_are_self_initialised_kuka_trackers_differing_in_w_e() {
    let v = CoarseToFineFamily.variants();
    let ids: Vec<_> = v.iter().map(|v| v.id).collect();
    assert_eq!(
        ids,
        ["coarse_to_fine_kp", "coarse_to_fine", "coarse_to_fine_kpe"]
    );
    assert_eq!(v[0].params.edge_weight, 0.0);
    assert_eq!(v[1].params.edge_weight, 1.0);
    assert_eq!(v[1].params.keypoint_weight_on_edges, 0.0, "the paper's");
    assert_eq!(
        coarse_to_fine::Params {
            edge_weight: 0.0,
            ..v[1].params.clone()
        },
        v[0].params,
        "the paper's variants differ in w_e only"
    );
    assert_eq!(
        coarse_to_fine::Params {
            keypoint_weight_on_edges: 0.0,
            ..v[2].params.clone()
        },
        v[1].params,
        "the third differs from the paper's in alpha_k on edge links only"
    );
    for (variant, spec) in registered().iter().zip(&v) {
        let card = variant.card();
        assert_eq!(card.id, spec.id);
        assert_eq!(card.init, InitProtocol::SelfInitialised);
        assert!(card.supports("kuka_lwr4_sdh2") && !card.reference);
        assert_eq!(card.parameters["edge_weight"], spec.params.edge_weight);
        assert!(
            card.inputs.contains(Inputs::DETECTIONS | Inputs::DEPTH),
            "the harness feeds it detections and depth"
        );
        assert_eq!(
            card.inputs.contains(Inputs::COLOUR),
            spec.params.edge_weight > 0.0
        );
    }
}

#[test]
fn invalid_parameters_are_refused_naming_the_field() {
    let v = &registered()[0];
    for (patch, field) in [
        (serde_json::json!({"iterations": 0}), "iterations"),
        (serde_json::json!({"render_scale": 0}), "render_scale"),
        (
            serde_json::json!({"canny": {"high_threshold": -1.0}}),
            "canny.high_threshold",
        ),
        (
            serde_json::json!({"full_state_leave_m": 0.001}),
            "full_state_leave_m",
        ),
    ] {
        let err = v
            .with_parameters("bad", &patch)
            .err()
            .map(|e| e.to_string());
        assert!(
            err.as_deref()
                .is_some_and(|e| e.contains(&format!("`{field}`"))),
            "{patch}: {err:?}"
        );
    }
    let ok = v.with_parameters("more_samples", &serde_json::json!({"init_samples": 100}));
    assert!(ok.is_ok_and(|v| v.card().parameters["init_samples"] == 100));
    assert!(
        CoarseToFine::new(coarse_to_fine::Params {
            iterations: 0,
            ..Default::default()
        })
        .is_err()
    );
}

#[test]
fn other_bodies_and_missing_distributions_are_refused() {
    let s = scene();
    let hand = kinematics::testing::shipped_model("hand27.dh.toml");
    let mut tracker = by_id("coarse_to_fine");
    assert!(matches!(
        tracker.init(&tracker_init(&hand, &s.view, 0)),
        Err(TrackError::Unsupported(_))
    ));
    tracker
        .init(&tracker_init(&s.model, &s.view, 0))
        .unwrap_or_else(|e| panic!("{e}"));
    let obs = observation(0, &s.view, s.keypoints.clone(), None);
    let Err(TrackError::Unsupported(why)) = tracker.track(&obs) else {
        panic!("a first frame without joint distributions cannot initialise");
    };
    assert!(why.contains("joint-position distributions"), "{why}");
}

#[test]
fn both_variants_start_from_the_same_sample_and_runs_repeat() {
    let s = scene();
    // wide distributions: the real sampling problem (every joint uniform over its row)
    let mut joints = single_bin_distributions(&s.model, &s.reference.state);
    for row in &mut joints.scores {
        row.iter_mut().for_each(|v| *v += 0.05);
    }
    let first_frame = |id: &str, seed: u64| {
        let mut t = CoarseToFine::new(
            CoarseToFineFamily
                .variants()
                .into_iter()
                .find(|v| v.id == id)
                .map(|v| v.params)
                .unwrap_or_default(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        t.init(&tracker_init(&s.model, &s.view, seed))
            .unwrap_or_else(|e| panic!("{e}"));
        let e = t
            .track(&observation(
                0,
                &s.view,
                s.keypoints.clone(),
                Some(joints.clone()),
            ))
            .unwrap_or_else(|e| panic!("{e}"));
        (e, t.last_frame().init_objective_m)
    };
    let (kp, kp_objective) = first_frame("coarse_to_fine_kp", 7);
    let (edges, edges_objective) = first_frame("coarse_to_fine", 7);
    assert!(kp_objective.is_some());
    assert_eq!(
        kp_objective, edges_objective,
        "same seed, same selected sample"
    );
    // frame 0 uses keypoints on every link in both variants: identical estimates
    assert_eq!(kp, edges);
    let (_, other_seed) = first_frame("coarse_to_fine", 8);
    assert_ne!(
        other_seed, edges_objective,
        "another seed draws other samples"
    );
}

#[test]
fn frames_without_usable_keypoints_are_lost_not_nan() {
    let s = scene();
    let joints = single_bin_distributions(&s.model, &s.reference.state);
    let mut tracker = by_id("coarse_to_fine");
    tracker
        .init(&tracker_init(&s.model, &s.view, 1))
        .unwrap_or_else(|e| panic!("{e}"));
    // frame 0: nothing above the score threshold: cannot initialise yet
    let weak: Vec<KeypointDetection> = s
        .keypoints
        .iter()
        .map(|k| KeypointDetection {
            score: 0.2,
            ..k.clone()
        })
        .collect();
    let e = tracker
        .track(&observation(0, &s.view, weak, Some(joints.clone())))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(e.lost && e.state.is_none());
    // frame 1: good detections: initialises and tracks
    let e = tracker
        .track(&observation(
            1,
            &s.view,
            s.keypoints.clone(),
            Some(joints.clone()),
        ))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(!e.lost, "{e:?}");
    // frame 2: garbage (non-finite pixels, detections far off, impossible depths)
    let garbage: Vec<KeypointDetection> = s
        .keypoints
        .iter()
        .enumerate()
        .map(|(i, k)| KeypointDetection {
            pixel: if i % 3 == 0 {
                [f64::NAN, 3.0]
            } else {
                [5.0 + i as f64, 470.0]
            },
            depth_m: Some(if i % 2 == 0 { 1e9 } else { -1.0 }),
            score: 0.99,
            ..k.clone()
        })
        .collect();
    let e = tracker
        .track(&observation(2, &s.view, garbage, None))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(e.lost, "garbage detections must give a lost frame");
    let state = e
        .state
        .unwrap_or_else(|| panic!("a state once initialised"));
    assert!(state.iter().all(|v| v.is_finite()));
    assert!(s.model.layout().within_limits(&state));
    // frame 3: no detections at all: lost, and the state is held (there is nothing to fit)
    let empty = track_api::Observation {
        detections: None,
        ..observation(3, &s.view, Vec::new(), None)
    };
    let e = tracker.track(&empty).unwrap_or_else(|e| panic!("{e}"));
    assert!(e.lost);
    assert_eq!(
        e.state,
        Some(state),
        "without tasks the state does not move"
    );
}
