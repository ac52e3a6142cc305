//! The suite `fingerprint` of results.json: a hash of each input that decides a suite's
//! scores (the suite file, each scenario's file, the detector and scoring settings, each
//! tracker's card with its parameters, artrack's version). `--resume` and `artrack merge`
//! refuse to mix results of different fingerprints and name the parts that changed.
//!
//! Frame and seed counts are not part of it: `--resume` reruns the runs scored over another
//! `--frames`, and a run's key carries its seed.

use crate::registry::Entry;
use crate::runner::SequenceSource;
use crate::suite::Suite;
use eval::Fingerprint;

/// The fingerprint of `suite` run with `trackers` on `source`'s scenarios.
pub fn suite_fingerprint(
    suite: &Suite,
    trackers: &[&Entry],
    source: &dyn SequenceSource,
) -> Fingerprint {
    // A suite parsed from text in a test has no file: its parsed settings stand in.
    let suite_bytes =
        std::fs::read(&suite.path).unwrap_or_else(|_| format!("{suite:?}").into_bytes());
    let mut parts: Vec<(String, Vec<u8>)> = vec![
        ("suite".to_string(), suite_bytes),
        (
            "detector".to_string(),
            serde_json::to_vec(&suite.detector).unwrap_or_default(),
        ),
        (
            "scoring".to_string(),
            format!("{:?} {:?}", suite.scoring, suite.runner).into_bytes(),
        ),
        (
            "artrack_version".to_string(),
            env!("CARGO_PKG_VERSION").as_bytes().to_vec(),
        ),
    ];
    parts.extend(
        source
            .scenario_inputs()
            .into_iter()
            .map(|(name, bytes)| (format!("scenario:{name}"), bytes)),
    );
    parts.extend(trackers.iter().map(|e| {
        (
            format!("tracker:{}", e.id()),
            serde_json::to_vec(&e.card).unwrap_or_default(),
        )
    }));
    Fingerprint::of(parts.iter().map(|(n, b)| (n.clone(), b.as_slice())))
}
