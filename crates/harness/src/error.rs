//! The harness's error type. Messages name the file, field or run and say how to fix it.
//!
//! Failures of a single run (a tracker that panics, returns NaN or diverges) are not errors:
//! they are recorded in results.json as failed runs and the suite goes on.

use std::path::PathBuf;

/// Why a suite (or a scoring job) cannot go on.
#[derive(Debug, thiserror::Error)]
pub enum HarnessError {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The suite file does not parse (the message has line and column).
    #[error("suite file {}: {message}", path.display())]
    SuiteSyntax {
        /// The suite file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A suite field has an invalid value.
    #[error("suite file {}: `{field}` = {value} is invalid: {fix}", path.display())]
    SuiteInvalid {
        /// The suite file.
        path: PathBuf,
        /// The field (`detector.pixel_sigma_px`, `scenario[2].path`).
        field: String,
        /// Its value.
        value: String,
        /// How to fix it.
        fix: String,
    },
    /// A tracker named on the command line or in the suite is not registered.
    #[error("unknown tracker `{name}`; registered trackers: {known}")]
    UnknownTracker {
        /// The name given.
        name: String,
        /// Every registered id.
        known: String,
    },
    /// A scenario named on the command line is not in the suite.
    #[error("unknown scenario `{name}`; the suite has: {known}")]
    UnknownScenario {
        /// The name given.
        name: String,
        /// Every scenario of the suite.
        known: String,
    },
    /// A scenario file is invalid (the scene crate's message says where and why).
    #[error(transparent)]
    Scenario(Box<scene::ScenarioError>),
    /// A dataset could not be rendered, written or read.
    #[error(transparent)]
    Dataset(Box<scene::DatasetError>),
    /// The detector refused its parameters or input.
    #[error(transparent)]
    Detector(#[from] detector::DetectorError),
    /// Scoring, results or report files failed.
    #[error(transparent)]
    Eval(#[from] eval::EvalError),
    /// A dataset folder is incomplete or damaged (every problem, each with its file).
    #[error(transparent)]
    DamagedDataset(#[from] scene::DatasetDamage),
    /// A dataset file does not hold what `artrack generate` writes.
    #[error("dataset file {}: {message}", path.display())]
    DatasetFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Bring-your-own estimates do not match the format or the dataset.
    #[error("estimates file {}: {message}", path.display())]
    Estimates {
        /// The estimates file.
        path: PathBuf,
        /// What is wrong, with the frame or field.
        message: String,
    },
    /// A single tracker run (`track_scenario`) stopped: the tracker panicked, returned an error
    /// or an invalid estimate, diverged, or does not support the body.
    #[error("tracker `{tracker}` on scenario {scenario}, frame {frame}: {reason}")]
    TrackerRun {
        /// The scenario.
        scenario: String,
        /// The tracker id.
        tracker: String,
        /// The frame it stopped at.
        frame: usize,
        /// What happened.
        reason: String,
    },
    /// The thread pool could not be built.
    #[error("cannot start {threads} worker threads: {message}; try a smaller --threads")]
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// The cause.
        message: String,
    },
    /// A registered tracker variant was refused (its parameters are invalid).
    #[error(transparent)]
    Variant(#[from] track_api::VariantError),
    /// The registry could not be built.
    #[error("tracker registry: {message}")]
    Registry {
        /// The cause.
        message: String,
    },
    /// The 3D-mouse analysis refused its input.
    #[error(transparent)]
    Mouse(#[from] crate::mouse::MouseAnalysisError),
    /// `--resume` found results of another suite fingerprint.
    #[error(
        "{} was written by a different suite ({}); its runs cannot be mixed with this one's: \
         run without --resume (or with another --out) to start afresh, or restore the inputs",
        path.display(), changes.join(", ")
    )]
    FingerprintMismatch {
        /// The results file.
        path: PathBuf,
        /// What changed (`scenario:x changed`, `tracker:y is new`).
        changes: Vec<String>,
    },
    /// `--resume` found results of another shard.
    #[error(
        "{} holds {found}, not {expected}; resume with the same --shard, or use another --out",
        path.display()
    )]
    ShardMismatch {
        /// The results file.
        path: PathBuf,
        /// What it holds.
        found: String,
        /// What is being run.
        expected: String,
    },
    /// `artrack merge` refused its shard directories.
    #[error("merge: {}: {message}", path.display())]
    Merge {
        /// The shard's results file.
        path: PathBuf,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// `--shard I/N` out of range.
    #[error("--shard {value}: give I/N with N >= 1 and 0 <= I < N (e.g. --shard 0/4)")]
    InvalidShard {
        /// The value given.
        value: String,
    },
    /// An overlay image could not be made.
    #[error("overlay of scenario {scenario}: {message}")]
    Overlay {
        /// The scenario.
        scenario: String,
        /// The cause.
        message: String,
    },
}

impl From<scene::ScenarioError> for HarnessError {
    fn from(e: scene::ScenarioError) -> Self {
        HarnessError::Scenario(Box::new(e))
    }
}

impl From<scene::DatasetError> for HarnessError {
    fn from(e: scene::DatasetError) -> Self {
        HarnessError::Dataset(Box::new(e))
    }
}

impl HarnessError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        HarnessError::Io {
            path: path.into(),
            source,
        }
    }
}
