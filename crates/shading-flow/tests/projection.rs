//! The projection Jacobian and the generalized-force map against central finite differences.

use crate::support::{camera, hand, start};
use kinematics::{LinkId, SpatialJacobian, Wrt};
use nalgebra::{Point3, Vector2};
use proptest::prelude::*;
use shading_flow::projection::{lift, world_projection_jacobian, wrench_of_point_force};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn projection_jacobian_matches_finite_differences(
        x in -0.1..0.1f64, y in -0.1..0.1f64, z in 0.25..0.5f64,
    ) {
        let cam = camera();
        let p = Point3::new(x, y, z);
        let j = world_projection_jacobian(&cam, &p);
        let h = 1e-6;
        for k in 0..3 {
            let mut plus = p;
            let mut minus = p;
            plus[k] += h;
            minus[k] -= h;
            let (Some(a), Some(b)) = (cam.project(&plus), cam.project(&minus)) else {
                return Err(TestCaseError::fail("point left the camera"));
            };
            let fd = (a - b) / (2.0 * h);
            let scale = fd.amax().max(1.0);
            prop_assert!((fd - j.column(k)).amax() < 1e-5 * scale, "column {k}: {fd} vs {}", j.column(k));
        }
        // the lifted force is orthogonal to the viewing ray: no depth force
        let f = Vector2::new(x * 100.0 + 1.0, y * 50.0 - 2.0);
        let ray = p - cam.world_from_camera().translation.vector;
        let lifted = lift(&cam, &p, &f);
        prop_assert!(lifted.dot(&ray.coords).abs() < 1e-9 * lifted.norm() * ray.coords.norm());
    }

    #[test]
    fn generalized_force_of_the_link_wrench_is_the_projected_jacobian_transpose(
        angles in prop::collection::vec(-0.3..0.9f64, 20),
        link_pick in 0usize..21,
        local in (-0.01..0.01f64, -0.01..0.01f64, -0.01..0.01f64),
        f in (-5.0..5.0f64, -5.0..5.0f64),
    ) {
        let model = hand();
        let cam = camera();
        let mut q = start(&model);
        for (k, a) in angles.iter().enumerate() {
            let p = &model.layout().params()[7 + k];
            q[7 + k] = a.clamp(p.lower, p.upper);
        }
        let link = LinkId(link_pick % model.links().len());
        let poses = model.forward(&q).unwrap_or_else(|e| panic!("{e}"));
        let point_in_link = Point3::new(local.0, local.1, local.2);
        let world = poses.world_from_link(link) * point_in_link;
        let f = Vector2::new(f.0, f.1);
        let wrench = wrench_of_point_force(&world, &lift(&cam, &world, &f));
        let mut spatial = SpatialJacobian::new(&model, Wrt::Tangent);
        model.spatial_jacobian_into(&poses, &mut spatial);
        let mut generalized = vec![0.0; model.layout().tangent_len()];
        for (c, col) in spatial.columns().iter().enumerate() {
            let moves = col.joint.is_none_or(|j| model.moves(j, link));
            if moves {
                generalized[col.state_column] += spatial.twists().column(c).dot(&wrench);
            }
        }
        let h = 1e-6;
        for (i, g) in generalized.iter().enumerate() {
            let mut delta = vec![0.0; model.layout().tangent_len()];
            delta[i] = 1.0;
            let pixel = |step: f64| {
                let qs = model.layout().integrate(&q, &delta, step);
                let ps = model.forward(&qs).unwrap_or_else(|e| panic!("{e}"));
                cam.project(&(ps.world_from_link(link) * point_in_link))
                    .unwrap_or_else(|| panic!("point left the camera"))
            };
            let fd = (pixel(h) - pixel(-h)) / (2.0 * h);
            let expected = fd.dot(&f);
            prop_assert!((expected - g).abs() < 1e-4 * expected.abs().max(1.0), "column {i}: (J_p J)^T f = {expected}, wrench gives {g}");
        }
    }
}
