//! artrack's CPU renderer: what a depth + colour camera sees of an articulated body and its
//! scene, fast enough for trackers to render their own hypotheses.
//!
//! * [`mesh`]: tessellation of every `kinematics::ShapeKind` into a [`mesh::RenderMesh`].
//! * [`scene`]: instances, surfaces and textures, lights, background, label convention.
//! * [`body`]: a model's tessellated visual shapes and their per-frame instances.
//! * [`raster`]: the tiled z-buffer rasteriser: z-depth, colour with shadows, labels, normals;
//!   [`ShadowCaster`], the same shadow maps queried at world points.
//! * [`stats`]: label pixel counts, occlusion ratios, keypoint projections and visibility.
//! * [`sensor`]: seeded sensor models (perfect, Kinect-v1-like depth, colour noise).
//! * [`overlay`]: wireframes, contours and markers over a colour frame (tiny-skia).
//! * [`gltf_export`]: the scene as binary glTF 2.0.
//!
//! This room draws what it is given: it knows nothing of scenario files, trajectories,
//! physics or trackers (the scene crate builds [`scene::SceneGeometry`] values and calls in).

pub mod body;
pub mod colour;
pub mod gltf_export;
pub mod mesh;
mod noise;
pub mod overlay;
pub mod raster;
pub mod reference;
pub mod scene;
pub mod sensor;
pub mod stats;

pub use body::BodyMeshes;
pub use mesh::{RenderMesh, Tessellation, tessellate};
pub use raster::{Frame, RenderOptions, Renderer, ShadowCaster};
pub use scene::{
    BACKGROUND_LABEL, Background, DirectionalLight, Instance, LINK_LABEL_BASE, Lighting,
    OBJECT_LABEL_BASE, SceneGeometry, Surface, Texture,
};
pub use sensor::{ColourSensor, DepthSensor, KinectV1Params, apply_colour, apply_depth};
pub use stats::{KeypointView, NEAR_LIMIT_M, in_view, keypoint_views, label_counts};
