//! artrack's harness: runs every registered tracker on every scenario of a suite, scores the
//! runs, and writes results and reports.
//!
//! This is the only crate that holds observations and truth side by side. It may touch
//! everything below it (scene, render, detector, eval, the trackers); it hands a tracker only
//! the `Observation` its variant declares and the frame-0 state when its card says so, and it
//! draws nothing on a terminal: progress goes to the caller's [`Progress`] callback.
//!
//! - [`suite`]: suite files (scenarios, trackers, frames, seeds, detector and scoring
//!   parameters).
//! - [`runner`]: [`run_suite_with`] plans the runs, renders each (scenario, seed) once, a
//!   window of frames at a time shared by its runs, runs trackers in parallel on a local
//!   thread pool, records failures, writes results run by run (`--resume` completes an
//!   interrupted suite) and the report. [`tracked`]: one tracker run, frame by frame, with
//!   its timings and estimate checks.
//! - [`registry`]: the reference baselines and the trackers crate's published variants.
//! - [`mouse`]: DigitEyes' 3D-mouse coupling analysis (estimated against true mouse states).
//! - [`baselines`]: `oracle` (ground truth plus calibrated noise; not a `Tracker`) and `frozen`.
//! - the simulated keypoint detector (not a CNN) comes from the `detector` crate; the harness
//!   builds its ground-truth input and hands its output to trackers inside observations.
//! - [`sequence`]: a rendered sequence, whole or as a [`FrameStream`], observations kept
//!   apart from the truth.
//! - [`scenes`]: the scene crate as a sequence source, and [`run_suite`] (`artrack run`).
//! - [`overlay`]: overlay images for the report.
//! - [`machine`]: the `machine` record of results.json and the calibration workload the
//!   normalised (`xref_*`) runtimes are in units of; [`fingerprint`]: the suite fingerprint
//!   `--resume` and `merge` check.
//! - [`merge`]: [`merge_shards`] joins the directories of `artrack run --shard I/N`.
//! - [`track`]: [`track_scenario`] runs one tracker over one scenario file and returns the
//!   estimated and true states per frame (for analyses such as `artrack mouse`).
//! - [`byo`]: [`score_dataset`] scores estimates made outside artrack (format in ESTIMATES.md).
//! - [`bop_score`]: [`score_bop_csv`] scores 6-D pose estimates per BOP object (a link in
//!   `--bop-links` datasets) with the toolkit's errors ([`bop_errors`]: ADD, MSSD, MSPD).
//! - [`dataset_run`]: [`run_dataset`] runs trackers over a dataset folder.
//! - [`mot`]: MOTChallenge files (gt.txt, one per tracker, interactions.csv) of multi-target
//!   runs; [`skin`]: the CPMC skin model learned from training subjects only.
//!
//! The command-line front end (crates/cli) maps `artrack run` options onto [`RunOptions`].
pub mod baselines;
pub mod bop_errors;
pub mod bop_score;
pub mod byo;
pub mod dataset_run;
pub mod error;
pub mod fingerprint;
pub mod fuzzing;
pub mod machine;
pub mod merge;
pub mod mot;
pub mod mouse;
pub mod overlay;
pub mod registry;
pub mod runner;
pub mod scenes;
pub mod sequence;
pub mod skin;
pub mod suite;
pub mod track;
pub mod tracked;

pub use bop_score::{BopScore, ObjectErrors, score_bop_csv};
pub use byo::{
    ParsedEstimates, ScoreDatasetOptions, ScoredDataset, parse_estimates, score_dataset,
};
pub use dataset_run::{DatasetSource, run_dataset};
pub use error::HarnessError;
pub use merge::{MergeOutcome, merge_shards};
pub use registry::{Entry, EntryKind, PatchError, Registry};
pub use runner::{
    Progress, ProgressUpdate, RunOptions, ScenarioInfo, SequenceSource, SuiteOutcome,
    run_suite_with,
};
pub use scenes::{SceneSource, run_suite};
pub use sequence::{FrameStream, OverlayFrame, RenderedSequence, SequenceHeader};
pub use suite::Suite;
pub use track::{TrackedSequence, track_rendered, track_scenario, track_scenario_in};
