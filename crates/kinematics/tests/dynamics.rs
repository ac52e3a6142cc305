//! The dynamics room: ABA against the composite-rigid-body solve, energy under
//! semi-implicit Euler, and lock-and-merge joint limits.

use kinematics::dynamics::{ArticulatedBody, DynState, DynamicsParams, Loads};
use kinematics::testing::{arb_model_and_state, arb_state, shipped_model};
use kinematics::{BaseKind, Model};
use nalgebra::{DVector, Vector6};
use proptest::prelude::*;
use std::sync::Arc;

fn hand() -> Arc<Model> {
    shipped_model("hand20.dh.toml")
}

fn supported(model: &Model) -> bool {
    model.base() != BaseKind::Planar && model.joints().iter().all(|j| j.mimic.is_none())
}

/// Deterministic pseudo-random numbers in [-1, 1] from a seed (the loads of a case).
fn numbers(seed: u64, n: usize) -> Vec<f64> {
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

fn random_loads(body: &ArticulatedBody, seed: u64, scale: f64) -> Loads {
    let mut loads = Loads::zero(body);
    let r = numbers(seed, 6 * body.link_count() + body.joint_dofs());
    for (l, w) in loads.link_wrenches.iter_mut().enumerate() {
        *w = Vector6::from_column_slice(&r[6 * l..6 * l + 6]) * scale;
    }
    let offset = 6 * body.link_count();
    for (k, t) in loads.joint_torques.iter_mut().enumerate() {
        *t = r[offset + k] * scale;
    }
    loads
}

/// `M^-1 (tau - C)`, the composite-rigid-body answer.
fn crba_accelerations(body: &ArticulatedBody, state: &DynState, loads: &Loads) -> DVector<f64> {
    let m = body.mass_matrix(&state.q).unwrap_or_else(|e| panic!("{e}"));
    let c = body
        .bias_forces(state, loads)
        .unwrap_or_else(|e| panic!("{e}"));
    let base = body.velocity_len() - body.joint_dofs();
    let mut tau = DVector::zeros(body.velocity_len());
    for (k, t) in loads.joint_torques.iter().enumerate() {
        tau[base + k] = *t;
    }
    m.cholesky()
        .unwrap_or_else(|| panic!("mass matrix not positive definite"))
        .solve(&(tau - c))
}

fn aba_accelerations(body: &ArticulatedBody, state: &DynState, loads: &Loads) -> DVector<f64> {
    let locked = vec![false; body.model().joints().len()];
    let acc = body
        .forward_dynamics(state, loads, &locked)
        .unwrap_or_else(|e| panic!("{e}"));
    let base = body.velocity_len() - body.joint_dofs();
    DVector::from_iterator(
        body.velocity_len(),
        acc.base.iter().take(base).copied().chain(acc.joints),
    )
}

fn assert_agree(aba: &DVector<f64>, crba: &DVector<f64>) -> Result<(), TestCaseError> {
    let scale = crba.amax().max(1.0);
    let diff = (aba - crba).amax();
    prop_assert!(
        diff <= 1e-9 * scale,
        "ABA and CRBA differ by {diff} (scale {scale})"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn aba_agrees_with_crba_on_the_hand(
        q in arb_state(hand().layout()),
        seed in any::<u64>(),
    ) {
        let params = DynamicsParams { armature: 1e-6, ..DynamicsParams::default() };
        let body = ArticulatedBody::new(hand(), params).unwrap_or_else(|e| panic!("{e}"));
        let v = numbers(seed ^ 7, body.velocity_len()).iter().map(|x| 3.0 * x).collect();
        let state = DynState { q, v };
        let loads = random_loads(&body, seed, 0.01);
        assert_agree(&aba_accelerations(&body, &state, &loads), &crba_accelerations(&body, &state, &loads))?;
    }

    #[test]
    fn aba_agrees_with_crba_on_random_trees(
        (model, q) in arb_model_and_state(6),
        seed in any::<u64>(),
    ) {
        prop_assume!(supported(&model));
        let params = DynamicsParams { armature: 1e-4, ..DynamicsParams::default() };
        let body = ArticulatedBody::new(model, params).unwrap_or_else(|e| panic!("{e}"));
        let v = numbers(seed ^ 11, body.velocity_len());
        let state = DynState { q, v };
        let loads = random_loads(&body, seed, 0.1);
        assert_agree(&aba_accelerations(&body, &state, &loads), &crba_accelerations(&body, &state, &loads))?;
    }

    #[test]
    fn lock_and_merge_never_leaves_the_limits(
        q in arb_state(hand().layout()),
        seed in any::<u64>(),
    ) {
        let params = DynamicsParams { damping_time: 0.2, ..DynamicsParams::default() };
        let body = ArticulatedBody::new(hand(), params).unwrap_or_else(|e| panic!("{e}"));
        let v = numbers(seed ^ 3, body.velocity_len()).iter().map(|x| 5.0 * x).collect();
        let mut state = DynState { q, v };
        for step in 0..30 {
            let loads = random_loads(&body, seed.wrapping_add(step), 1e-3);
            let before = state.clone();
            let stepped = body.step(&mut state, &loads, 0.01);
            prop_assert!(stepped.is_ok(), "step {step}: {stepped:?} from {before:?}");
            let violations = hand().layout().violations(&state.q, 0.0);
            prop_assert!(violations.is_empty(), "step {step}: {violations:?}");
        }
    }
}

#[test]
fn kinetic_energy_is_conserved_to_integrator_accuracy() {
    let body =
        ArticulatedBody::new(hand(), DynamicsParams::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut q = hand().layout().neutral();
    for (k, x) in numbers(5, q.len()).iter().enumerate().skip(7) {
        q[k] = 0.4 + 0.3 * x; // inside every finger range, away from the limits
    }
    let v: Vec<f64> = numbers(9, body.velocity_len())
        .iter()
        .map(|x| 0.5 * x)
        .collect();
    let drift = |dt: f64| {
        let mut state = DynState {
            q: q.clone(),
            v: v.clone(),
        };
        let e0 = body
            .kinetic_energy(&state)
            .unwrap_or_else(|e| panic!("{e}"));
        let loads = Loads::zero(&body);
        let steps = (0.05 / dt).round() as usize;
        let mut worst: f64 = 0.0;
        for _ in 0..steps {
            body.step_free(&mut state, &loads, dt)
                .unwrap_or_else(|e| panic!("{e}"));
            let e = body
                .kinetic_energy(&state)
                .unwrap_or_else(|e| panic!("{e}"));
            worst = worst.max((e - e0).abs() / e0);
        }
        worst
    };
    let coarse = drift(1e-4);
    let fine = drift(2.5e-5);
    assert!(coarse < 2e-2, "relative energy drift {coarse} at dt = 1e-4");
    assert!(
        fine < 0.5 * coarse,
        "first-order integrator: drift {fine} at dt/4 should be well under {coarse}"
    );
}

#[test]
fn a_joint_pushed_against_its_limit_is_locked_and_one_pulled_away_is_not() {
    let body =
        ArticulatedBody::new(hand(), DynamicsParams::default()).unwrap_or_else(|e| panic!("{e}"));
    let model = hand();
    let pip = model.joint_id("index_j3").unwrap_or_else(|e| panic!("{e}"));
    let raw = model
        .layout()
        .index_of("index_j3")
        .unwrap_or_else(|| panic!("no index_j3"));
    let vi = body
        .velocity_index(pip)
        .unwrap_or_else(|| panic!("index_j3 moves"));
    let mut q = model.layout().neutral();
    q[raw] = 0.0; // its lower limit
    let base = body.velocity_len() - body.joint_dofs();
    for (sign, expect_locked) in [(-1.0, true), (1.0, false)] {
        let mut state = body.at_rest(&q).unwrap_or_else(|e| panic!("{e}"));
        let mut loads = Loads::zero(&body);
        loads.joint_torques[vi - base] = sign * 1e-3;
        let report = body
            .step(&mut state, &loads, 0.01)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(report.locked.contains(&pip.0), expect_locked, "{report:?}");
        assert!(state.q[raw] >= 0.0);
        if !expect_locked {
            assert!(state.q[raw] > 0.0, "pulled away from the limit, it moves");
        }
    }
}
