//! Scores for articulated and multi-target trackers, and everything around them: the results
//! schema users script against, reports, and the comparison with a committed baseline.
//!
//! The pieces, in the order data flows through them:
//! - [`truth`]: the scorer's own ground-truth types; the harness converts scenes into them
//!   (this crate does not depend on the scene crate, and nothing here reaches a tracker).
//! - [`score`]: a [`Scorer`] per sequence turns a run's estimates into per-frame records and
//!   [`Metrics`], using [`articulated`] errors, [`pck`], [`loss`], [`occlusion`] binning,
//!   [`multi_target`] scores (with the [`assignment`] solver), the CPMC hand scores of
//!   [`interactions`], [`runtime`] statistics and the
//!   Cramér-Rao floor ([`crlb`]).
//! - [`results`]: results.json and the per-frame CSV, written one run at a time and atomically,
//!   and read back for `--resume`; [`provenance`]: its `machine` record (with the calibration
//!   figure the `xref_*` runtimes are in units of) and the suite `fingerprint`.
//! - [`report`]: report.md and a self-contained report.html with plots.
//! - [`compare`]: baseline comparison with a tolerances file; [`dashboard`]: benchmark-dashboard
//!   JSON.
//!
//! RESULTS.md beside this crate documents the file formats and every metric.
//!
//! This room may read the truth it is handed (its own [`truth`] types) and the estimates and
//! cards of `track-api`; it may not depend on the scene, detector or harness crates, render
//! anything, or run a tracker: it only scores, stores and reports.
pub mod articulated;
pub mod assignment;
pub mod compare;
pub mod crlb;
pub mod dashboard;
pub mod error;
pub mod inference;
pub mod input;
pub mod interactions;
pub mod loss;
pub mod metrics;
pub mod multi_target;
pub mod occlusion;
pub mod pairwise;
pub mod pck;
pub mod provenance;
pub mod report;
pub mod results;
pub mod runtime;
pub mod score;
pub mod stats;
pub mod truth;

pub use compare::{Comparison, TimingBasis, Tolerances, compare, timing_basis};
pub use dashboard::{dashboard, write_dashboard};
pub use error::EvalError;
pub use metrics::{Direction, MetricSpec, Metrics, Timing, metric_spec};
pub use multi_target::{MatchCriterion, MultiTargetConfig};
pub use provenance::{Calibration, Fingerprint, Machine, Shard};
pub use report::{
    Overlay, Report, ReportInput, build_report, load_overlays, save_overlays, write_report,
};
pub use results::{
    ComparisonRequest, Protocol, ResultsFile, ResultsStore, RunKey, RunRecord, RunStatus,
    SCHEMA_VERSION, ScenarioSummary, Sweep, merge_scenarios, parse_results, read_results,
};
pub use runtime::FrameTimes;
pub use score::{FrameRecord, RunScore, ScoreConfig, Scorer};
pub use truth::{DepthNoise, KeypointPx, ObservationNoise, SequenceTruth, TargetTruth, TruthFrame};
