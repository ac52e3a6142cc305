//! Forward-kinematics invariants over random models and every shipped model.

use kinematics::testing::{arb_model_and_state, shipped_models};
use kinematics::urdf::{parse_urdf, to_urdf_string};
use kinematics::{LinkId, Model};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use std::path::Path;

fn round_trip(model: &Model) -> Model {
    parse_urdf(
        &to_urdf_string(model),
        Path::new("exported.urdf"),
        Path::new("."),
    )
    .expect("exported URDF loads")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Moving one state value moves exactly the links below the joints it drives.
    #[test]
    fn a_joint_moves_only_its_descendants((model, q) in arb_model_and_state(8), pick in any::<prop::sample::Index>()) {
        let layout = model.layout();
        let base_len = layout.base().raw_len();
        prop_assume!(layout.len() > base_len);
        let param = base_len + pick.index(layout.len() - base_len);
        let mut moved = q.clone();
        moved[param] += 0.3;
        let (a, b) = (model.forward(&q).expect("valid"), model.forward(&moved).expect("valid"));
        let driven = model.joints_driven_by(param);
        for l in 0..model.links().len() {
            let should_move = driven.iter().any(|&j| model.moves(j, LinkId(l)));
            let d = (a.world_from_link(LinkId(l)).to_homogeneous() - b.world_from_link(LinkId(l)).to_homogeneous()).abs().max();
            if !should_move {
                prop_assert!(d == 0.0, "link {l} moved by {d}");
            }
        }
    }

    /// The converse: the joint's own child carries a point one metre off the joint axis, and
    /// that point moves by exactly the chord of the rotation (revolute) or by the displacement
    /// (prismatic) when the state value moves.
    #[test]
    fn a_joint_moves_its_child_off_the_axis((model, q) in arb_model_and_state(8), pick in any::<prop::sample::Index>()) {
        let layout = model.layout();
        let base_len = layout.base().raw_len();
        prop_assume!(layout.len() > base_len);
        let param = base_len + pick.index(layout.len() - base_len);
        let Some(joint_id) = model
            .joints_driven_by(param)
            .into_iter()
            .find(|&j| model.joints()[j.0].mimic.is_none())
        else {
            return Err(TestCaseError::fail(format!("no joint owns parameter {param}")));
        };
        let joint = &model.joints()[joint_id.0];
        let step = 0.3;
        let mut moved = q.clone();
        moved[param] += step;
        let (a, b) = (model.forward(&q).expect("valid"), model.forward(&moved).expect("valid"));
        let world_from_joint = a.world_from_link(joint.parent) * joint.parent_from_joint;
        let axis_in_world = world_from_joint.rotation * joint.axis.into_inner();
        let off_axis = axis_in_world.cross(&Vector3::x()).try_normalize(1e-3)
            .unwrap_or_else(|| axis_in_world.cross(&Vector3::y()).normalize());
        // A point on the joint origin's perpendicular, 1 m from the axis, fixed in the child.
        let point_in_world = world_from_joint * nalgebra::Point3::origin() + off_axis;
        let point_in_child = a.world_from_link(joint.child).inverse_transform_point(&point_in_world);
        let moved_point = b.world_from_link(joint.child) * point_in_child;
        let distance = (moved_point - point_in_world).norm();
        let expected = if joint.joint_type == kinematics::JointType::Prismatic {
            step
        } else {
            2.0 * (step / 2.0_f64).sin()
        };
        prop_assert!((distance - expected).abs() < 1e-9, "{:?} joint: moved {distance}, expected {expected}", joint.joint_type);
    }

    #[test]
    fn rotations_stay_orthonormal((model, q) in arb_model_and_state(10)) {
        let poses = model.forward(&q).expect("valid");
        for p in poses.all() {
            prop_assert!(kinematics::pose::orthonormality_error(&p.rotation) < 1e-12);
        }
    }

    /// Writing a model as URDF and reading it back gives the same link poses (DH tails become
    /// fixed joints to intermediate links).
    #[test]
    fn urdf_export_round_trips((model, q) in arb_model_and_state(8)) {
        let back = round_trip(&model);
        prop_assert_eq!(back.layout().len(), model.layout().len());
        let (a, b) = (model.forward(&q).expect("valid"), back.forward(&q).expect("valid"));
        for (l, link) in model.links().iter().enumerate() {
            let lb = back.link_id(&link.name).expect("same link names");
            let d = (a.world_from_link(LinkId(l)).to_homogeneous() - b.world_from_link(lb).to_homogeneous()).abs().max();
            prop_assert!(d < 1e-9, "link {} differs by {d}", link.name);
        }
    }

    /// Mirroring twice gives the model back, and the mirrored model at the same state is the
    /// mirror image (y -> -y) of the original in its root frame.
    #[test]
    fn mirroring_is_an_involution_and_a_reflection((model, q) in arb_model_and_state(8)) {
        let mirror = model.mirrored();
        prop_assert_eq!(&mirror.mirrored(), model.as_ref());
        let (a, b) = (model.forward(&q).expect("valid"), mirror.forward(&q).expect("valid"));
        let m = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
        let root_a = a.world_from_link(model.root()).inverse();
        let root_b = b.world_from_link(mirror.root()).inverse();
        for l in 0..model.links().len() {
            let ra = (root_a * a.world_from_link(LinkId(l))).to_homogeneous();
            let rb = (root_b * b.world_from_link(LinkId(l))).to_homogeneous();
            let mm = m.to_homogeneous();
            prop_assert!((mm * ra * mm - rb).abs().max() < 1e-12);
        }
    }
}

#[test]
fn dh_models_equal_their_urdf_export() {
    let mut rng = seeded::Stream::new(3, "dh-vs-urdf");
    for model in shipped_models() {
        let back = round_trip(&model);
        for _ in 0..10 {
            let q = model.layout().sample(&mut rng);
            let (a, b) = (
                model.forward(&q).expect("valid"),
                back.forward(&q).expect("valid"),
            );
            for (l, link) in model.links().iter().enumerate() {
                let lb = back.link_id(&link.name).expect("same names");
                let d = (a.world_from_link(LinkId(l)).to_homogeneous()
                    - b.world_from_link(lb).to_homogeneous())
                .abs()
                .max();
                assert!(
                    d < 1e-9,
                    "{}: link {} differs by {d}",
                    model.name(),
                    link.name
                );
            }
        }
    }
}

#[test]
fn a_left_hand_from_a_right_hand() {
    let right = kinematics::testing::shipped_model("hand27.dh.toml");
    let left = right.mirrored();
    let q = right.layout().neutral();
    let (a, b) = (
        right.forward(&q).expect("valid"),
        left.forward(&q).expect("valid"),
    );
    let thumb = right.link_id("thumb_distal").expect("thumb");
    // The thumb is on +y for the right hand and on -y for the left.
    assert!(a.world_from_link(thumb).translation.y > 0.03);
    assert!(
        (b.world_from_link(thumb).translation.y + a.world_from_link(thumb).translation.y).abs()
            < 1e-12
    );
}
