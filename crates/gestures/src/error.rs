//! The crate's error type: every variant names what was wrong and what would be accepted.

/// What went wrong in the gesture room.
#[derive(Debug, thiserror::Error)]
pub enum GestureError {
    /// A trajectory or feature sequence holds NaN or infinity.
    #[error("{what} has a non-finite value at frame {frame}; trajectories must be finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The first bad frame.
        frame: usize,
    },
    /// An input that needs at least one element is empty.
    #[error("{what} is empty; {needed}")]
    Empty {
        /// Which input.
        what: &'static str,
        /// What it should hold.
        needed: &'static str,
    },
    /// A sequence is shorter than the operation needs.
    #[error("{what} has {frames} frames; at least {needed} are needed")]
    TooShort {
        /// Which input.
        what: &'static str,
        /// Its length.
        frames: usize,
        /// The minimum.
        needed: usize,
    },
    /// A parameter is outside its valid range.
    #[error("{what} = {value} is out of range: expected {expected}")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: String,
        /// The accepted range.
        expected: &'static str,
    },
    /// A recogniser was asked to learn with no example of some gesture.
    #[error("no training example of gesture `{0}`: every gesture of the lexicon needs one")]
    MissingGesture(String),
    /// A name that is not a gesture, method, protocol or command.
    #[error("unknown {kind} `{name}`; known: {known}")]
    Unknown {
        /// What kind of name.
        kind: &'static str,
        /// The name given.
        name: String,
        /// The accepted names.
        known: String,
    },
    /// A protocol on a tracker's trajectories was started without them.
    #[error(
        "source `{source_id}` is a tracker: render the recordings, track them and pass the observed \
         samples to `protocol::run_protocol_on`"
    )]
    NeedsObservations {
        /// The source's id.
        source_id: String,
    },
    /// Observed recordings that do not match the data set the configuration describes.
    #[error("observed recording {index}: {problem}; expected {expected}")]
    ObservedMismatch {
        /// Index of the recording, in generation order.
        index: usize,
        /// What differs.
        problem: String,
        /// What the configuration's data set holds there.
        expected: String,
    },
    /// Writing results failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, GestureError>;

/// `Err(OutOfRange)` unless `lo <= value <= hi` (and finite).
pub(crate) fn check_range(
    what: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<()> {
    within(
        value.is_finite() && value >= lo && value <= hi,
        what,
        value,
        expected,
    )
}

/// `Err(OutOfRange)` unless `lo <= value <= hi`.
pub(crate) fn check_count(
    what: &'static str,
    value: usize,
    lo: usize,
    hi: usize,
    expected: &'static str,
) -> Result<()> {
    within((lo..=hi).contains(&value), what, value, expected)
}

/// `Ok` if `ok`, else `OutOfRange` for `what` = `value`.
fn within(
    ok: bool,
    what: &'static str,
    value: impl ToString,
    expected: &'static str,
) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(GestureError::OutOfRange {
            what,
            value: value.to_string(),
            expected,
        })
    }
}
