//! Forward kinematics and Jacobian benchmarks (issue 2 targets, one core):
//! FK of all LWR4 links <= 250 ns; FK + palm 6 x n frame Jacobian of LWR4 + SDH2 <= 500 ns;
//! FK + every link-frame Jacobian of hand27 <= 1.5 us.
//!
//! Run: `cargo bench -p artrack-benches --bench kinematics`. Measured on the 2-core 2.6 GHz
//! Xeon this project is developed on, quiet: 202 ns, 468 ns and 1.07 us (1.64 us when the
//! link Jacobians are formed one call per link); for scale, Pinocchio 4.1 on the same machine:
//! 0.48 us for LWR4 FK, 1.65 us for FK plus all joint Jacobians of a 27-DOF free-flyer hand.

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::{FrameJacobian, LinkId, LinkJacobians, Model, Poses, Wrt, load_model};
use std::hint::black_box;
use std::path::Path;

fn model(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots")
        .join(name);
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn states(model: &Model, n: usize) -> Vec<Vec<f64>> {
    let mut rng = seeded::Stream::new(7, "bench/states");
    (0..n).map(|_| model.layout().sample(&mut rng)).collect()
}

fn fk_lwr4(c: &mut Criterion) {
    let m = model("kuka_lwr4.dh.toml");
    let qs = states(&m, 64);
    let mut poses = Poses::for_model(&m);
    let mut i = 0;
    c.bench_function("fk/lwr4 all links", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            m.forward_into(black_box(&qs[i]), &mut poses)
                .expect("valid state");
            black_box(&poses);
        })
    });
}

fn fk_palm_jacobian_lwr4_sdh2(c: &mut Criterion) {
    let m = model("kuka_lwr4_sdh2.urdf");
    let palm = m.link_id("sdh2_palm_link").expect("palm link");
    let qs = states(&m, 64);
    let mut poses = Poses::for_model(&m);
    let mut jac = FrameJacobian::zeros(m.layout().columns(Wrt::Tangent));
    let mut i = 0;
    c.bench_function("fk+palm frame jacobian/lwr4+sdh2", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            m.forward_into(black_box(&qs[i]), &mut poses)
                .expect("valid state");
            m.frame_jacobian_into(&poses, palm, Wrt::Tangent, &mut jac);
            black_box(&jac);
        })
    });
}

fn fk_all_frame_jacobians_hand27(c: &mut Criterion) {
    let m = model("hand27.dh.toml");
    let qs = states(&m, 64);
    let mut poses = Poses::for_model(&m);
    let cols = m.layout().columns(Wrt::Tangent);
    let mut all = LinkJacobians::new(&m, Wrt::Tangent);
    let mut i = 0;
    c.bench_function("fk+all link frame jacobians/hand27", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            m.forward_into(black_box(&qs[i]), &mut poses)
                .expect("valid state");
            m.update_link_jacobians(&poses, &mut all);
            black_box(&all);
        })
    });
    // The same result through the one-link-at-a-time dense API, for comparison.
    let mut jacs: Vec<FrameJacobian> = (0..m.links().len())
        .map(|_| FrameJacobian::zeros(cols))
        .collect();
    c.bench_function(
        "fk+all link frame jacobians, one call per link/hand27",
        |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                m.forward_into(black_box(&qs[i]), &mut poses)
                    .expect("valid state");
                for (l, jac) in jacs.iter_mut().enumerate() {
                    m.frame_jacobian_into(&poses, LinkId(l), Wrt::Tangent, jac);
                }
                black_box(&jacs);
            })
        },
    );
}

criterion_group!(
    benches,
    fk_lwr4,
    fk_palm_jacobian_lwr4_sdh2,
    fk_all_frame_jacobians_hand27
);
criterion_main!(benches);
