//! Why a detector could not run.

/// Detector errors; each message names the offending field or input and the fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DetectorError {
    /// A parameter is out of range.
    #[error("detector parameter `{field}` = {value}: {fix}")]
    Parameter {
        /// The parameter's path in the `[detector]` table, e.g. `keypoints.pixel_sigma_px`.
        field: &'static str,
        /// The value given.
        value: String,
        /// What to give instead.
        fix: &'static str,
    },
    /// The simulated detector was called without ground truth.
    #[error(
        "the simulated detector needs the frame's ground truth (DetectorFrame::truth is None): \
         the harness must build a DetectorTruth for simulated detectors"
    )]
    MissingTruth,
    /// The ground truth does not match the model or the views.
    #[error("detector truth: {what} has {got} entries but {expected} were expected ({fix})")]
    TruthShape {
        /// Which list is wrong.
        what: &'static str,
        /// Entries expected.
        expected: usize,
        /// Entries given.
        got: usize,
        /// How to fix it.
        fix: &'static str,
    },
    /// A view has no depth image (the simulated detector reads each keypoint's depth).
    #[error(
        "detector input: view {camera} has no depth image (hand the detector full views, as \
         rendered)"
    )]
    MissingDepth {
        /// The camera's index.
        camera: usize,
    },
}
