//! From a perturbed start on noise-free rendered data (the reference KUKA scene rendered with
//! the render crate, perfect keypoint detections), both variants converge to the true state.
//!
//! The start: joint distributions whose mass lies in the bin of `truth + offset` (offsets of
//! 0.1 to 0.15 rad on every joint; samples land within 6 degrees of that), so the sampled start
//! is 0.05 to 0.2 rad off on every joint. Every in-image keypoint is detected (a heatmap
//! predicts occluded keypoints too): with only the visible ones, the flange roll `lwr_a7` is
//! not observable in this view. The temporal prior (towards each frame's warm start) slows
//! the approach of weakly observed joints (a finger tip seen edge-on), hence tens of frames.

use crate::fixtures::{observation, palm_error_m, scene, single_bin_distributions, tracker_init};
use coarse_to_fine::{CoarseToFine, CoarseToFineFamily, Params};
use track_api::{Family, KeypointDetection, Tracker};

const OFFSETS: [f64; 14] = [
    0.12, -0.1, 0.15, 0.1, -0.12, 0.1, 0.15, 0.1, -0.1, 0.1, 0.1, -0.1, 0.1, 0.1,
];

/// Tracks the static scene for `frames` frames; returns the final state and the tracker.
fn track(params: Params, frames: usize) -> (Vec<f64>, CoarseToFine) {
    let s = scene();
    let start: Vec<f64> = s
        .reference
        .state
        .iter()
        .zip(OFFSETS)
        .map(|(q, o)| q + o)
        .collect();
    let joints = single_bin_distributions(&s.model, &start);
    let keypoints: Vec<KeypointDetection> = s
        .keypoints
        .iter()
        .map(|k| KeypointDetection {
            score: 0.95,
            ..k.clone()
        })
        .collect();
    let mut tracker = CoarseToFine::new(params).unwrap_or_else(|e| panic!("{e}"));
    tracker
        .init(&tracker_init(&s.model, &s.view, 3))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut state = Vec::new();
    for f in 0..frames {
        let e = tracker
            .track(&observation(
                f,
                &s.view,
                keypoints.clone(),
                Some(joints.clone()),
            ))
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(!e.lost, "frame {f}: {e:?}");
        state = e.state.unwrap_or_else(|| panic!("frame {f} has no state"));
    }
    (state, tracker)
}

fn max_joint_error(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn params_of(id: &str) -> Params {
    CoarseToFineFamily
        .variants()
        .into_iter()
        .find(|v| v.id == id)
        .map(|v| v.params)
        .unwrap_or_else(|| panic!("{id}"))
}

#[test]
fn keypoints_only_converges_to_the_true_state() {
    let s = scene();
    let (q, tracker) = track(params_of("coarse_to_fine_kp"), 30);
    let init = tracker.last_frame();
    assert_eq!(init.links_on_edges, 0, "w_e = 0 never switches to edges");
    assert!(max_joint_error(&q, &s.reference.state) < 2e-3, "{q:?}");
    assert!(palm_error_m(&s.model, &q, &s.reference.state) < 5e-4);
}

#[test]
fn keypoints_and_edges_converge_to_the_true_state() {
    for id in ["coarse_to_fine", "coarse_to_fine_kpe"] {
        keypoints_and_edges_converge(id);
    }
}

fn keypoints_and_edges_converge(id: &str) {
    let s = scene();
    let (q, tracker) = track(params_of(id), 16);
    let report = tracker.last_frame();
    assert!(
        report.links_on_edges >= 4,
        "links switched to edges: {report:?}"
    );
    assert!(
        report.edge_tasks > 100 && report.renders == 10,
        "{report:?}"
    );
    // edge tasks carry about a pixel of quantisation: the fixed point is within millimetres
    let joint = max_joint_error(&q, &s.reference.state);
    let palm = palm_error_m(&s.model, &q, &s.reference.state);
    assert!(joint < 0.04, "{id}: max joint error {joint} rad");
    assert!(palm < 3e-3, "{id}: palm error {palm} m");
}
