//! DigitEyes per-frame cost (issue 5 target: at least 1 kHz, i.e. <= 1 ms per frame, for the
//! 27-DOF hand with two 640 x 480 cameras on one core).
//!
//! Two frames of the whole-hand rig (`digiteyes::synthetic::hand27_rig`) are rendered once;
//! the benchmarks then time `Tracker::track` alone (feature measurement in both cameras,
//! self-occlusion tests and the Gauss-Newton iterations):
//!
//! * `still`: the same frame again and again (the estimate is already converged);
//! * `moving`: the two frames alternately, 1.5 mm of palm motion and 2 to 3 degrees of finger
//!   flexion apart, so every call has real work to do.
//!
//! Run: `cargo bench -p artrack-benches --bench digiteyes` (the per-frame median and p95 of a
//! longer sequence come from `cargo run --release -p studies --example digiteyes_sequence`).

use criterion::{Criterion, criterion_group, criterion_main};
use digiteyes::synthetic::{hand27_rig, hand27_start};
use digiteyes::{Config, DigitEyes};
use kinematics::{Projection, load_model};
use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;
use track_api::{Observation, Tracker};

/// The start state and a second state moved a little from it.
fn two_states(model: &kinematics::Model) -> [Vec<f64>; 2] {
    let start = hand27_start(model);
    let mut moved = start.clone();
    moved[0] += 0.0015;
    for name in ["index_mcp", "middle_pip", "ring_mcp", "thumb_ip"] {
        if let Some(i) = model.layout().index_of(name) {
            moved[i] += 2.5f64.to_radians();
        }
    }
    [start, moved]
}

fn digiteyes_hand27_two_cameras(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/hand27.dh.toml");
    let model = Arc::new(load_model(&path).unwrap_or_else(|e| panic!("{e}")));
    let mut rig = hand27_rig(Arc::clone(&model), Projection::Pinhole).expect("rig");
    let states = two_states(&model);
    let frames: Vec<Observation> = states
        .iter()
        .enumerate()
        .map(|(f, q)| rig.observe(f, f as f64 / 15.0, q).expect("render"))
        .collect();
    let mut tracker = DigitEyes::new(Config::default()).expect("config");
    tracker
        .init(&rig.tracker_init(&states[0], 15.0))
        .expect("init");
    // The first frame also learns the edge polarity; keep it out of the timings.
    tracker.track(&frames[0]).expect("track");
    c.bench_function("digiteyes/hand27 2 x 640x480 frame (still)", |b| {
        b.iter(|| black_box(tracker.track(black_box(&frames[0])).expect("track")))
    });
    let mut k = 0;
    c.bench_function("digiteyes/hand27 2 x 640x480 frame (moving)", |b| {
        b.iter(|| {
            k = 1 - k;
            black_box(tracker.track(black_box(&frames[k])).expect("track"))
        })
    });
}

criterion_group!(benches, digiteyes_hand27_two_cameras);
criterion_main!(benches);
