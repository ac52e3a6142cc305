//! Shared fixtures: the reference KUKA scene rendered noise-free, perfect detections of it,
//! and narrow joint distributions around a chosen state.

use kinematics::Model;
use render::reference::ReferenceScene;
use std::sync::{Arc, OnceLock};
use track_api::{
    Detections, JointDistributions, KeypointDetection, Observation, TrackerInit, View,
};

/// The reference scene (rendered once per test binary).
pub struct Scene {
    pub reference: ReferenceScene,
    pub model: Arc<Model>,
    pub view: View,
    /// Perfect keypoint detections: every keypoint in the image; visible ones score 0.95,
    /// hidden ones 0.3 (rejected by the tracker); depth read from the rendered depth.
    pub keypoints: Vec<KeypointDetection>,
}

pub fn scene() -> &'static Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE.get_or_init(|| {
        let reference = ReferenceScene::kuka(&kinematics::testing::robots_dir())
            .unwrap_or_else(|e| panic!("{e}"));
        let frame = reference
            .render_at(&reference.state)
            .unwrap_or_else(|e| panic!("{e}"));
        let view = View::new(
            Arc::new(reference.camera.clone()),
            Arc::new(frame.depth),
            Arc::new(frame.colour),
        );
        let model = Arc::new(reference.model.clone());
        let keypoints = perfect_keypoints(&model, &reference.state, &view);
        Scene {
            reference,
            model,
            view,
            keypoints,
        }
    })
}

/// Detections at the true projections of `state`'s keypoints, with the depth image's readings;
/// hidden keypoints score 0.3 (below the tracker's 0.5 cut).
pub fn perfect_keypoints(model: &Model, state: &[f64], view: &View) -> Vec<KeypointDetection> {
    track_api::testing::perfect_keypoints(model, state, view, 0.3).unwrap_or_else(|e| panic!("{e}"))
}

/// Distributions with all mass in the 60-bin bin holding each value of `centre` (so samples
/// land within 6 degrees of it).
pub fn single_bin_distributions(model: &Model, centre: &[f64]) -> JointDistributions {
    track_api::testing::single_bin_distributions(model, centre, 0.0)
}

pub fn observation(
    frame: usize,
    view: &View,
    keypoints: Vec<KeypointDetection>,
    joints: Option<JointDistributions>,
) -> Observation {
    Observation {
        frame,
        time_s: frame as f64 / 30.0,
        views: vec![view.clone()],
        detections: Some(Arc::new(Detections {
            detector: "perfect test detections".to_string(),
            keypoints: vec![keypoints],
            joint_distributions: joints,
        })),
    }
}

pub fn tracker_init(model: &Arc<Model>, view: &View, seed: u64) -> TrackerInit {
    TrackerInit {
        model: Arc::clone(model),
        cameras: vec![Arc::clone(&view.camera)],
        initial_state: None,
        frame_rate_hz: 30.0,
        seed,
    }
}

/// World distance between the palm link origins of two states (m).
pub fn palm_error_m(model: &Model, a: &[f64], b: &[f64]) -> f64 {
    let palm = model
        .link_id("sdh2_palm_link")
        .unwrap_or_else(|e| panic!("{e}"));
    let pa = model.forward(a).unwrap_or_else(|e| panic!("{e}"));
    let pb = model.forward(b).unwrap_or_else(|e| panic!("{e}"));
    (pa.world_from_link(palm).translation.vector - pb.world_from_link(palm).translation.vector)
        .norm()
}
