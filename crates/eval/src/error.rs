//! The scorer's error type: every variant names what to fix (file, line, field, frame).

use std::path::PathBuf;

/// What can go wrong while scoring, or reading and writing results.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The ground truth handed to the scorer is inconsistent (a harness bug, or a damaged
    /// dataset).
    #[error("ground truth of frame {frame} is inconsistent: {what}")]
    BadTruth {
        /// Frame index.
        frame: usize,
        /// What is wrong.
        what: String,
    },
    /// An estimate cannot be scored (wrong state length, NaN, unknown frame).
    #[error("estimate of frame {frame} cannot be scored: {what}")]
    BadEstimate {
        /// Frame index.
        frame: usize,
        /// What is wrong.
        what: String,
    },
    /// There are not as many estimates (or timings) as frames.
    #[error("{what}: expected one per frame ({expected}), got {got}")]
    FrameCount {
        /// What was counted.
        what: &'static str,
        /// Frames in the sequence.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A scoring parameter is out of range.
    #[error("scoring parameter `{field}` = {value} is invalid: {fix}")]
    BadConfig {
        /// Parameter name.
        field: &'static str,
        /// Its value.
        value: String,
        /// How to fix it.
        fix: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A JSON file does not parse or does not match the schema.
    #[error("{path}: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The cause (with line and column).
        #[source]
        source: serde_json::Error,
    },
    /// An input file is too large, or holds what JSON does not (`NaN`).
    #[error(transparent)]
    Input(#[from] crate::input::InputError),
    /// A TOML file does not parse or does not match the schema.
    #[error("{path}: {message}")]
    Toml {
        /// The file.
        path: PathBuf,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A bug: something this crate made could not be encoded.
    #[error("internal error: {0}")]
    Internal(String),
    /// A CSV file written by us is damaged.
    #[error("{path}:{line}: {message}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A results file of an unsupported schema version.
    #[error(
        "{path}: results schema version {found} is not supported (this build reads version {supported}); re-run the suite or compare with a matching artrack version"
    )]
    SchemaVersion {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
        /// The version this build reads.
        supported: u32,
    },
    /// Resuming into a directory that holds another suite's results.
    #[error(
        "{path} holds results of suite `{found}`, not `{expected}`: choose another --out directory or run without --resume"
    )]
    SuiteMismatch {
        /// The results file.
        path: PathBuf,
        /// The suite recorded there.
        found: String,
        /// The suite being run.
        expected: String,
    },
}

impl EvalError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        EvalError::Io {
            path: path.into(),
            source,
        }
    }
}
