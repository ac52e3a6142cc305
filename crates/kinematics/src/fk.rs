//! Forward kinematics: `world_from_link` for every link, and the joint frames Jacobians need.
//!
//! One pass over the joints (parents first). The result, [`Poses`], also keeps each joint's
//! world axis and origin and the base's rate axes so that any number of point and frame
//! Jacobians can then be formed without recomputing transforms.
//!
//! Speed: FK is the inner loop of every tracker and of the Pinocchio peer benchmark
//! (`benches/peers.rs`, results/kinematics-peers.md), so the pass is hand-written rather than
//! a chain of generic `Isometry3` products, each choice measured there:
//! - joints whose axis is a coordinate axis (every DH joint, most URDF joints) rotate the
//!   parent's rotation matrix by updating two of its columns, and identity origins and tails
//!   are skipped; fixed transforms are stored by what they need (identity, translation along
//!   one axis, rotation about one axis, general);
//! - every column is read and written at a constant slot (a `match` on the axis, never an
//!   index computed at run time): a run-time column index makes the compiler keep the whole
//!   matrix in memory, and the mixed-width stores and loads that follow stall on store
//!   forwarding (removing that, with the column updates always inlined, cut the time of
//!   LWR4's FK by about 30% on an AMD EPYC);
//! - the joint values and the sines and cosines of their angles are computed first, for all
//!   joints ([`Poses`] keeps them, so there is no allocation), because they depend on the state
//!   only: the processor then overlaps these polynomials instead of waiting for each inside
//!   the chain of dependent rotation updates.
//!
//! None of this changes a bit of the results: the same IEEE operations run in the same order
//! (no fused multiply-add, nothing that depends on CPU features); `examples/fk_digest.rs`
//! hashes the bits of FK and every Jacobian form so that a change can be checked.

use crate::error::StateError;
use crate::model::{Joint, JointType, LinkId, Model};
use crate::pose::{
    Pose, pose_from_parts, quaternion_rate_matrix, rotation_about, rotation_about_sin_cos, sin_cos,
};
use crate::state::BaseKind;
use nalgebra::{Matrix3, Matrix3x4, Point3, Rotation3, Translation3, Unit, Vector3};

/// A joint's axis and origin in world coordinates (after its parent moved, before its own
/// motion: the axis is the same before and after).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointFrame {
    /// Unit axis, world coordinates.
    pub axis: Vector3<f64>,
    /// A point on the axis (the joint frame origin), world coordinates.
    pub origin: Vector3<f64>,
}

/// How a joint moves its child, precomputed when the model is built.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Motion {
    kind: MotionKind,
    /// `parent_from_joint`.
    pre: Fixed,
    /// `joint_from_child`.
    tail: Fixed,
}

/// A fixed transform, stored by what it needs to compute (DH rows and URDF origins are
/// often pure translations or the identity).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Fixed {
    Identity,
    Translation(Offset),
    /// A translation followed by a rotation about coordinate axis `axis` (DH's `Rx(alpha)`).
    AxisRotation {
        translation: Offset,
        axis: usize,
        sin: f64,
        cos: f64,
    },
    General(Pose),
}

/// The coordinate axis a rotation turns about, with the angle's sine and cosine.
fn coordinate_axis_rotation(m: &Matrix3<f64>) -> Option<(usize, f64, f64)> {
    (0..3).find_map(|k| {
        let (i, j) = cyclic_pair(k);
        let e = Vector3::ith(k, 1.0);
        let fixed = m.column(k).into_owned() == e && m.row(k).transpose() == e;
        // R_k(a) has [cos, sin] in column i at rows (i, j).
        (fixed && m[(i, i)] == m[(j, j)] && m[(i, j)] == -m[(j, i)])
            .then(|| (k, m[(j, i)], m[(i, i)]))
    })
}

/// The two axes a rotation about axis `k` mixes, in cyclic order.
#[inline(always)]
fn cyclic_pair(k: usize) -> (usize, usize) {
    match k {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    }
}

impl Fixed {
    fn of(p: &Pose) -> Self {
        let r = p.rotation.matrix();
        let t = p.translation.vector;
        if *r == Matrix3::identity() {
            return if t == Vector3::zeros() {
                Fixed::Identity
            } else {
                Fixed::Translation(Offset::of(&t))
            };
        }
        match coordinate_axis_rotation(r) {
            Some((axis, sin, cos)) => Fixed::AxisRotation {
                translation: Offset::of(&t),
                axis,
                sin,
                cos,
            },
            None => Fixed::General(*p),
        }
    }

    /// `(rotation, translation) * self`, in place.
    #[inline(always)]
    fn apply(&self, rotation: &mut Matrix3<f64>, translation: &mut Vector3<f64>) {
        match self {
            Fixed::Identity => {}
            Fixed::Translation(t) => t.apply(rotation, translation),
            Fixed::AxisRotation {
                translation: t,
                axis,
                sin,
                cos,
            } => {
                t.apply(rotation, translation);
                rotate_columns_by(rotation, *axis, *sin, *cos);
            }
            Fixed::General(p) => {
                *translation += *rotation * p.translation.vector;
                *rotation *= p.rotation.matrix();
            }
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum MotionKind {
    Fixed,
    /// Rotation about coordinate axis `axis` (0, 1, 2) of the joint frame, angle times `sign`.
    RotateAxis {
        axis: usize,
        sign: f64,
    },
    /// Rotation about a general unit axis.
    Rotate(Unit<Vector3<f64>>),
    /// Translation along a unit axis.
    Translate(Vector3<f64>),
}

impl Motion {
    pub(crate) fn of(joint: &Joint) -> Self {
        let a = joint.axis.into_inner();
        let kind = match joint.joint_type {
            JointType::Fixed => MotionKind::Fixed,
            JointType::Prismatic => MotionKind::Translate(a),
            JointType::Revolute | JointType::Continuous => {
                match (0..3)
                    .find(|&k| a[k].abs() == 1.0 && a.iter().filter(|v| **v == 0.0).count() == 2)
                {
                    Some(k) => MotionKind::RotateAxis {
                        axis: k,
                        sign: a[k],
                    },
                    None => MotionKind::Rotate(joint.axis),
                }
            }
        };
        Self {
            kind,
            pre: Fixed::of(&joint.parent_from_joint),
            tail: Fixed::of(&joint.joint_from_child),
        }
    }
}

/// Column `axis` of `m`, read from a constant slot: indexing the column at run time would
/// make the compiler keep the matrix in memory instead of registers for the whole FK step.
#[inline(always)]
fn axis_column(m: &Matrix3<f64>, axis: usize) -> Vector3<f64> {
    match axis {
        0 => m.fixed_view::<3, 1>(0, 0).into_owned(),
        1 => m.fixed_view::<3, 1>(0, 1).into_owned(),
        _ => m.fixed_view::<3, 1>(0, 2).into_owned(),
    }
}

/// Right-multiplies `m` by the rotation about coordinate axis `axis` with sine `s`, cosine `c`.
/// `R_k` mixes the two columns other than `k`, its cyclic successors `(i, j)`; the dispatch
/// makes them constants, so the update is six multiply-adds on fixed slots.
#[inline(always)]
fn rotate_columns_by(m: &mut Matrix3<f64>, axis: usize, s: f64, c: f64) {
    match axis {
        0 => mix_columns::<1, 2>(m, s, c),
        1 => mix_columns::<2, 0>(m, s, c),
        _ => mix_columns::<0, 1>(m, s, c),
    }
}

/// Columns `(I, J)` of `m` become `(c I + s J, c J - s I)`.
#[inline(always)]
fn mix_columns<const I: usize, const J: usize>(m: &mut Matrix3<f64>, s: f64, c: f64) {
    let (ci, cj) = (
        m.fixed_view::<3, 1>(0, I).into_owned(),
        m.fixed_view::<3, 1>(0, J).into_owned(),
    );
    m.fixed_view_mut::<3, 1>(0, I).copy_from(&(ci * c + cj * s));
    m.fixed_view_mut::<3, 1>(0, J).copy_from(&(cj * c - ci * s));
}

/// A joint's value and, for a rotating joint, the sine and cosine of its angle (of `sign *
/// value` about a signed coordinate axis).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct JointTrig {
    value: f64,
    sin: f64,
    cos: f64,
}

/// A fixed translation, stored by what it needs (DH offsets and URDF origins often lie along
/// one coordinate axis of the frame they are given in).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Offset {
    Zero,
    /// `value` along coordinate axis `axis`.
    Along {
        axis: usize,
        value: f64,
    },
    General(Vector3<f64>),
}

impl Offset {
    fn of(t: &Vector3<f64>) -> Self {
        let nonzero: Vec<usize> = (0..3).filter(|&k| t[k] != 0.0).collect();
        match nonzero.as_slice() {
            [] => Offset::Zero,
            [k] => Offset::Along {
                axis: *k,
                value: t[*k],
            },
            _ => Offset::General(*t),
        }
    }

    /// `translation += rotation * self`.
    #[inline(always)]
    fn apply(&self, rotation: &Matrix3<f64>, translation: &mut Vector3<f64>) {
        match *self {
            Offset::Zero => {}
            Offset::Along { axis, value } => match axis {
                0 => *translation += rotation.fixed_view::<3, 1>(0, 0) * value,
                1 => *translation += rotation.fixed_view::<3, 1>(0, 1) * value,
                _ => *translation += rotation.fixed_view::<3, 1>(0, 2) * value,
            },
            Offset::General(t) => *translation += rotation * t,
        }
    }
}

/// The base placement and the derivatives of its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BaseFrame {
    /// Origin of the root link (point about which base rotations act), world.
    pub origin: Vector3<f64>,
    /// Floating: `2 E(q/|q|) / |q|` — column j is d(omega)/d(q_j) for the raw components.
    pub quaternion_rates: Matrix3x4<f64>,
    /// Planar: the plane's x, y and normal axes in world coordinates (columns).
    pub plane_axes: Matrix3<f64>,
}

/// The result of forward kinematics at one state.
#[derive(Clone, Debug, PartialEq)]
pub struct Poses {
    pub(crate) world_from_link: Vec<Pose>,
    pub(crate) joint_frames: Vec<JointFrame>,
    pub(crate) base: BaseFrame,
    /// Each joint's value, sine and cosine at the state (the first step of the FK pass).
    pub(crate) joint_trig: Vec<JointTrig>,
}

impl Poses {
    /// Poses with room for `model` (all identities).
    pub fn for_model(model: &Model) -> Self {
        Self {
            world_from_link: vec![Pose::identity(); model.links.len()],
            joint_frames: vec![JointFrame::default(); model.joints.len()],
            joint_trig: vec![JointTrig::default(); model.joints.len()],
            base: BaseFrame {
                origin: Vector3::zeros(),
                quaternion_rates: Matrix3x4::zeros(),
                plane_axes: Matrix3::identity(),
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
        self.forward_plain(q, poses)
    }

    /// [`Model::forward_into`] without the hook, kept as its own function so that the FK-only
    /// path is compiled on its own.
    #[inline(never)]
    fn forward_plain(&self, q: &[f64], poses: &mut Poses) -> Result<(), StateError> {
        self.forward_with(q, poses, |_, _| {})
    }

    /// The FK pass, calling `on_joint(k, frame)` with each moving joint's world frame as soon
    /// as it is known (the fused spatial Jacobian writes its twist there, while it is hot).
    #[inline(always)]
    pub(crate) fn forward_with(
        &self,
        q: &[f64],
        poses: &mut Poses,
        mut on_joint: impl FnMut(usize, &JointFrame),
    ) -> Result<(), StateError> {
        self.layout.validate(q)?;
        assert_eq!(
            poses.world_from_link.len(),
            self.links.len(),
            "Poses belong to another model"
        );
        poses.world_from_link[0] = self.root_pose(q, &mut poses.base);
        // Moved out for the pass (no allocation) so that the steps can write the other fields.
        let mut trig = std::mem::take(&mut poses.joint_trig);
        self.joint_trig(q, &mut trig);
        for (k, t) in trig.iter().enumerate() {
            self.joint_step(k, t, poses, &mut on_joint);
        }
        poses.joint_trig = trig;
        Ok(())
    }

    /// Every joint's value and the sines and cosines of the rotating ones' angles, ahead of
    /// the pass that composes the transforms: they depend on the state alone, not on the parent
    /// poses, so the processor overlaps these polynomials instead of waiting on each one
    /// inside the chain of dependent rotation updates.
    #[inline(always)]
    fn joint_trig(&self, q: &[f64], out: &mut [JointTrig]) {
        assert_eq!(
            out.len(),
            self.joints.len(),
            "Poses belong to another model"
        );
        for ((slot, drive), motion) in out.iter_mut().zip(&self.drives).zip(&self.motions) {
            let value = drive.map_or(0.0, |d| d.multiplier * q[d.param] + d.offset);
            let (sin, cos) = match motion.kind {
                MotionKind::RotateAxis { sign, .. } => sin_cos(sign * value),
                MotionKind::Rotate(_) => sin_cos(value),
                MotionKind::Fixed | MotionKind::Translate(_) => (0.0, 1.0),
            };
            *slot = JointTrig { value, sin, cos };
        }
    }

    /// Joint `k`'s child pose and world frame from its parent's pose.
    #[inline(always)]
    fn joint_step(
        &self,
        k: usize,
        trig: &JointTrig,
        poses: &mut Poses,
        on_joint: &mut impl FnMut(usize, &JointFrame),
    ) {
        let (joint, motion) = (&self.joints[k], &self.motions[k]);
        let world_from_parent = &poses.world_from_link[joint.parent.0];
        let mut rotation = world_from_parent.rotation.into_inner();
        let mut translation = world_from_parent.translation.vector;
        motion.pre.apply(&mut rotation, &mut translation);
        let origin = translation;
        let axis_world = match motion.kind {
            MotionKind::Fixed => Vector3::zeros(),
            MotionKind::RotateAxis { axis, sign } => {
                let a = axis_column(&rotation, axis) * sign;
                rotate_columns_by(&mut rotation, axis, trig.sin, trig.cos);
                a
            }
            MotionKind::Rotate(axis) => {
                let a = rotation * axis.into_inner();
                rotation *= rotation_about_sin_cos(&axis, trig.sin, trig.cos).into_inner();
                a
            }
            MotionKind::Translate(axis) => {
                let a = rotation * axis;
                translation += a * trig.value;
                a
            }
        };
        let frame = JointFrame {
            axis: axis_world,
            origin,
        };
        if !matches!(motion.kind, MotionKind::Fixed) {
            on_joint(k, &frame);
        }
        poses.joint_frames[k] = frame;
        motion.tail.apply(&mut rotation, &mut translation);
        poses.world_from_link[joint.child.0] = Pose::from_parts(
            Translation3::from(translation),
            Rotation3::from_matrix_unchecked(rotation),
        );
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
