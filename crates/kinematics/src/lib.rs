//! Kinematic trees for articulated tracking: one in-memory model built from URDF or from DH
//! tables, forward kinematics of every link, point and frame Jacobians (raw-state and
//! tangent-space), joint limits, named state layouts, link shapes, keypoints, and the pinhole /
//! orthographic camera models the renderer and the trackers share.
//!
//! This room is pure geometry: it knows nothing of scenes, images, trackers or ground truth.
pub mod camera;
pub mod dh;
pub mod error;
pub mod fk;
pub mod jacobian;
pub mod mesh;
pub mod model;
pub mod pose;
pub mod shape;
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
pub use pose::Pose;
pub use shape::{Material, MaterialId, Shape, ShapeKind, TriMesh};
pub use state::{BaseKind, ParamKind, StateLayout, StateParam, Wrt};

/// Loads a model by file name: `*.urdf` through urdf-rs, `*.dh.toml` (or `*.toml`) as a DH
/// table.
pub fn load_model(path: impl AsRef<std::path::Path>) -> Result<Model, ModelError> {
    let path = path.as_ref();
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if name.ends_with(".urdf") || name.ends_with(".xacro") || name.ends_with(".xml") {
        urdf::load_urdf(path)
    } else if name.ends_with(".toml") {
        dh::load_dh(path)
    } else {
        Err(ModelError::UnknownFormat {
            path: path.to_path_buf(),
        })
    }
}
pub mod check;
#[cfg(feature = "testing")]
pub mod testing;
