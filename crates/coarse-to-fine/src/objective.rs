//! The tracking objective and its step (Rauch et al. eqs. 5-9).
//!
//! Tasks are summed per link and cue; at the step they are averaged (eqs. 5-6), weighted
//! per link (`alpha_k`, `alpha_e` from the link's cue and the global `w_e`, eqs. 7-8) and
//! stacked, 3 rows per link. With `J` the stacked `d phi / d q` and `phi` the stacked averaged
//! `d_v`, the Gauss-Newton step on `|phi|^2` over the active columns is
//!
//! ```text
//! delta = -(J^T J + lambda^2 I)^-1 J^T phi
//! ```
//!
//! which is the paper's `q + J^+ phi` (eq. 9) once one notes that `d d_v / d q = -(I - l l^T
//! / |l|^2) J_kin` points against the model point's motion; `lambda` damps the
//! pseudo-inverse. The step is scaled down as a whole if any joint would move by more than
//! `max_step_rad`.
//!
//! With a temporal prior of weight `mu` (artrack's addition, [`Prior`]) the step also pays
//! `mu^2 |q + delta - q_0|^2` for leaving the frame's warm start `q_0`:
//! `delta = -(J^T J + (lambda^2 + mu^2) I)^-1 (J^T phi + mu^2 (q - q_0))`. Directions the
//! frame's tasks hardly observe then stay where the previous frame left them instead of
//! wandering over the iterations.

use crate::p2l::{LineOfSight, P2lTask};
use crate::switching::Cue;
use kinematics::{LinkId, Model, Poses, Wrt};
use nalgebra::{DMatrix, DVector, Matrix3xX, Point3, Vector3};

/// Summed tasks of one link and one cue.
#[derive(Clone, Debug, PartialEq)]
struct TaskSum {
    jacobian: Matrix3xX<f64>,
    d_v: Vector3<f64>,
    count: usize,
}

impl TaskSum {
    fn new(columns: usize) -> Self {
        Self {
            jacobian: Matrix3xX::zeros(columns),
            d_v: Vector3::zeros(),
            count: 0,
        }
    }

    fn clear(&mut self) {
        self.jacobian.fill(0.0);
        self.d_v.fill(0.0);
        self.count = 0;
    }
}

/// The per-link task sums of one iteration.
pub struct Objective {
    keypoint: Vec<TaskSum>,
    edge: Vec<TaskSum>,
    point_jacobian: Matrix3xX<f64>,
    columns: usize,
}

/// A temporal prior: the current offset from the frame's warm start and its weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prior<'a> {
    /// `q - q_0` in the tangent space (one entry per column).
    pub offset: &'a [f64],
    /// Weight `mu` (m: a joint offset of 1 rad costs like a task residual of `mu`).
    pub weight_m: f64,
}

/// How each link's averaged tasks are weighted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkWeights {
    /// `alpha_k`.
    pub keypoint: f64,
    /// `w_e alpha_e`.
    pub edge: f64,
}

impl LinkWeights {
    /// The paper's weights for a link on `cue` with global edge weight `w_e`: `alpha_k = 1`
    /// on keypoints, `alpha_e = 1` (times `w_e`) on edges and `alpha_k = keypoint_on_edges`
    /// there (the paper: 0; see `Params::keypoint_weight_on_edges`); `tracked = false` gives
    /// zero weights (links outside the current stage).
    pub fn of(cue: Cue, edge_weight: f64, keypoint_on_edges: f64, tracked: bool) -> Self {
        match (tracked, cue) {
            (false, _) => Self {
                keypoint: 0.0,
                edge: 0.0,
            },
            (true, Cue::Keypoints) => Self {
                keypoint: 1.0,
                edge: 0.0,
            },
            (true, Cue::Edges) => Self {
                keypoint: keypoint_on_edges,
                edge: edge_weight,
            },
        }
    }
}

impl Objective {
    /// Empty sums for `links` links and `columns` state columns.
    pub fn new(links: usize, columns: usize) -> Self {
        Self {
            keypoint: vec![TaskSum::new(columns); links],
            edge: vec![TaskSum::new(columns); links],
            point_jacobian: Matrix3xX::zeros(columns),
            columns,
        }
    }

    /// Forgets every task.
    pub fn clear(&mut self) {
        self.keypoint
            .iter_mut()
            .chain(&mut self.edge)
            .for_each(TaskSum::clear);
    }

    /// Number of tasks of `cue` summed for `link`.
    pub fn count(&self, cue: Cue, link: usize) -> usize {
        let sums = match cue {
            Cue::Keypoints => &self.keypoint,
            Cue::Edges => &self.edge,
        };
        sums.get(link).map_or(0, |s| s.count)
    }

    /// Adds the task of model point `point_world` on `link` against `line`, and returns it.
    pub fn add(
        &mut self,
        cue: Cue,
        model: &Model,
        poses: &Poses,
        link: LinkId,
        point_world: &Point3<f64>,
        line: &LineOfSight,
    ) -> P2lTask {
        let task = line.task(point_world);
        self.add_task(cue, model, poses, link, point_world, line, &task);
        task
    }

    /// Adds an already evaluated task (see [`Objective::add`]).
    #[allow(clippy::too_many_arguments)]
    pub fn add_task(
        &mut self,
        cue: Cue,
        model: &Model,
        poses: &Poses,
        link: LinkId,
        point_world: &Point3<f64>,
        line: &LineOfSight,
        task: &P2lTask,
    ) {
        let sums = match cue {
            Cue::Keypoints => &mut self.keypoint,
            Cue::Edges => &mut self.edge,
        };
        let Some(sum) = sums.get_mut(link.0) else {
            return;
        };
        model.point_jacobian_into(
            poses,
            link,
            point_world,
            Wrt::Tangent,
            &mut self.point_jacobian,
        );
        let m = line.task_projector(task);
        sum.jacobian.gemm(1.0, &m, &self.point_jacobian, 1.0);
        sum.d_v += task.d_v;
        sum.count += 1;
    }

    /// The damped Gauss-Newton step over the columns with `active[c] = true` (tangent
    /// space; zero on the others), with link weights from `weights(link)` and an optional
    /// temporal prior. `None` when no task carries weight or the system cannot be solved.
    pub fn step(
        &self,
        weights: impl Fn(usize) -> LinkWeights,
        active: &[bool],
        damping_m: f64,
        prior: Option<Prior>,
        max_step_rad: f64,
    ) -> Option<DVector<f64>> {
        let columns: Vec<usize> = (0..self.columns)
            .filter(|&c| active.get(c) == Some(&true))
            .collect();
        let n = columns.len();
        if n == 0 {
            return None;
        }
        let mut normal = DMatrix::<f64>::zeros(n, n);
        let mut gradient = DVector::<f64>::zeros(n);
        let mut rows = 0usize;
        let mut link_jacobian = Matrix3xX::<f64>::zeros(n);
        for (link, (kp, edge)) in self.keypoint.iter().zip(&self.edge).enumerate() {
            let w = weights(link);
            let mut phi = Vector3::zeros();
            link_jacobian.fill(0.0);
            let mut used = false;
            for (sum, weight) in [(kp, w.keypoint), (edge, w.edge)] {
                if sum.count == 0 || weight == 0.0 {
                    continue;
                }
                used = true;
                let scale = weight / sum.count as f64;
                phi += sum.d_v * scale;
                for (k, &c) in columns.iter().enumerate() {
                    let mut col = link_jacobian.column_mut(k);
                    col.axpy(scale, &sum.jacobian.column(c), 1.0);
                }
            }
            if !used {
                continue;
            }
            rows += 3;
            normal.gemm_tr(1.0, &link_jacobian, &link_jacobian, 1.0);
            gradient.gemv_tr(1.0, &link_jacobian, &phi, 1.0);
        }
        if rows == 0 {
            return None;
        }
        for k in 0..n {
            normal[(k, k)] += damping_m * damping_m;
        }
        if let Some(p) = prior {
            let mu2 = p.weight_m * p.weight_m;
            for (k, &c) in columns.iter().enumerate() {
                normal[(k, k)] += mu2;
                gradient[k] += mu2 * p.offset.get(c).copied().unwrap_or(0.0);
            }
        }
        let solved = normal.cholesky()?.solve(&(-gradient));
        if !solved.iter().all(|v| v.is_finite()) {
            return None;
        }
        let largest = solved.amax();
        let scale = if largest > max_step_rad {
            max_step_rad / largest
        } else {
            1.0
        };
        let mut delta = DVector::zeros(self.columns);
        for (k, &c) in columns.iter().enumerate() {
            delta[c] = solved[k] * scale;
        }
        Some(delta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prior_pulls_unobserved_joints_back_to_the_warm_start() {
        let model = kinematics::testing::shipped_model("kuka_lwr4_sdh2.urdf");
        let q = model.layout().neutral();
        let poses = model.forward(&q).unwrap_or_else(|e| panic!("{e}"));
        let link = LinkId(1); // moved by lwr_a1_joint only
        let p = poses.point_in_world(link, &Point3::new(0.07, 0.0, 0.2));
        // a line of sight passing 1 cm beside the point, along world z
        let line = LineOfSight {
            start: p + Vector3::new(0.0, 0.01, 0.5),
            direction: Vector3::z(),
        };
        let mut objective = Objective::new(model.links().len(), model.layout().tangent_len());
        objective.add(Cue::Keypoints, &model, &poses, link, &p, &line);
        let active = vec![true; model.layout().tangent_len()];
        let weights = |_| LinkWeights::of(Cue::Keypoints, 0.0, 0.0, true);
        let mut offset = vec![0.0; active.len()];
        offset[3] = 0.1; // lwr_a4_joint moved away from the warm start, unobserved here
        let (lambda, mu) = (0.01, 0.03);
        let prior = Prior {
            offset: &offset,
            weight_m: mu,
        };
        let step = objective
            .step(weights, &active, lambda, Some(prior), 10.0)
            .unwrap_or_else(|| panic!("a step"));
        let expected = -0.1 * mu * mu / (lambda * lambda + mu * mu);
        assert!((step[3] - expected).abs() < 1e-12, "{}", step[3]);
        // the observed joint still moves the point towards the line
        assert!(step[0].abs() > 1e-3);
        let without = objective
            .step(weights, &active, lambda, None, 10.0)
            .unwrap_or_else(|| panic!("a step"));
        assert_eq!(without[3], 0.0);
    }

    #[test]
    fn weights_follow_the_cue_and_the_stage() {
        assert_eq!(
            LinkWeights::of(Cue::Keypoints, 1.0, 0.0, true).keypoint,
            1.0
        );
        assert_eq!(LinkWeights::of(Cue::Edges, 0.0, 0.0, true).edge, 0.0);
        assert_eq!(LinkWeights::of(Cue::Edges, 1.0, 0.0, true).edge, 1.0);
        assert_eq!(LinkWeights::of(Cue::Edges, 1.0, 0.0, true).keypoint, 0.0);
        assert_eq!(LinkWeights::of(Cue::Edges, 1.0, 0.5, true).keypoint, 0.5);
        assert_eq!(LinkWeights::of(Cue::Edges, 1.0, 0.5, false).keypoint, 0.0);
        assert_eq!(LinkWeights::of(Cue::Edges, 1.0, 0.0, false).edge, 0.0);
    }
}
