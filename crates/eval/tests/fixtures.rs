//! Shared fixtures: robot models from robots/, cameras around them, and truth built from
//! states by forward kinematics (so that a perfect estimate is exact).

use eval::truth::{DepthNoise, KeypointPx, ObservationNoise, SequenceTruth, TruthFrame};
use kinematics::{Camera, Intrinsics, Model, Projection};
use nalgebra::{Point3, Vector3};
use std::path::PathBuf;
use std::sync::Arc;

pub fn model(file: &str) -> Arc<Model> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(file);
    match kinematics::load_model(&path) {
        Ok(m) => Arc::new(m),
        Err(e) => panic!("cannot load {}: {e}", path.display()),
    }
}

/// A 640 x 480 pinhole camera at `eye` looking at `target`.
pub fn camera(name: &str, eye: [f64; 3], target: [f64; 3]) -> Arc<Camera> {
    let up = if eye[0].abs() + eye[1].abs() < 1e-9 {
        Vector3::y()
    } else {
        Vector3::z()
    };
    match Camera::look_at(
        name,
        Intrinsics::from_fov(640, 480, 60.0),
        Projection::Pinhole,
        Point3::from(eye),
        Point3::from(target),
        up,
    ) {
        Ok(c) => Arc::new(c),
        Err(e) => panic!("bad camera: {e}"),
    }
}

/// The truth of one frame at `state`: every keypoint visible where it projects into the image.
pub fn truth_frame(
    model: &Model,
    cameras: &[Arc<Camera>],
    state: &[f64],
    occluded: f64,
) -> TruthFrame {
    let poses = match model.forward(state) {
        Ok(p) => p,
        Err(e) => panic!("bad state: {e}"),
    };
    let keypoints_world: Vec<Point3<f64>> = model
        .keypoints()
        .iter()
        .map(|k| poses.point_in_world(k.link, &k.point_in_link))
        .collect();
    let keypoints_px = cameras
        .iter()
        .map(|c| {
            keypoints_world
                .iter()
                .map(|p| {
                    let px = c.project(p);
                    KeypointPx {
                        pixel: px.map(|q| [q.x, q.y]),
                        visible: px.is_some_and(|q| c.in_image(&q)),
                    }
                })
                .collect()
        })
        .collect();
    TruthFrame {
        time_s: 0.0,
        state: state.to_vec(),
        world_from_link: poses.all().to_vec(),
        keypoints_world,
        keypoints_px,
        body_occluded_fraction: occluded,
        targets: Vec::new(),
    }
}

/// A sequence over `states` at 30 Hz with the given occluded fractions.
pub fn sequence(
    model: Arc<Model>,
    cameras: Vec<Arc<Camera>>,
    states: &[Vec<f64>],
    occluded: &[f64],
    palm: &str,
    forearm: Option<&str>,
    noise: ObservationNoise,
) -> SequenceTruth {
    let frames = states
        .iter()
        .zip(occluded)
        .enumerate()
        .map(|(i, (s, o))| {
            let mut f = truth_frame(&model, &cameras, s, *o);
            f.time_s = i as f64 / 30.0;
            f
        })
        .collect();
    let link = |name: &str| model.link_id(name).ok();
    SequenceTruth {
        palm_link: link(palm),
        forearm_link: forearm.and_then(link),
        model: model.clone(),
        cameras,
        frame_rate_hz: 30.0,
        frames,
        noise,
    }
}

/// Keypoints at 1.5 px, Kinect-like depth on every camera.
pub fn kinect_noise(cameras: usize) -> ObservationNoise {
    ObservationNoise {
        keypoint_sigma_px: Some(1.5),
        depth: vec![DepthNoise::KINECT_V1; cameras],
    }
}

/// The KUKA arm with two cameras 2 m away.
pub fn kuka_cameras() -> Vec<Arc<Camera>> {
    vec![
        camera("front", [2.0, 0.3, 0.8], [0.0, 0.0, 0.6]),
        camera("side", [0.4, 2.0, 1.0], [0.0, 0.0, 0.6]),
    ]
}

/// The 27-DOF hand at 0.6 m from two cameras, palm at the origin.
pub fn hand_cameras() -> Vec<Arc<Camera>> {
    vec![
        camera("top", [0.0, 0.0, 0.6], [0.0, 0.0, 0.0]),
        camera("oblique", [0.4, 0.3, 0.4], [0.0, 0.0, 0.0]),
    ]
}

/// A random in-limit state of `model` from a seed; floating bases are placed near the origin.
pub fn random_state(model: &Model, seed: u64) -> Vec<f64> {
    let mut rng = seeded::Stream::new(seed, "eval-fixture-state");
    let mut q = model.layout().sample(&mut rng);
    if model.base() == kinematics::BaseKind::Floating {
        for v in &mut q[0..3] {
            *v *= 0.1;
        }
    }
    q
}
