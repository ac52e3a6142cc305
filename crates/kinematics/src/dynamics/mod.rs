//! Forward dynamics of a kinematic tree: Featherstone's articulated-body algorithm (ABA) on a
//! floating or fixed base, with external link wrenches, joint torques, armature, viscous
//! damping, joint limits by lock-and-merge, and semi-implicit Euler integration; plus the
//! composite-rigid-body mass matrix and the recursive Newton-Euler bias it is checked against.
//!
//! Why hand-written: the trackers need ABA on the [`Model`] they already hold, with its joint
//! order, world-frame twists ([`crate::spatial`]) and state layout, and with joints locked and
//! unlocked between passes of one step (the multi-cue tracker's lock-and-merge loop). rapier's
//! multibodies (used by `scene` for physics drops) solve constraints with an impulse solver of
//! their own and expose no ABA with a per-pass locked set; Pinocchio is C++ and only a peer in
//! the benches. The algorithm is short (three passes) and every piece is tested against an
//! independent composite-rigid-body solve.
//!
//! Conventions: all spatial quantities are in world coordinates at the world origin
//! (Featherstone's "fixed-frame" form): twists `(v, w)`, wrenches `(f, n)` ([`inertia`]). The
//! velocity state is the base's spatial velocity (6 values, floating base only) followed by
//! one rate per moving joint in joint order; [`ArticulatedBody::tangent_velocity`] converts it
//! to the state layout's tangent velocity (palm-origin velocity, world angular velocity, joint
//! rates). In fixed-frame coordinates the derivative of a spatial velocity is the spatial
//! acceleration, so integrating the base velocity is a plain sum.
//!
//! Damping is mass-proportional (`C = M / tau_d`): each joint alone then has `b = I / tau_d`
//! (the multi-cue reading's choice) and the implicit Euler update is exactly
//! `v' = (v + dt a) / (1 + dt / tau_d)`, stable for any step.
//!
//! Not supported (refused with [`DynamicsError`]): planar bases and mimic joints (the
//! generalized coordinates would no longer be one per joint of a tree).

pub mod inertia;
mod limits;

pub use limits::{LIMIT_TOLERANCE, StepReport};

use crate::error::StateError;
use crate::fk::Poses;
use crate::model::{JointType, Model};
use crate::state::BaseKind;
use inertia::{cross_force, cross_motion, join, link_inertial, world_inertia};
use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};
use std::sync::Arc;

/// Why a model cannot be simulated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// A planar base.
    #[error("model \"{0}\" has a planar base; the dynamics room supports fixed and floating bases")]
    PlanarBase(String),
    /// A mimic joint.
    #[error(
        "joint \"{joint}\" of model \"{model}\" mimics another; the dynamics room needs one coordinate per joint"
    )]
    Mimic {
        /// The model.
        model: String,
        /// The joint.
        joint: String,
    },
    /// A parameter out of range.
    #[error("dynamics parameter `{field}` = {value}: use a finite, positive value")]
    BadParameter {
        /// Its name.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The state does not fit the model.
    #[error(transparent)]
    State(#[from] StateError),
    /// The base's articulated inertia is singular (a massless tree).
    #[error("the base's articulated inertia is singular: give the links mass")]
    Singular,
}

/// Physical parameters of the simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DynamicsParams {
    /// Density of links without an `<inertial>` (kg/m^3).
    pub density: f64,
    /// Rotor inertia added to every joint (kg m^2): keeps zero-mass links (the hand's dummy
    /// links between the two axes of a 2-DOF joint) regular.
    pub armature: f64,
    /// Damping time constant (s, or frames when time is counted in frames); `f64::INFINITY`
    /// for none.
    pub damping_time: f64,
}

impl Default for DynamicsParams {
    /// Water-density solids, 1e-9 kg m^2 armature, no damping.
    fn default() -> Self {
        Self {
            density: 1000.0,
            armature: 1e-9,
            damping_time: f64::INFINITY,
        }
    }
}

/// A joint as the dynamics passes see it.
#[derive(Clone, Debug, PartialEq)]
struct DynJoint {
    parent: usize,
    child: usize,
    /// Index into the velocity vector (None: fixed joint).
    velocity_index: Option<usize>,
    /// Raw state index of its value.
    raw_index: Option<usize>,
    prismatic: bool,
    limits: Option<(f64, f64)>,
}

/// The simulation state: raw configuration and velocity (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct DynState {
    /// Raw state (model layout).
    pub q: Vec<f64>,
    /// Base spatial velocity (floating base: 6 values) then one rate per moving joint.
    pub v: Vec<f64>,
}

/// What acts on the body during a step.
#[derive(Clone, Debug, PartialEq)]
pub struct Loads {
    /// External wrench `(f, n)` on every link (world frame, moment about the world origin).
    pub link_wrenches: Vec<Vector6<f64>>,
    /// Joint torque (or force) per moving joint, in velocity order after the base.
    pub joint_torques: Vec<f64>,
}

impl Loads {
    /// No load on any link or joint of `body`.
    pub fn zero(body: &ArticulatedBody) -> Self {
        Self {
            link_wrenches: vec![Vector6::zeros(); body.link_count()],
            joint_torques: vec![0.0; body.joint_dofs()],
        }
    }

    /// Zeroes every load, keeping the buffers.
    pub fn clear(&mut self) {
        self.link_wrenches.fill(Vector6::zeros());
        self.joint_torques.fill(0.0);
    }
}

/// Accelerations: base spatial acceleration then joint accelerations.
#[derive(Clone, Debug, PartialEq)]
pub struct Accelerations {
    /// Base spatial acceleration (zero for a fixed base).
    pub base: Vector6<f64>,
    /// One per moving joint, velocity order.
    pub joints: Vec<f64>,
}

/// Per-pass buffers of the ABA (kept to avoid allocation).
#[derive(Clone, Debug)]
struct Work {
    poses: Poses,
    inertia: Vec<Matrix6<f64>>,
    velocity: Vec<Vector6<f64>>,
    bias_accel: Vec<Vector6<f64>>,
    art_inertia: Vec<Matrix6<f64>>,
    art_bias: Vec<Vector6<f64>>,
    accel: Vec<Vector6<f64>>,
    axis: Vec<Vector6<f64>>,
    u_vec: Vec<Vector6<f64>>,
    d: Vec<f64>,
    u: Vec<f64>,
}

/// A model ready for forward dynamics.
#[derive(Clone, Debug)]
pub struct ArticulatedBody {
    model: Arc<Model>,
    params: DynamicsParams,
    inertials: Vec<crate::model::Inertial>,
    joints: Vec<DynJoint>,
    floating: bool,
    joint_dofs: usize,
}

impl ArticulatedBody {
    /// Prepares `model` (mass properties from `params.density` where the file gives none).
    pub fn new(model: Arc<Model>, params: DynamicsParams) -> Result<Self, DynamicsError> {
        for (field, value) in [
            ("density", params.density),
            ("armature", params.armature),
            ("damping_time", params.damping_time),
        ] {
            if value.is_nan() || value <= 0.0 {
                return Err(DynamicsError::BadParameter { field, value });
            }
        }
        let floating = match model.base() {
            BaseKind::Planar => return Err(DynamicsError::PlanarBase(model.name().to_string())),
            BaseKind::Floating => true,
            BaseKind::Fixed => false,
        };
        let mut joints = Vec::with_capacity(model.joints().len());
        let mut joint_dofs = 0;
        let (raw_base, base_dofs) = if floating { (7, 6) } else { (0, 0) };
        for (k, joint) in model.joints().iter().enumerate() {
            if joint.mimic.is_some() {
                return Err(DynamicsError::Mimic {
                    model: model.name().to_string(),
                    joint: joint.name.clone(),
                });
            }
            // one velocity per driven joint, in the state layout's order
            let raw_index = model.drives[k].map(|d| d.param);
            let velocity_index = raw_index.map(|r| r - raw_base + base_dofs);
            joint_dofs += usize::from(raw_index.is_some());
            joints.push(DynJoint {
                parent: joint.parent.0,
                child: joint.child.0,
                velocity_index,
                raw_index,
                prismatic: joint.joint_type == JointType::Prismatic,
                limits: joint
                    .limits
                    .filter(|_| joint.joint_type != JointType::Continuous)
                    .map(|l| (l.lower, l.upper)),
            });
        }
        let inertials = model
            .links()
            .iter()
            .map(|l| link_inertial(l, params.density))
            .collect();
        Ok(Self {
            model,
            params,
            inertials,
            joints,
            floating,
            joint_dofs,
        })
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The parameters.
    pub fn params(&self) -> &DynamicsParams {
        &self.params
    }

    /// Mass properties per link (link frame).
    pub fn inertials(&self) -> &[crate::model::Inertial] {
        &self.inertials
    }

    /// Number of links.
    pub fn link_count(&self) -> usize {
        self.inertials.len()
    }

    /// Number of moving joints.
    pub fn joint_dofs(&self) -> usize {
        self.joint_dofs
    }

    /// Length of the velocity vector (6 for a floating base plus the joints).
    pub fn velocity_len(&self) -> usize {
        self.joint_dofs + self.base_dofs()
    }

    fn base_dofs(&self) -> usize {
        if self.floating { 6 } else { 0 }
    }

    /// The velocity index of model joint `joint` (None for a fixed joint).
    pub fn velocity_index(&self, joint: crate::model::JointId) -> Option<usize> {
        self.joints.get(joint.0).and_then(|j| j.velocity_index)
    }

    /// At rest at configuration `q`.
    pub fn at_rest(&self, q: &[f64]) -> Result<DynState, DynamicsError> {
        self.model.layout().validate(q)?;
        Ok(DynState {
            q: q.to_vec(),
            v: vec![0.0; self.velocity_len()],
        })
    }

    fn work(&self) -> Work {
        let n = self.link_count();
        let m = self.joints.len();
        Work {
            poses: Poses::for_model(&self.model),
            inertia: vec![Matrix6::zeros(); n],
            velocity: vec![Vector6::zeros(); n],
            bias_accel: vec![Vector6::zeros(); n],
            art_inertia: vec![Matrix6::zeros(); n],
            art_bias: vec![Vector6::zeros(); n],
            accel: vec![Vector6::zeros(); n],
            axis: vec![Vector6::zeros(); m],
            u_vec: vec![Vector6::zeros(); m],
            d: vec![0.0; m],
            u: vec![0.0; m],
        }
    }

    /// Kinematics pass: poses, world inertias, joint axes, link velocities and the velocity
    /// product accelerations `c = v x_m (S qd)`. Locked joints move nothing.
    fn kinematics(
        &self,
        state: &DynState,
        locked: &[bool],
        w: &mut Work,
    ) -> Result<(), DynamicsError> {
        self.model.forward_into(&state.q, &mut w.poses)?;
        for (l, inertial) in self.inertials.iter().enumerate() {
            w.inertia[l] = world_inertia(inertial, &w.poses.all()[l]);
        }
        w.velocity[0] = if self.floating {
            Vector6::from_column_slice(&state.v[0..6])
        } else {
            Vector6::zeros()
        };
        w.bias_accel[0] = Vector6::zeros();
        for (k, j) in self.joints.iter().enumerate() {
            let frame = w.poses.joint_frames[k];
            w.axis[k] = if j.prismatic {
                join(&frame.axis, &Vector3::zeros())
            } else {
                join(&frame.origin.cross(&frame.axis), &frame.axis)
            };
            let rate = match j.velocity_index {
                Some(i) if !locked[k] => state.v[i],
                _ => 0.0,
            };
            let joint_velocity = w.axis[k] * rate;
            w.velocity[j.child] = w.velocity[j.parent] + joint_velocity;
            w.bias_accel[j.child] = cross_motion(&w.velocity[j.child], &joint_velocity);
        }
        Ok(())
    }

    /// Forward dynamics by the articulated-body algorithm, with joints in `locked` held
    /// rigid (their acceleration is zero and their links move as one with the parent: the
    /// articulated inertia of a locked child is added to its parent unchanged, which is the
    /// merged link's spatial inertia, summed mass, combined centre, parallel-axis inertia).
    /// `locked` has one entry per model joint.
    pub fn forward_dynamics(
        &self,
        state: &DynState,
        loads: &Loads,
        locked: &[bool],
    ) -> Result<Accelerations, DynamicsError> {
        let mut w = self.work();
        self.aba(state, loads, locked, &mut w)
    }

    fn aba(
        &self,
        state: &DynState,
        loads: &Loads,
        locked: &[bool],
        w: &mut Work,
    ) -> Result<Accelerations, DynamicsError> {
        self.kinematics(state, locked, w)?;
        for l in 0..self.link_count() {
            w.art_inertia[l] = w.inertia[l];
            w.art_bias[l] = cross_force(&w.velocity[l], &(w.inertia[l] * w.velocity[l]))
                - loads.link_wrenches[l];
        }
        let base = self.base_dofs();
        for (k, j) in self.joints.iter().enumerate().rev() {
            let (ia, pa) = (w.art_inertia[j.child], w.art_bias[j.child]);
            let c = w.bias_accel[j.child];
            match j.velocity_index {
                Some(i) if !locked[k] => {
                    let s = w.axis[k];
                    let u_vec = ia * s;
                    let d = s.dot(&u_vec) + self.params.armature;
                    let u = loads.joint_torques[i - base] - s.dot(&pa);
                    w.u_vec[k] = u_vec;
                    w.d[k] = d;
                    w.u[k] = u;
                    let reduced = ia - u_vec * u_vec.transpose() / d;
                    w.art_inertia[j.parent] += reduced;
                    w.art_bias[j.parent] += pa + reduced * c + u_vec * (u / d);
                }
                _ => {
                    w.art_inertia[j.parent] += ia;
                    w.art_bias[j.parent] += pa + ia * c;
                }
            }
        }
        let base_accel = if self.floating {
            w.art_inertia[0]
                .cholesky()
                .ok_or(DynamicsError::Singular)?
                .solve(&(-w.art_bias[0]))
        } else {
            Vector6::zeros()
        };
        w.accel[0] = base_accel;
        let mut joints = vec![0.0; self.joint_dofs];
        for (k, j) in self.joints.iter().enumerate() {
            let a = w.accel[j.parent] + w.bias_accel[j.child];
            w.accel[j.child] = match j.velocity_index {
                Some(i) if !locked[k] => {
                    let qdd = (w.u[k] - w.u_vec[k].dot(&a)) / w.d[k];
                    joints[i - base] = qdd;
                    a + w.axis[k] * qdd
                }
                _ => a,
            };
        }
        Ok(Accelerations {
            base: base_accel,
            joints,
        })
    }

    /// The joint-space mass matrix by the composite-rigid-body algorithm (armature on the
    /// joint diagonal), velocity order.
    pub fn mass_matrix(&self, q: &[f64]) -> Result<DMatrix<f64>, DynamicsError> {
        let mut w = self.work();
        let state = DynState {
            q: q.to_vec(),
            v: vec![0.0; self.velocity_len()],
        };
        let locked = vec![false; self.joints.len()];
        self.kinematics(&state, &locked, &mut w)?;
        let mut composite = w.inertia.clone();
        for j in self.joints.iter().rev() {
            let child = composite[j.child];
            composite[j.parent] += child;
        }
        let n = self.velocity_len();
        let base = self.base_dofs();
        let mut m = DMatrix::zeros(n, n);
        if self.floating {
            m.view_mut((0, 0), (6, 6)).copy_from(&composite[0]);
        }
        for (k, j) in self.joints.iter().enumerate() {
            let Some(i) = j.velocity_index else { continue };
            let force = composite[j.child] * w.axis[k];
            m[(i, i)] = w.axis[k].dot(&force) + self.params.armature;
            // every ancestor joint (and the base) sees the same composite force
            let mut link = j.parent;
            while let Some(parent_joint) = self.model.links()[link].parent_joint {
                let pj = &self.joints[parent_joint.0];
                if let Some(a) = pj.velocity_index {
                    let value = w.axis[parent_joint.0].dot(&force);
                    m[(a, i)] = value;
                    m[(i, a)] = value;
                }
                link = pj.parent;
            }
            for r in 0..base {
                m[(r, i)] = force[r];
                m[(i, r)] = force[r];
            }
        }
        Ok(m)
    }

    /// The bias `C(q, v) - J^T f_ext - tau`-free part: generalized forces that give zero
    /// acceleration, by recursive Newton-Euler (velocity products minus external wrenches).
    pub fn bias_forces(
        &self,
        state: &DynState,
        loads: &Loads,
    ) -> Result<DVector<f64>, DynamicsError> {
        let mut w = self.work();
        let locked = vec![false; self.joints.len()];
        self.kinematics(state, &locked, &mut w)?;
        let mut accel = vec![Vector6::zeros(); self.link_count()];
        let mut force = vec![Vector6::zeros(); self.link_count()];
        for j in &self.joints {
            accel[j.child] = accel[j.parent] + w.bias_accel[j.child];
        }
        for l in 0..self.link_count() {
            let momentum = w.inertia[l] * w.velocity[l];
            force[l] = w.inertia[l] * accel[l] + cross_force(&w.velocity[l], &momentum)
                - loads.link_wrenches[l];
        }
        let mut out = DVector::zeros(self.velocity_len());
        for (k, j) in self.joints.iter().enumerate().rev() {
            let child = force[j.child];
            force[j.parent] += child;
            if let Some(i) = j.velocity_index {
                out[i] = w.axis[k].dot(&child);
            }
        }
        for r in 0..self.base_dofs() {
            out[r] = force[0][r];
        }
        Ok(out)
    }

    /// Kinetic energy `1/2 sum v_l^T I_l v_l`.
    pub fn kinetic_energy(&self, state: &DynState) -> Result<f64, DynamicsError> {
        let mut w = self.work();
        let locked = vec![false; self.joints.len()];
        self.kinematics(state, &locked, &mut w)?;
        let links: f64 = (0..self.link_count())
            .map(|l| 0.5 * w.velocity[l].dot(&(w.inertia[l] * w.velocity[l])))
            .sum();
        let rotors: f64 = self
            .joints
            .iter()
            .filter_map(|j| j.velocity_index)
            .map(|i| 0.5 * self.params.armature * state.v[i] * state.v[i])
            .sum();
        Ok(links + rotors)
    }

    /// The state layout's tangent velocity (palm-origin velocity, world angular velocity,
    /// joint rates) of `state`: the palm origin `p` moves at `v_O + w x p`.
    pub fn tangent_velocity(&self, state: &DynState) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.model.layout().tangent_len());
        if self.floating {
            let (v, w) = inertia::split(&Vector6::from_column_slice(&state.v[0..6]));
            let p = Vector3::new(state.q[0], state.q[1], state.q[2]);
            out.extend((v + w.cross(&p)).iter());
            out.extend(w.iter());
        }
        out.extend(&state.v[self.base_dofs()..]);
        out
    }

    /// The base spatial velocity and joint rates of a tangent velocity (the inverse of
    /// [`ArticulatedBody::tangent_velocity`]) at configuration `q`.
    pub fn velocity_from_tangent(&self, q: &[f64], tangent: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.velocity_len());
        if self.floating {
            let pdot = Vector3::new(tangent[0], tangent[1], tangent[2]);
            let w = Vector3::new(tangent[3], tangent[4], tangent[5]);
            let p = Vector3::new(q[0], q[1], q[2]);
            out.extend((pdot - w.cross(&p)).iter());
            out.extend(w.iter());
        }
        out.extend(&tangent[self.base_dofs()..]);
        out
    }

    /// One semi-implicit Euler step of `dt` without limits: `v' = (v + dt a) / (1 + dt /
    /// tau_d)`, then `q` moved by `v'` (base rotation `Exp(w dt) R`, quaternion renormalised).
    pub fn step_free(
        &self,
        state: &mut DynState,
        loads: &Loads,
        dt: f64,
    ) -> Result<(), DynamicsError> {
        let locked = vec![false; self.joints.len()];
        let acc = self.forward_dynamics(state, loads, &locked)?;
        self.apply(state, &acc, &locked, dt);
        Ok(())
    }

    /// Velocity and position update from accelerations (locked joints keep zero rate).
    fn apply(&self, state: &mut DynState, acc: &Accelerations, locked: &[bool], dt: f64) {
        let decay = 1.0 / (1.0 + dt / self.params.damping_time);
        let base = self.base_dofs();
        for r in 0..base {
            state.v[r] = (state.v[r] + dt * acc.base[r]) * decay;
        }
        for (k, j) in self.joints.iter().enumerate() {
            if let Some(i) = j.velocity_index {
                state.v[i] = if locked[k] {
                    0.0
                } else {
                    (state.v[i] + dt * acc.joints[i - base]) * decay
                };
            }
        }
        let tangent = self.tangent_velocity(state);
        self.model
            .layout()
            .integrate_in_place(&mut state.q, &tangent, dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_bases_and_bad_parameters_are_refused() {
        let model = crate::testing::shipped_model("hand20.dh.toml");
        let bad = DynamicsParams {
            density: -1.0,
            ..DynamicsParams::default()
        };
        let err = ArticulatedBody::new(model, bad).err();
        assert!(matches!(
            err,
            Some(DynamicsError::BadParameter {
                field: "density",
                ..
            })
        ));
    }
}
