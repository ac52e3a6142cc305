//! Errors of the DigitEyes room.
//!
//! Each variant says what was wrong with the input (model, camera, state, configuration) and
//! how to fix it. The tracker maps them onto `track_api::TrackError` at its boundary.

use kinematics::StateError;

/// Why DigitEyes could not be set up or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DigitEyesError {
    /// The body model has no shape DigitEyes can turn into a feature.
    #[error(
        "model \"{model}\" has no cylinder, capped cylinder or hemisphere on any link, so DigitEyes has no link or tip feature to track; give the finger links cylinder shapes and the tips hemispheres"
    )]
    NoFeatures {
        /// The model's name.
        model: String,
    },
    /// A state did not fit the model.
    #[error("state for model \"{model}\": {source}")]
    State {
        /// The model's name.
        model: String,
        /// What the kinematics library found wrong.
        source: StateError,
    },
    /// The harness gave no frame-0 state, which DigitEyes' protocol needs.
    #[error(
        "DigitEyes starts from a known frame-0 state (protocol \"initialised from ground truth\"), but TrackerInit::initial_state is None; pass the frame-0 state"
    )]
    MissingInitialState,
    /// No camera was given, or the tracker was asked for more than there are.
    #[error("DigitEyes needs at least one camera; {detail}")]
    NoCamera {
        /// What was given.
        detail: String,
    },
    /// An observation does not match the cameras given at initialisation.
    #[error("frame {frame}: {detail}")]
    ObservationMismatch {
        /// The frame index.
        frame: usize,
        /// What differs and what was expected.
        detail: String,
    },
    /// The body is not one DigitEyes is set up for.
    #[error(
        "DigitEyes tracks the bodies hand27 and mouse_hand, not \"{model}\"; run it on a hand scenario"
    )]
    UnsupportedBody {
        /// The model's name.
        model: String,
    },
    /// A named keypoint or joint the 3D-mouse mapping needs is not in the model.
    #[error("3D mouse: model \"{model}\" has no {kind} named \"{name}\"; {fix}")]
    MouseModel {
        /// The model's name.
        model: String,
        /// `keypoint` or `joint`.
        kind: &'static str,
        /// The missing name.
        name: String,
        /// What to do.
        fix: String,
    },
}
