//! Every analytic Jacobian against central finite differences (proptest).

use kinematics::check::{check_jacobians, perturb};
use kinematics::testing::{arb_model_and_state, arb_state, shipped_model, shipped_models};
use kinematics::{LinkId, Model, Wrt};
use proptest::prelude::*;

const TOL: f64 = 1e-6;

/// Worst disagreement over every link's origin, keypoints and frame at state `q`.
fn worst_error(model: &Model, q: &[f64]) -> f64 {
    let poses = model.forward(q).expect("valid state");
    let mut worst = 0.0_f64;
    for wrt in [Wrt::Raw, Wrt::Tangent] {
        for c in 0..model.layout().columns(wrt) {
            let (plus, minus) = perturb(model, q, wrt, c);
            let (pp, pm) = (
                model.forward(&plus).expect("valid"),
                model.forward(&minus).expect("valid"),
            );
            for kp in model.keypoints() {
                let p = poses.point_in_world(kp.link, &kp.point_in_link);
                let j = model.point_jacobian(&poses, kp.link, &p, wrt);
                let fd = (pp.point_in_world(kp.link, &kp.point_in_link)
                    - pm.point_in_world(kp.link, &kp.point_in_link))
                    / 2e-6;
                worst = worst.max((j.column(c) - fd).abs().max());
            }
            for l in 0..model.links().len() {
                let j = model.frame_jacobian(&poses, LinkId(l), wrt);
                let fd = (pp.world_from_link(LinkId(l)).translation.vector
                    - pm.world_from_link(LinkId(l)).translation.vector)
                    / 2e-6;
                worst = worst.max((j.column(c).fixed_rows::<3>(0) - fd).abs().max());
            }
        }
    }
    worst
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_models_match_finite_differences((model, q) in arb_model_and_state(8)) {
        let e = worst_error(&model, &q);
        prop_assert!(e < TOL, "worst error {e:e}");
    }

    #[test]
    fn hand27_matches_finite_differences(q in arb_state(shipped_model("hand27.dh.toml").layout())) {
        let m = shipped_model("hand27.dh.toml");
        prop_assert!(worst_error(&m, &q) < TOL);
    }

    #[test]
    fn kuka_sdh2_matches_finite_differences(q in arb_state(shipped_model("kuka_lwr4_sdh2.urdf").layout())) {
        let m = shipped_model("kuka_lwr4_sdh2.urdf");
        prop_assert!(worst_error(&m, &q) < TOL);
    }
}

#[test]
fn every_shipped_model_passes_the_full_check() {
    for m in shipped_models() {
        let r = check_jacobians(&m, 5, 11).expect("check runs");
        assert!(r.entries > 0);
        assert!(
            r.worst_error < TOL,
            "{}: {:e} at {}",
            m.name(),
            r.worst_error,
            r.worst_at
        );
    }
}

#[test]
fn mimic_joint_adds_to_its_drivers_column() {
    let m = shipped_model("kuka_lwr4_sdh2.urdf");
    let knuckle = m
        .layout()
        .index_of("sdh2_finger_11_joint")
        .expect("knuckle is a state value");
    assert!(
        m.layout().index_of("sdh2_finger_21_joint").is_none(),
        "mimic joints have no state value"
    );
    let driven = m.joints_driven_by(knuckle);
    assert_eq!(driven.len(), 2, "the knuckle drives itself and its mimic");
    // A point on the second finger moves when the knuckle turns.
    // Flex the second finger so that its tip is off the knuckle's axis.
    let mut q = m.layout().neutral();
    q[m.layout()
        .index_of("sdh2_finger_22_joint")
        .expect("proximal joint")] = 0.6;
    let poses = m.forward(&q).expect("valid");
    let tip = m
        .keypoints()
        .iter()
        .find(|k| k.name == "sdh2_finger_23_tip")
        .expect("tip keypoint");
    let p = poses.point_in_world(tip.link, &tip.point_in_link);
    let j = m.point_jacobian(&poses, tip.link, &p, Wrt::Raw);
    assert!(j.column(knuckle).norm() > 1e-3);
}

#[test]
fn raw_quaternion_columns_are_digiteyes_eq_10() {
    // On the unit sphere d p / d q_j = (2 E(q) e_j) x (p - t); the polynomial (unnormalised)
    // rotation differs off the sphere by a radial term 2 q_j R p_local.
    let m = shipped_model("hand27.dh.toml");
    let mut q = m.layout().sample(&mut seeded::Stream::new(5, "quat"));
    let poses = m.forward(&q).expect("valid");
    let tip = m
        .keypoints()
        .iter()
        .find(|k| k.name == "index_tip")
        .expect("tip");
    let p = poses.point_in_world(tip.link, &tip.point_in_link);
    let j = m.point_jacobian(&poses, tip.link, &p, Wrt::Raw);
    let wxyz = [q[3], q[4], q[5], q[6]];
    let e = kinematics::pose::quaternion_rate_matrix(wxyz);
    let t = nalgebra::Vector3::new(q[0], q[1], q[2]);
    for c in 0..4 {
        let expected = (2.0 * e.column(c)).cross(&(p.coords - t));
        assert!((j.column(3 + c) - expected).norm() < 1e-12);
    }
    let root_from_point = poses.world_from_link(m.root()).inverse() * p;
    let raw =
        |w: [f64; 4]| kinematics::pose::rotation_from_raw_quaternion(w) * root_from_point.coords;
    for c in 0..4 {
        let mut wp = wxyz;
        let mut wm = wxyz;
        wp[c] += 1e-6;
        wm[c] -= 1e-6;
        let fd_raw = (raw(wp) - raw(wm)) / 2e-6;
        let rot = poses.world_from_link(m.root()).rotation;
        let radial = 2.0 * wxyz[c] * (rot * root_from_point.coords);
        assert!(
            (fd_raw - (j.column(3 + c) + radial)).norm() < 1e-6,
            "component {c}"
        );
    }
    // Off the sphere the normalised map's derivative shrinks by 1 / |q|.
    for v in &mut q[3..7] {
        *v *= 2.0;
    }
    let poses2 = m.forward(&q).expect("valid");
    let j2 = m.point_jacobian(&poses2, tip.link, &p, Wrt::Raw);
    assert!((j2.column(4) * 2.0 - j.column(4)).norm() < 1e-9);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The all-links update equals one dense call per link, in both parameterisations,
    /// including models whose mimic joints share a column with their driver.
    #[test]
    fn link_jacobians_equal_per_link_calls((model, q) in arb_model_and_state(10)) {
        let poses = model.forward(&q).expect("valid");
        for wrt in [Wrt::Raw, Wrt::Tangent] {
            let mut all = kinematics::LinkJacobians::new(&model, wrt);
            // twice, so that stale values from the first update would show
            model.update_link_jacobians(&poses, &mut all);
            let other = model.forward(&model.layout().neutral()).expect("valid");
            model.update_link_jacobians(&other, &mut all);
            model.update_link_jacobians(&poses, &mut all);
            for l in 0..model.links().len() {
                let dense = model.frame_jacobian(&poses, LinkId(l), wrt);
                prop_assert!((all.of(LinkId(l)) - dense).abs().max() < 1e-15);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The compact spatial Jacobian gives every link's frame Jacobian (v + w x p summed over
    /// the link's columns), and those agree with central finite differences of the link
    /// origins; with no mimic joint its columns are exactly the state's columns.
    #[test]
    fn spatial_jacobian_gives_every_link_jacobian((model, q) in arb_model_and_state(10)) {
        let poses = model.forward(&q).expect("valid");
        for wrt in [Wrt::Raw, Wrt::Tangent] {
            let mut s = kinematics::SpatialJacobian::new(&model, wrt);
            let other = model.forward(&model.layout().neutral()).expect("valid");
            model.spatial_jacobian_into(&other, &mut s);
            model.spatial_jacobian_into(&poses, &mut s);
            // The fused pass gives the same poses and twists, bit for bit.
            let mut fused = kinematics::SpatialJacobian::new(&model, wrt);
            let mut fused_poses = kinematics::Poses::for_model(&model);
            model.forward_spatial_into(&q, &mut fused_poses, &mut fused).expect("valid");
            prop_assert_eq!(&fused_poses, &poses);
            prop_assert_eq!(fused.twists(), s.twists());
            let cols = model.layout().columns(wrt);
            if model.joints().iter().all(|j| j.mimic.is_none()) {
                prop_assert_eq!(s.twists().ncols(), cols);
                for (c, tc) in s.columns().iter().enumerate() {
                    prop_assert_eq!(tc.state_column, c);
                }
            }
            let mut from_twists = kinematics::FrameJacobian::zeros(cols);
            for l in 0..model.links().len() {
                s.link_frame_jacobian_into(&model, &poses, LinkId(l), &mut from_twists);
                let dense = model.frame_jacobian(&poses, LinkId(l), wrt);
                prop_assert!((&from_twists - &dense).abs().max() < 1e-12);
            }
            for c in 0..cols {
                let (plus, minus) = perturb(&model, &q, wrt, c);
                let (pp, pm) = (
                    model.forward(&plus).expect("valid"),
                    model.forward(&minus).expect("valid"),
                );
                for l in 0..model.links().len() {
                    s.link_frame_jacobian_into(&model, &poses, LinkId(l), &mut from_twists);
                    let fd = (pp.world_from_link(LinkId(l)).translation.vector
                        - pm.world_from_link(LinkId(l)).translation.vector)
                        / 2e-6;
                    prop_assert!((from_twists.column(c).fixed_rows::<3>(0) - fd).abs().max() < TOL);
                }
            }
        }
    }
}
