//! Named state layouts, joint limits, and the tangent space optimisers step in.
//!
//! A model's *raw state* `q` lists, in order: the base parameters (none for a fixed base;
//! `x, y, yaw` for a planar base; `tx, ty, tz, qw, qx, qy, qz` for a floating base, the 7
//! parameters of DigitEyes' palm), then one value per actuated, non-mimic joint in joint order
//! (radians or metres). Mimic joints have no entry: they follow their driving joint.
//!
//! The *tangent space* (velocities, optimiser increments) has the same layout except that the
//! four quaternion components are replaced by a 3-vector world-frame rotation increment
//! `(rx, ry, rz)`: a step `delta` updates the base as `t <- t + delta_t` and
//! `R <- Exp(delta_r) R` (the increment is applied on the *left*, in world coordinates), then
//! the quaternion is renormalised. See [`StateLayout::integrate`].

use crate::error::StateError;
use crate::model::JointId;
use crate::pose::quaternion_of;
use nalgebra::{Rotation3, UnitQuaternion, Vector3};

/// What a raw state parameter is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKind {
    /// Floating-base translation along world x, y or z (0, 1, 2), metres.
    BaseTranslation(usize),
    /// Floating-base quaternion component w, x, y or z (0..=3).
    BaseQuaternion(usize),
    /// Planar-base position along the plane's x or y axis (0, 1), metres.
    PlanarPosition(usize),
    /// Planar-base rotation about the plane's normal, radians.
    PlanarYaw,
    /// A revolute or continuous joint angle (radians).
    JointAngle(JointId),
    /// A prismatic joint displacement (metres).
    JointDisplacement(JointId),
}

impl ParamKind {
    /// Whether the parameter is an angle (reports show it in degrees).
    pub fn is_angle(self) -> bool {
        matches!(self, ParamKind::PlanarYaw | ParamKind::JointAngle(_))
    }

    /// Whether the parameter belongs to the base.
    pub fn is_base(self) -> bool {
        !matches!(
            self,
            ParamKind::JointAngle(_) | ParamKind::JointDisplacement(_)
        )
    }
}

/// One named raw state parameter with its limits (infinite where unbounded).
#[derive(Clone, Debug, PartialEq)]
pub struct StateParam {
    /// Name shared by trackers, reports and the command line.
    pub name: String,
    /// What it is.
    pub kind: ParamKind,
    /// Lower limit.
    pub lower: f64,
    /// Upper limit.
    pub upper: f64,
}

/// How the root link is placed in the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseKind {
    /// Fixed: no state parameters.
    Fixed,
    /// Planar: x, y, yaw in a fixed plane.
    Planar,
    /// Floating: translation and unit quaternion (w, x, y, z).
    Floating,
}

impl BaseKind {
    /// Raw parameters the base contributes.
    pub fn raw_len(self) -> usize {
        match self {
            BaseKind::Fixed => 0,
            BaseKind::Planar => 3,
            BaseKind::Floating => 7,
        }
    }

    /// Tangent parameters the base contributes.
    pub fn tangent_len(self) -> usize {
        match self {
            BaseKind::Fixed => 0,
            BaseKind::Planar => 3,
            BaseKind::Floating => 6,
        }
    }
}

/// Which parameterisation a Jacobian's columns (or a step) refer to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Wrt {
    /// The raw state: for a floating base, the 4 quaternion components (DigitEyes eq. 10).
    Raw,
    /// The tangent space: a 6-DOF base increment (translation, world rotation vector).
    Tangent,
}

/// A violated limit.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitViolation {
    /// Index in the raw state.
    pub index: usize,
    /// Parameter name.
    pub name: String,
    /// The value.
    pub value: f64,
    /// Its lower limit.
    pub lower: f64,
    /// Its upper limit.
    pub upper: f64,
}

/// The named layout of a model's raw and tangent states.
#[derive(Clone, Debug, PartialEq)]
pub struct StateLayout {
    pub(crate) model: String,
    pub(crate) base: BaseKind,
    pub(crate) params: Vec<StateParam>,
}

const TANGENT_BASE_NAMES: [&str; 6] = [
    "base_dx", "base_dy", "base_dz", "base_rx", "base_ry", "base_rz",
];

impl StateLayout {
    /// The raw parameters in order.
    pub fn params(&self) -> &[StateParam] {
        &self.params
    }

    /// Number of raw parameters (`nq`).
    pub fn len(&self) -> usize {
        self.params.len()
    }

    /// Whether the state is empty (a fixed model without joints).
    pub fn is_empty(&self) -> bool {
        self.params.is_empty()
    }

    /// Number of tangent parameters (`nv`).
    pub fn tangent_len(&self) -> usize {
        self.params.len() - self.base.raw_len() + self.base.tangent_len()
    }

    /// The base kind.
    pub fn base(&self) -> BaseKind {
        self.base
    }

    /// Columns of a Jacobian taken with respect to `wrt`.
    pub fn columns(&self, wrt: Wrt) -> usize {
        match wrt {
            Wrt::Raw => self.len(),
            Wrt::Tangent => self.tangent_len(),
        }
    }

    /// Names of the columns of a Jacobian taken with respect to `wrt`.
    pub fn column_names(&self, wrt: Wrt) -> Vec<String> {
        match (wrt, self.base) {
            (Wrt::Raw, _) | (Wrt::Tangent, BaseKind::Fixed | BaseKind::Planar) => {
                self.params.iter().map(|p| p.name.clone()).collect()
            }
            (Wrt::Tangent, BaseKind::Floating) => TANGENT_BASE_NAMES
                .iter()
                .map(|s| s.to_string())
                .chain(self.params[7..].iter().map(|p| p.name.clone()))
                .collect(),
        }
    }

    /// Index of the raw parameter called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }

    /// The tangent column of raw joint parameter `raw` (joints only; base columns differ).
    #[inline]
    pub(crate) fn tangent_column_of_joint(&self, raw: usize) -> usize {
        raw - self.base.raw_len() + self.base.tangent_len()
    }

    /// The neutral state: identity base (quaternion 1, 0, 0, 0), joints at zero or, where zero
    /// is outside the limits, at the nearest limit.
    pub fn neutral(&self) -> Vec<f64> {
        let mut q: Vec<f64> = self
            .params
            .iter()
            .map(|p| match p.kind {
                ParamKind::BaseQuaternion(0) => 1.0,
                _ => 0.0_f64.clamp(p.lower, p.upper),
            })
            .collect();
        self.clamp(&mut q);
        q
    }

    /// Checks the length and finiteness of `q` and that a quaternion has a direction.
    pub fn validate(&self, q: &[f64]) -> Result<(), StateError> {
        if q.len() != self.params.len() {
            return Err(StateError::WrongLength {
                model: self.model.clone(),
                expected: self.params.len(),
                got: q.len(),
                names: self
                    .params
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        // `v * 0` is NaN exactly for a non-finite `v`, and the sum is NaN if any term is: one
        // vectorisable pass in the common case, the search for the culprit only on failure.
        let any_non_finite = q.iter().map(|v| v * 0.0).sum::<f64>().is_nan();
        if let Some(index) = any_non_finite
            .then(|| q.iter().position(|v| !v.is_finite()))
            .flatten()
        {
            return Err(StateError::NotFinite {
                index,
                name: self.params[index].name.clone(),
                value: q[index],
            });
        }
        if self.base == BaseKind::Floating {
            let wxyz = [q[3], q[4], q[5], q[6]];
            if wxyz.iter().map(|v| v * v).sum::<f64>() < 1e-24 {
                return Err(StateError::ZeroQuaternion { wxyz });
            }
        }
        Ok(())
    }

    /// Every parameter outside its limits (a tolerance `tol` is allowed).
    pub fn violations(&self, q: &[f64], tol: f64) -> Vec<LimitViolation> {
        self.params
            .iter()
            .zip(q)
            .enumerate()
            .filter(|(_, (p, v))| **v < p.lower - tol || **v > p.upper + tol)
            .map(|(index, (p, &value))| LimitViolation {
                index,
                name: p.name.clone(),
                value,
                lower: p.lower,
                upper: p.upper,
            })
            .collect()
    }

    /// Whether every parameter is within its limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        self.violations(q, 0.0).is_empty()
    }

    /// Clamps every parameter into its limits (the quaternion is left as is).
    pub fn clamp(&self, q: &mut [f64]) {
        for (v, p) in q.iter_mut().zip(&self.params) {
            if !matches!(p.kind, ParamKind::BaseQuaternion(_)) {
                *v = v.clamp(p.lower, p.upper);
            }
        }
    }

    /// Projects `q` onto the feasible set: joints clamped into their limits and the quaternion
    /// normalised (with w >= 0, so that the projection is unique). Idempotent.
    pub fn project(&self, q: &mut [f64]) {
        self.clamp(q);
        if self.base == BaseKind::Floating {
            normalise_quaternion(&mut q[3..7]);
        }
    }

    /// Applies a tangent-space step: `q + step * delta` with the base rotation updated as
    /// `Exp(step * delta_r) R` (world frame, left) and the quaternion renormalised.
    /// Joint limits are not enforced: call [`StateLayout::project`] if they must be.
    pub fn integrate(&self, q: &[f64], delta: &[f64], step: f64) -> Vec<f64> {
        let mut out = q.to_vec();
        self.integrate_in_place(&mut out, delta, step);
        out
    }

    /// In-place form of [`StateLayout::integrate`].
    pub fn integrate_in_place(&self, q: &mut [f64], delta: &[f64], step: f64) {
        debug_assert_eq!(delta.len(), self.tangent_len());
        match self.base {
            BaseKind::Fixed | BaseKind::Planar => {
                for (v, d) in q.iter_mut().zip(delta) {
                    *v += step * d;
                }
            }
            BaseKind::Floating => {
                for k in 0..3 {
                    q[k] += step * delta[k];
                }
                let rot = UnitQuaternion::from_scaled_axis(
                    Vector3::new(delta[3], delta[4], delta[5]) * step,
                );
                let cur = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                    q[3], q[4], q[5], q[6],
                ));
                let next = rot * cur;
                let wxyz = quaternion_of(&next.to_rotation_matrix());
                // keep the hemisphere of the input so that small steps stay small in q
                let sign = if wxyz.iter().zip(&q[3..7]).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                for k in 0..4 {
                    q[3 + k] = sign * wxyz[k];
                }
                for (v, d) in q[7..].iter_mut().zip(&delta[6..]) {
                    *v += step * d;
                }
            }
        }
    }

    /// The tangent vector `delta` with `integrate(from, delta, 1) = to` (base rotation by the
    /// logarithm of `R_to R_from^T`).
    pub fn difference(&self, from: &[f64], to: &[f64]) -> Vec<f64> {
        match self.base {
            BaseKind::Fixed | BaseKind::Planar => to.iter().zip(from).map(|(a, b)| a - b).collect(),
            BaseKind::Floating => {
                let rot = |q: &[f64]| {
                    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                        q[3], q[4], q[5], q[6],
                    ))
                };
                let rel = rot(to) * rot(from).inverse();
                let r = rel.scaled_axis();
                let mut d = Vec::with_capacity(self.tangent_len());
                d.extend((0..3).map(|k| to[k] - from[k]));
                d.extend_from_slice(r.as_slice());
                d.extend(to[7..].iter().zip(&from[7..]).map(|(a, b)| a - b));
                d
            }
        }
    }

    /// The base rotation of a floating state as a rotation matrix (normalised).
    pub fn base_rotation(&self, q: &[f64]) -> Option<Rotation3<f64>> {
        (self.base == BaseKind::Floating)
            .then(|| crate::pose::rotation_from_quaternion([q[3], q[4], q[5], q[6]]))
            .flatten()
    }
}

/// Normalises a (w, x, y, z) quaternion slice in place, choosing w >= 0. A quaternion whose
/// norm is already 1 to within rounding is only sign-corrected, which makes the operation
/// exactly idempotent.
pub fn normalise_quaternion(wxyz: &mut [f64]) {
    let n = wxyz.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(n > 0.0 && n.is_finite()) {
        return;
    }
    let scale = if (n - 1.0).abs() <= 4.0 * f64::EPSILON {
        1.0
    } else {
        1.0 / n
    };
    let s = if wxyz[0] < 0.0 { -scale } else { scale };
    if s != 1.0 {
        wxyz.iter_mut().for_each(|v| *v *= s);
    }
}
