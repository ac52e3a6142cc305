//! Forward kinematics: `world_from_link` for every link, and the joint frames Jacobians need.
//!
//! One pass over the joints (parents first). The result, [`Poses`], also keeps each joint's
//! world axis and origin and the base's rate axes so that any number of point and frame
//! Jacobians can then be formed without recomputing transforms.

use crate::error::StateError;
use crate::model::{JointType, LinkId, Model};
use crate::pose::{Pose, pose_from_parts, quaternion_rate_matrix, rotation_about};
use crate::state::BaseKind;
use nalgebra::{Matrix3x4, Point3, Rotation3, Translation3, Vector3};

/// A joint's axis and origin in world coordinates (after its parent moved, before its own
/// motion: the axis is the same before and after).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointFrame {
    /// Unit axis, world coordinates.
    pub axis: Vector3<f64>,
    /// A point on the axis (the joint frame origin), world coordinates.
    pub origin: Vector3<f64>,
}

/// The base placement and the derivatives of its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BaseFrame {
    /// Origin of the root link (point about which base rotations act), world.
    pub origin: Vector3<f64>,
    /// Floating: `2 E(q/|q|) / |q|` — column j is d(omega)/d(q_j) for the raw components.
    pub quaternion_rates: Matrix3x4<f64>,
    /// Planar: the plane's x, y and normal axes in world coordinates (columns).
    pub plane_axes: nalgebra::Matrix3<f64>,
}

/// The result of forward kinematics at one state.
#[derive(Clone, Debug, PartialEq)]
pub struct Poses {
    pub(crate) world_from_link: Vec<Pose>,
    pub(crate) joint_frames: Vec<JointFrame>,
    pub(crate) base: BaseFrame,
}

impl Poses {
    /// Poses with room for `model` (all identities).
    pub fn for_model(model: &Model) -> Self {
        Self {
            world_from_link: vec![Pose::identity(); model.links.len()],
            joint_frames: vec![JointFrame::default(); model.joints.len()],
            base: BaseFrame {
                origin: Vector3::zeros(),
                quaternion_rates: Matrix3x4::zeros(),
                plane_axes: nalgebra::Matrix3::identity(),
            },
        }
    }

    /// world_from_link of `link`.
    #[inline]
    pub fn world_from_link(&self, link: LinkId) -> &Pose {
        &self.world_from_link[link.0]
    }

    /// Every link's pose, in link order.
    pub fn all(&self) -> &[Pose] {
        &self.world_from_link
    }

    /// The world axis and origin of a joint.
    pub fn joint_frame(&self, joint: crate::model::JointId) -> &JointFrame {
        &self.joint_frames[joint.0]
    }

    /// A point given in `link`'s frame, in world coordinates.
    #[inline]
    pub fn point_in_world(&self, link: LinkId, point_in_link: &Point3<f64>) -> Point3<f64> {
        self.world_from_link[link.0] * point_in_link
    }
}

impl Model {
    /// Forward kinematics at raw state `q` (validated: length, finiteness, quaternion).
    pub fn forward(&self, q: &[f64]) -> Result<Poses, StateError> {
        let mut poses = Poses::for_model(self);
        self.forward_into(q, &mut poses)?;
        Ok(poses)
    }

    /// Forward kinematics into an existing [`Poses`] (no allocation).
    pub fn forward_into(&self, q: &[f64], poses: &mut Poses) -> Result<(), StateError> {
        self.layout.validate(q)?;
        debug_assert_eq!(poses.world_from_link.len(), self.links.len());
        poses.world_from_link[0] = self.root_pose(q, &mut poses.base);
        for (k, joint) in self.joints.iter().enumerate() {
            let world_from_parent = poses.world_from_link[joint.parent.0];
            let world_from_joint = world_from_parent * joint.parent_from_joint;
            let axis_world = world_from_joint.rotation * joint.axis.into_inner();
            poses.joint_frames[k] = JointFrame {
                axis: axis_world,
                origin: world_from_joint.translation.vector,
            };
            let value = self.drives[k].map_or(0.0, |d| d.multiplier * q[d.param] + d.offset);
            let moved = match joint.joint_type {
                JointType::Fixed => world_from_joint,
                JointType::Revolute | JointType::Continuous => {
                    world_from_joint
                        * Pose::from_parts(
                            Translation3::identity(),
                            rotation_about(&joint.axis, value),
                        )
                }
                JointType::Prismatic => {
                    world_from_joint
                        * Pose::from_parts(
                            Translation3::from(joint.axis.into_inner() * value),
                            Rotation3::identity(),
                        )
                }
            };
            poses.world_from_link[joint.child.0] = moved * joint.joint_from_child;
        }
        Ok(())
    }

    /// world_from_root and the base's derivative data.
    fn root_pose(&self, q: &[f64], base: &mut BaseFrame) -> Pose {
        let pose = match self.base {
            BaseKind::Fixed => self.world_from_base,
            BaseKind::Planar => {
                let local = pose_from_parts(
                    Vector3::new(q[0], q[1], 0.0),
                    rotation_about(&Vector3::z_axis(), q[2]),
                );
                base.plane_axes = *self.world_from_base.rotation.matrix();
                self.world_from_base * local
            }
            BaseKind::Floating => {
                let wxyz = [q[3], q[4], q[5], q[6]];
                let norm = wxyz.iter().map(|v| v * v).sum::<f64>().sqrt();
                let unit = wxyz.map(|v| v / norm);
                base.quaternion_rates = quaternion_rate_matrix(unit) * (2.0 / norm);
                let rotation =
                    crate::pose::rotation_from_quaternion(unit).unwrap_or_else(Rotation3::identity);
                pose_from_parts(Vector3::new(q[0], q[1], q[2]), rotation)
            }
        };
        base.origin = pose.translation.vector;
        pose
    }
}
