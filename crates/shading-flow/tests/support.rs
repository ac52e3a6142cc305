//! The hand20 scene of the scenarios (fingers up, back of the hand to the camera, one
//! 320 x 240 camera 45 cm away), rendered with the DigitEyes test rig.

use digiteyes::synthetic::SyntheticRig;
use kinematics::testing::shipped_model;
use kinematics::{Camera, Intrinsics, Model, Projection};
use nalgebra::{Point3, Vector3};
use render::{DirectionalLight, Lighting};
use std::sync::Arc;

pub fn hand() -> Arc<Model> {
    shipped_model("hand20.dh.toml")
}

/// The scenarios' start: palm at (0, 0, 0.33) with fingers up, fingers slightly flexed.
pub fn start(model: &Model) -> Vec<f64> {
    let mut q = model.layout().neutral();
    q[..7].copy_from_slice(&[0.0, 0.0, 0.33, 0.5, 0.5, -0.5, 0.5]);
    for name in ["index_j2", "middle_j2", "ring_j2", "little_j2", "thumb_j2"] {
        if let Some(i) = model.layout().index_of(name) {
            q[i] = 5f64.to_radians();
        }
    }
    q
}

pub fn camera() -> Arc<Camera> {
    Arc::new(
        Camera::look_at(
            "front",
            Intrinsics::from_fov(320, 240, 50.0),
            Projection::Pinhole,
            Point3::new(0.0, -0.45, 0.42),
            Point3::new(0.0, 0.0, 0.40),
            Vector3::z(),
        )
        .unwrap_or_else(|e| panic!("{e}")),
    )
}

/// The scenarios' top light (or ambient light only).
pub fn lighting(directional: bool) -> Lighting {
    Lighting {
        lights: if directional {
            vec![DirectionalLight {
                direction_world: Vector3::new(0.0, 1.0, -0.5),
                intensity: 0.9,
                colour: [1.0; 3],
                shadows: true,
            }]
        } else {
            Vec::new()
        },
        ambient: if directional { 0.2 } else { 1.0 },
    }
}

pub fn rig(directional: bool) -> SyntheticRig {
    let mut rig = SyntheticRig::new(hand(), vec![camera()]);
    rig.lighting = lighting(directional);
    rig
}
