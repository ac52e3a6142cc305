//! Forward kinematics and Jacobian benchmarks (issue 2 targets, one core):
//! FK of all LWR4 links <= 250 ns; FK + palm 6 x n frame Jacobian of LWR4 + SDH2 <= 500 ns;
//! FK + every link-frame Jacobian of hand27 <= 1.5 us; and (issue 13) FK of all hand27 links
//! and FK + the compact spatial Jacobian of hand27, the cases `peers.rs` compares with
//! Pinocchio.
//!
//! Run: `cargo bench -p artrack-benches --bench kinematics`. Measured numbers, and the ratios
//! to Pinocchio on the same machine in the same run, are in results/kinematics-peers.md.

#[path = "kin_cases.rs"]
#[allow(dead_code)]
mod kin_cases;

use criterion::{Criterion, criterion_group, criterion_main};
use kin_cases::{model, peer_cases, states};
use kinematics::{FrameJacobian, LinkId, Poses, Wrt};
use std::hint::black_box;

fn shared_cases(c: &mut Criterion) {
    for mut case in peer_cases() {
        c.bench_function(case.name, |b| b.iter(&mut case.run));
    }
}

/// The all-links result through the one-link-at-a-time dense API, for comparison.
fn one_call_per_link_hand27(c: &mut Criterion) {
    let m = model("hand27.dh.toml");
    let qs = states(&m, 64);
    let mut poses = Poses::for_model(&m);
    let cols = m.layout().columns(Wrt::Tangent);
    let mut jacs: Vec<FrameJacobian> = (0..m.links().len())
        .map(|_| FrameJacobian::zeros(cols))
        .collect();
    let mut i = 0;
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

criterion_group!(benches, shared_cases, one_call_per_link_hand27);
criterion_main!(benches);
