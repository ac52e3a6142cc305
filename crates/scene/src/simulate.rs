//! Ground truth of a scenario over time: the body's motion through forward kinematics and
//! the objects' motion through [`crate::physics`].

use crate::error::ScenarioError;
use crate::scenario::Scenario;
use crate::truth::{FrameTruth, SceneSequence};

/// Simulates every frame of `scenario`: the body's state, link poses and keypoints from the
/// motion, object poses from their paths and the physics. Deterministic; no camera data yet
/// (see [`crate::render_sequence`]).
pub fn simulate(scenario: &Scenario) -> Result<SceneSequence, ScenarioError> {
    let model = &scenario.model;
    let object_poses = crate::physics::object_poses(scenario)?;
    let mut frames = Vec::with_capacity(scenario.frames);
    for (frame, world_from_object) in object_poses.into_iter().enumerate() {
        let time_s = scenario.time_of(frame);
        let state = scenario.motion.state_at(time_s);
        let poses = model.forward(&state).map_err(|e| ScenarioError::Motion {
            file: scenario.path.clone(),
            frame,
            message: e.to_string(),
        })?;
        let keypoints_world = model
            .keypoints()
            .iter()
            .map(|k| poses.point_in_world(k.link, &k.point_in_link))
            .collect();
        frames.push(FrameTruth {
            frame,
            time_s,
            state,
            world_from_link: poses.all().to_vec(),
            world_from_object,
            keypoints_world,
            cameras: Vec::new(),
        });
    }
    Ok(SceneSequence {
        scenario: scenario.name.clone(),
        frame_rate_hz: scenario.frame_rate_hz,
        seed: scenario.seed,
        state_names: model
            .layout()
            .params()
            .iter()
            .map(|p| p.name.clone())
            .collect(),
        link_names: model.links().iter().map(|l| l.name.clone()).collect(),
        keypoint_names: model.keypoints().iter().map(|k| k.name.clone()).collect(),
        object_names: scenario.objects.iter().map(|o| o.name.clone()).collect(),
        camera_names: scenario
            .cameras
            .iter()
            .map(|c| c.camera.name().to_string())
            .collect(),
        frames,
    })
}
