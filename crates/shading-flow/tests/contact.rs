//! Capsule contact penalties: equal and opposite, separating, and keeping fingers apart.

use crate::support::{hand, start};
use kinematics::dynamics::{ArticulatedBody, DynamicsParams, Loads};
use shading_flow::contact::{Capsules, Penetration};
use shading_flow::projection::wrench_of_point_force;

fn deepest(capsules: &Capsules, q: &[f64]) -> Option<Penetration> {
    let poses = hand().forward(q).unwrap_or_else(|e| panic!("{e}"));
    let mut out = Vec::new();
    capsules.penetrations(&poses, &mut out);
    out.into_iter().max_by(|a, b| a.depth.total_cmp(&b.depth))
}

fn squeezed() -> Vec<f64> {
    let model = hand();
    let mut q = start(&model);
    // index and middle turned towards each other about their abduction axes
    for (name, deg) in [("index_j1", -12.0), ("middle_j1", 12.0)] {
        let i = model
            .layout()
            .index_of(name)
            .unwrap_or_else(|| panic!("{name}"));
        q[i] = f64::to_radians(deg);
    }
    q
}

#[test]
fn penalties_are_equal_opposite_and_separating() {
    let model = hand();
    let capsules = Capsules::of_model(&model);
    assert!(
        capsules.pair_count() >= 90,
        "{} pairs",
        capsules.pair_count()
    );
    assert!(
        deepest(&capsules, &start(&model)).is_none(),
        "fingers apart at the start"
    );
    let p = deepest(&capsules, &squeezed()).unwrap_or_else(|| panic!("squeezed fingers overlap"));
    assert!(p.depth > 1e-3, "{p:?}");
    let fa = p.force_on_a(1.0);
    // pushes a away from b
    assert!(fa.dot(&(p.point_b - p.point_a)) < 0.0 || fa.dot(&p.normal) < 0.0);
    let (wa, wb) = (
        wrench_of_point_force(&p.point_a, &fa),
        wrench_of_point_force(&p.point_b, &(-fa)),
    );
    assert!((wa + wb).rows(0, 3).norm() < 1e-12, "forces cancel");
}

#[test]
fn the_penalty_separates_interpenetrating_fingers() {
    let model = hand();
    let capsules = Capsules::of_model(&model);
    let params = DynamicsParams {
        damping_time: 0.3,
        ..DynamicsParams::default()
    };
    let body = ArticulatedBody::new(model, params).unwrap_or_else(|e| panic!("{e}"));
    let run = |with_contact: bool| {
        let mut state = body.at_rest(&squeezed()).unwrap_or_else(|e| panic!("{e}"));
        let mut loads = Loads::zero(&body);
        let mut found = Vec::new();
        for _ in 0..40 {
            loads.clear();
            if with_contact {
                let poses = hand().forward(&state.q).unwrap_or_else(|e| panic!("{e}"));
                capsules.penetrations(&poses, &mut found);
                for p in &found {
                    let f = p.force_on_a(0.01 * 10.0);
                    loads.link_wrenches[p.link_a] += wrench_of_point_force(&p.point_a, &f);
                    loads.link_wrenches[p.link_b] += wrench_of_point_force(&p.point_b, &(-f));
                }
            }
            body.step(&mut state, &loads, 0.1)
                .unwrap_or_else(|e| panic!("{e}"));
        }
        deepest(&capsules, &state.q).map_or(0.0, |p| p.depth)
    };
    let (without, with) = (run(false), run(true));
    assert!(
        without > 1e-3,
        "without contact the overlap stays: {without}"
    );
    // (0.25 with the first version's capsules, which capped the full cylinder length and so
    // overlapped deeper; the inscribed capsules' shallower overlap gets a weaker penalty)
    assert!(
        with < 0.5 * without,
        "with contact {with} vs without {without}"
    );
}
