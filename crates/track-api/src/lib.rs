//! The contract between the harness and every tracker.
//!
//! A tracker sees, per frame, an [`Observation`]: the (noisy) images of each camera, the camera
//! models, the body model, and detector outputs where its protocol uses them. Nothing in an
//! `Observation` is ground truth, and this crate does not depend on the scene crate, so no
//! tracker can even name a ground-truth type: the separation is made by types, not by
//! discipline. Trackers whose protocol needs a known start (DigitEyes, the dynamics tracker)
//! receive the frame-0 state explicitly in [`TrackerInit::initial_state`], and their
//! [`TrackerInfo::init`] says so, so that every report can label them.
//!
//! A tracker answers with an [`Estimate`]: the full state where it estimates one, per-target
//! positions and boxes (the particle-filter family), a confidence and a "lost" flag.

use kinematics::{Camera, Model};
use std::sync::Arc;
use vision::{DepthImage, GrayF32, Rgb8};

/// What one camera delivered for one frame.
#[derive(Clone, Debug)]
pub struct View {
    /// The calibrated camera (intrinsics and pose are known to every tracker).
    pub camera: Arc<Camera>,
    /// Observed z-depth in metres (0 = no return), after the sensor model.
    pub depth: Arc<DepthImage>,
    /// Observed 8-bit sRGB colour, after the sensor model.
    pub colour: Arc<Rgb8>,
    /// The colour image as grey levels in [0, 1] (computed once per frame, shared).
    pub grey: Arc<GrayF32>,
}

impl View {
    /// A view of observed `depth` and `colour` from `camera`, with the grey image derived from
    /// the colour (once, shared by every reader).
    pub fn new(camera: Arc<Camera>, depth: Arc<DepthImage>, colour: Arc<Rgb8>) -> Self {
        let grey = Arc::new(vision::convert::rgb_to_gray(&colour));
        Self {
            camera,
            depth,
            colour,
            grey,
        }
    }
}

/// One detected 2-D keypoint (from a detector model, never from ground truth directly).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KeypointDetection {
    /// Index into the body model's keypoints.
    pub keypoint: usize,
    /// Pixel position (u, v).
    pub pixel: [f64; 2],
    /// Detector score in [0, 1] (the heatmap maximum).
    pub score: f64,
    /// The observed depth reading at the pixel (metres), if the depth image has one.
    pub depth_m: Option<f64>,
}

/// Per-joint position distributions over bins (Rauch et al.: 15 joints x 60 bins on [-pi, pi)).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointDistributions {
    /// The state parameter each row belongs to (names as in the model's layout).
    pub params: Vec<String>,
    /// Lower edge of the first bin (radians).
    pub lower: f64,
    /// Upper edge of the last bin (radians).
    pub upper: f64,
    /// Scores, one row per parameter, one column per bin (not necessarily normalised).
    pub scores: Vec<Vec<f64>>,
}

/// What a detector reported for one frame.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Detections {
    /// The detector's name and kind, e.g. `simulated keypoint detector (not a CNN)`; reports
    /// print it.
    pub detector: String,
    /// Keypoint detections per camera (outer index: camera, as in `Observation::views`).
    pub keypoints: Vec<Vec<KeypointDetection>>,
    /// Joint-position distributions, where the detector provides them.
    pub joint_distributions: Option<JointDistributions>,
}

/// Everything a tracker may look at for one frame.
#[derive(Clone, Debug)]
pub struct Observation {
    /// Frame index in the sequence.
    pub frame: usize,
    /// Time stamp (seconds since the first frame).
    pub time_s: f64,
    /// One view per camera.
    pub views: Vec<View>,
    /// Detector outputs, for trackers whose protocol uses a detector.
    pub detections: Option<Arc<Detections>>,
}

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

/// A tracker's identity card.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackerInfo {
    /// Unique id (`digiteyes`, `coarse_to_fine_kp`, ...).
    pub id: String,
    /// The paper it implements, or `reference baseline`.
    pub paper: String,
    /// Body models (model names, as in their files) it can track.
    pub bodies: Vec<String>,
    /// How it gets its first state.
    pub init: InitProtocol,
    /// Whether this is a reference baseline (oracle, frozen) rather than a published method.
    pub reference: bool,
    /// Its parameters, as name = value strings, for reports.
    pub parameters: Vec<(String, String)>,
}

impl TrackerInfo {
    /// Whether the tracker supports the model called `model_name`.
    pub fn supports(&self, model_name: &str) -> bool {
        self.bodies.iter().any(|b| b == model_name)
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
    /// Target label (`face`, `left_hand`, ...).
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

/// Why a tracker could not produce an estimate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// The tracker cannot run on this input (wrong body, missing detector, no camera).
    #[error("unsupported input: {0}")]
    Unsupported(String),
    /// The estimate became invalid (NaN, exploded) and the tracker cannot recover.
    #[error("diverged: {0}")]
    Diverged(String),
    /// Another failure.
    #[error("{0}")]
    Other(String),
}

/// An articulated tracker.
pub trait Tracker: Send {
    /// Identity and protocol.
    fn info(&self) -> TrackerInfo;

    /// Called once before the first frame.
    fn init(&mut self, init: &TrackerInit) -> Result<(), TrackError>;

    /// Called once per frame, in order.
    fn track(&mut self, observation: &Observation) -> Result<Estimate, TrackError>;
}
