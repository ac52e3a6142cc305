//! Reduced protocols end to end (the full ones run from the CLI: `artrack gestures`), and bad
//! input refused with a clear error.

use gestures::protocol::{Protocol, ProtocolConfig, folds};
use gestures::{GestureError, Method, Source, run_protocol, run_protocol_on};

fn reduced(protocol: Protocol) -> ProtocolConfig {
    let mut c = ProtocolConfig::paper(protocol);
    c.subjects = 4;
    c.repetitions = 3;
    c.impaired_subjects = 1;
    c.folds = 4;
    c.bootstrap_resamples = 200;
    c.windows = if protocol == Protocol::CrossValidation {
        vec![12, 19]
    } else {
        vec![]
    };
    c
}

#[test]
fn folds_never_share_a_subject() {
    let config = reduced(Protocol::CrossValidation);
    let samples = gestures::lexicon::generate(&gestures::LexiconConfig {
        subjects: 5,
        repetitions: 2,
        ..gestures::LexiconConfig::default()
    })
    .expect("samples");
    for fold in folds(config.protocol, &samples, 5) {
        for &i in &fold.train {
            assert!(
                fold.test
                    .iter()
                    .all(|&j| samples[j].subject != samples[i].subject)
            );
        }
        assert_eq!(fold.train.len() + fold.test.len(), samples.len());
    }
    for fold in folds(Protocol::OneShot, &samples, 5) {
        assert_eq!(fold.train.len(), 10, "one example per gesture");
        assert!(
            fold.test
                .iter()
                .all(|&j| samples[j].subject != samples[fold.train[0]].subject)
        );
    }
}

/// A reduced cross-validation (4 subjects, one impaired, 3 repetitions: 96 tests per method).
/// Tolerances: the full protocol's CONDENSATION reaches well above 90 %; with a quarter of the
/// training subjects the floor asserted is 80 %, and every method must beat chance (12.5 %)
/// by a wide margin (40 %).
#[test]
fn reduced_cross_validation_scores_every_method() {
    let r = run_protocol(&reduced(Protocol::CrossValidation)).expect("cv");
    assert_eq!(r.protocol, "cv");
    assert_eq!(r.source, "truth");
    assert_eq!(r.methods.len(), 5);
    for m in &r.methods {
        assert_eq!(m.tests, 4 * 3 * 8);
        assert!(m.accuracy > 0.4, "{} {}", m.method, m.accuracy);
        assert!(m.accuracy_ci95[0] <= m.accuracy && m.accuracy <= m.accuracy_ci95[1]);
        assert_eq!(m.recall.len(), 8);
        assert_eq!(m.confusion.iter().flatten().sum::<usize>(), m.tests);
    }
    let condensation = &r.methods[0];
    assert_eq!(condensation.method, "condensation");
    assert!(condensation.accuracy >= 0.8, "{}", condensation.accuracy);
    assert_eq!(r.window_curve.len(), 2);
    let json = serde_json::to_value(&r).expect("json");
    for key in ["protocol", "source", "methods"] {
        assert!(json.get(key).is_some(), "{key}");
    }
    for key in [
        "method",
        "accuracy",
        "accuracy_ci95",
        "recall",
        "ms_per_gesture",
    ] {
        assert!(json["methods"][0].get(key).is_some(), "{key}");
    }
    let md = gestures::results::markdown(&r);
    assert!(md.contains("## Confusion matrix: hmm"));
    assert!(md.contains("accuracy vs window size"));
    // Same seed, same results (timings aside).
    let again = run_protocol(&reduced(Protocol::CrossValidation)).expect("again");
    for (a, b) in r.methods.iter().zip(&again.methods) {
        assert_eq!(a.confusion, b.confusion);
        assert_eq!(a.accuracy_ci95, b.accuracy_ci95);
    }
}

#[test]
fn reduced_one_shot_learns_from_one_example_per_gesture() {
    let mut c = reduced(Protocol::OneShot);
    c.folds = 2;
    c.methods = vec![Method::Condensation, Method::DtwNn];
    let r = run_protocol(&c).expect("one-shot");
    assert_eq!(r.gestures.len(), 10);
    assert_eq!(r.folds, 2);
    for m in &r.methods {
        assert_eq!(m.tests, 2 * 3 * 3 * 10);
        assert!(m.accuracy > 0.5, "{} {}", m.method, m.accuracy);
    }
}

#[test]
fn bad_configurations_are_errors() {
    let mut c = reduced(Protocol::CrossValidation);
    c.folds = 9;
    assert!(matches!(
        run_protocol(&c),
        Err(GestureError::OutOfRange { .. })
    ));
    c = reduced(Protocol::CrossValidation);
    c.methods.clear();
    assert!(matches!(run_protocol(&c), Err(GestureError::Empty { .. })));
    c = reduced(Protocol::CrossValidation);
    c.subjects = 100_000;
    assert!(run_protocol(&c).is_err());
    c = reduced(Protocol::CrossValidation);
    c.recognisers.condensation.sigma_obs = f64::NAN;
    assert!(run_protocol(&c).is_err());
    assert!(Protocol::from_id("leave-one-out").is_err());
    assert!(Method::from_id("svm").is_err());
}

/// The observed-recordings entry point: the truth passed as observations gives the truth's
/// results; a tracker source without observations, and observations that do not match the
/// configuration, are errors naming what differs.
#[test]
fn observed_recordings_run_the_same_protocol_and_are_checked() {
    let mut c = reduced(Protocol::CrossValidation);
    c.subjects = 3;
    c.repetitions = 2;
    c.folds = 3;
    c.windows.clear();
    c.methods = vec![Method::Condensation, Method::BasicMotion];
    let truth = run_protocol(&c).expect("truth");
    let samples = gestures::lexicon::generate(&c.lexicon_config()).expect("samples");
    c.source = Source::from_id("cpmc").expect("a tracker id");
    assert_eq!(c.source, Source::Tracker("cpmc".into()));
    assert!(matches!(
        run_protocol(&c),
        Err(GestureError::NeedsObservations { .. })
    ));
    let observed = run_protocol_on(&c, &samples).expect("observed");
    assert_eq!(observed.source, "cpmc");
    for (a, b) in truth.methods.iter().zip(&observed.methods) {
        assert_eq!(a.confusion, b.confusion);
    }
    let mismatch = |samples: &[gestures::Sample]| {
        matches!(
            run_protocol_on(&c, samples),
            Err(GestureError::ObservedMismatch { .. })
        )
    };
    assert!(mismatch(&samples[1..]));
    let mut swapped = samples.clone();
    swapped.swap(0, 1);
    assert!(mismatch(&swapped));
    let mut short = samples.clone();
    short[3].trajectory = short[3].trajectory.slice(0, 5);
    assert!(mismatch(&short));
    assert!(Source::from_id("").is_err() && Source::from_id("a b").is_err());
}

/// The lab task, one able-bodied user, one run per mode: every run finishes and counts its
/// gestures (the mode ordering is a result of the full study, not asserted here).
#[test]
fn lab_task_runs_in_every_mode() {
    let mut config = gestures::robot::StudyConfig::paper();
    config.protocol.subjects = 4;
    config.protocol.repetitions = 3;
    config.protocol.impaired_subjects = 1;
    config.users = vec![0];
    config.runs = 1;
    let r = gestures::robot::run_study(&config).expect("study");
    assert_eq!(r.modes.len(), 3);
    assert_eq!(r.runs.len(), 3);
    for run in &r.runs {
        assert!(run.completed, "{run:?}");
        assert!(run.gestures >= 4 && run.time_s > 20.0, "{run:?}");
    }
    let md = gestures::robot::markdown(&r);
    assert!(md.contains("| discrete |") && md.contains("| hybrid |"));
    config.users = vec![7];
    assert!(gestures::robot::run_study(&config).is_err());
    config.users.clear();
    assert!(gestures::robot::run_study(&config).is_err());
}
