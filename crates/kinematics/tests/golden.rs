//! Hand-computed LWR4 poses, and the DH table against the hand-written URDF.

use kinematics::testing::{arb_state, shipped_model};
use kinematics::{LinkId, Pose};
use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

fn flange(q: &[f64]) -> Pose {
    let m = shipped_model("kuka_lwr4.dh.toml");
    let poses = m.forward(q).expect("valid");
    *poses.world_from_link(m.link_id("lwr_arm_7_link").expect("link 7"))
}

fn assert_pose(p: &Pose, t: [f64; 3], r: Matrix3<f64>) {
    assert!(
        (p.translation.vector - Vector3::from(t)).norm() < 1e-12,
        "translation {:?}",
        p.translation.vector
    );
    assert!(
        (p.rotation.matrix() - r).abs().max() < 1e-12,
        "rotation {}",
        p.rotation.matrix()
    );
}

#[test]
fn straight_up_at_zero() {
    // Every alpha pair cancels at q = 0: the flange is at d1 + d3 + d5 + d7 = 1.1785 m.
    assert_pose(&flange(&[0.0; 7]), [0.0, 0.0, 1.1785], Matrix3::identity());
}

#[test]
fn shoulder_at_ninety_degrees() {
    // q2 = pi/2 lays the arm along -x at shoulder height (0.3105 m); R2 = [[0,0,-1],[0,1,0],[1,0,0]].
    let r2 = Matrix3::new(0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0);
    let mut q = [0.0; 7];
    q[1] = FRAC_PI_2;
    assert_pose(&flange(&q), [-0.868, 0.0, 0.3105], r2);
    // Turning the base by pi/2 as well swings it to -y.
    q[0] = FRAC_PI_2;
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2).into_inner();
    assert_pose(&flange(&q), [0.0, -0.868, 0.3105], rz * r2);
}

#[test]
fn elbow_at_ninety_degrees() {
    // q4 = pi/2: the forearm (0.39 + 0.078 m) points along +x from the elbow at 0.7105 m.
    let mut q = [0.0; 7];
    q[3] = FRAC_PI_2;
    let rx = |a: f64| Rotation3::from_axis_angle(&Vector3::x_axis(), a).into_inner();
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2).into_inner();
    assert_pose(
        &flange(&q),
        [0.468, 0.0, 0.7105],
        rx(-FRAC_PI_2) * rz * rx(FRAC_PI_2),
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// URDF link i (i = 1..7) is DH frame i-1 turned about its z axis, and the SDH2 palm frame
    /// is DH frame 7: the hand-written URDF is the published DH table.
    #[test]
    fn urdf_arm_is_the_dh_table(q in arb_state(shipped_model("kuka_lwr4.dh.toml").layout())) {
        let dh = shipped_model("kuka_lwr4.dh.toml");
        let urdf = shipped_model("kuka_lwr4_sdh2.urdf");
        let mut qu = urdf.layout().neutral();
        for (i, v) in q.iter().enumerate() {
            qu[urdf.layout().index_of(&format!("lwr_a{}_joint", i + 1)).expect("arm joint")] = *v;
        }
        let pd = dh.forward(&q).expect("valid");
        let pu = urdf.forward(&qu).expect("valid");
        for i in 1..8 {
            let u = pu.world_from_link(urdf.link_id(&format!("lwr_arm_{i}_link")).expect("link"));
            let d = pd.world_from_link(LinkId(i - 1));
            prop_assert!((u.translation.vector - d.translation.vector).norm() < 1e-12);
            prop_assert!((u.rotation.matrix().column(2) - d.rotation.matrix().column(2)).norm() < 1e-12);
        }
        let palm = pu.world_from_link(urdf.link_id("sdh2_palm_link").expect("palm"));
        let f7 = pd.world_from_link(LinkId(7));
        prop_assert!((palm.to_homogeneous() - f7.to_homogeneous()).abs().max() < 1e-12);
    }
}
