//! What a tracker sees: per frame, one [`View`] per camera and the detector's outputs, each
//! present only where the variant declared the input ([`Observation::restricted_to`]).

use crate::capabilities::Inputs;
use crate::tracker::TrackError;
use kinematics::Camera;
use std::sync::Arc;
use vision::{DepthImage, GrayF32, Rgb8};

/// What one camera delivered for one frame. Images a variant did not declare are `None`.
#[derive(Clone, Debug)]
pub struct View {
    /// The calibrated camera (intrinsics and pose are known to every tracker).
    pub camera: Arc<Camera>,
    /// Observed z-depth in metres (0 = no return), after the sensor model.
    pub depth: Option<Arc<DepthImage>>,
    /// Observed 8-bit sRGB colour, after the sensor model.
    pub colour: Option<Arc<Rgb8>>,
    /// The colour image as grey levels in [0, 1] (computed once per frame, shared).
    pub grey: Option<Arc<GrayF32>>,
}

impl View {
    /// A view of observed `depth` and `colour` from `camera`, with the grey image derived from
    /// the colour (once, shared by every reader).
    pub fn new(camera: Arc<Camera>, depth: Arc<DepthImage>, colour: Arc<Rgb8>) -> Self {
        let grey = Arc::new(vision::convert::rgb_to_gray(&colour));
        Self {
            camera,
            depth: Some(depth),
            colour: Some(colour),
            grey: Some(grey),
        }
    }

    /// The depth image, or [`TrackError::MissingInput`] when the variant did not declare it.
    pub fn depth(&self) -> Result<&DepthImage, TrackError> {
        present(&self.depth, Inputs::DEPTH)
    }

    /// The colour image, or [`TrackError::MissingInput`].
    pub fn colour(&self) -> Result<&Rgb8, TrackError> {
        present(&self.colour, Inputs::COLOUR)
    }

    /// The grey image, or [`TrackError::MissingInput`].
    pub fn grey(&self) -> Result<&GrayF32, TrackError> {
        present(&self.grey, Inputs::GREY)
    }

    /// The same view with only the images in `inputs`.
    pub fn restricted_to(&self, inputs: Inputs) -> View {
        let keep = |flag: Inputs| inputs.contains(flag);
        View {
            camera: Arc::clone(&self.camera),
            depth: self.depth.clone().filter(|_| keep(Inputs::DEPTH)),
            colour: self.colour.clone().filter(|_| keep(Inputs::COLOUR)),
            grey: self.grey.clone().filter(|_| keep(Inputs::GREY)),
        }
    }
}

fn present<T>(image: &Option<Arc<T>>, input: Inputs) -> Result<&T, TrackError> {
    image.as_deref().ok_or(TrackError::MissingInput(input))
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
    /// Detector outputs, for variants that declare keypoints or joint distributions.
    pub detections: Option<Arc<Detections>>,
}

impl Observation {
    /// The detections, or [`TrackError::MissingInput`] naming `input` when there are none.
    pub fn detections(&self, input: Inputs) -> Result<&Detections, TrackError> {
        self.detections
            .as_deref()
            .ok_or(TrackError::MissingInput(input))
    }

    /// The observation a variant that reads `inputs` is handed: images it did not declare
    /// removed from every view, keypoints and joint distributions kept only if declared (no
    /// detections at all if it reads neither). Images are shared, not copied.
    pub fn restricted_to(&self, inputs: Inputs) -> Observation {
        let detections = self.detections.as_ref().and_then(|d| {
            let keep_keypoints = inputs.contains(Inputs::KEYPOINTS);
            let keep_joints = inputs.contains(Inputs::JOINT_DISTRIBUTIONS);
            match (keep_keypoints, keep_joints) {
                (false, false) => None,
                (true, true) => Some(Arc::clone(d)),
                _ => Some(Arc::new(Detections {
                    detector: d.detector.clone(),
                    keypoints: if keep_keypoints {
                        d.keypoints.clone()
                    } else {
                        Vec::new()
                    },
                    joint_distributions: d.joint_distributions.clone().filter(|_| keep_joints),
                })),
            }
        });
        Observation {
            frame: self.frame,
            time_s: self.time_s,
            views: self.views.iter().map(|v| v.restricted_to(inputs)).collect(),
            detections,
        }
    }
}
