//! State estimation (section 5.2): Gauss-Newton with a constant diagonal stabiliser,
//!
//! ```text
//! q_{k+1} = q_k - (J^T J + S)^-1 J^T R          (eq. 5)
//! ```
//!
//! with `J` and `R` evaluated at `q_k` on the measurements of the current frame (they are
//! measured once per pass, at the estimate the pass starts from, and stay fixed while the state
//! iterates).
//! After each step the state is projected back onto its feasible set: joint limits are
//! clamped and the palm quaternion is renormalised (`kinematics::StateLayout::project`).
//!
//! Two parameterisations of the palm rotation:
//!
//! * [`Wrt::Raw`] (the paper): the step is taken in the 4 raw quaternion components. `J` has
//!   a null direction along `q` itself (the rotation depends on `q / |q|` only); `S` makes the
//!   system invertible and, being the same on all four components, leaves that direction out
//!   of the step.
//! * [`Wrt::Tangent`]: the step is a world-frame rotation vector applied as `Exp(dr) R`
//!   (`kinematics::StateLayout::integrate`), one column fewer and no null direction.
//!
//! Optionally (the tracker's default, not the paper's), rows are weighted with the Huber loss:
//! a residual beyond `huber_px` enters with weight `huber_px / |r|`, re-evaluated at every
//! step (iteratively reweighted least squares), so that one mismeasured feature, for instance
//! a short distal link whose axis line was fitted to a neighbour's edge, pulls with a bounded
//! force instead of one growing with its residual.
//!
//! `S` has one value per kind of state column, in px^2 per unit^2 of that column (see
//! [`Stabiliser`]); the normal equations are accumulated directly from residual rows and solved
//! by an in-place Cholesky factorisation, so a frame allocates nothing.

use crate::residual::{ResidualBuffers, ResidualContext, RowSink, residual_rows};
use kinematics::{BaseKind, Model, ParamKind, Poses, StateError, StateLayout, Wrt};

/// The diagonal of `S`, per kind of state column (px^2 per unit^2: a value `s` makes moving
/// that column by `1 / sqrt(s)` units cost as much as a 1 px residual).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stabiliser {
    /// Joint angles and a planar base's yaw (px^2 / rad^2).
    pub angle: f64,
    /// Base translation (px^2 / m^2).
    pub translation: f64,
    /// Raw quaternion components (px^2 per unit^2).
    pub quaternion: f64,
    /// Tangent-space base rotation (px^2 / rad^2).
    pub rotation: f64,
}

impl Default for Stabiliser {
    /// 1 px of residual is worth 0.1 rad of a joint, 1 cm of palm translation, 0.05 of a
    /// quaternion component (about 0.1 rad) or 0.1 rad of tangent rotation. These are our
    /// choices: the paper's values are not given.
    fn default() -> Self {
        Self {
            angle: 100.0,
            translation: 1.0e4,
            quaternion: 400.0,
            rotation: 100.0,
        }
    }
}

impl Stabiliser {
    /// The diagonal of `S` for `layout`'s columns with respect to `wrt`, into `out`.
    pub fn diagonal_into(&self, layout: &StateLayout, wrt: Wrt, out: &mut Vec<f64>) {
        out.clear();
        let tangent_base = wrt == Wrt::Tangent && layout.base() == BaseKind::Floating;
        for p in layout.params() {
            let value = match p.kind {
                ParamKind::BaseTranslation(_) | ParamKind::PlanarPosition(_) => self.translation,
                ParamKind::BaseQuaternion(0) if tangent_base => continue,
                ParamKind::BaseQuaternion(_) if tangent_base => self.rotation,
                ParamKind::BaseQuaternion(_) => self.quaternion,
                ParamKind::JointDisplacement(_) => self.translation,
                ParamKind::PlanarYaw | ParamKind::JointAngle(_) => self.angle,
            };
            out.push(value);
        }
    }
}

/// Normal equations `J^T J` (lower triangle) and `J^T R`, accumulated row by row, optionally
/// with Huber weights (see [`NormalEquations::set_huber_px`]).
#[derive(Clone, Debug)]
pub struct NormalEquations {
    n: usize,
    huber_px: f64,
    /// Row-major n x n; only the lower triangle is accumulated.
    jtj: Vec<f64>,
    jtr: Vec<f64>,
    cost: f64,
    squares: f64,
    rows: usize,
}

impl Default for NormalEquations {
    fn default() -> Self {
        Self {
            n: 0,
            huber_px: f64::INFINITY,
            jtj: Vec::new(),
            jtr: Vec::new(),
            cost: 0.0,
            squares: 0.0,
            rows: 0,
        }
    }
}

impl NormalEquations {
    /// Rows whose residual exceeds `huber_px` in magnitude enter with the Huber weight
    /// `huber_px / |r|` (iteratively reweighted least squares: the linear tail of the Huber
    /// loss), and the cost becomes the Huber loss `2 k |r| - k^2` for them; `f64::INFINITY`
    /// (the default) is plain least squares.
    pub fn set_huber_px(&mut self, huber_px: f64) {
        self.huber_px = huber_px;
    }

    /// Zeroed equations for `n` columns (reusing the buffers).
    pub fn reset(&mut self, n: usize) {
        self.n = n;
        self.jtj.clear();
        self.jtj.resize(n * n, 0.0);
        self.jtr.clear();
        self.jtr.resize(n, 0.0);
        self.cost = 0.0;
        self.squares = 0.0;
        self.rows = 0;
    }

    /// The minimised cost: the sum of squared residuals, with Huber losses for rows beyond
    /// the threshold (px^2).
    pub fn cost(&self) -> f64 {
        self.cost
    }

    /// Sum of squared residuals, unweighted (px^2).
    pub fn squared_sum(&self) -> f64 {
        self.squares
    }

    /// Residual rows accumulated.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// `J^T R`.
    pub fn gradient(&self) -> &[f64] {
        &self.jtr
    }
}

impl RowSink for NormalEquations {
    #[inline]
    fn row(&mut self, columns: &[usize], jacobian: &[f64], value: f64) {
        let magnitude = value.abs();
        let (weight, loss) = if magnitude <= self.huber_px {
            (1.0, value * value)
        } else {
            let k = self.huber_px;
            (k / magnitude, k * (2.0 * magnitude - k))
        };
        self.cost += loss;
        self.squares += value * value;
        self.rows += 1;
        let n = self.n;
        for (k, &a) in columns.iter().enumerate() {
            let ja = weight * jacobian[a];
            self.jtr[a] += ja * value;
            let row = &mut self.jtj[a * n..(a + 1) * n];
            for &b in &columns[..=k] {
                row[b] += ja * jacobian[b];
            }
        }
    }
}

/// Solves `(J^T J + diag(s)) x = -J^T R` into `x` with `work` as scratch; `false` if the
/// matrix is not positive definite (it always is for `s > 0`).
pub fn solve_damped(
    ne: &NormalEquations,
    s: &[f64],
    work: &mut Vec<f64>,
    x: &mut Vec<f64>,
) -> bool {
    let n = ne.n;
    work.clear();
    work.extend_from_slice(&ne.jtj);
    for (i, si) in s.iter().enumerate().take(n) {
        work[i * n + i] += si;
    }
    if !cholesky_in_place(work, n) {
        return false;
    }
    x.clear();
    x.extend(ne.jtr.iter().map(|g| -g));
    cholesky_solve_in_place(work, n, x);
    x.iter().all(|v| v.is_finite())
}

/// Lower Cholesky factor of the symmetric matrix whose lower triangle is in `a` (row-major),
/// in place. `false` if a pivot is not positive.
fn cholesky_in_place(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let (done, rest) = a.split_at_mut(j * n);
        let row_j = &mut rest[..n];
        // Row j: l_jk for k < j from the rows above, then the pivot.
        for k in 0..j {
            let row_k = &done[k * n..k * n + k];
            let s = row_j[k] - dot(&row_j[..k], row_k);
            row_j[k] = s / done[k * n + k];
        }
        let d = row_j[j] - dot(&row_j[..j], &row_j[..j]);
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        row_j[j] = d.sqrt();
    }
    true
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Solves `L L^T x = b` in place for the factor from [`cholesky_in_place`].
fn cholesky_solve_in_place(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let row = &l[i * n..i * n + i + 1];
        b[i] = (b[i] - dot(&row[..i], &b[..i])) / row[i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// What one Gauss-Newton run did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Steps taken.
    pub iterations: u32,
    /// Residual rows (at the last evaluation).
    pub rows: usize,
    /// The minimised cost before the first step (px^2; see [`NormalEquations::cost`]).
    pub initial_cost: f64,
    /// The minimised cost at the returned state (px^2).
    pub final_cost: f64,
    /// Sum of squared residuals at the returned state, unweighted (px^2).
    pub final_squared_px2: f64,
}

impl SolveReport {
    /// Root-mean-square residual at the returned state, unweighted (px); 0 without rows.
    pub fn rms_px(&self) -> f64 {
        if self.rows == 0 {
            0.0
        } else {
            (self.final_squared_px2 / self.rows as f64).sqrt()
        }
    }
}

/// Gauss-Newton settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveSettings {
    /// Parameterisation of the palm rotation.
    pub wrt: Wrt,
    /// Largest number of steps per pass.
    pub iterations: u32,
    /// Stop when no component of a step exceeds this (radians, metres, quaternion units).
    pub step_tolerance: f64,
    /// Stop when a step lowers the sum of squared residuals by less than this fraction.
    pub cost_tolerance: f64,
    /// The diagonal stabiliser.
    pub stabiliser: Stabiliser,
    /// Residuals beyond this (px) are down-weighted with the Huber loss; `f64::INFINITY` for
    /// the paper's plain least squares.
    pub huber_px: f64,
}

/// The Gauss-Newton solver's reusable buffers.
#[derive(Clone, Debug)]
pub struct GaussNewton {
    normal: NormalEquations,
    diagonal: Vec<f64>,
    work: Vec<f64>,
    step: Vec<f64>,
    previous: Vec<f64>,
    poses: Poses,
    buffers: ResidualBuffers,
}

impl GaussNewton {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.layout().len();
        Self {
            normal: NormalEquations::default(),
            diagonal: Vec::with_capacity(n),
            work: Vec::with_capacity(n * n),
            step: Vec::with_capacity(n),
            previous: Vec::with_capacity(n),
            poses: Poses::for_model(model),
            buffers: ResidualBuffers::new(n),
        }
    }

    /// The link poses at the state of the last evaluation.
    pub fn poses(&self) -> &Poses {
        &self.poses
    }

    fn evaluate(&mut self, ctx: &ResidualContext<'_>, q: &[f64]) -> Result<(), StateError> {
        ctx.model.forward_into(q, &mut self.poses)?;
        self.normal.reset(ctx.model.layout().columns(ctx.wrt));
        residual_rows(ctx, &self.poses, &mut self.buffers, &mut self.normal);
        Ok(())
    }

    /// Runs up to `settings.iterations` steps of eq. 5 from `q` (updated in place, always
    /// feasible). It stops early when the step or the relative decrease of the cost falls
    /// below the tolerances, and undoes a step that raised the cost (then stops): the returned
    /// state is never worse than the start.
    pub fn run(
        &mut self,
        ctx: &ResidualContext<'_>,
        settings: &SolveSettings,
        q: &mut [f64],
    ) -> Result<SolveReport, StateError> {
        let layout = ctx.model.layout();
        settings
            .stabiliser
            .diagonal_into(layout, ctx.wrt, &mut self.diagonal);
        self.normal.set_huber_px(settings.huber_px);
        self.evaluate(ctx, q)?;
        let mut report = SolveReport {
            rows: self.normal.rows(),
            initial_cost: self.normal.cost(),
            final_cost: self.normal.cost(),
            final_squared_px2: self.normal.squared_sum(),
            iterations: 0,
        };
        while report.iterations < settings.iterations && self.normal.rows() > 0 {
            if !solve_damped(&self.normal, &self.diagonal, &mut self.work, &mut self.step) {
                break;
            }
            let largest = self.step.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            self.previous.clear();
            self.previous.extend_from_slice(q);
            apply_step(layout, ctx.wrt, q, &self.step);
            report.iterations += 1;
            self.evaluate(ctx, q)?;
            let cost = self.normal.cost();
            if cost > report.final_cost {
                // The linearisation overshot: keep the better state and stop.
                q.copy_from_slice(&self.previous);
                break;
            }
            let gain = (report.final_cost - cost) / report.final_cost.max(f64::MIN_POSITIVE);
            report.rows = self.normal.rows();
            report.final_cost = cost;
            report.final_squared_px2 = self.normal.squared_sum();
            if largest < settings.step_tolerance || gain < settings.cost_tolerance {
                break;
            }
        }
        Ok(report)
    }
}

/// `q <- project(q + step)` (raw) or `q <- project(integrate(q, step))` (tangent).
pub fn apply_step(layout: &StateLayout, wrt: Wrt, q: &mut [f64], step: &[f64]) {
    match wrt {
        Wrt::Raw => q.iter_mut().zip(step).for_each(|(v, d)| *v += d),
        Wrt::Tangent => layout.integrate_in_place(q, step, 1.0),
    }
    layout.project(q);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One unknown `x` seen by four rows `x - 0` and one outlier row `x - 10`: least squares
    /// lands at the mean 2, the Huber weights keep it near the inliers.
    #[test]
    fn huber_weights_bound_an_outliers_pull() {
        let solve = |huber_px: f64| {
            let mut ne = NormalEquations::default();
            ne.set_huber_px(huber_px);
            let mut x = 0.0;
            for _ in 0..20 {
                ne.reset(1);
                for target in [0.0, 0.0, 0.0, 0.0, 10.0] {
                    ne.row(&[0], &[1.0], x - target);
                }
                let (mut work, mut step) = (Vec::new(), Vec::new());
                assert!(solve_damped(&ne, &[1e-9], &mut work, &mut step));
                x += step[0];
            }
            (x, ne)
        };
        let (plain, ne) = solve(f64::INFINITY);
        assert!((plain - 2.0).abs() < 1e-9, "{plain}");
        assert!((ne.cost() - ne.squared_sum()).abs() < 1e-9);
        let (robust, ne) = solve(1.0);
        // Fixed point of IRLS: 4 x = 1 (the outlier's bounded pull), x = 0.25.
        assert!((robust - 0.25).abs() < 1e-6, "{robust}");
        assert!(ne.cost() < ne.squared_sum());
    }

    #[test]
    fn cholesky_solves_a_damped_system() {
        // J = [[1, 2], [0, 1], [1, 0]], R = [1, 2, 3], S = diag(0.5, 0.25).
        let mut ne = NormalEquations::default();
        ne.reset(2);
        ne.row(&[0, 1], &[1.0, 2.0], 1.0);
        ne.row(&[1], &[0.0, 1.0], 2.0);
        ne.row(&[0], &[1.0, 0.0], 3.0);
        assert_eq!(ne.rows(), 3);
        assert!((ne.cost() - 14.0).abs() < 1e-12);
        let (mut work, mut x) = (Vec::new(), Vec::new());
        assert!(solve_damped(&ne, &[0.5, 0.25], &mut work, &mut x));
        // (J^T J + S) = [[2.5, 2], [2, 5.25]], J^T R = [4, 4].
        let a = nalgebra::Matrix2::new(2.5, 2.0, 2.0, 5.25);
        let expected = -(a.try_inverse().expect("invertible") * nalgebra::Vector2::new(4.0, 4.0));
        assert!((x[0] - expected[0]).abs() < 1e-12 && (x[1] - expected[1]).abs() < 1e-12);
        // Without damping the singular direction makes it fail.
        let mut singular = NormalEquations::default();
        singular.reset(2);
        singular.row(&[0], &[1.0, 0.0], 1.0);
        assert!(!solve_damped(&singular, &[0.0, 0.0], &mut work, &mut x));
    }
}
