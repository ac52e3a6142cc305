//! One tracker over one scenario, with the estimated and the true state of every frame side by
//! side: for analyses that need the per-frame states rather than the scores (the DigitEyes
//! 3D-mouse coupling report behind `artrack mouse`).
//!
//! [`track_scenario`] renders a scenario file with the scene crate exactly as `artrack run`
//! does ([`SceneSource`], default detector and scoring parameters), runs one registered tracker
//! (or the oracle) over it under the same checks as the suite runner (a panic, an error, a
//! non-finite or diverged estimate is an error here, not a failed run), and returns a
//! [`TrackedSequence`]. [`track_rendered`] does the same on a sequence that is already rendered.
//!
//! The true states come from the scorer's truth; the tracker never sees them (it receives the
//! frame-0 state only if its protocol is "initialised from ground truth", as in the runner).

use crate::baselines::oracle_estimates;
use crate::error::HarnessError;
use crate::registry::{EntryKind, Registry};
use crate::runner::{ProgressCounter, SequenceSource};
use crate::scenes::SceneSource;
use crate::sequence::RenderedSequence;
use crate::suite::{RunnerSection, ScoringSection, Suite, SuiteScenario, default_bodies};
use crate::tracked::track_sequence;
use kinematics::Model;
use std::path::Path;
use std::sync::Arc;
use track_api::Estimate;

/// One tracker's run over one scenario: per frame, its estimate and the true state.
#[derive(Clone, Debug)]
pub struct TrackedSequence {
    /// Scenario name.
    pub scenario: String,
    /// Tracker id.
    pub tracker: String,
    /// Seed of the sensor and detector noise (and of the tracker).
    pub seed: u64,
    /// The body model.
    pub model: Arc<Model>,
    /// Frame rate (Hz): frame `f` is at `f / frame_rate_hz` seconds.
    pub frame_rate_hz: f64,
    /// The true raw state of every frame.
    pub truth_states: Vec<Vec<f64>>,
    /// The tracker's estimate of every frame (same length).
    pub estimates: Vec<Estimate>,
    /// Wall time of each `track` call (ms).
    pub ms_per_frame: Vec<f64>,
}

impl TrackedSequence {
    /// The estimated raw state of every frame; an error names the first frame whose estimate
    /// has no state (a multi-target tracker).
    pub fn estimated_states(&self) -> Result<Vec<&[f64]>, HarnessError> {
        self.estimates
            .iter()
            .enumerate()
            .map(|(frame, e)| {
                e.state
                    .as_deref()
                    .ok_or_else(|| self.failure(frame, "its estimate has no body state".into()))
            })
            .collect()
    }

    fn failure(&self, frame: usize, reason: String) -> HarnessError {
        HarnessError::TrackerRun {
            scenario: self.scenario.clone(),
            tracker: self.tracker.clone(),
            frame,
            reason,
        }
    }
}

/// Renders the scenario file `scenario_path` (cut to `frames` frames when given, at `seed` or
/// the scenario's own seed) and runs the registered tracker `tracker_id` over it (the standard
/// registry: `oracle`, `frozen` and every published tracker).
pub fn track_scenario(
    scenario_path: &Path,
    tracker_id: &str,
    frames: Option<usize>,
    seed: Option<u64>,
) -> Result<TrackedSequence, HarnessError> {
    // a single-scenario suite has the default detector and no variants: the standard registry
    track_scenario_in(
        &Registry::standard_default()?,
        scenario_path,
        tracker_id,
        frames,
        seed,
    )
}

/// [`track_scenario`] with the tracker `tracker_id` of `registry` (for example the standard
/// registry with a variant of changed parameters added, [`Registry::add`]).
pub fn track_scenario_in(
    registry: &Registry,
    scenario_path: &Path,
    tracker_id: &str,
    frames: Option<usize>,
    seed: Option<u64>,
) -> Result<TrackedSequence, HarnessError> {
    let suite = single_scenario_suite(scenario_path, frames);
    if registry.get(tracker_id).is_none() {
        return Err(HarnessError::UnknownTracker {
            name: tracker_id.to_string(),
            known: registry.ids(),
        });
    }
    let source = SceneSource::load(&suite, None, frames)?;
    let seed = seed.unwrap_or(source.scenarios()[0].base_seed);
    let sequence = source.render(0, seed)?;
    track_rendered(&sequence, registry, tracker_id, suite.runner.divergence_m)
}

/// Runs `tracker_id` of `registry` over a rendered sequence (at the sequence's seed), failing on
/// a panic, an error, an invalid estimate or a palm farther than `divergence_m` from the truth.
pub fn track_rendered(
    sequence: &RenderedSequence,
    registry: &Registry,
    tracker_id: &str,
    divergence_m: f64,
) -> Result<TrackedSequence, HarnessError> {
    let entry = registry
        .get(tracker_id)
        .ok_or_else(|| HarnessError::UnknownTracker {
            name: tracker_id.to_string(),
            known: registry.ids(),
        })?;
    let failure = |frame: usize, reason: String| HarnessError::TrackerRun {
        scenario: sequence.scenario.clone(),
        tracker: tracker_id.to_string(),
        frame,
        reason,
    };
    let body = sequence.model.name();
    if !entry.supports(body) {
        return Err(failure(
            0,
            format!(
                "it does not support the body \"{body}\" (it supports: {})",
                entry.card.bodies_label()
            ),
        ));
    }
    let seed = sequence.seed;
    let (estimates, ms_per_frame) = match &entry.kind {
        EntryKind::Oracle { pixel_sigma_px } => {
            oracle_estimates(sequence.truth(), &sequence.scenario, seed, *pixel_sigma_px)
        }
        EntryKind::Tracker(variant) => {
            let progress = ProgressCounter::new(None, 0, 0);
            let (estimates, times) =
                track_sequence(sequence, variant, seed, divergence_m, &progress)
                    .map_err(|f| failure(f.frames_done, f.reason))?;
            (estimates, times.wall_ms)
        }
    };
    Ok(TrackedSequence {
        scenario: sequence.scenario.clone(),
        tracker: tracker_id.to_string(),
        seed,
        model: sequence.model.clone(),
        frame_rate_hz: sequence.frame_rate_hz,
        truth_states: sequence
            .truth()
            .frames
            .iter()
            .map(|f| f.state.clone())
            .collect(),
        estimates,
        ms_per_frame,
    })
}

/// A suite of one scenario with every other setting at its default (what a suite file with
/// only `[[scenario]] path = ...` gives).
fn single_scenario_suite(scenario_path: &Path, frames: Option<usize>) -> Suite {
    Suite {
        name: "single".to_string(),
        path: scenario_path.to_path_buf(),
        trackers: None,
        seeds: 1,
        frames,
        overlays: false,
        detector: Default::default(),
        scoring: ScoringSection::default(),
        runner: RunnerSection::default(),
        bodies: default_bodies(),
        sweeps: Vec::new(),
        comparisons: Vec::new(),
        variants: Vec::new(),
        scenarios: vec![SuiteScenario {
            path: scenario_path.to_path_buf(),
            frames: None,
            trackers: None,
            description: None,
            name: None,
            resolution: None,
        }],
    }
}
