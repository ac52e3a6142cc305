//! Per-frame ground truth.
//!
//! These types exist only in this crate: trackers do not depend on `scene`, so they cannot
//! name them, let alone read them. The harness hands trackers observations built from the
//! rendered images and keeps the truth for the scorer.
//!
//! [`crate::simulate()`] fills the motion part (state, link and object poses, keypoints in the
//! world); [`crate::render_sequence`] adds one [`CameraTruth`] per camera (keypoint
//! projections and visibility, per-link visible and unoccluded pixel counts).

use kinematics::Pose;
use nalgebra::Point3;

/// Ground truth of a whole sequence.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneSequence {
    /// Scenario name.
    pub scenario: String,
    /// Frame rate (Hz).
    pub frame_rate_hz: f64,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Raw state parameter names, in state order.
    pub state_names: Vec<String>,
    /// Link names, in model order (link i has segmentation label 1 + i).
    pub link_names: Vec<String>,
    /// Keypoint names, in model order.
    pub keypoint_names: Vec<String>,
    /// Object names (object k has segmentation label 1000 + k).
    pub object_names: Vec<String>,
    /// Camera names, in scenario order.
    pub camera_names: Vec<String>,
    /// One entry per frame.
    pub frames: Vec<FrameTruth>,
}

/// Ground truth of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameTruth {
    /// Frame index.
    pub frame: usize,
    /// Time since frame 0 (s).
    pub time_s: f64,
    /// The body's raw state (radians, metres; floating base quaternion w first).
    pub state: Vec<f64>,
    /// world_from_link of every link.
    pub world_from_link: Vec<Pose>,
    /// world_from_object of every object.
    pub world_from_object: Vec<Pose>,
    /// Every keypoint in world coordinates (m).
    pub keypoints_world: Vec<Point3<f64>>,
    /// One entry per camera once rendered; empty before.
    pub cameras: Vec<CameraTruth>,
}

/// What one camera saw of the ground truth in one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraTruth {
    /// One entry per keypoint, in model order.
    pub keypoints: Vec<KeypointTruth>,
    /// One entry per link, in model order.
    pub links: Vec<PixelCounts>,
    /// The whole body (all links).
    pub body: PixelCounts,
    /// Visible pixels of each object.
    pub object_visible_px: Vec<u32>,
}

/// A keypoint seen by a camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeypointTruth {
    /// Projected pixel (x, y), pixel centres at integers; NaN when behind the camera.
    pub pixel: [f64; 2],
    /// z-depth in the camera frame (m).
    pub depth_m: f64,
    /// In front of the camera and inside the image.
    pub in_image: bool,
    /// In the image and not hidden by anything (the body itself, occluders, distractors).
    pub visible: bool,
}

/// Pixel counts of a link (or the body) in one camera.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PixelCounts {
    /// Pixels showing it in the full scene.
    pub visible_px: u32,
    /// Pixels it covers when only the body is rendered (self-occlusion still counts, scene
    /// objects and the table do not).
    pub unoccluded_px: u32,
}

impl PixelCounts {
    /// The share hidden by scene objects, `1 - visible / unoccluded` in [0, 1]; `None` when
    /// it is not in view at all (nothing to occlude).
    pub fn occlusion_ratio(&self) -> Option<f64> {
        (self.unoccluded_px > 0).then(|| {
            (1.0 - f64::from(self.visible_px) / f64::from(self.unoccluded_px)).clamp(0.0, 1.0)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn occlusion_ratio_of_counts() {
        let c = PixelCounts {
            visible_px: 25,
            unoccluded_px: 100,
        };
        assert_eq!(c.occlusion_ratio(), Some(0.75));
        assert_eq!(PixelCounts::default().occlusion_ratio(), None);
        let more = PixelCounts {
            visible_px: 120,
            unoccluded_px: 100,
        };
        assert_eq!(more.occlusion_ratio(), Some(0.0));
    }
}
