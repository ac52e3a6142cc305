//! The estimator on synthetic features (no image): perfect measurements at a true state.

use crate::support::{hand_cameras, ideal, joint_error_deg, model, palm_error_mm, residuals};
use digiteyes::residual::{ResidualContext, link_point_fractions};
use digiteyes::solve::{GaussNewton, SolveSettings, Stabiliser};
use digiteyes::{FeatureModel, synthetic};
use kinematics::{Camera, Model, ParamKind, Projection, Wrt};
use std::sync::Arc;

fn settings(wrt: Wrt, iterations: u32) -> SolveSettings {
    SolveSettings {
        wrt,
        iterations,
        step_tolerance: 0.0,
        cost_tolerance: 0.0,
        stabiliser: Stabiliser::default(),
        huber_px: f64::INFINITY,
    }
}

/// `q` moved by a seeded random amount: joints by up to `angle` rad, the base by up to
/// `shift` m and (floating base) rotated by up to `angle` rad.
fn perturbed(model: &Model, q: &[f64], angle: f64, shift: f64, seed: u64) -> Vec<f64> {
    let layout = model.layout();
    let mut rng = seeded::Stream::new(seed, "digiteyes/tests/perturbation");
    let mut delta = vec![0.0; layout.tangent_len()];
    let names = layout.column_names(Wrt::Tangent);
    for (d, name) in delta.iter_mut().zip(&names) {
        let translation = name.starts_with("base_d") || name == "base_x" || name == "base_y";
        let scale = if translation { shift } else { angle };
        *d = rng.uniform_in(-scale, scale);
    }
    let mut out = layout.integrate(q, &delta, 1.0);
    layout.project(&mut out);
    out
}

struct Case {
    model: Arc<Model>,
    cameras: Vec<Arc<Camera>>,
    truth: Vec<f64>,
}

fn cases(projection: Projection) -> Vec<Case> {
    let hand = model("hand27.dh.toml");
    let mouse = model("mouse_hand.dh.toml");
    let mouse_cameras = synthetic::mouse_rig(Arc::clone(&mouse), projection)
        .expect("rig")
        .cameras;
    let mut mouse_truth = mouse.layout().neutral();
    for (name, deg) in [
        ("index_mcp", 20.0),
        ("index_pip", -15.0),
        ("index_dip", -10.0),
        ("thumb_abd", 10.0),
        ("little_abd", -8.0),
    ] {
        let i = mouse.layout().index_of(name).expect("param");
        mouse_truth[i] = f64::to_radians(deg);
    }
    vec![
        Case {
            truth: synthetic::hand27_start(&hand),
            cameras: hand_cameras(&hand, projection),
            model: hand,
        },
        Case {
            model: mouse,
            cameras: mouse_cameras,
            truth: mouse_truth,
        },
    ]
}

fn run(
    case: &Case,
    features: &FeatureModel,
    wrt: Wrt,
    iterations: u32,
    q: &mut [f64],
) -> digiteyes::solve::SolveReport {
    let measurements = ideal(&case.model, features, &case.cameras, &case.truth);
    let points = link_point_fractions(2);
    let ctx = ResidualContext {
        model: &case.model,
        features,
        cameras: &case.cameras,
        measurements: &measurements,
        link_points: &points,
        wrt,
    };
    GaussNewton::new(&case.model)
        .run(&ctx, &settings(wrt, iterations), q)
        .expect("valid state")
}

#[test]
fn one_step_from_a_small_perturbation_reduces_the_residual() {
    for projection in [Projection::Pinhole, Projection::Orthographic] {
        for case in cases(projection) {
            let features = FeatureModel::of_model(&case.model).expect("features");
            for wrt in [Wrt::Raw, Wrt::Tangent] {
                for seed in 0..4 {
                    let mut q = perturbed(&case.model, &case.truth, 0.03, 0.003, seed);
                    let report = run(&case, &features, wrt, 1, &mut q);
                    assert!(report.rows >= 16, "{} rows", report.rows);
                    assert!(
                        report.final_cost < 0.25 * report.initial_cost,
                        "{} {projection:?} {wrt:?} seed {seed}: cost {} -> {}",
                        case.model.name(),
                        report.initial_cost,
                        report.final_cost
                    );
                }
            }
        }
    }
}

#[test]
fn the_true_state_is_the_fixed_point() {
    for projection in [Projection::Pinhole, Projection::Orthographic] {
        for case in cases(projection) {
            let features = FeatureModel::of_model(&case.model).expect("features");
            for wrt in [Wrt::Raw, Wrt::Tangent] {
                let measurements = ideal(&case.model, &features, &case.cameras, &case.truth);
                let (r, _) = residuals(
                    &case.model,
                    &features,
                    &case.cameras,
                    &measurements,
                    wrt,
                    &case.truth,
                );
                assert!(r.amax() < 1e-9, "residual at the truth: {}", r.amax());
                let mut q = case.truth.clone();
                let report = run(&case, &features, wrt, 3, &mut q);
                let moved = q
                    .iter()
                    .zip(&case.truth)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(
                    moved < 1e-10,
                    "{} {wrt:?}: moved by {moved}",
                    case.model.name()
                );
                assert!(report.final_cost < 1e-18);
            }
        }
    }
}

#[test]
fn iterating_converges_to_the_true_state() {
    for projection in [Projection::Pinhole, Projection::Orthographic] {
        for case in cases(projection) {
            let features = FeatureModel::of_model(&case.model).expect("features");
            for wrt in [Wrt::Raw, Wrt::Tangent] {
                let mut q = perturbed(&case.model, &case.truth, 0.05, 0.005, 11);
                let report = run(&case, &features, wrt, 60, &mut q);
                let joints = joint_error_deg(&case.model, &q, &case.truth);
                let base = match case.model.layout().params()[0].kind {
                    ParamKind::BaseTranslation(_) => palm_error_mm(&q, &case.truth),
                    _ => ((q[0] - case.truth[0]).hypot(q[1] - case.truth[1])) * 1e3,
                };
                assert!(
                    joints < 0.05 && base < 0.05 && report.rms_px() < 1e-3,
                    "{} {projection:?} {wrt:?}: joints {joints:.4} deg, base {base:.4} mm, rms {:.2e} px",
                    case.model.name(),
                    report.rms_px()
                );
            }
        }
    }
}
