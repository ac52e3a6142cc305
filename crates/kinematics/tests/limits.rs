//! Limits: check, clamp, projection; tangent-space integration.

use kinematics::testing::{arb_model_and_state, shipped_models};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn projection_is_idempotent_and_feasible((model, q) in arb_model_and_state(8), noise in prop::collection::vec(-3.0..3.0f64, 0..64)) {
        let layout = model.layout();
        let mut x: Vec<f64> = q.iter().zip(noise.iter().chain(std::iter::repeat(&0.5))).map(|(a, b)| a + b).collect();
        layout.project(&mut x);
        prop_assert!(layout.within_limits(&x));
        let mut again = x.clone();
        layout.project(&mut again);
        prop_assert_eq!(x, again);
    }

    #[test]
    fn integrate_then_difference_recovers_the_step((model, q) in arb_model_and_state(6), scale in 0.01..0.5f64) {
        let layout = model.layout();
        let delta: Vec<f64> = (0..layout.tangent_len()).map(|i| scale * ((i as f64 * 0.7).sin())).collect();
        let moved = layout.integrate(&q, &delta, 1.0);
        let back = layout.difference(&q, &moved);
        for (a, b) in back.iter().zip(&delta) {
            prop_assert!((a - b).abs() < 1e-9, "{back:?} vs {delta:?}");
        }
    }
}

#[test]
fn clamp_and_violations_agree() {
    for m in shipped_models() {
        let layout = m.layout();
        let mut q = layout.neutral();
        let mut pushed = 0;
        for (v, p) in q.iter_mut().zip(layout.params()) {
            if p.upper.is_finite() && !matches!(p.kind, kinematics::ParamKind::BaseQuaternion(_)) {
                *v = p.upper + 0.25;
                pushed += 1;
            }
        }
        assert_eq!(layout.violations(&q, 0.0).len(), pushed, "{}", m.name());
        assert!(
            layout.violations(&q, 0.3).is_empty(),
            "tolerance is honoured"
        );
        layout.clamp(&mut q);
        assert!(layout.violations(&q, 0.0).is_empty(), "{}", m.name());
    }
}

#[test]
fn neutral_state_is_within_limits() {
    for m in shipped_models() {
        assert!(
            m.layout().within_limits(&m.layout().neutral()),
            "{}",
            m.name()
        );
    }
}
