//! Detectors: what turns one frame's images into the keypoint detections and joint-position
//! distributions that Rauch et al. (2019) obtain from a multitask CNN on the depth image.
//!
//! * [`Detector`] is the interface. Its input is a [`DetectorFrame`]: the **observed** images
//!   of every camera (`track_api::View`: noisy depth and colour, the calibrated camera), the
//!   body model, and a key that seeds any randomness. A learned detector reads the observed
//!   images only; [`DetectorFrame::truth`] is `None` for it.
//! * [`SimulatedDetector`] is the first implementation and **not a learned detector**: it
//!   reads the ground truth the harness puts in [`DetectorFrame::truth`] and degrades it with
//!   the noise model of [`SimulatedDetectorParams`]. Its name says so, and so does the
//!   `Detections::detector` string every report prints.
//! * [`truth`] holds that ground-truth input ([`DetectorTruth`]) and the helpers that measure
//!   it from the renderer's buffers (keypoint projections, visibility and occluded fraction,
//!   distractor pixels).
//!
//! Where this crate sits: the harness (the one room that reads ground truth) builds a
//! [`DetectorFrame`] per frame, calls a detector, and hands the resulting
//! `track_api::Detections` to trackers inside their `Observation`. Trackers never depend on
//! this crate, so they cannot reach the truth through it.

pub mod error;
pub mod joints;
pub mod keypoints;
pub mod params;
pub mod truth;

pub use error::DetectorError;
pub use params::{JointDistributionParams, KeypointParams, SimulatedDetectorParams};
pub use truth::{CameraTruth, DetectorTruth, KeypointTruth, Occlusion, OcclusionProbe};

use kinematics::Model;
use seeded::Stream;
use track_api::{Detections, View};

/// What seeds a detector's randomness: the same key gives the same detections, whatever the
/// thread that runs the frame and whatever ran before it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameKey<'a> {
    /// The run's seed.
    pub seed: u64,
    /// The scenario's name.
    pub scenario: &'a str,
    /// The frame index.
    pub frame: usize,
}

impl FrameKey<'_> {
    /// The stream named `detector/<scenario>/<frame>/<part>` under the seed.
    pub fn stream(&self, part: &str) -> Stream {
        Stream::new(
            self.seed,
            &format!("detector/{}/{}/{part}", self.scenario, self.frame),
        )
    }
}

/// One frame as a detector sees it.
#[derive(Clone, Copy, Debug)]
pub struct DetectorFrame<'a> {
    /// Seed, scenario and frame index.
    pub key: FrameKey<'a>,
    /// The body model (keypoint order and state layout of the outputs).
    pub model: &'a Model,
    /// The observed images, one view per camera (the same views trackers get).
    pub views: &'a [View],
    /// Ground truth, for simulated detectors only; `None` when a learned detector runs.
    pub truth: Option<&'a DetectorTruth>,
}

/// A keypoint and joint-position detector.
///
/// Implementations return, per camera in `frame.views` order, at most one detection per model
/// keypoint (the maximum of its heatmap: pixel, score, and the observed depth reading there),
/// and optionally one row of bin scores per joint. A learned detector implements this from
/// `frame.views` alone; the simulated one needs `frame.truth`.
pub trait Detector: Send + Sync {
    /// A name saying what kind of detector this is (printed in every report).
    fn name(&self) -> String;

    /// The detections of one frame.
    fn detect(&self, frame: &DetectorFrame) -> Result<Detections, DetectorError>;
}

/// The simulated detector: ground-truth keypoints and joint values degraded by the noise model
/// of [`SimulatedDetectorParams`] (pixel noise, scores, occlusion-dependent dropout, outliers
/// on distractors; blurred, possibly bimodal joint distributions). See [`keypoints`] and
/// [`joints`] for the exact model.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulatedDetector {
    params: SimulatedDetectorParams,
}

impl SimulatedDetector {
    /// A detector with checked parameters.
    pub fn new(params: SimulatedDetectorParams) -> Result<Self, DetectorError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// Its parameters.
    pub fn params(&self) -> &SimulatedDetectorParams {
        &self.params
    }
}

impl Detector for SimulatedDetector {
    fn name(&self) -> String {
        self.params.label()
    }

    fn detect(&self, frame: &DetectorFrame) -> Result<Detections, DetectorError> {
        let truth = frame.truth.ok_or(DetectorError::MissingTruth)?;
        truth.check_against(frame.model, frame.views.len())?;
        let keypoints = frame
            .views
            .iter()
            .zip(&truth.cameras)
            .enumerate()
            .map(|(camera, (view, camera_truth))| {
                let depth = view
                    .depth
                    .as_deref()
                    .ok_or(DetectorError::MissingDepth { camera })?;
                Ok(keypoints::detect_camera(
                    &self.params.keypoints,
                    depth,
                    camera_truth,
                    &frame.key,
                    camera,
                ))
            })
            .collect::<Result<_, DetectorError>>()?;
        let joint_distributions = self
            .params
            .joints
            .enabled
            .then(|| {
                joints::distributions(
                    &self.params.joints,
                    frame.model.layout(),
                    &truth.state,
                    &mut frame.key.stream("joints"),
                )
            })
            .filter(|d| !d.params.is_empty());
        Ok(Detections {
            detector: self.name(),
            keypoints,
            joint_distributions,
        })
    }
}
