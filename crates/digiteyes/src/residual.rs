//! The residual model (section 5.1) and its Jacobian (eqs. 6-10).
//!
//! * **Link residual** (eq. 3): for points `p_k` along the model's cylinder axis (by default its
//!   two ends), the signed image distance `n . pi(p_k(q)) - d` to the measured line
//!   `n . x = d` (`n` unit). Its gradient (eq. 6) is the kinematic Jacobian of the point
//!   projected on the line normal: `n^T dpi/dP R_cw dp/dq`.
//! * **Tip residual**: the 2-D vector `pi(c(q)) - t` from the measured tip `t` to the projected
//!   tip centre; its Jacobian (eq. 7) is `dpi/dP R_cw dc/dq`.
//!
//! `dp/dq` comes from the kinematics library in world coordinates (revolute columns
//! `a x (p - o)`, eq. 8; palm translation, eq. 9; the four raw quaternion components
//! `omega_j x (p - t)` with `omega_j = 2 E(q) e_j`, eq. 10 and appendix A; or, for the
//! tangent-space variant, a world rotation vector), is rotated into each camera's frame by
//! `R_cw` and chained with `kinematics::Camera::projection_jacobian` (orthographic, as in the
//! paper, or pinhole). The residuals of every camera are concatenated (section 5.3): a link
//! measured in one view only still contributes its rows.
//!
//! Residuals are produced row by row into a [`RowSink`]: the Gauss-Newton solver accumulates
//! its normal equations directly ([`crate::solve::NormalEquations`]), tests collect dense
//! matrices ([`DenseResiduals`]). Each row carries the state columns that can be non-zero (its
//! link's support), which keeps accumulation cheap.

use crate::features::FeatureModel;
use crate::geometry::MIN_DEPTH_M;
use crate::measure::ViewMeasurements;
use kinematics::{Camera, Model, PointJacobian, Poses, Projection, Wrt};
use nalgebra::{DMatrix, DVector, Point3, RowVector3, Vector2};
use std::sync::Arc;

/// Receives residual rows.
pub trait RowSink {
    /// One residual `value` (px) with Jacobian entries `jacobian[c]` for the columns `c` in
    /// `columns` (every other entry is zero; `jacobian` has the full column count).
    fn row(&mut self, columns: &[usize], jacobian: &[f64], value: f64);
}

/// Everything the residual needs besides the state.
pub struct ResidualContext<'a> {
    /// The body model.
    pub model: &'a Model,
    /// Its features.
    pub features: &'a FeatureModel,
    /// The cameras, in the order of `measurements`.
    pub cameras: &'a [Arc<Camera>],
    /// Per camera, the measured features.
    pub measurements: &'a [ViewMeasurements],
    /// Fractions along each link axis where link residuals are taken.
    pub link_points: &'a [f64],
    /// Columns of the Jacobian: raw state or tangent space.
    pub wrt: Wrt,
}

/// Reusable buffers for producing residual rows.
#[derive(Clone, Debug)]
pub struct ResidualBuffers {
    point_jacobian: PointJacobian,
    row: Vec<f64>,
}

impl ResidualBuffers {
    /// Buffers for Jacobians with `columns` columns.
    pub fn new(columns: usize) -> Self {
        Self {
            point_jacobian: PointJacobian::zeros(columns),
            row: vec![0.0; columns],
        }
    }

    /// Resizes the buffers for Jacobians with `columns` columns (no-op when they fit).
    fn ensure(&mut self, columns: usize) {
        if self.point_jacobian.ncols() != columns {
            *self = Self::new(columns);
        }
    }
}

/// The link-residual fractions for `count` points along an axis: evenly from one end to the
/// other (`count >= 2`; one point sits at the middle).
pub fn link_point_fractions(count: usize) -> Vec<f64> {
    match count {
        0 | 1 => vec![0.5],
        n => (0..n).map(|k| k as f64 / (n - 1) as f64).collect(),
    }
}

/// The camera-frame derivative rows `w^T dpi/dP R_cw` for image direction `w`.
#[inline]
fn image_gradient(camera: &Camera, p_camera: &Point3<f64>, w: &Vector2<f64>) -> RowVector3<f64> {
    let jp = camera.projection_jacobian(p_camera);
    let r = camera.camera_from_world().rotation.matrix();
    (w.transpose() * jp) * r
}

/// Fills `row[c] = g . J[:, c]` for the active columns.
#[inline]
fn chain(g: &RowVector3<f64>, jacobian: &PointJacobian, columns: &[usize], row: &mut [f64]) {
    for &c in columns {
        let col = jacobian.column(c);
        row[c] = g[0] * col[0] + g[1] * col[1] + g[2] * col[2];
    }
}

fn visible(camera: &Camera, p: &Point3<f64>) -> bool {
    camera.projection() == Projection::Orthographic || p.z > MIN_DEPTH_M
}

/// Produces every residual row at the link poses `poses` (forward kinematics of the state).
pub fn residual_rows(
    ctx: &ResidualContext<'_>,
    poses: &Poses,
    buffers: &mut ResidualBuffers,
    sink: &mut impl RowSink,
) {
    buffers.ensure(ctx.model.layout().columns(ctx.wrt));
    let ResidualBuffers {
        point_jacobian,
        row,
    } = buffers;
    for (i, f) in ctx.features.links.iter().enumerate() {
        if ctx.measurements.iter().all(|m| m.lines[i].is_none()) {
            continue;
        }
        let columns = ctx.features.columns_of(f.link).get(ctx.wrt);
        for &t in ctx.link_points {
            let p_world = poses.point_in_world(f.link, &f.axis_point_in_link(t));
            ctx.model
                .point_jacobian_into(poses, f.link, &p_world, ctx.wrt, point_jacobian);
            for (camera, measured) in ctx.cameras.iter().zip(ctx.measurements) {
                let Some(line) = &measured.lines[i] else {
                    continue;
                };
                let p = camera.point_in_camera(&p_world);
                if !visible(camera, &p) {
                    continue;
                }
                let value = line.distance(&camera.project_camera_point(&p));
                chain(
                    &image_gradient(camera, &p, &line.normal),
                    point_jacobian,
                    columns,
                    row,
                );
                sink.row(columns, row, value);
            }
        }
    }
    for (i, f) in ctx.features.tips.iter().enumerate() {
        if ctx.measurements.iter().all(|m| m.tips[i].is_none()) {
            continue;
        }
        let columns = ctx.features.columns_of(f.link).get(ctx.wrt);
        let p_world = poses.point_in_world(f.link, &f.centre_in_link);
        ctx.model
            .point_jacobian_into(poses, f.link, &p_world, ctx.wrt, point_jacobian);
        for (camera, measured) in ctx.cameras.iter().zip(ctx.measurements) {
            let Some(tip) = &measured.tips[i] else {
                continue;
            };
            let p = camera.point_in_camera(&p_world);
            if !visible(camera, &p) {
                continue;
            }
            let offset = camera.project_camera_point(&p) - tip.point_px;
            for (axis, value) in [(Vector2::x(), offset.x), (Vector2::y(), offset.y)] {
                chain(
                    &image_gradient(camera, &p, &axis),
                    point_jacobian,
                    columns,
                    row,
                );
                sink.row(columns, row, value);
            }
        }
    }
}

/// A sink that keeps every row: the residual vector and the dense Jacobian (for tests,
/// analysis and the Cramér-Rao floor; the tracker itself never builds these).
#[derive(Clone, Debug, Default)]
pub struct DenseResiduals {
    columns: usize,
    values: Vec<f64>,
    jacobian: Vec<f64>,
}

impl DenseResiduals {
    /// An empty collection for Jacobians of `columns` columns.
    pub fn new(columns: usize) -> Self {
        Self {
            columns,
            ..Self::default()
        }
    }

    /// The residual vector R (px).
    pub fn residual(&self) -> DVector<f64> {
        DVector::from_column_slice(&self.values)
    }

    /// The Jacobian dR/dq (rows x columns).
    pub fn jacobian(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.values.len(), self.columns, &self.jacobian)
    }
}

impl RowSink for DenseResiduals {
    fn row(&mut self, columns: &[usize], jacobian: &[f64], value: f64) {
        self.values.push(value);
        let start = self.jacobian.len();
        self.jacobian.resize(start + self.columns, 0.0);
        for &c in columns {
            self.jacobian[start + c] = jacobian[c];
        }
    }
}

/// The residual vector and Jacobian at state `q` (allocating; for tests and analysis).
pub fn dense_residuals(
    ctx: &ResidualContext<'_>,
    q: &[f64],
) -> Result<DenseResiduals, kinematics::StateError> {
    let poses = ctx.model.forward(q)?;
    let columns = ctx.model.layout().columns(ctx.wrt);
    let mut buffers = ResidualBuffers::new(columns);
    let mut dense = DenseResiduals::new(columns);
    residual_rows(ctx, &poses, &mut buffers, &mut dense);
    Ok(dense)
}
