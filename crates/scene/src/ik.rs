//! Damped least-squares inverse kinematics for `reach` scripts.
//!
//! Solves for joint values that put a point fixed to a link at a world target (and,
//! optionally, the link frame at a world orientation), moving only the chosen joints:
//! `dq = J^T (J J^T + lambda^2 I)^-1 e`, with `J` the kinematics crate's tangent-space point
//! Jacobian (position rows) stacked over the frame Jacobian's angular rows, `e` the position
//! error and `rho` times the rotation error (the logarithm of `R_target R^T`, world frame;
//! `rho` = 0.1 m/rad makes a 0.1 rad error weigh like 1 cm). Each step is scaled down (its
//! direction kept) until no revolute joint moves more than 0.2 rad and no prismatic joint
//! more than 2 cm, and projected onto the joint limits after each iteration. The solve is
//! deterministic: same model, start and goal, same answer.

use kinematics::{LinkId, Model, ParamKind, Wrt};
use nalgebra::{DMatrix, DVector, Point3, Rotation3, Vector3};

/// What a reach asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachGoal {
    /// The link that reaches.
    pub link: LinkId,
    /// The point on it (link frame, m).
    pub point_in_link: Point3<f64>,
    /// Where the point must go (world, m).
    pub target_world: Point3<f64>,
    /// The link frame's orientation at the goal (world), if constrained.
    pub rotation_world: Option<Rotation3<f64>>,
}

/// The outcome of a solve.
#[derive(Clone, Debug, PartialEq)]
pub struct IkSolution {
    /// The raw state found.
    pub state: Vec<f64>,
    /// Remaining position error (m).
    pub position_error_m: f64,
    /// Remaining orientation error (rad; 0 when unconstrained).
    pub rotation_error_rad: f64,
    /// Iterations (damped least-squares steps) taken.
    pub iterations: usize,
    /// Why the solve stopped.
    pub stop: IkStop,
}

/// Why [`solve`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IkStop {
    /// Both errors fell below their tolerances.
    Converged,
    /// The iteration budget ran out; the best state seen is returned.
    IterationLimit,
    /// Forward kinematics refused a state (it left the valid domain); the best state seen is
    /// returned.
    InvalidState,
    /// The damped normal equations could not be factored (non-finite Jacobian or error); the
    /// best state seen is returned.
    SingularStep,
}

/// Weight of orientation errors against position errors (m per rad).
const ROTATION_WEIGHT_M_PER_RAD: f64 = 0.1;
/// Damping (same units as the weighted error).
const DAMPING: f64 = 0.01;
/// Largest change of one revolute or continuous joint per iteration (rad).
const MAX_STEP_RAD: f64 = 0.2;
/// Largest change of one prismatic joint per iteration (m).
const MAX_STEP_M: f64 = 0.02;

/// The step limit of raw parameter `raw`: metres for prismatic joints, radians otherwise.
fn step_limit(model: &Model, raw: usize) -> f64 {
    match model.layout().params().get(raw).map(|p| p.kind) {
        Some(ParamKind::JointDisplacement(_)) => MAX_STEP_M,
        _ => MAX_STEP_RAD,
    }
}
/// Converged when the position error is below this (m)...
pub const POSITION_TOLERANCE_M: f64 = 1e-5;
/// ... and the orientation error below this (rad).
pub const ROTATION_TOLERANCE_RAD: f64 = 1e-4;
const MAX_ITERATIONS: usize = 500;

/// Solves the reach from `start`, moving only the raw parameters `params` (joints).
pub fn solve(model: &Model, start: &[f64], params: &[usize], goal: &ReachGoal) -> IkSolution {
    let layout = model.layout();
    let base = layout.base();
    let tangent_of = |raw: usize| raw - base.raw_len() + base.tangent_len();
    let rows = if goal.rotation_world.is_some() { 6 } else { 3 };
    let mut q = start.to_vec();
    let limits: Vec<f64> = params.iter().map(|&raw| step_limit(model, raw)).collect();
    let mut best = (f64::INFINITY, q.clone(), 0.0, 0.0);
    let mut iterations = 0;
    let mut stop = IkStop::IterationLimit;
    while iterations < MAX_ITERATIONS {
        let Ok(poses) = model.forward(&q) else {
            stop = IkStop::InvalidState;
            break;
        };
        let world_from_link = poses.world_from_link(goal.link);
        let point_world = world_from_link * goal.point_in_link;
        let position_error = goal.target_world - point_world;
        let rotation_error = goal
            .rotation_world
            .map(|r| (r * world_from_link.rotation.inverse()).scaled_axis())
            .unwrap_or_else(Vector3::zeros);
        let cost = position_error.norm() + ROTATION_WEIGHT_M_PER_RAD * rotation_error.norm();
        if cost < best.0 {
            best = (
                cost,
                q.clone(),
                position_error.norm(),
                rotation_error.norm(),
            );
        }
        if position_error.norm() < POSITION_TOLERANCE_M
            && rotation_error.norm() < ROTATION_TOLERANCE_RAD
        {
            return IkSolution {
                state: q,
                position_error_m: position_error.norm(),
                rotation_error_rad: rotation_error.norm(),
                iterations,
                stop: IkStop::Converged,
            };
        }
        let point_j = model.point_jacobian(&poses, goal.link, &point_world, Wrt::Tangent);
        let frame_j = model.frame_jacobian(&poses, goal.link, Wrt::Tangent);
        let mut j = DMatrix::zeros(rows, params.len());
        for (c, &raw) in params.iter().enumerate() {
            let col = tangent_of(raw);
            for r in 0..3 {
                j[(r, c)] = point_j[(r, col)];
            }
            if rows == 6 {
                for r in 0..3 {
                    j[(3 + r, c)] = ROTATION_WEIGHT_M_PER_RAD * frame_j[(3 + r, col)];
                }
            }
        }
        let mut e = DVector::zeros(rows);
        e.fixed_rows_mut::<3>(0).copy_from(&position_error);
        if rows == 6 {
            e.fixed_rows_mut::<3>(3)
                .copy_from(&(rotation_error * ROTATION_WEIGHT_M_PER_RAD));
        }
        let jjt = &j * j.transpose() + DMatrix::identity(rows, rows) * (DAMPING * DAMPING);
        let Some(y) = jjt.cholesky().map(|c| c.solve(&e)) else {
            stop = IkStop::SingularStep;
            break;
        };
        let dq = j.transpose() * y;
        let scale = step_scale(dq.as_slice(), &limits);
        for (c, &raw) in params.iter().enumerate() {
            q[raw] += scale * dq[c];
        }
        layout.clamp(&mut q);
        iterations += 1;
    }
    IkSolution {
        state: best.1,
        position_error_m: best.2,
        rotation_error_rad: best.3,
        iterations,
        stop,
    }
}

/// The factor in (0, 1] that brings every `|dq[c]|` within `limits[c]`, keeping the step's
/// direction (1 when it already fits).
fn step_scale(dq: &[f64], limits: &[f64]) -> f64 {
    dq.iter()
        .zip(limits)
        .filter(|(d, limit)| d.abs() > **limit)
        .map(|(d, limit)| limit / d.abs())
        .fold(1.0, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::load_model;
    use std::path::Path;

    fn kuka() -> Model {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/kuka_lwr4_sdh2.urdf");
        load_model(path).expect("the shipped KUKA model loads")
    }

    #[test]
    fn reaches_a_reachable_point_and_orientation() {
        let model = kuka();
        let layout = model.layout();
        let arm: Vec<usize> = (0..7).collect();
        let mut q = layout.neutral();
        q[1] = 0.5;
        q[3] = -1.0;
        q[5] = 0.6;
        let poses = model.forward(&q).expect("valid");
        let palm = model.link_id("sdh2_palm_link").expect("palm exists");
        let target = poses.world_from_link(palm);
        let goal = ReachGoal {
            link: palm,
            point_in_link: Point3::origin(),
            target_world: Point3::from(target.translation.vector),
            rotation_world: Some(target.rotation),
        };
        let sol = solve(&model, &layout.neutral(), &arm, &goal);
        assert!(sol.position_error_m < POSITION_TOLERANCE_M, "{sol:?}");
        assert!(sol.rotation_error_rad < ROTATION_TOLERANCE_RAD, "{sol:?}");
        assert!(layout.within_limits(&sol.state));
    }

    #[test]
    fn unreachable_points_report_the_miss() {
        let model = kuka();
        let palm = model.link_id("sdh2_palm_link").expect("palm exists");
        let goal = ReachGoal {
            link: palm,
            point_in_link: Point3::origin(),
            target_world: Point3::new(3.0, 0.0, 0.5),
            rotation_world: None,
        };
        let sol = solve(
            &model,
            &model.layout().neutral(),
            &(0..7).collect::<Vec<_>>(),
            &goal,
        );
        assert!(sol.position_error_m > 1.5, "{sol:?}");
        assert_eq!(sol.stop, IkStop::IterationLimit);
        assert_eq!(sol.iterations, MAX_ITERATIONS);
    }

    #[test]
    fn converged_solves_report_their_real_iteration_count() {
        let model = kuka();
        let palm = model.link_id("sdh2_palm_link").expect("palm exists");
        let start = model.layout().neutral();
        let here = *model.forward(&start).expect("valid").world_from_link(palm);
        let goal = ReachGoal {
            link: palm,
            point_in_link: Point3::origin(),
            target_world: Point3::from(here.translation.vector),
            rotation_world: None,
        };
        let sol = solve(&model, &start, &(0..7).collect::<Vec<_>>(), &goal);
        assert_eq!((sol.stop, sol.iterations), (IkStop::Converged, 0));
    }

    #[test]
    fn steps_are_limited_per_joint_kind() {
        let (rad, m) = (MAX_STEP_RAD, MAX_STEP_M);
        assert_eq!(step_scale(&[0.1, 0.01], &[rad, m]), 1.0);
        // A 10 cm prismatic step is cut to 2 cm although it is below 0.2.
        let scale = step_scale(&[0.05, 0.1], &[rad, m]);
        assert!((scale - 0.2).abs() < 1e-15, "{scale}");
        // The tightest joint decides, and the direction is kept.
        let scale = step_scale(&[-1.0, 0.04], &[rad, m]);
        assert!((scale - 0.2).abs() < 1e-15, "{scale}");
        // Revolute-only steps scale exactly as MAX_STEP_RAD / max |dq| (shipped results).
        let dq = [0.3, -0.7, 0.25];
        assert_eq!(step_scale(&dq, &[rad; 3]), rad / 0.7);
    }

    #[test]
    fn prismatic_joints_step_at_most_two_centimetres() {
        let text = r#"<robot name="slider"><link name="base"/><link name="carriage"/>
            <joint name="slide" type="prismatic"><parent link="base"/><child link="carriage"/>
            <axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
            </robot>"#;
        let model = kinematics::urdf::parse_urdf(text, Path::new("slider.urdf"), Path::new("."))
            .expect("valid URDF");
        let carriage = model.link_id("carriage").expect("link exists");
        let goal = ReachGoal {
            link: carriage,
            point_in_link: Point3::origin(),
            target_world: Point3::new(1.0, 0.0, 0.0),
            rotation_world: None,
        };
        let sol = solve(&model, &[0.0], &[0], &goal);
        assert_eq!(sol.stop, IkStop::Converged, "{sol:?}");
        // 1 m at no more than 2 cm a step: at least 50 steps (one per 2 cm, then the tail).
        assert!(sol.iterations >= 50, "{sol:?}");
        assert!((sol.state[0] - 1.0).abs() < POSITION_TOLERANCE_M);
    }
}
