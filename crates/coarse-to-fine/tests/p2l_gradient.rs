//! The P2L gradient (eq. 4 with the clamp) matches central finite differences of `d_v(q)`,
//! over random KUKA states, random model points and random lines, on both sides of the clamp.

use coarse_to_fine::p2l::LineOfSight;
use kinematics::{LinkId, Model, Wrt};
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;
use std::sync::Arc;

fn kuka() -> Arc<Model> {
    kinematics::testing::shipped_model("kuka_lwr4_sdh2.urdf")
}

/// `d_v` of the point `point_in_link` on `link` at state `q` against `line`.
fn d_v(
    model: &Model,
    q: &[f64],
    link: LinkId,
    point_in_link: &Point3<f64>,
    line: &LineOfSight,
) -> Vector3<f64> {
    let poses = model.forward(q).unwrap_or_else(|e| panic!("{e}"));
    line.task(&poses.point_in_world(link, point_in_link)).d_v
}

/// A random state, model point, line direction, offset of the line from the point, distance
/// of the line's start from the point along the line, and the side of the clamp.
type Case = (Vec<f64>, usize, [f64; 3], [f64; 3], [f64; 3], f64, bool);

fn arb_case() -> impl Strategy<Value = Case> {
    let model = kuka();
    let links = model.links().len();
    (
        kinematics::testing::arb_state(model.layout()),
        0..links,
        prop::array::uniform3(-0.08f64..0.08),
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(-0.1f64..0.1),
        0.05f64..0.5,
        any::<bool>(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn p2l_gradient_matches_finite_differences(
        (q, link, point, direction, offset, distance, behind) in arb_case()
    ) {
        let model = kuka();
        let link = LinkId(link);
        let point_in_link = Point3::from(point);
        let direction = Vector3::from(direction);
        prop_assume!(direction.norm() > 0.2);
        let poses = model.forward(&q).unwrap_or_else(|e| panic!("{e}"));
        let p = poses.point_in_world(link, &point_in_link);
        // a line passing near p; its start `distance` along the line in front of p (the point
        // lies behind the start: unclamped) or behind it (clamped)
        let unit = direction.normalize();
        let offset = Vector3::from(offset);
        let across = offset - unit * offset.dot(&unit);
        let along = unit * if behind { -distance } else { distance };
        let line = LineOfSight { start: p + across + along, direction };
        let task = line.task(&p);
        prop_assert_eq!(task.clamped, !behind);
        let mut j = kinematics::PointJacobian::zeros(model.layout().columns(Wrt::Tangent));
        model.point_jacobian_into(&poses, link, &p, Wrt::Tangent, &mut j);
        let analytic = line.task_jacobian(&task, &j);
        let h = 1e-6;
        for c in 0..q.len() {
            let (mut plus, mut minus) = (q.clone(), q.clone());
            plus[c] += h;
            minus[c] -= h;
            let numeric = (d_v(&model, &plus, link, &point_in_link, &line)
                - d_v(&model, &minus, link, &point_in_link, &line))
                / (2.0 * h);
            let err = (numeric - analytic.column(c)).norm();
            prop_assert!(err < 1e-6 * (1.0 + numeric.norm()), "column {}: analytic {:?}, numeric {:?}", c, analytic.column(c), numeric);
        }
    }
}

#[test]
fn the_clamp_allows_occlusion_but_not_a_point_in_front_of_the_observed_surface() {
    // camera at the origin looking along +z; observed surface at 1 m on the optical axis
    let line = LineOfSight {
        start: Point3::new(0.0, 0.0, 1.0),
        direction: Vector3::new(0.0, 0.0, 1.0),
    };
    // a model point 20 cm behind the observed surface, 1 cm off the ray: only pulled sideways
    let hidden = line.task(&Point3::new(0.01, 0.0, 1.2));
    assert!(!hidden.clamped);
    assert!((hidden.d_v - Vector3::new(-0.01, 0.0, 0.0)).norm() < 1e-12);
    // a model point 20 cm in front of it: pulled back to the observed surface
    let in_front = line.task(&Point3::new(0.01, 0.0, 0.8));
    assert!(in_front.clamped);
    assert!((in_front.d_v - Vector3::new(-0.01, 0.0, 0.2)).norm() < 1e-12);
}
