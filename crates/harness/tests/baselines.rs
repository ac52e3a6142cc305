//! The reference baselines: the oracle reaches the Cramér-Rao floor, frozen holds frame 0.

use crate::fixtures::*;
use harness::SequenceSource;
use harness::baselines::{Frozen, FrozenFamily, oracle_estimates};
use track_api::testing::{Fixture, check_variant};
use track_api::{Tracker, Variant};

#[test]
fn the_oracle_sits_at_the_floor() {
    let source = SyntheticSource::new(&[("a", 40)]);
    let sequence = source.render(0, 3).unwrap_or_else(|e| panic!("{e}"));
    let (estimates, ms) = oracle_estimates(sequence.truth(), &sequence.scenario, 3, 1.5);
    assert_eq!((estimates.len(), ms.len()), (40, 40));
    let m = sequence
        .scorer
        .score(&estimates, Some(eval::FrameTimes::wall(&ms)))
        .map(|s| s.metrics)
        .unwrap_or_default();
    let ratio = m.crlb_ratio.unwrap_or(0.0);
    // an efficient estimator's palm RMSE over 40 frames: about the floor
    assert!((0.7..1.3).contains(&ratio), "crlb_ratio {ratio}");
    assert!(m.palm_err_cm_mean.unwrap_or(1.0) < 1.0);
    // deterministic per seed, different across seeds
    let (again, _) = oracle_estimates(sequence.truth(), &sequence.scenario, 3, 1.5);
    assert_eq!(estimates, again);
    let (other, _) = oracle_estimates(sequence.truth(), &sequence.scenario, 4, 1.5);
    assert_ne!(estimates, other);
}

#[test]
fn frozen_holds_the_first_state_and_needs_it() {
    let source = SyntheticSource::new(&[("a", 6)]);
    let sequence = source.render(0, 0).unwrap_or_else(|e| panic!("{e}"));
    let mut frozen = Frozen::default();
    let variants = Variant::all_of(FrozenFamily).unwrap_or_else(|e| panic!("{e}"));
    let init = sequence.tracker_init(variants[0].card(), 0);
    assert_eq!(
        init.initial_state.as_ref(),
        Some(&sequence.truth().frames[0].state)
    );
    assert!(frozen.init(&init).is_ok());
    let estimates: Vec<_> = sequence
        .observations
        .iter()
        .map(|o| frozen.track(o).unwrap_or_default())
        .collect();
    assert!(
        estimates
            .iter()
            .all(|e| e.state.as_ref() == Some(&sequence.truth().frames[0].state))
    );
    let mut no_truth = init.clone();
    no_truth.initial_state = None;
    assert!(Frozen::default().init(&no_truth).is_err());
}

#[test]
fn frozen_passes_the_conformance_kit() {
    let source = SyntheticSource::new(&[("a", 4)]);
    let sequence = source.render(0, 0).unwrap_or_else(|e| panic!("{e}"));
    for variant in Variant::all_of(FrozenFamily).unwrap_or_else(|e| panic!("{e}")) {
        let fixture = Fixture {
            init: sequence.tracker_init(variant.card(), 3),
            frames: sequence.observations.clone(),
        };
        let checked = check_variant(&variant, &fixture);
        assert_eq!(checked.frames, 4);
        assert!(checked.refused_bodies.is_empty(), "frozen runs on any body");
    }
}
