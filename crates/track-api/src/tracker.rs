//! The per-run contract: [`Tracker::init`] once with a [`TrackerInit`], then
//! [`Tracker::track`] once per frame, answering an [`Estimate`] or a [`TrackError`].

use crate::capabilities::Inputs;
use kinematics::{Camera, Model};
use std::sync::Arc;

/// How a tracker obtains its first state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitProtocol {
    /// The harness hands it the frame-0 ground-truth state (reports label it so).
    GroundTruthStart,
    /// It initialises itself from the observations.
    SelfInitialised,
}

impl InitProtocol {
    /// The label reports print.
    pub fn label(self) -> &'static str {
        match self {
            InitProtocol::GroundTruthStart => "initialised from ground truth",
            InitProtocol::SelfInitialised => "self-initialised",
        }
    }
}

/// What the harness hands a tracker before the first frame.
#[derive(Clone, Debug)]
pub struct TrackerInit {
    /// The body model (the same one that generated the data: model error is not studied).
    pub model: Arc<Model>,
    /// The cameras, in `Observation::views` order.
    pub cameras: Vec<Arc<Camera>>,
    /// Frame-0 state, only for trackers with [`InitProtocol::GroundTruthStart`].
    pub initial_state: Option<Vec<f64>>,
    /// Frame rate of the sequence (Hz).
    pub frame_rate_hz: f64,
    /// Seed for any randomness in the tracker (particle filters, sampled starts).
    pub seed: u64,
}

/// An estimated target (for the multi-target particle-filter family).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TargetEstimate {
    /// Target label ([`crate::Target::label`]: `face`, `left_hand`, `right_hand`).
    pub label: String,
    /// Image position of the target centre (pixels, first camera).
    pub centre_px: [f64; 2],
    /// 3-D position (metres, world), where estimated.
    pub position_m: Option<[f64; 3]>,
    /// Bounding box (u_min, v_min, u_max, v_max) in pixels.
    pub bbox_px: [f64; 4],
}

/// A tracker's answer for one frame.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimate {
    /// The full raw state (model layout order), where the tracker estimates one.
    pub state: Option<Vec<f64>>,
    /// Per-target estimates.
    pub targets: Vec<TargetEstimate>,
    /// Confidence in [0, 1].
    pub confidence: f64,
    /// The tracker believes it has lost the target.
    pub lost: bool,
    /// Optimiser iterations (or particles x steps) spent on this frame.
    pub iterations: u32,
}

impl Estimate {
    /// The first non-finite number of the estimate (state, confidence, target geometry), as
    /// `(what, value)`; `None` when every number is finite.
    pub fn first_non_finite(&self) -> Option<(String, f64)> {
        let state = self.state.iter().flatten().enumerate();
        let bad_state = state
            .map(|(i, v)| (format!("state[{i}]"), *v))
            .find(|(_, v)| !v.is_finite());
        let target_numbers = self.targets.iter().flat_map(|t| {
            let position = t.position_m.into_iter().flatten();
            let numbers = t.centre_px.into_iter().chain(t.bbox_px).chain(position);
            numbers.map(move |v| (format!("target {}", t.label), v))
        });
        bad_state
            .or_else(|| {
                Some(("confidence".to_string(), self.confidence)).filter(|(_, v)| !v.is_finite())
            })
            .or_else(|| target_numbers.into_iter().find(|(_, v)| !v.is_finite()))
    }
}

/// Why a tracker could not produce an estimate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// The tracker cannot run on this input (wrong body, missing detector, no camera).
    #[error("unsupported input: {0}")]
    Unsupported(String),
    /// The observation lacks an input the tracker reads: its variant did not declare it, or
    /// the sequence has none (for example no detector).
    #[error("missing input: {} (declare it in the variant's inputs, or run on a sequence that provides it)", .0.label())]
    MissingInput(Inputs),
    /// The estimate became invalid (NaN, exploded) and the tracker cannot recover.
    #[error("diverged: {0}")]
    Diverged(String),
    /// Another failure.
    #[error("{0}")]
    Other(String),
}

/// An articulated tracker: one instance per run, made by its [`crate::Variant`].
pub trait Tracker: Send {
    /// Called once before the first frame. A body the tracker does not support is refused
    /// with [`TrackError::Unsupported`].
    fn init(&mut self, init: &TrackerInit) -> Result<(), TrackError>;

    /// Called once per frame, in order.
    fn track(&mut self, observation: &Observation) -> Result<Estimate, TrackError>;
}

use crate::observation::Observation;
