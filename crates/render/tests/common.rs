//! Fixtures shared by the test modules.

use kinematics::{Camera, Intrinsics, Pose, Projection, ShapeKind};
use nalgebra::{Point3, Vector3};
use render::mesh::{Tessellation, tessellate};
use render::scene::{Instance, Surface};
use render::{Background, SceneGeometry};
use std::path::PathBuf;
use std::sync::Arc;

/// The robots/ folder of the workspace.
pub fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

/// A pinhole camera of the given size and horizontal field of view at the world origin with
/// the OpenCV axes (camera frame = world frame).
pub fn origin_camera(width: u32, height: u32, fov_deg: f64) -> Camera {
    Camera::new(
        "test",
        Intrinsics::from_fov(width, height, fov_deg),
        Projection::Pinhole,
        Pose::identity(),
    )
    .expect("valid camera")
}

/// A camera at `eye` looking at `target` with world z up.
pub fn looking(width: u32, height: u32, eye: Point3<f64>, target: Point3<f64>) -> Camera {
    Camera::look_at(
        "test",
        Intrinsics::from_fov(width, height, 60.0),
        Projection::Pinhole,
        eye,
        target,
        Vector3::z(),
    )
    .expect("valid camera")
}

/// An untextured instance of a primitive.
pub fn instance(kind: &ShapeKind, world_from_mesh: Pose, label: u16, albedo: [f32; 3]) -> Instance {
    Instance {
        label,
        mesh: Arc::new(tessellate(kind, &Tessellation::default())),
        world_from_mesh,
        surface: Surface::plain(albedo),
        casts_shadows: true,
    }
}

/// An axis-aligned box centred at `centre` with half sizes `half` (walls are thin boxes).
pub fn slab(centre: [f64; 3], half: [f64; 3], label: u16) -> Instance {
    instance(
        &ShapeKind::Box {
            half_extents: Vector3::from(half),
        },
        kinematics::pose::translation(Vector3::from(centre)),
        label,
        [0.5; 3],
    )
}

/// A scene of the given instances on a black background.
pub fn scene(instances: Vec<Instance>) -> SceneGeometry {
    SceneGeometry {
        instances,
        background: Background::Colour([0.0; 3]),
    }
}
