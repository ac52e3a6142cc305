//! The conformance kit: what every registered variant must do, checked the same way for all.
//!
//! [`check_variant`] runs a variant over a fixture (a body it tracks, its cameras, a few
//! frames with every input present) the way the harness does (fresh tracker per run, frames
//! restricted to the variant's declared inputs, the frame-0 state only for ground-truth-start
//! variants) and panics with the variant's id and the broken rule:
//!
//! 1. **never NaN**: every estimate is finite (a lost track says `lost`, it does not return
//!    garbage), confidence in [0, 1], a state of the model's layout size where the variant
//!    declares a state;
//! 2. **refuses a body it does not track** with [`TrackError::Unsupported`] from `init` (every
//!    shipped model its card does not list is tried);
//! 3. **deterministic**: two runs with the same seed give the same estimates, bit for bit;
//! 4. **thread-count independent**: the same estimates inside rayon pools of 1 and 2 threads;
//! 5. **no panic on degenerate frames**: an empty frame (no views, no detections), an all-black
//!    frame (colour and grey zero, no keypoints) and a frame whose depth is NaN everywhere,
//!    each between two good frames, answer an error or a finite estimate.

use crate::family::Variant;
use crate::observation::{Detections, Observation, View};
use crate::tracker::{Estimate, InitProtocol, TrackError, TrackerInit};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;

/// What the kit runs a variant on.
#[derive(Clone, Debug)]
pub struct Fixture {
    /// A body the variant tracks, its cameras, the seed, and the frame-0 state (handed over
    /// only to variants with [`InitProtocol::GroundTruthStart`]).
    pub init: TrackerInit,
    /// At least two frames with every input present (the kit restricts them).
    pub frames: Vec<Observation>,
}

/// What the kit checked, for the test's output.
#[derive(Clone, Debug, PartialEq)]
pub struct Checked {
    /// The variant.
    pub id: String,
    /// Frames tracked per run.
    pub frames: usize,
    /// Bodies refused with `Unsupported`.
    pub refused_bodies: Vec<String>,
    /// Estimates marked lost on the fixture (of `frames`).
    pub lost: usize,
}

/// Runs every check of the module docs on `variant`; panics naming the variant and the rule
/// it broke.
pub fn check_variant(variant: &Variant, fixture: &Fixture) -> Checked {
    let id = variant.id().to_string();
    assert!(
        fixture.frames.len() >= 2,
        "conformance fixture for {id}: needs at least two frames"
    );
    let first = run(variant, fixture, &fixture.frames)
        .unwrap_or_else(|e| panic!("conformance: {id}: the fixture run failed: {e}"));
    for (f, estimate) in first.iter().enumerate() {
        check_estimate(variant, fixture, f, estimate);
    }
    let again = run(variant, fixture, &fixture.frames)
        .unwrap_or_else(|e| panic!("conformance: {id}: the second run failed: {e}"));
    assert_same(&id, "two runs with the same seed", &first, &again);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap_or_else(|e| panic!("conformance: cannot build a thread pool: {e}"));
        let pooled = pool
            .install(|| run(variant, fixture, &fixture.frames))
            .unwrap_or_else(|e| {
                panic!("conformance: {id}: the run at {threads} threads failed: {e}")
            });
        assert_same(&id, &format!("a run at {threads} threads"), &first, &pooled);
    }
    let refused_bodies = check_unsupported_bodies(variant, fixture);
    check_degenerate_frames(variant, fixture);
    Checked {
        id,
        frames: first.len(),
        refused_bodies,
        lost: first.iter().filter(|e| e.lost).count(),
    }
}

/// The init a variant gets from the harness for the fixture.
fn init_for(variant: &Variant, init: &TrackerInit) -> TrackerInit {
    let ground_truth = variant.card().init == InitProtocol::GroundTruthStart;
    TrackerInit {
        initial_state: init.initial_state.clone().filter(|_| ground_truth),
        ..init.clone()
    }
}

/// One fresh run over `frames`, each restricted to the variant's inputs. A panic is reported
/// as an error naming the frame.
fn run(
    variant: &Variant,
    fixture: &Fixture,
    frames: &[Observation],
) -> Result<Vec<Estimate>, String> {
    let inputs = variant.card().inputs;
    let mut tracker = variant.build();
    let init = init_for(variant, &fixture.init);
    guarded("init", || tracker.init(&init))?.map_err(|e| format!("init: {e}"))?;
    frames
        .iter()
        .map(|o| {
            let observation = o.restricted_to(inputs);
            let at = format!("frame {}", o.frame);
            guarded(&at, || tracker.track(&observation))?.map_err(|e| format!("{at}: {e}"))
        })
        .collect()
}

fn guarded<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| {
        let message = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        format!("panicked in {what}: {message}")
    })
}

fn check_estimate(variant: &Variant, fixture: &Fixture, frame: usize, estimate: &Estimate) {
    let id = variant.id();
    if let Some(violation) = estimate.first_violation() {
        panic!("conformance: {id}: frame {frame}: {violation}");
    }
    if variant.card().estimates.state {
        let n = fixture.init.model.layout().len();
        let got = estimate.state.as_ref().map(Vec::len);
        assert_eq!(
            got,
            Some(n),
            "conformance: {id}: frame {frame}: declares a state but returned {got:?} values \
             (the model has {n})"
        );
    }
}

fn assert_same(id: &str, what: &str, a: &[Estimate], b: &[Estimate]) {
    let bytes = |e: &[Estimate]| serde_json::to_string(e).unwrap_or_default();
    assert!(
        bytes(a) == bytes(b),
        "conformance: {id}: {what} gave other estimates than the first run"
    );
}

fn check_unsupported_bodies(variant: &Variant, fixture: &Fixture) -> Vec<String> {
    let card = variant.card();
    if card.bodies.is_empty() {
        return Vec::new();
    }
    let mut refused = Vec::new();
    for model in kinematics::testing::shipped_models() {
        if card.supports(model.name()) {
            continue;
        }
        let mut tracker = variant.build();
        let init = TrackerInit {
            initial_state: Some(model.layout().neutral()),
            model: Arc::clone(&model),
            ..init_for(variant, &fixture.init)
        };
        match guarded("init", || tracker.init(&init)) {
            Ok(Err(TrackError::Unsupported(_))) => refused.push(model.name().to_string()),
            other => panic!(
                "conformance: {}: init on body {} (not in its card: {}) must fail with \
                 Unsupported, got {other:?}",
                card.id,
                model.name(),
                card.bodies_label()
            ),
        }
    }
    refused
}

/// An empty frame, an all-black frame and an all-NaN-depth frame, numbered `frame`.
fn degenerate_frames(good: &Observation) -> Vec<(&'static str, Observation)> {
    let map_views = |f: &dyn Fn(&View) -> View| Observation {
        views: good.views.iter().map(f).collect(),
        ..good.clone()
    };
    let black = map_views(&|v| View {
        colour: v
            .colour
            .as_ref()
            .map(|c| Arc::new(vision::Rgb8::new(c.width(), c.height(), [0; 3]))),
        grey: v
            .grey
            .as_ref()
            .map(|g| Arc::new(vision::GrayF32::new(g.width(), g.height(), 0.0))),
        ..v.clone()
    });
    let black = Observation {
        detections: good.detections.as_ref().map(|d| {
            Arc::new(Detections {
                keypoints: vec![Vec::new(); d.keypoints.len()],
                ..(**d).clone()
            })
        }),
        ..black
    };
    let nan_depth = map_views(&|v| View {
        depth: v
            .depth
            .as_ref()
            .map(|d| Arc::new(vision::DepthImage::new(d.width(), d.height(), f32::NAN))),
        ..v.clone()
    });
    let empty = Observation {
        views: Vec::new(),
        detections: None,
        ..good.clone()
    };
    vec![
        ("an empty frame", empty),
        ("an all-black frame", black),
        ("an all-NaN-depth frame", nan_depth),
    ]
}

fn check_degenerate_frames(variant: &Variant, fixture: &Fixture) {
    let id = variant.id();
    let (before, after) = (&fixture.frames[0], &fixture.frames[1]);
    for (what, frame) in degenerate_frames(after) {
        let inputs = variant.card().inputs;
        let mut tracker = variant.build();
        let init = init_for(variant, &fixture.init);
        match guarded("init", || tracker.init(&init)) {
            Ok(Ok(())) => {}
            other => panic!("conformance: {id}: init on the fixture failed: {other:?}"),
        }
        for (step, observation) in [
            ("the frame before", before),
            (what, &frame),
            ("the frame after", after),
        ] {
            let observation = observation.restricted_to(inputs);
            match guarded(step, || tracker.track(&observation)) {
                Err(panic) => panic!("conformance: {id}: {what}: {panic}"),
                Ok(Ok(estimate)) => {
                    if let Some(violation) = estimate.first_violation() {
                        panic!("conformance: {id}: {what}: {step}: {violation}");
                    }
                }
                Ok(Err(_)) => {}
            }
        }
    }
}
