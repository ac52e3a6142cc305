//! Cost of the coarse-to-fine tracker (crates/coarse-to-fine) per 640 x 480 frame on the
//! renderer's reference KUKA LWR4 + SDH2 scene, tracked in its steady state (converged, 9 links
//! on edges): 10 iterations, each with forward kinematics, the keypoint tasks and, for the
//! edge variant, one hypothesis render over the body's region, model edge extraction,
//! pairing and the edge tasks, plus the per-frame Canny + distance transform.
//!
//! * `coarse_to_fine/frame_keypoints_only`: `coarse_to_fine_kp` (w_e = 0), no rendering.
//! * `coarse_to_fine/frame_keypoints_edges`: `coarse_to_fine` (w_e = 1), one hypothesis render
//!   per iteration (the first `coarse_iterations`, 4 by default, at half resolution); target
//!   <= 15 ms on one core (Rauch et al.: 0.37 s). `coarse_to_fine_kpe` costs the same: it
//!   differs only in the weights of the tasks.
//! * `coarse_to_fine/frame_keypoints_edges_rerender_0.25px`: the same with `rerender_px =
//!   0.25` (re-render only when the model edges moved by more than a quarter pixel; here, in
//!   the steady state of a static scene, hardly ever).
//! * `coarse_to_fine/hypothesis_render`, `model_edges`, `observed_edges`: its parts.
//!
//! After the criterion output, the median and 95th percentile of the per-frame times are
//! printed. Single-core figures:
//! `RAYON_NUM_THREADS=1 cargo bench -p artrack-benches --bench coarse_to_fine`.

use coarse_to_fine::edges::{EdgeExtraction, ModelEdges, ObservedEdges};
use coarse_to_fine::hypothesis::HypothesisRenderer;
use coarse_to_fine::{CoarseToFine, CoarseToFineFamily};
use criterion::{Criterion, criterion_group, criterion_main};
use render::reference::ReferenceScene;
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};
use track_api::Family;
use track_api::{Detections, Observation, Tracker, TrackerInit, View};

/// The reference scene, its noise-free observation and perfect detections.
struct Fixture {
    reference: ReferenceScene,
    observation: Observation,
}

fn fixture() -> Fixture {
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let reference = ReferenceScene::kuka(&robots)
        .unwrap_or_else(|e| panic!("the reference scene must load: {e}"));
    let frame = reference
        .render_at(&reference.state)
        .unwrap_or_else(|e| panic!("reference state: {e}"));
    let view = View::new(
        Arc::new(reference.camera.clone()),
        Arc::new(frame.depth),
        Arc::new(frame.colour),
    );
    let model = &reference.model;
    let keypoints = track_api::testing::perfect_keypoints(model, &reference.state, &view, 0.95)
        .unwrap_or_else(|e| panic!("{e}"));
    // distributions peaked one bin away from the truth: a start about 0.1 rad off
    let off: Vec<f64> = reference.state.iter().map(|&x| x + 0.1).collect();
    let joint_distributions = Some(track_api::testing::single_bin_distributions(
        model, &off, 0.01,
    ));
    let observation = Observation {
        frame: 0,
        time_s: 0.0,
        views: vec![view],
        detections: Some(Arc::new(Detections {
            detector: "perfect detections (benchmark input)".into(),
            keypoints: vec![keypoints],
            joint_distributions,
        })),
    };
    Fixture {
        reference,
        observation,
    }
}

/// A tracker of variant `id` with `rerender_px`, initialised and run for 10 frames (steady
/// state).
fn warm_tracker(f: &Fixture, id: &str, rerender_px: f64) -> CoarseToFine {
    let mut params = CoarseToFineFamily
        .variants()
        .into_iter()
        .find(|v| v.id == id)
        .map(|v| v.params)
        .unwrap_or_else(|| panic!("variant {id}"));
    params.rerender_px = rerender_px;
    let mut tracker = CoarseToFine::new(params).unwrap_or_else(|e| panic!("{e}"));
    let init = TrackerInit {
        model: Arc::new(f.reference.model.clone()),
        cameras: vec![Arc::clone(&f.observation.views[0].camera)],
        initial_state: None,
        frame_rate_hz: 30.0,
        seed: 1,
    };
    tracker.init(&init).unwrap_or_else(|e| panic!("{e}"));
    for _ in 0..10 {
        tracker
            .track(&f.observation)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    tracker
}

/// Runs `f` once per criterion iteration, keeping every duration for the percentiles.
fn timed(samples: &mut Vec<Duration>, iters: u64, mut f: impl FnMut()) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        let start = Instant::now();
        f();
        let d = start.elapsed();
        samples.push(d);
        total += d;
    }
    total
}

fn percentiles(name: &str, samples: &mut [Duration]) {
    samples.sort();
    let at = |p: f64| samples[((samples.len() - 1) as f64 * p) as usize].as_secs_f64() * 1e3;
    println!(
        "{name}: median {:.3} ms, p95 {:.3} ms over {} calls",
        at(0.5),
        at(0.95),
        samples.len()
    );
}

fn bench_frames(c: &mut Criterion) {
    let f = fixture();
    let mut group = c.benchmark_group("coarse_to_fine");
    let mut summary = Vec::new();
    let runs = [
        ("frame_keypoints_only", "coarse_to_fine_kp", 0.0),
        ("frame_keypoints_edges", "coarse_to_fine", 0.0),
        (
            "frame_keypoints_edges_rerender_0.25px",
            "coarse_to_fine",
            0.25,
        ),
    ];
    for (name, id, rerender_px) in runs {
        let mut tracker = warm_tracker(&f, id, rerender_px);
        let mut samples = Vec::new();
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                timed(&mut samples, iters, || {
                    let e = tracker
                        .track(&f.observation)
                        .unwrap_or_else(|e| panic!("{e}"));
                    black_box(e.state);
                })
            })
        });
        let report = tracker.last_frame().clone();
        summary.push((name, samples, report));
    }

    let model = &f.reference.model;
    let camera = &f.reference.camera;
    let poses = model
        .forward(&f.reference.state)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut hypothesis = HypothesisRenderer::new(model);
    let rect = hypothesis
        .bounds(camera, &poses, 2)
        .unwrap_or_else(|| panic!("the body is in view"));
    let region = HypothesisRenderer::region(camera, rect, 1).unwrap_or_else(|| panic!("region"));
    group.bench_function("hypothesis_render", |b| {
        b.iter(|| black_box(hypothesis.render(model, &poses, &region).0.as_slice()[0]))
    });
    let (depth, labels) = {
        let (d, l) = hypothesis.render(model, &poses, &region);
        (d.clone(), l.clone())
    };
    let rules = EdgeExtraction {
        occluding_contours: false,
        depth_step_m: 0.02,
        label_edges: false,
        stride: 1,
    };
    let mut edges = ModelEdges::new();
    group.bench_function("model_edges", |b| {
        b.iter(|| {
            edges.extract(&depth, &labels, &region, &poses, &rules);
            black_box(edges.pixels().len())
        })
    });
    let observed_rect = hypothesis
        .bounds(camera, &poses, 24)
        .unwrap_or_else(|| panic!("the body is in view"));
    let mut observed = ObservedEdges::new(Default::default());
    let colour = f.observation.views[0]
        .colour()
        .expect("the fixture renders colour");
    group.bench_function("observed_edges", |b| {
        b.iter(|| {
            observed.detect(colour, observed_rect);
            black_box(observed.len())
        })
    });
    group.finish();
    for (name, mut samples, report) in summary {
        percentiles(&format!("coarse_to_fine/{name}"), &mut samples);
        println!("  last frame: {report:?}");
    }
}

criterion_group!(benches, bench_frames);
criterion_main!(benches);
