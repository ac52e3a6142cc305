//! Kinematic trees for articulated tracking: one in-memory model built from URDF (as ROS
//! description packages ship it) or from DH tables, forward kinematics of every link, point
//! and frame Jacobians (raw-state and tangent-space), the compact spatial Jacobian (world-frame
//! joint twists), joint limits, named state layouts, link shapes, meshes, keypoints, and the
//! pinhole / orthographic camera models the renderer and the trackers share.
//!
//! This room is pure geometry: it knows nothing of scenes, images, trackers or ground truth.
pub mod camera;
pub mod dh;
pub mod dynamics;
pub mod error;
pub mod fk;
pub mod jacobian;
pub mod limits;
pub mod mesh;
pub mod model;
pub mod options;
pub mod pose;
pub mod shape;
pub mod spatial;
pub mod state;
pub mod urdf;

pub use camera::{Camera, CameraError, Intrinsics, Projection};
pub use check::{CheckReport, check_jacobians};
pub use error::{LookupError, ModelError, StateError};
pub use fk::{JointFrame, Poses};
pub use jacobian::{
    FrameJacobian, LinkJacobians, PointJacobian, frame_jacobian_in, point_jacobian_in,
};
pub use model::{
    Joint, JointId, JointLimits, JointType, Keypoint, Link, LinkId, Model, ModelBuilder,
};
pub use options::{LoadOptions, MeshPolicy, PackagePath};
pub use pose::Pose;
pub use shape::{Material, MaterialId, Shape, ShapeKind, TriMesh};
pub use spatial::{SpatialJacobian, TwistColumn};
pub use state::{BaseKind, ParamKind, StateLayout, StateParam, Wrt};

/// Loads a model by file name: `*.urdf` through urdf-rs, `*.dh.toml` (or `*.toml`) as a DH
/// table; every mesh must load (see [`load_model_with`] for other options).
pub fn load_model(path: impl AsRef<std::path::Path>) -> Result<Model, ModelError> {
    load_model_with(path, &LoadOptions::default()).map(|l| l.model)
}

/// A model and what was left out while loading it.
#[derive(Clone, Debug)]
pub struct LoadedModel {
    /// The model.
    pub model: Model,
    /// One message per mesh skipped under [`MeshPolicy::SkipUnusable`], naming the file, the
    /// link and the mesh.
    pub warnings: Vec<String>,
}

/// [`load_model`] with options: where `package://` points, absolute mesh paths, and whether
/// meshes are needed. The options apply to URDF files; a DH table's meshes (relative paths
/// only) are always loaded as written.
pub fn load_model_with(
    path: impl AsRef<std::path::Path>,
    options: &LoadOptions,
) -> Result<LoadedModel, ModelError> {
    let path = path.as_ref();
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if name.ends_with(".urdf") || name.ends_with(".xacro") || name.ends_with(".xml") {
        urdf::load_urdf_with(path, options)
    } else if name.ends_with(".toml") {
        Ok(LoadedModel {
            model: dh::load_dh(path)?,
            warnings: Vec::new(),
        })
    } else {
        Err(ModelError::UnknownFormat {
            path: path.to_path_buf(),
        })
    }
}
pub mod check;
#[cfg(feature = "testing")]
pub mod testing;
