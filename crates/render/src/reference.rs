//! The reference scene of the renderer's benchmarks, tests and examples: the KUKA LWR4 + SDH2
//! arm (robots/kuka_lwr4_sdh2.urdf) about 1 m in front of a 640 x 480 camera with a 60 degree
//! horizontal field of view, standing on a textured table, next to a box and a cylinder, lit by
//! one shadow-casting light from above plus ambient.
//!
//! It exists so that the figures in reports ("frames per second of the KUKA scene") always
//! refer to the same scene; the scene crate builds its own scenes from scenario files.

use crate::body::BodyMeshes;
use crate::mesh::{Tessellation, tessellate};
use crate::raster::{Frame, RenderOptions, Renderer};
use crate::scene::{
    Background, DirectionalLight, Instance, Lighting, SceneGeometry, Surface, Texture, object_label,
};
use kinematics::{Camera, Intrinsics, Model, ModelError, Pose, Projection, ShapeKind, StateError};
use nalgebra::{Point3, Vector3};
use std::path::Path;
use std::sync::Arc;

/// Why the reference scene could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// The robot model did not load.
    #[error("reference scene: {0}")]
    Model(#[from] ModelError),
    /// The camera was refused.
    #[error("reference scene: {0}")]
    Camera(#[from] kinematics::CameraError),
}

/// The reference KUKA scene.
#[derive(Clone, Debug)]
pub struct ReferenceScene {
    /// The robot model.
    pub model: Model,
    /// Its tessellated visual shapes.
    pub body: BodyMeshes,
    /// Table, box and cylinder (labels `OBJECT_LABEL_BASE + 0, 1, 2`).
    pub objects: Vec<Instance>,
    /// The camera.
    pub camera: Camera,
    /// The lights.
    pub lighting: Lighting,
    /// A bent arm configuration in which every link is in view.
    pub state: Vec<f64>,
}

impl ReferenceScene {
    /// Loads `kuka_lwr4_sdh2.urdf` from `robots_dir` and builds the scene.
    pub fn kuka(robots_dir: &Path) -> Result<Self, ReferenceError> {
        let model = kinematics::load_model(robots_dir.join("kuka_lwr4_sdh2.urdf"))?;
        let quality = Tessellation::default();
        let body = BodyMeshes::new(&model, &quality);
        let mut state = model.layout().neutral();
        for (i, value) in [0.4, 0.6, 0.0, -1.1, 0.3, 0.8, 0.0].into_iter().enumerate() {
            if let Some(q) = state.get_mut(i) {
                *q = value;
            }
        }
        let object =
            |kind: ShapeKind, at: [f64; 3], surface: Surface, casts: bool, k: usize| Instance {
                label: object_label(k),
                mesh: Arc::new(tessellate(&kind, &quality)),
                world_from_mesh: kinematics::pose::translation(Vector3::from(at)),
                surface,
                casts_shadows: casts,
            };
        let objects = vec![
            object(
                ShapeKind::Box {
                    half_extents: Vector3::new(1.0, 1.0, 0.01),
                },
                [0.2, 0.0, -0.01],
                Surface::textured(Arc::new(Texture::wood(0.02, 7))),
                false,
                0,
            ),
            object(
                ShapeKind::Box {
                    half_extents: Vector3::new(0.06, 0.05, 0.05),
                },
                [0.45, -0.25, 0.05],
                Surface::plain([0.1, 0.3, 0.6]),
                true,
                1,
            ),
            object(
                ShapeKind::Cylinder {
                    radius: 0.04,
                    length: 0.2,
                },
                [0.5, 0.25, 0.1],
                Surface::plain([0.6, 0.55, 0.1]),
                true,
                2,
            ),
        ];
        let camera = Camera::look_at(
            "reference",
            Intrinsics::from_fov(640, 480, 60.0),
            Projection::Pinhole,
            Point3::new(1.25, 0.35, 0.75),
            Point3::new(0.2, 0.0, 0.45),
            Vector3::z(),
        )?;
        let lighting = Lighting {
            lights: vec![DirectionalLight {
                direction_world: Vector3::new(-0.3, -0.4, -1.0),
                intensity: 0.8,
                colour: [1.0; 3],
                shadows: true,
            }],
            ambient: 0.2,
        };
        Ok(Self {
            model,
            body,
            objects,
            camera,
            lighting,
            state,
        })
    }

    /// The body's instances at raw state `q`, appended to `out`.
    pub fn body_instances(&self, q: &[f64], out: &mut Vec<Instance>) -> Result<(), StateError> {
        let poses = self.model.forward(q)?;
        self.body.instances(&self.model, &poses, out);
        Ok(())
    }

    /// The full scene (body and objects) at raw state `q`.
    pub fn scene_at(&self, q: &[f64]) -> Result<SceneGeometry, StateError> {
        let mut instances = Vec::new();
        self.body_instances(q, &mut instances)?;
        instances.extend(self.objects.iter().cloned());
        Ok(SceneGeometry {
            instances,
            background: Background::Texture(Arc::new(Texture::noise(
                0.3,
                [[0.35, 0.38, 0.42], [0.6, 0.62, 0.65]],
                11,
            ))),
        })
    }

    /// Every output (depth, colour, labels, normals) of the full scene at raw state `q`, from a
    /// fresh renderer at the camera's resolution: for tests, examples and benches that need
    /// one observed frame (a loop should keep its own [`Renderer`]).
    pub fn render_at(&self, q: &[f64]) -> Result<Frame, StateError> {
        let geometry = self.scene_at(q)?;
        let (w, h) = self.camera.size();
        let mut renderer = Renderer::new(w as usize, h as usize);
        Ok(renderer
            .render(&self.camera, &geometry, &self.lighting, &RenderOptions::ALL)
            .clone())
    }

    /// The world pose of the camera (for moving it in tests).
    pub fn camera_pose(&self) -> &Pose {
        self.camera.world_from_camera()
    }
}
