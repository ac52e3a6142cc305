//! Shared helpers: shipped models, rigs, ideal measurements, errors against the truth.

use digiteyes::measure::ViewMeasurements;
use digiteyes::residual::{ResidualContext, dense_residuals, link_point_fractions};
use digiteyes::{FeatureModel, synthetic};
use kinematics::{Camera, Model, ParamKind, Projection, Wrt};
use std::path::PathBuf;
use std::sync::Arc;

/// The repository's robots/ folder.
pub fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

/// A shipped model by file name.
pub fn model(file: &str) -> Arc<Model> {
    let path = robots().join(file);
    Arc::new(kinematics::load_model(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

/// The two-camera hand rig's cameras.
pub fn hand_cameras(model: &Arc<Model>, projection: Projection) -> Vec<Arc<Camera>> {
    synthetic::hand27_rig(Arc::clone(model), projection)
        .expect("rig")
        .cameras
}

/// Perfect measurements of every feature at state `q`, per camera.
pub fn ideal(
    model: &Model,
    features: &FeatureModel,
    cameras: &[Arc<Camera>],
    q: &[f64],
) -> Vec<ViewMeasurements> {
    let poses = model.forward(q).expect("state");
    cameras
        .iter()
        .map(|c| ViewMeasurements::ideal(features, c, &poses))
        .collect()
}

/// Residual vector and Jacobian at `q` for fixed measurements.
pub fn residuals(
    model: &Model,
    features: &FeatureModel,
    cameras: &[Arc<Camera>],
    measurements: &[ViewMeasurements],
    wrt: Wrt,
    q: &[f64],
) -> (nalgebra::DVector<f64>, nalgebra::DMatrix<f64>) {
    let points = link_point_fractions(2);
    let ctx = ResidualContext {
        model,
        features,
        cameras,
        measurements,
        link_points: &points,
        wrt,
    };
    let dense = dense_residuals(&ctx, q).expect("state");
    (dense.residual(), dense.jacobian())
}

/// Mean absolute joint-angle error (degrees) over the joint parameters.
pub fn joint_error_deg(model: &Model, estimate: &[f64], truth: &[f64]) -> f64 {
    let (sum, n) = model
        .layout()
        .params()
        .iter()
        .zip(estimate.iter().zip(truth))
        .filter(|(p, _)| matches!(p.kind, ParamKind::JointAngle(_)))
        .fold((0.0, 0), |(s, n), (_, (e, t))| (s + (e - t).abs(), n + 1));
    (sum / n as f64).to_degrees()
}

/// Palm (base) position error (mm).
pub fn palm_error_mm(estimate: &[f64], truth: &[f64]) -> f64 {
    let d: f64 = (0..3).map(|k| (estimate[k] - truth[k]).powi(2)).sum();
    d.sqrt() * 1e3
}
