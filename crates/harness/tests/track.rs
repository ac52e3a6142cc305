//! One tracker over one sequence: estimates and truth per frame, failures as errors.

use crate::fixtures::*;
use harness::{HarnessError, SequenceSource, track_rendered, track_scenario};

#[test]
fn estimates_and_truth_come_frame_by_frame() {
    let source = SyntheticSource::new(&[("a", 7)]);
    let sequence = source.render(0, 3).unwrap_or_else(|e| panic!("{e}"));
    let registry = registry(&[("noisy", Behaviour::Noisy)]);
    let run = track_rendered(&sequence, &registry, "noisy", 10.0).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (run.scenario.as_str(), run.tracker.as_str(), run.seed),
        ("a", "noisy", 3)
    );
    assert_eq!(run.truth_states, states(&source.model, 7));
    assert_eq!((run.estimates.len(), run.ms_per_frame.len()), (7, 7));
    let estimated = run.estimated_states().unwrap_or_else(|e| panic!("{e}"));
    // the test tracker returns the neutral state with noise on the first seven values
    let neutral = source.model.layout().neutral();
    assert!(
        estimated
            .iter()
            .all(|q| q[7..] == neutral[7..] && q[..7] != neutral[..7])
    );
    assert_eq!(run.frame_rate_hz, 10.0);
    // the oracle runs too: the truth plus noise at the Cramér-Rao floor, which is wide for the
    // fixture's few keypoints, so only the palm position is checked against a bound
    let oracle =
        track_rendered(&sequence, &registry, "oracle", 10.0).unwrap_or_else(|e| panic!("{e}"));
    let states = oracle.estimated_states().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(states.len(), run.truth_states.len());
    for (e, t) in states.iter().zip(&run.truth_states) {
        assert_ne!(*e, t.as_slice(), "the oracle adds noise");
        let palm = (0..3).map(|i| (e[i] - t[i]).powi(2)).sum::<f64>().sqrt();
        assert!(palm < 0.15, "palm {palm} m from the truth");
    }
}

#[test]
fn failures_name_the_tracker_and_the_frame() {
    let source = SyntheticSource::new(&[("a", 6)]);
    let sequence = source.render(0, 0).unwrap_or_else(|e| panic!("{e}"));
    let failing = registry(&[
        ("panicky", Behaviour::PanicAt(2)),
        ("nan", Behaviour::NanAt(4)),
    ]);
    for (id, frame, words) in [("panicky", 2, "panicked"), ("nan", 4, "NaN")] {
        match track_rendered(&sequence, &failing, id, 10.0) {
            Err(HarnessError::TrackerRun {
                tracker,
                frame: f,
                reason,
                ..
            }) => {
                assert_eq!((tracker.as_str(), f), (id, frame));
                assert!(reason.contains(words), "{reason}");
            }
            other => panic!("{id}: {other:?}"),
        }
    }
    let unknown = track_rendered(&sequence, &failing, "nope", 10.0);
    assert!(matches!(unknown, Err(HarnessError::UnknownTracker { .. })));
    // a palm limit of 1 mm makes the noisy tracker diverge at once
    let noisy = registry(&[("noisy", Behaviour::Noisy)]);
    let diverged = track_rendered(&sequence, &noisy, "noisy", 1e-3);
    assert!(
        matches!(&diverged, Err(HarnessError::TrackerRun { reason, .. }) if reason.contains("diverged")),
        "{diverged:?}"
    );
}

#[test]
fn a_scenario_file_is_rendered_and_tracked() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/mouse_hand_3d_mouse.toml");
    let run = track_scenario(&path, "frozen", Some(3), None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(run.scenario, "mouse_hand_3d_mouse");
    assert_eq!(run.seed, 4, "the scenario's own seed by default");
    assert_eq!((run.truth_states.len(), run.estimates.len()), (3, 3));
    assert_eq!(run.frame_rate_hz, 30.0);
    // frozen holds the frame-0 state it was given
    let estimated = run.estimated_states().unwrap_or_else(|e| panic!("{e}"));
    assert!(
        estimated
            .iter()
            .all(|q| *q == run.truth_states[0].as_slice())
    );
    assert!(matches!(
        track_scenario(&path, "no_such_tracker", Some(2), None),
        Err(HarnessError::UnknownTracker { .. })
    ));
}

#[test]
fn detector_output_reaches_only_the_trackers_that_declare_it() {
    let source = SyntheticSource::new(&[("a", 4)]);
    let sequence = source.render(0, 0).unwrap_or_else(|e| panic!("{e}"));
    assert!(sequence.observations.iter().all(|o| o.detections.is_some()));
    let trackers = registry(&[
        ("declares", Behaviour::UsesDetector),
        ("does_not", Behaviour::ReportsDetections),
    ]);
    let value_6 = |id: &str| -> Vec<f64> {
        let run = track_rendered(&sequence, &trackers, id, 10.0).unwrap_or_else(|e| panic!("{e}"));
        let states = run.estimated_states().unwrap_or_else(|e| panic!("{e}"));
        states.iter().map(|q| q[6]).collect()
    };
    assert!(
        value_6("declares").iter().all(|&v| v > 0.0),
        "it saw keypoints"
    );
    assert_eq!(
        value_6("does_not"),
        vec![0.0; 4],
        "it was handed no detections"
    );
}
