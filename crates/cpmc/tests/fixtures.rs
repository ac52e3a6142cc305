//! A rendered seated user (subject s1's body, arms bent with the hands in front) seen by an
//! RGB-D camera 1.2 m away, for the conformance kit and the tracking smoke test. The body
//! stands alone in front of an empty background (no depth return behind it).

use kinematics::{Camera, Intrinsics, Model, Projection};
use nalgebra::{Point3, Vector3};
use render::{
    Background, BodyMeshes, DirectionalLight, Lighting, RenderOptions, Renderer, SceneGeometry,
    Tessellation,
};
use std::sync::{Arc, OnceLock};
use track_api::{Observation, TrackerInit, View};

/// The shared fixture.
pub struct Seated {
    pub model: Arc<Model>,
    pub camera: Arc<Camera>,
    pub frames: Vec<Observation>,
}

/// A pose with both forearms forward, the hands `spread` radians apart (shoulder abduction).
fn pose(model: &Model, spread: f64) -> Vec<f64> {
    let mut q = model.layout().neutral();
    let mut set = |name: &str, v: f64| {
        if let Some(i) = model.layout().index_of(name) {
            q[i] = v;
        }
    };
    for side in ["left", "right"] {
        set(&format!("{side}_shoulder_flex"), 0.3);
        set(&format!("{side}_shoulder_abd"), spread);
        set(&format!("{side}_elbow"), 1.5);
        set(&format!("{side}_finger_flex"), 0.4);
    }
    q
}

/// Renders frame `k` (the hands part slowly).
fn render(model: &Model, body: &BodyMeshes, camera: &Camera, k: usize) -> View {
    let poses = model
        .forward(&pose(model, 0.15 + 0.01 * k as f64))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut instances = Vec::new();
    body.instances(model, &poses, &mut instances);
    let geometry = SceneGeometry {
        instances,
        background: Background::Colour([0.3, 0.32, 0.35]),
    };
    let lighting = Lighting {
        lights: vec![DirectionalLight {
            direction_world: Vector3::new(-0.5, 0.2, -1.0),
            intensity: 0.85,
            colour: [1.0; 3],
            shadows: true,
        }],
        ambient: 0.25,
    };
    let (w, h) = camera.size();
    let mut renderer = Renderer::new(w as usize, h as usize);
    let frame = renderer
        .render(camera, &geometry, &lighting, &RenderOptions::ALL)
        .clone();
    View::new(
        Arc::new(camera.clone()),
        Arc::new(frame.depth),
        Arc::new(frame.colour),
    )
}

pub fn seated() -> &'static Seated {
    static SEATED: OnceLock<Seated> = OnceLock::new();
    SEATED.get_or_init(|| {
        let model = kinematics::testing::shipped_model("seated_user_s1.urdf");
        let camera = Camera::look_at(
            "kinect",
            Intrinsics::from_fov(320, 240, 58.0),
            Projection::Pinhole,
            Point3::new(1.2, 0.0, 0.47),
            Point3::new(0.0, 0.0, 0.47),
            Vector3::z(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let body = BodyMeshes::new(&model, &Tessellation::default());
        let frames = (0..4)
            .map(|k| Observation {
                frame: k,
                time_s: k as f64 / 30.0,
                views: vec![render(&model, &body, &camera, k)],
                detections: None,
            })
            .collect();
        Seated {
            model,
            camera: Arc::new(camera),
            frames,
        }
    })
}

pub fn init(seed: u64) -> TrackerInit {
    let s = seated();
    TrackerInit {
        model: Arc::clone(&s.model),
        cameras: vec![Arc::clone(&s.camera)],
        initial_state: None,
        frame_rate_hz: 30.0,
        seed,
    }
}
