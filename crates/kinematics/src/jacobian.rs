//! Point and frame Jacobians from a [`Poses`], in world or any other frame.
//!
//! Columns follow the raw state (`Wrt::Raw`: a floating base contributes the 4 quaternion
//! components, DigitEyes eq. 10 and appendix A) or the tangent space (`Wrt::Tangent`: a 6-DOF
//! base increment, translation then world rotation vector; see [`crate::state`]). Formulas
//! (MATH.md): a revolute joint with world axis `a` through `o` gives `a x (p - o)`; a prismatic
//! joint `a`; a mimic joint `k a_m x (p - o_m)` added to its driver's column; a quaternion
//! component `q_j` gives `omega_j x (p - t)` with `omega_j = 2 E(q/|q|) e_j / |q|` — the exact
//! derivative of the normalised rotation `R(q/|q|)` that forward kinematics uses, at any
//! non-zero q (on the unit sphere it is DigitEyes' `2 E(q) e_j`).
//!
//! Frame Jacobians stack the linear velocity of the link origin (rows 0..3) over the angular
//! velocity (rows 3..6).

use crate::fk::Poses;
use crate::model::{LinkId, Model};
use crate::state::{BaseKind, Wrt};
use nalgebra::{Dyn, Matrix3xX, OMatrix, Point3, Rotation3, U6, Vector3};

/// A 6 x n frame Jacobian (linear rows first).
pub type FrameJacobian = OMatrix<f64, U6, Dyn>;
/// A 3 x n point Jacobian.
pub type PointJacobian = Matrix3xX<f64>;

/// A column-major Jacobian buffer: 3 rows (point) or 6 rows (frame: linear over angular).
///
/// With `ASSIGN`, columns are overwritten instead of accumulated: valid when every column is
/// written at most once (no mimic joint shares a column with its driver in the same chain),
/// and it saves zeroing them first.
struct Columns<'a, const ROWS: usize, const ASSIGN: bool = false> {
    data: &'a mut [f64],
}

impl<const ROWS: usize, const ASSIGN: bool> Columns<'_, ROWS, ASSIGN> {
    #[inline(always)]
    fn add(&mut self, col: usize, linear: &Vector3<f64>, angular: &Vector3<f64>) {
        let c = &mut self.data[col * ROWS..(col + 1) * ROWS];
        let values = [
            linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
        ];
        for (dst, v) in c.iter_mut().zip(values) {
            if ASSIGN {
                *dst = v;
            } else {
                *dst += v;
            }
        }
    }
}

impl Model {
    /// The 3 x n Jacobian of a point fixed to `link`, given by its world position, in world
    /// coordinates.
    pub fn point_jacobian(
        &self,
        poses: &Poses,
        link: LinkId,
        point_world: &Point3<f64>,
        wrt: Wrt,
    ) -> PointJacobian {
        let mut j = PointJacobian::zeros(self.layout.columns(wrt));
        self.point_jacobian_into(poses, link, point_world, wrt, &mut j);
        j
    }

    /// In-place form of [`Model::point_jacobian`]; `out` must have the right column count.
    pub fn point_jacobian_into(
        &self,
        poses: &Poses,
        link: LinkId,
        point_world: &Point3<f64>,
        wrt: Wrt,
        out: &mut PointJacobian,
    ) {
        assert_eq!(
            out.ncols(),
            self.layout.columns(wrt),
            "Jacobian has the wrong column count"
        );
        out.as_mut_slice().fill(0.0);
        let mut cols = Columns::<3> {
            data: out.as_mut_slice(),
        };
        self.accumulate(poses, link, &point_world.coords, wrt, &mut cols);
    }

    /// The 6 x n frame Jacobian of `link` (velocity of its origin over its angular velocity),
    /// world coordinates.
    pub fn frame_jacobian(&self, poses: &Poses, link: LinkId, wrt: Wrt) -> FrameJacobian {
        let mut j = FrameJacobian::zeros(self.layout.columns(wrt));
        self.frame_jacobian_into(poses, link, wrt, &mut j);
        j
    }

    /// In-place form of [`Model::frame_jacobian`].
    pub fn frame_jacobian_into(
        &self,
        poses: &Poses,
        link: LinkId,
        wrt: Wrt,
        out: &mut FrameJacobian,
    ) {
        assert_eq!(
            out.ncols(),
            self.layout.columns(wrt),
            "Jacobian has the wrong column count"
        );
        out.as_mut_slice().fill(0.0);
        let origin = poses.world_from_link[link.0].translation.vector;
        let mut cols = Columns::<6> {
            data: out.as_mut_slice(),
        };
        self.accumulate(poses, link, &origin, wrt, &mut cols);
    }

    /// Adds every column that moves `p` (world) on `link`.
    fn accumulate<const ROWS: usize, const ASSIGN: bool>(
        &self,
        poses: &Poses,
        link: LinkId,
        p: &Vector3<f64>,
        wrt: Wrt,
        out: &mut Columns<'_, ROWS, ASSIGN>,
    ) {
        self.accumulate_base(poses, p, wrt, out);
        for entry in &self.support[link.0] {
            let frame = &poses.joint_frames[entry.joint.0];
            let col = match wrt {
                Wrt::Raw => entry.raw_column,
                Wrt::Tangent => entry.tangent_column,
            };
            let k = entry.drive.multiplier;
            let axis = frame.axis * k;
            if entry.prismatic {
                out.add(col, &axis, &Vector3::zeros());
            } else {
                out.add(col, &axis.cross(&(p - frame.origin)), &axis);
            }
        }
    }

    fn accumulate_base<const ROWS: usize, const ASSIGN: bool>(
        &self,
        poses: &Poses,
        p: &Vector3<f64>,
        wrt: Wrt,
        out: &mut Columns<'_, ROWS, ASSIGN>,
    ) {
        let base = &poses.base;
        let r = p - base.origin;
        match self.base {
            BaseKind::Fixed => {}
            BaseKind::Planar => {
                let axes = &base.plane_axes;
                let zero = Vector3::zeros();
                out.add(0, &axes.column(0).into_owned(), &zero);
                out.add(1, &axes.column(1).into_owned(), &zero);
                let normal = axes.column(2).into_owned();
                out.add(2, &normal.cross(&r), &normal);
            }
            BaseKind::Floating => {
                for k in 0..3 {
                    out.add(k, &Vector3::ith(k, 1.0), &Vector3::zeros());
                }
                match wrt {
                    Wrt::Raw => {
                        for j in 0..4 {
                            let omega = base.quaternion_rates.column(j).into_owned();
                            out.add(3 + j, &omega.cross(&r), &omega);
                        }
                    }
                    Wrt::Tangent => {
                        for k in 0..3 {
                            let e = Vector3::ith(k, 1.0);
                            out.add(3 + k, &e.cross(&r), &e);
                        }
                    }
                }
            }
        }
    }
}

/// The frame Jacobians of every link at once, in buffers kept between calls.
///
/// Each link's Jacobian is non-zero only in the base columns and the columns of the joints
/// between it and the root, a set fixed by the model; those columns are rewritten on every
/// update and the others stay zero from construction, so updating all links costs what
/// their support costs, not `links x 6 x n` stores.
#[derive(Clone, Debug)]
pub struct LinkJacobians {
    wrt: Wrt,
    jacobians: Vec<FrameJacobian>,
    /// Per link: every column that can be non-zero (base columns and support columns).
    live_columns: Vec<Vec<usize>>,
    /// Per link: whether two support joints share a column (a mimic below its driver), so
    /// that the columns must be zeroed and accumulated rather than assigned.
    shared_columns: Vec<bool>,
}

impl LinkJacobians {
    /// Zeroed Jacobians of every link of `model`, with respect to `wrt`.
    pub fn new(model: &Model, wrt: Wrt) -> Self {
        let cols = model.layout.columns(wrt);
        let base_cols = match wrt {
            Wrt::Raw => model.base.raw_len(),
            Wrt::Tangent => model.base.tangent_len(),
        };
        let (live_columns, shared_columns) = model
            .support
            .iter()
            .map(|support| {
                let mut live: Vec<usize> = (0..base_cols).collect();
                for e in support {
                    live.push(match wrt {
                        Wrt::Raw => e.raw_column,
                        Wrt::Tangent => e.tangent_column,
                    });
                }
                let written = live.len();
                live.sort_unstable();
                live.dedup();
                let shared = live.len() != written;
                (live, shared)
            })
            .unzip();
        Self {
            wrt,
            jacobians: vec![FrameJacobian::zeros(cols); model.links.len()],
            live_columns,
            shared_columns,
        }
    }

    /// The frame Jacobian of `link` (as of the last [`Model::update_link_jacobians`]).
    pub fn of(&self, link: LinkId) -> &FrameJacobian {
        &self.jacobians[link.0]
    }

    /// All of them, in link order.
    pub fn all(&self) -> &[FrameJacobian] {
        &self.jacobians
    }
}

impl Model {
    /// Recomputes every link's frame Jacobian (world coordinates) from `poses`.
    pub fn update_link_jacobians(&self, poses: &Poses, out: &mut LinkJacobians) {
        assert_eq!(
            out.jacobians.len(),
            self.links.len(),
            "LinkJacobians belong to another model"
        );
        for (l, jac) in out.jacobians.iter_mut().enumerate() {
            let data = jac.as_mut_slice();
            let origin = poses.world_from_link[l].translation.vector;
            if out.shared_columns[l] {
                for &c in &out.live_columns[l] {
                    data[6 * c..6 * c + 6].fill(0.0);
                }
                let mut cols = Columns::<6, false> { data };
                self.accumulate(poses, LinkId(l), &origin, out.wrt, &mut cols);
            } else {
                let mut cols = Columns::<6, true> { data };
                self.accumulate(poses, LinkId(l), &origin, out.wrt, &mut cols);
            }
        }
    }
}

/// Re-expresses a world point Jacobian in another frame: `target_from_world.rotation * J`
/// (e.g. `camera_from_world` for DigitEyes' camera-frame Jacobians, eqs. 8-10).
pub fn point_jacobian_in(j: &PointJacobian, target_from_world: &Rotation3<f64>) -> PointJacobian {
    target_from_world.matrix() * j
}

/// Re-expresses a world frame Jacobian in another frame (both 3-row blocks rotated). The
/// linear rows stay the velocity of the link origin.
pub fn frame_jacobian_in(j: &FrameJacobian, target_from_world: &Rotation3<f64>) -> FrameJacobian {
    let mut out = j.clone();
    let r = target_from_world.matrix();
    for mut c in out.column_iter_mut() {
        let lin = r * c.fixed_rows::<3>(0);
        let ang = r * c.fixed_rows::<3>(3);
        c.fixed_rows_mut::<3>(0).copy_from(&lin);
        c.fixed_rows_mut::<3>(3).copy_from(&ang);
    }
    out
}
