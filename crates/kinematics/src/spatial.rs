//! The compact spatial Jacobian: one 6 x m matrix of world-frame twists, one column per base
//! state column and per moving joint (what Pinocchio's `computeJointJacobians` produces).
//!
//! Column `c` is the spatial velocity, at the world origin and in world axes, that a unit rate
//! of its state column gives the bodies it moves: linear rows 0..3 `v` (the velocity of the
//! point of the body at the world origin) over angular rows 3..6 `w`. A revolute joint with
//! world axis `a` through `o` gives `(o x a, a)`, a prismatic joint `(a, 0)`; a mimic joint's
//! column is its twist times the mimic multiplier and belongs to its driver's state column.
//! The velocity of a point `p` on a link is `v + w x p` summed over the columns that move the
//! link, so any link's frame Jacobian ([`crate::Model::frame_jacobian`]) and `J^T r` products
//! follow from this one matrix. Without mimic joints the columns are exactly the state's
//! (raw or tangent) columns.
//!
//! This room only forms the matrix from [`Poses`]; it computes no transforms of its own.

use crate::error::StateError;
use crate::fk::{JointFrame, Poses};
use crate::jacobian::FrameJacobian;
use crate::model::{JointId, JointType, LinkId, Model};
use crate::state::{BaseKind, Wrt};
use nalgebra::Vector3;

/// Where a twist column belongs in the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwistColumn {
    /// The joint it comes from (`None` for a base column).
    pub joint: Option<JointId>,
    /// The state column (raw or tangent, as the Jacobian was made for) it contributes to.
    pub state_column: usize,
}

/// The world-frame twists of every base column and moving joint, in a buffer kept between
/// calls (see the module docs).
#[derive(Clone, Debug)]
pub struct SpatialJacobian {
    wrt: Wrt,
    twists: FrameJacobian,
    columns: Vec<TwistColumn>,
    /// Per joint: its twist column, if it moves.
    joint_column: Vec<Option<usize>>,
    /// Per joint: how its twist is written, if it moves.
    twist_of_joint: Vec<Option<JointTwist>>,
    base_columns: usize,
}

impl SpatialJacobian {
    /// A zeroed spatial Jacobian for `model`, its base columns following `wrt`.
    pub fn new(model: &Model, wrt: Wrt) -> Self {
        let base_columns = match wrt {
            Wrt::Raw => model.base.raw_len(),
            Wrt::Tangent => model.base.tangent_len(),
        };
        let mut columns: Vec<TwistColumn> = (0..base_columns)
            .map(|c| TwistColumn {
                joint: None,
                state_column: c,
            })
            .collect();
        let mut joint_column = vec![None; model.joints.len()];
        let mut twist_of_joint = vec![None; model.joints.len()];
        for (k, joint) in model.joints.iter().enumerate() {
            let Some(drive) = model.drives[k] else {
                continue;
            };
            joint_column[k] = Some(columns.len());
            columns.push(TwistColumn {
                joint: Some(JointId(k)),
                state_column: match wrt {
                    Wrt::Raw => drive.param,
                    Wrt::Tangent => model.layout.tangent_column_of_joint(drive.param),
                },
            });
            twist_of_joint[k] = Some(JointTwist {
                column: columns.len() - 1,
                multiplier: (drive.multiplier != 1.0).then_some(drive.multiplier),
                prismatic: joint.joint_type == JointType::Prismatic,
            });
        }
        Self {
            wrt,
            twists: FrameJacobian::zeros(columns.len()),
            columns,
            joint_column,
            twist_of_joint,
            base_columns,
        }
    }

    /// The 6 x m twists (linear rows first), as of the last [`Model::spatial_jacobian_into`].
    pub fn twists(&self) -> &FrameJacobian {
        &self.twists
    }

    /// Where each twist column belongs in the state.
    pub fn columns(&self) -> &[TwistColumn] {
        &self.columns
    }

    /// The state columns the Jacobian was made for.
    pub fn wrt(&self) -> Wrt {
        self.wrt
    }

    /// The twist column of `joint`, if it moves.
    pub fn column_of(&self, joint: JointId) -> Option<usize> {
        self.joint_column[joint.0]
    }

    /// The frame Jacobian of `link` (velocity of its origin over its angular velocity, world
    /// coordinates, state columns) assembled from the twists: `v + w x p` for every column
    /// that moves the link, summed into its state column. `out` must have the state's column
    /// count; it is overwritten.
    pub fn link_frame_jacobian_into(
        &self,
        model: &Model,
        poses: &Poses,
        link: LinkId,
        out: &mut FrameJacobian,
    ) {
        assert_eq!(
            out.ncols(),
            model.layout.columns(self.wrt),
            "Jacobian has the wrong column count"
        );
        out.fill(0.0);
        let p = poses.world_from_link[link.0].translation.vector;
        let mut add = |c: usize| {
            let t = self.twists.column(c);
            let w = Vector3::new(t[3], t[4], t[5]);
            let v = Vector3::new(t[0], t[1], t[2]) + w.cross(&p);
            let mut dst = out.column_mut(self.columns[c].state_column);
            dst[0] += v.x;
            dst[1] += v.y;
            dst[2] += v.z;
            dst[3] += w.x;
            dst[4] += w.y;
            dst[5] += w.z;
        };
        for c in 0..self.base_columns {
            add(c);
        }
        for &j in &model.ancestors[link.0] {
            if let Some(c) = self.joint_column[j.0] {
                add(c);
            }
        }
    }
}

impl Model {
    /// Forms every twist of `out` from `poses` (see [`crate::spatial`]).
    pub fn spatial_jacobian_into(&self, poses: &Poses, out: &mut SpatialJacobian) {
        self.check_spatial(out);
        let data = out.twists.as_mut_slice();
        self.base_twists(poses, out.wrt, data);
        for (twist, frame) in out.twist_of_joint.iter().zip(&poses.joint_frames) {
            if let Some(t) = twist {
                t.write(frame, data);
            }
        }
    }

    /// [`Model::forward_into`] and [`Model::spatial_jacobian_into`] in one pass over the
    /// joints, each twist written as soon as its joint's frame is known (the same values, bit
    /// for bit, as the two calls).
    pub fn forward_spatial_into(
        &self,
        q: &[f64],
        poses: &mut Poses,
        out: &mut SpatialJacobian,
    ) -> Result<(), StateError> {
        self.check_spatial(out);
        let data = out.twists.as_mut_slice();
        let twist_of_joint = &out.twist_of_joint;
        self.forward_with(q, poses, |k, frame| {
            if let Some(t) = &twist_of_joint[k] {
                t.write(frame, data);
            }
        })?;
        self.base_twists(poses, out.wrt, data);
        Ok(())
    }

    fn check_spatial(&self, out: &SpatialJacobian) {
        assert_eq!(
            out.joint_column.len(),
            self.joints.len(),
            "SpatialJacobian belongs to another model"
        );
    }

    /// The base columns' twists.
    fn base_twists(&self, poses: &Poses, wrt: Wrt, data: &mut [f64]) {
        let base = &poses.base;
        let o = base.origin;
        match self.base {
            BaseKind::Fixed => {}
            BaseKind::Planar => {
                let axes = &base.plane_axes;
                put(data, 0, axes.column(0).into_owned(), Vector3::zeros());
                put(data, 1, axes.column(1).into_owned(), Vector3::zeros());
                let n = axes.column(2).into_owned();
                put(data, 2, o.cross(&n), n);
            }
            BaseKind::Floating => {
                for k in 0..3 {
                    put(data, k, Vector3::ith(k, 1.0), Vector3::zeros());
                }
                match wrt {
                    Wrt::Raw => {
                        for j in 0..4 {
                            let w = base.quaternion_rates.column(j).into_owned();
                            put(data, 3 + j, o.cross(&w), w);
                        }
                    }
                    Wrt::Tangent => {
                        for k in 0..3 {
                            let w = Vector3::ith(k, 1.0);
                            put(data, 3 + k, o.cross(&w), w);
                        }
                    }
                }
            }
        }
    }
}

/// Column `c` of the twists: linear `v` over angular `w`.
#[inline(always)]
fn put(data: &mut [f64], c: usize, v: Vector3<f64>, w: Vector3<f64>) {
    let d = &mut data[6 * c..6 * c + 6];
    d[0] = v.x;
    d[1] = v.y;
    d[2] = v.z;
    d[3] = w.x;
    d[4] = w.y;
    d[5] = w.z;
}

/// How a moving joint's twist is written: revolute `(o x a, a)`, prismatic `(a, 0)`, times
/// the mimic multiplier when there is one.
#[derive(Clone, Copy, Debug)]
struct JointTwist {
    column: usize,
    multiplier: Option<f64>,
    prismatic: bool,
}

impl JointTwist {
    #[inline(always)]
    fn write(&self, frame: &JointFrame, data: &mut [f64]) {
        let a = match self.multiplier {
            Some(k) => frame.axis * k,
            None => frame.axis,
        };
        if self.prismatic {
            put(data, self.column, a, Vector3::zeros());
        } else {
            put(data, self.column, frame.origin.cross(&a), a);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LinkId;

    #[test]
    fn a_revolute_joint_through_an_offset_origin_has_twist_o_cross_a() {
        let text = r#"<robot name="r"><link name="a"/><link name="b"/>
            <joint name="j" type="revolute"><origin xyz="1 2 0"/><parent link="a"/><child link="b"/>
            <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="0" velocity="0"/></joint></robot>"#;
        let m = crate::urdf::parse_urdf(
            text,
            std::path::Path::new("r.urdf"),
            std::path::Path::new("."),
        )
        .expect("valid");
        let poses = m.forward(&[0.3]).expect("state");
        let mut s = SpatialJacobian::new(&m, Wrt::Raw);
        m.spatial_jacobian_into(&poses, &mut s);
        let t = s.twists().column(0);
        // o x a = (1, 2, 0) x (0, 0, 1) = (2, -1, 0).
        assert_eq!(
            [t[0], t[1], t[2], t[3], t[4], t[5]],
            [2.0, -1.0, 0.0, 0.0, 0.0, 1.0]
        );
        let mut j = FrameJacobian::zeros(1);
        s.link_frame_jacobian_into(&m, &poses, LinkId(1), &mut j);
        // The child's origin lies on the axis: no linear velocity.
        assert!(j.column(0).fixed_rows::<3>(0).norm() < 1e-15);
    }
}
