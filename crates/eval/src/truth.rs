//! Ground truth as the scorer sees it.
//!
//! These types are the scorer's own: the harness converts the scene crate's ground truth into
//! them, so that `eval` never depends on how scenes are simulated. A [`SequenceTruth`] holds
//! everything that is true of one rendered sequence (one scenario at one seed): the body model
//! and cameras, per-frame states, link poses, keypoints in 3-D and in every camera with their
//! visibility, the body's occluded fraction, the multi-target boxes, and the noise model of the
//! observations (for the Cramér-Rao floor).
//!
//! Nothing here is ever handed to a tracker.

use crate::error::EvalError;
use kinematics::{Camera, LinkId, Model, Pose};
use nalgebra::Point3;
use std::sync::Arc;

/// A keypoint as one camera sees it in the ground truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeypointPx {
    /// Its projection (u, v) in pixels, `None` when it lies behind the camera.
    pub pixel: Option<[f64; 2]>,
    /// Whether it is inside the image and not hidden (by the body itself or an occluder).
    pub visible: bool,
}

/// One tracked target of a multi-target sequence (face, left hand, right hand).
#[derive(Clone, Debug, PartialEq)]
pub struct TargetTruth {
    /// The label a tracker must report for it (`face`, `left_hand`, ...).
    pub label: String,
    /// Whether the target is in view in this frame.
    pub present: bool,
    /// Centre of its bounding box in the first camera (pixels).
    pub centre_px: [f64; 2],
    /// Bounding box (u_min, v_min, u_max, v_max) in the first camera (pixels).
    pub bbox_px: [f64; 4],
    /// Its 3-D position (metres, world), where known.
    pub position_m: Option<[f64; 3]>,
}

/// The truth of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthFrame {
    /// Time stamp (seconds since the first frame).
    pub time_s: f64,
    /// The raw state in the model's layout.
    pub state: Vec<f64>,
    /// Every link's pose, in model link order.
    pub world_from_link: Vec<Pose>,
    /// Every model keypoint in world coordinates (metres), in model keypoint order.
    pub keypoints_world: Vec<Point3<f64>>,
    /// Per camera (outer, camera order), per keypoint (inner, model order).
    pub keypoints_px: Vec<Vec<KeypointPx>>,
    /// Share of the body's pixels hidden by occluders, in [0, 1] (from the renderer's visible
    /// and unoccluded counts: 1 - visible / unoccluded, over every camera).
    pub body_occluded_fraction: f64,
    /// Multi-target truth (empty for single-body sequences).
    pub targets: Vec<TargetTruth>,
}

/// Depth-reading noise of one camera, as the Cramér-Rao floor models it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DepthNoise {
    /// The floor uses no depth reading from this camera (no depth sensor, or a noiseless
    /// "perfect" one, which has no finite Fisher information: see [`crate::crlb`]).
    Unused,
    /// Axial noise `sigma_z = base_m + quadratic_per_m * (z - offset_m)^2` (Kinect v1, Nguyen,
    /// Izadi and Lovell 2012: 0.0012, 0.0019, 0.4), with readings only between `min_m` and
    /// `max_m`, plus the variance `step^2 / 12` of disparity quantisation whose depth step is
    /// `quantisation_per_m * z^2` (Kinect v1: 1/8 px of disparity, 580 px focal length,
    /// 0.075 m baseline: 0.125 / (580 * 0.075) per metre).
    Axial {
        /// Constant term (metres).
        base_m: f64,
        /// Quadratic coefficient (1 / metre).
        quadratic_per_m: f64,
        /// Depth at which the quadratic term vanishes (metres).
        offset_m: f64,
        /// Nearest depth with a reading (metres).
        min_m: f64,
        /// Farthest depth with a reading (metres).
        max_m: f64,
        /// Quantisation step over z^2 (1 / metre); 0 without quantisation.
        quantisation_per_m: f64,
    },
}

impl DepthNoise {
    /// The Kinect-v1 axial model of MATH.md, valid 0.4 to 4 m.
    pub const KINECT_V1: DepthNoise = DepthNoise::Axial {
        base_m: 0.0012,
        quadratic_per_m: 0.0019,
        offset_m: 0.4,
        min_m: 0.4,
        max_m: 4.0,
        quantisation_per_m: 0.125 / (580.0 * 0.075),
    };

    /// The standard deviation of a reading at z-depth `z_m`, `None` when there is no reading.
    pub fn sigma_m(&self, z_m: f64) -> Option<f64> {
        match *self {
            DepthNoise::Unused => None,
            DepthNoise::Axial {
                base_m,
                quadratic_per_m,
                offset_m,
                min_m,
                max_m,
                quantisation_per_m,
            } => (z_m >= min_m && z_m <= max_m)
                .then(|| {
                    let axial = base_m + quadratic_per_m * (z_m - offset_m).powi(2);
                    let step = quantisation_per_m * z_m * z_m;
                    (axial * axial + step * step / 12.0).sqrt()
                })
                .filter(|s| *s > 0.0),
        }
    }
}

/// The observation model the Cramér-Rao floor is computed for.
#[derive(Clone, Debug, PartialEq)]
pub struct ObservationNoise {
    /// Pixel noise (standard deviation, each axis) of the keypoint detector; `None` when the
    /// sequence has no detector model.
    pub keypoint_sigma_px: Option<f64>,
    /// Depth noise per camera (camera order); missing entries mean [`DepthNoise::Unused`].
    pub depth: Vec<DepthNoise>,
}

impl ObservationNoise {
    /// The depth model of camera `camera`.
    pub fn depth_of(&self, camera: usize) -> DepthNoise {
        self.depth
            .get(camera)
            .copied()
            .unwrap_or(DepthNoise::Unused)
    }

    /// A one-line description for reports, e.g. `keypoints 1.5 px + depth (Kinect v1 axial)`.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(s) = self.keypoint_sigma_px {
            parts.push(format!("keypoint projections ({s} px)"));
        }
        let depth_cameras = self
            .depth
            .iter()
            .filter(|d| !matches!(d, DepthNoise::Unused))
            .count();
        if depth_cameras > 0 {
            parts.push(format!(
                "keypoint depth readings (axial sigma_z model, {depth_cameras} camera(s))"
            ));
        }
        if parts.is_empty() {
            "no observation noise model".to_string()
        } else {
            parts.join(" + ")
        }
    }
}

/// Everything true of one rendered sequence.
#[derive(Clone, Debug)]
pub struct SequenceTruth {
    /// The body model that generated the data.
    pub model: Arc<Model>,
    /// The cameras, in observation order.
    pub cameras: Vec<Arc<Camera>>,
    /// Frame rate (Hz).
    pub frame_rate_hz: f64,
    /// Per-frame truth, in order.
    pub frames: Vec<TruthFrame>,
    /// The palm / end-effector link (position errors and the floor are measured at its
    /// origin), where the body has one.
    pub palm_link: Option<LinkId>,
    /// The forearm link (Rauch et al.'s second curve), where the body has one.
    pub forearm_link: Option<LinkId>,
    /// Observation noise, for the Cramér-Rao floor.
    pub noise: ObservationNoise,
}

impl SequenceTruth {
    /// Checks that every frame agrees with the model and cameras (state length, link and
    /// keypoint counts, one keypoint row per camera, finite values).
    pub fn validate(&self) -> Result<(), EvalError> {
        let links = self.model.links().len();
        let keypoints = self.model.keypoints().len();
        let bad = |frame: usize, what: String| EvalError::BadTruth { frame, what };
        for (f, frame) in self.frames.iter().enumerate() {
            self.model
                .layout()
                .validate(&frame.state)
                .map_err(|e| bad(f, format!("state: {e}")))?;
            if frame.world_from_link.len() != links {
                return Err(bad(
                    f,
                    format!(
                        "{} link poses for a model with {links} links",
                        frame.world_from_link.len()
                    ),
                ));
            }
            if frame.keypoints_world.len() != keypoints {
                return Err(bad(
                    f,
                    format!(
                        "{} keypoints for a model with {keypoints}",
                        frame.keypoints_world.len()
                    ),
                ));
            }
            if frame.keypoints_px.len() != self.cameras.len()
                || frame.keypoints_px.iter().any(|row| row.len() != keypoints)
            {
                return Err(bad(
                    f,
                    format!(
                        "keypoint projections must have one row of {keypoints} per camera ({} cameras)",
                        self.cameras.len()
                    ),
                ));
            }
            if !(0.0..=1.0).contains(&frame.body_occluded_fraction) {
                return Err(bad(
                    f,
                    format!(
                        "body_occluded_fraction {} is outside [0, 1]",
                        frame.body_occluded_fraction
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinect_sigma_combines_axial_noise_and_quantisation() {
        let axial = 0.0012 + 0.0019 * 0.6f64.powi(2);
        let step = 0.125 / (580.0 * 0.075);
        let expected = (axial * axial + step * step / 12.0).sqrt();
        let got = DepthNoise::KINECT_V1.sigma_m(1.0).unwrap_or(0.0);
        assert!((got - expected).abs() < 1e-12, "{got} vs {expected}");
        assert_eq!(DepthNoise::KINECT_V1.sigma_m(0.3), None);
        assert_eq!(DepthNoise::KINECT_V1.sigma_m(4.5), None);
        assert_eq!(DepthNoise::Unused.sigma_m(1.0), None);
    }
}
