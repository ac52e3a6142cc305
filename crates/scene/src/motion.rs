//! Ground-truth body motion: keyframes in joint space, then scripted motions layered on top.
//!
//! The motion is a pure function of time, `q(t)` in the model's raw state layout. It is built
//! in two layers:
//!
//! 1. **Keyframes**: every keyframe sets some state parameters by name; a parameter a
//!    keyframe does not mention keeps its value from the previous keyframe (the first keyframe
//!    starts from the neutral state, with a floating base at `body.base`). Each parameter is
//!    then interpolated through its keyframe values ([`crate::trajectory`]); a floating base's
//!    rotation is interpolated on the rotation manifold.
//! 2. **Scripts**, applied in file order, each over a time window with a C2 weight
//!    `w(t)` ([`Window`]): a *blend* moves a set of joints from the value the layers below give
//!    them towards targets, `q_j <- q_j + (target_j - q_j) w(t)` (finger flexion, grasp
//!    closure, and reaching, whose targets come from inverse kinematics at load time, see
//!    [`crate::ik`]); a *palm rotation* turns the base by `angle * w(t)` about a world axis
//!    (through a pivot, or the base origin). A blend of C2 functions with a C2 weight is C2,
//!    so the whole motion is as smooth as its interpolation scheme.

use crate::trajectory::{RotationTrack, ScalarTrack, Window};
use kinematics::BaseKind;
use nalgebra::{Point3, Quaternion, Unit, UnitQuaternion, Vector3};

/// One scripted motion, compiled to state-space form.
#[derive(Clone, Debug, PartialEq)]
pub enum Script {
    /// Moves raw parameters `params` towards `targets` with the window's weight.
    Blend {
        /// What the file called it (`finger_flexion`, `grasp_closure`, `reach`).
        kind: &'static str,
        /// Raw state indices.
        params: Vec<usize>,
        /// Target values (radians or metres), one per parameter.
        targets: Vec<f64>,
        /// When and how.
        window: Window,
    },
    /// Rotates the base by `angle_rad * w(t)` about a world axis.
    PalmRotation {
        /// Unit axis, world frame (the plane normal for a planar base).
        axis: Unit<Vector3<f64>>,
        /// Full rotation angle (radians).
        angle_rad: f64,
        /// World point the rotation turns the base position about (None: the base origin).
        pivot: Option<Point3<f64>>,
        /// When and how.
        window: Window,
    },
}

impl Script {
    /// The script's window.
    pub fn window(&self) -> &Window {
        match self {
            Script::Blend { window, .. } | Script::PalmRotation { window, .. } => window,
        }
    }
}

/// The ground-truth motion of a body.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    base: BaseKind,
    /// One track per raw parameter (the quaternion entries of a floating base are unused).
    tracks: Vec<ScalarTrack>,
    /// The floating base's rotation.
    base_rotation: Option<RotationTrack>,
    scripts: Vec<Script>,
}

impl Motion {
    /// A motion from per-parameter tracks, the base rotation (floating bases) and scripts.
    pub fn new(
        base: BaseKind,
        tracks: Vec<ScalarTrack>,
        base_rotation: Option<RotationTrack>,
        scripts: Vec<Script>,
    ) -> Self {
        Self {
            base,
            tracks,
            base_rotation,
            scripts,
        }
    }

    /// The scripts, in the order they are applied.
    pub fn scripts(&self) -> &[Script] {
        &self.scripts
    }

    /// Appends a script (the validator compiles reach scripts against the motion so far).
    pub(crate) fn push_script(&mut self, script: Script) {
        self.scripts.push(script);
    }

    /// The raw state at time `t` (s).
    pub fn state_at(&self, t: f64) -> Vec<f64> {
        self.state_with_scripts(t, self.scripts.len())
    }

    /// The raw state at `t` with only the first `n` scripts applied.
    pub fn state_with_scripts(&self, t: f64, n: usize) -> Vec<f64> {
        let mut q: Vec<f64> = self.tracks.iter().map(|tr| tr.value(t)).collect();
        if let (BaseKind::Floating, Some(rot)) = (self.base, &self.base_rotation) {
            write_quaternion(&mut q, &rot.rotation(t));
        }
        for script in self.scripts.iter().take(n) {
            self.apply(script, t, &mut q);
        }
        q
    }

    fn apply(&self, script: &Script, t: f64, q: &mut [f64]) {
        match script {
            Script::Blend {
                params,
                targets,
                window,
                ..
            } => {
                let w = window.weight(t);
                for (&p, &target) in params.iter().zip(targets) {
                    q[p] += (target - q[p]) * w;
                }
            }
            Script::PalmRotation {
                axis,
                angle_rad,
                pivot,
                window,
            } => {
                let angle = angle_rad * window.weight(t);
                match self.base {
                    BaseKind::Floating => {
                        let turn = UnitQuaternion::from_axis_angle(axis, angle);
                        let current = read_quaternion(q);
                        write_quaternion(q, &(turn * current));
                        if let Some(pivot) = pivot {
                            let p = Vector3::new(q[0], q[1], q[2]) - pivot.coords;
                            let moved = pivot.coords + turn * p;
                            q[..3].copy_from_slice(moved.as_slice());
                        }
                    }
                    BaseKind::Planar => q[2] += angle,
                    BaseKind::Fixed => {}
                }
            }
        }
    }
}

/// The floating-base quaternion of a raw state (components 3..7, w first).
pub(crate) fn read_quaternion(q: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[4], q[5], q[6]))
}

/// Writes a floating-base quaternion into a raw state without changing its sign (so that
/// the raw state stays continuous in time).
pub(crate) fn write_quaternion(q: &mut [f64], r: &UnitQuaternion<f64>) {
    let c = r.quaternion();
    q[3] = c.w;
    q[4] = c.i;
    q[5] = c.j;
    q[6] = c.k;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::{Interpolation, Profile};

    #[test]
    fn blend_moves_towards_target_and_back() {
        let tracks = vec![ScalarTrack::constant(0.1), ScalarTrack::constant(0.0)];
        let script = Script::Blend {
            kind: "finger_flexion",
            params: vec![0],
            targets: vec![1.0],
            window: Window {
                start_s: 1.0,
                duration_s: 2.0,
                profile: Profile::ThereAndBack { cycles: 1 },
            },
        };
        let m = Motion::new(BaseKind::Fixed, tracks, None, vec![script]);
        assert!((m.state_at(0.0)[0] - 0.1).abs() < 1e-12);
        assert!((m.state_at(2.0)[0] - 1.0).abs() < 1e-12);
        assert!((m.state_at(3.5)[0] - 0.1).abs() < 1e-12);
        assert_eq!(m.state_with_scripts(2.0, 0)[0], 0.1);
    }

    #[test]
    fn palm_rotation_turns_about_pivot() {
        let mut tracks: Vec<ScalarTrack> = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
            .iter()
            .map(|&v| ScalarTrack::constant(v))
            .collect();
        tracks.push(ScalarTrack::constant(0.0));
        let rot = RotationTrack::new(
            vec![0.0],
            vec![nalgebra::Rotation3::identity()],
            Interpolation::MinimumJerk,
        )
        .expect("one keyframe");
        let script = Script::PalmRotation {
            axis: Vector3::z_axis(),
            angle_rad: std::f64::consts::FRAC_PI_2,
            pivot: Some(Point3::origin()),
            window: Window {
                start_s: 0.0,
                duration_s: 1.0,
                profile: Profile::Ramp,
            },
        };
        let m = Motion::new(BaseKind::Floating, tracks, Some(rot), vec![script]);
        let q = m.state_at(2.0);
        assert!((q[0]).abs() < 1e-12 && (q[1] - 1.0).abs() < 1e-12);
        let r = read_quaternion(&q);
        assert!((r.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
