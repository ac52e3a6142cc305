//! The residual Jacobian (eqs. 6-10) against central finite differences, over random states
//! near the measured one, for both hands, both camera models and both parameterisations.

use crate::support::{hand_cameras, ideal, model, residuals};
use digiteyes::{FeatureModel, synthetic};
use kinematics::{Camera, Model, Projection, Wrt};
use proptest::prelude::*;
use std::sync::Arc;

/// The largest difference between the analytic Jacobian at `q` and central differences, and
/// the largest analytic entry.
fn jacobian_error(
    model: &Model,
    cameras: &[Arc<Camera>],
    reference: &[f64],
    q: &[f64],
    wrt: Wrt,
) -> (f64, f64) {
    let features = FeatureModel::of_model(model).expect("features");
    let measurements = ideal(model, &features, cameras, reference);
    let (r0, j) = residuals(model, &features, cameras, &measurements, wrt, q);
    let layout = model.layout();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for c in 0..layout.columns(wrt) {
        let shifted = |sign: f64| -> Vec<f64> {
            match wrt {
                Wrt::Raw => {
                    let mut x = q.to_vec();
                    x[c] += sign * h;
                    x
                }
                Wrt::Tangent => {
                    let mut delta = vec![0.0; layout.tangent_len()];
                    delta[c] = sign * h;
                    layout.integrate(q, &delta, 1.0)
                }
            }
        };
        let (rp, _) = residuals(model, &features, cameras, &measurements, wrt, &shifted(1.0));
        let (rm, _) = residuals(
            model,
            &features,
            cameras,
            &measurements,
            wrt,
            &shifted(-1.0),
        );
        assert_eq!(rp.len(), r0.len());
        let fd = (rp - rm) / (2.0 * h);
        worst = worst.max((fd - j.column(c)).amax());
    }
    (worst, j.amax())
}

/// A state within `scale` of `reference` (joints in rad, base in m, rotation in rad),
/// clamped into the joint limits.
fn near(model: &Model, reference: &[f64], offsets: &[f64], scale: f64) -> Vec<f64> {
    let layout = model.layout();
    let delta: Vec<f64> = offsets
        .iter()
        .take(layout.tangent_len())
        .map(|o| o * scale)
        .collect();
    let mut q = layout.integrate(reference, &delta, 1.0);
    layout.clamp(&mut q);
    q
}

fn check(
    model: &Model,
    cameras: &[Arc<Camera>],
    reference: &[f64],
    offsets: &[f64],
) -> Result<(), TestCaseError> {
    let q = near(model, reference, offsets, 0.05);
    for wrt in [Wrt::Raw, Wrt::Tangent] {
        let (err, scale) = jacobian_error(model, cameras, reference, &q, wrt);
        prop_assert!(
            err < 1e-5 * scale.max(1.0),
            "{} {wrt:?}: |J - FD| = {err:.3e} for |J| = {scale:.3e}",
            model.name()
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn hand27_jacobian_matches_finite_differences(
        offsets in prop::collection::vec(-1.0f64..1.0, 27),
        orthographic in any::<bool>(),
    ) {
        let hand = model("hand27.dh.toml");
        let projection = if orthographic { Projection::Orthographic } else { Projection::Pinhole };
        let cameras = hand_cameras(&hand, projection);
        let reference = synthetic::hand27_start(&hand);
        check(&hand, &cameras, &reference, &offsets)?;
    }

    #[test]
    fn mouse_hand_jacobian_matches_finite_differences(
        offsets in prop::collection::vec(-1.0f64..1.0, 8),
        orthographic in any::<bool>(),
    ) {
        let mouse = model("mouse_hand.dh.toml");
        let projection = if orthographic { Projection::Orthographic } else { Projection::Pinhole };
        let cameras = synthetic::mouse_rig(Arc::clone(&mouse), projection).expect("rig").cameras;
        let mut reference = mouse.layout().neutral();
        let mcp = mouse.layout().index_of("index_mcp").expect("mcp");
        reference[mcp] = 0.3;
        check(&mouse, &cameras, &reference, &offsets)?;
    }
}

/// Off the unit sphere the raw quaternion columns are the derivative of the normalised
/// rotation (what forward kinematics uses), so they still match finite differences.
#[test]
fn raw_quaternion_columns_hold_off_the_unit_sphere() {
    let hand = model("hand27.dh.toml");
    let cameras = hand_cameras(&hand, Projection::Pinhole);
    let reference = synthetic::hand27_start(&hand);
    let mut q = reference.clone();
    for v in &mut q[3..7] {
        *v *= 1.3;
    }
    q[4] += 0.05;
    let (err, scale) = jacobian_error(&hand, &cameras, &reference, &q, Wrt::Raw);
    assert!(err < 1e-5 * scale, "{err:.3e} vs {scale:.3e}");
}
