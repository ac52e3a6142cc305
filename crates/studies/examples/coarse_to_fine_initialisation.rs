//! The initialisation experiment of issue 6: on the four KUKA scenarios rendered by the harness
//! (exactly as `artrack run` renders them, several seeds each), how often do the 50 samples
//! drawn from the simulated detector's joint distributions lead to convergence, and how does
//! that depend on the half-turn confusion of the distributions?
//!
//! Per (scenario, seed) the sequence is rendered once; then, for every setting of the
//! detector's `half_turn_confusion` (height of the second mode half a turn away, relative to
//! the main one) and `half_turn_swap_rate` (chance per roll joint that the wrong mode is the
//! higher one), the frame-0 joint distributions are regenerated from the frame-0 truth with the
//! detector's own stream (`detector/<scenario>/0/joints`, so the default setting reproduces the
//! harness's frame 0 bit for bit) and the keypoint-only variant tracks `FRAMES` frames from the
//! selected sample. Ground truth is read here, by the experiment, never by the tracker.
//!
//! Printed per setting, over all sequences:
//! * `samples ok`: the mean share of the 50 samples whose four roll joints (the half-turn
//!   joints) are all within a quarter turn of the truth;
//! * `start ok`: the share of sequences whose selected sample is;
//! * `start palm`: the median palm error of the selected sample (cm);
//! * `converged`: the share of sequences whose mean palm error over the last 5 frames is under
//!   `CONVERGED_CM` (default 3, the behind-occlusion target);
//! * `final palm`: the median of that mean (cm);
//!
//! and then, per setting, the sequences that did not converge.
//!
//! `cargo run --release -p studies --example coarse_to_fine_initialisation`
//! (`SEEDS`, default 10 per scenario, seeds `base + 0 .. base + SEEDS - 1` of each scenario's
//! base seed; `FRAMES`, default 20; `CONVERGED_CM`, default 3.)

use coarse_to_fine::sampling::sample_states;
use coarse_to_fine::{CoarseToFine, CoarseToFineFamily};
use detector::FrameKey;
use detector::params::JointDistributionParams;
use harness::{RenderedSequence, SceneSource, SequenceSource, Suite};
use kinematics::{LinkId, Model, ParamKind};
use seeded::Stream;
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::path::PathBuf;
use std::sync::Arc;
use track_api::{Detections, Family, Observation, Tracker, Variant};

const SCENARIOS: [&str; 4] = [
    "kuka_grasp_box",
    "kuka_grasp_bottle",
    "kuka_occluded_bottle",
    "kuka_grasp_behind_occluder",
];

/// (half_turn_confusion, half_turn_swap_rate): a sweep of each around the default (0.5, 0.1).
const SETTINGS: [(f64, f64); 9] = [
    (0.0, 0.0),
    (0.25, 0.1),
    (0.5, 0.0),
    (0.5, 0.1),
    (0.5, 0.3),
    (0.5, 0.5),
    (0.75, 0.1),
    (1.0, 0.1),
    (1.0, 0.5),
];

fn env<T: std::str::FromStr>(name: &str) -> Option<T> {
    std::env::var(name).ok().and_then(|s| s.parse().ok())
}

/// One (scenario, seed, setting) outcome.
struct Outcome {
    /// Scenario and seed.
    sequence: String,
    samples_ok: f64,
    start_ok: bool,
    start_palm_cm: f64,
    final_palm_cm: f64,
}

fn wrapped(x: f64) -> f64 {
    (x + PI).rem_euclid(TAU) - PI
}

/// Whether every half-turn joint of `q` is within a quarter turn of `truth`.
fn half_turns_right(model: &Model, joints: &[String], q: &[f64], truth: &[f64]) -> bool {
    model
        .layout()
        .params()
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(p.kind, ParamKind::JointAngle(_)) && joints.contains(&p.name))
        .all(|(i, _)| wrapped(q[i] - truth[i]).abs() < FRAC_PI_2)
}

fn palm_error_cm(model: &Model, palm: LinkId, q: &[f64], truth: &[f64]) -> f64 {
    let at = |s: &[f64]| {
        model
            .forward(s)
            .map(|p| p.all()[palm.0].translation.vector)
            .unwrap_or_else(|e| panic!("forward kinematics: {e}"))
    };
    100.0 * (at(q) - at(truth)).norm()
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

fn run_setting(
    sequence: &RenderedSequence,
    joints: &JointDistributionParams,
    suite_joints: &JointDistributionParams,
    frames: usize,
) -> Outcome {
    let model = &sequence.model;
    let truth = sequence.truth();
    let truth0 = &truth.frames[0].state;
    let palm = model
        .link_id("sdh2_palm_link")
        .unwrap_or_else(|e| panic!("{e}"));
    let key = FrameKey {
        seed: sequence.seed,
        scenario: &sequence.scenario,
        frame: 0,
    };
    let distributions =
        detector::joints::distributions(joints, model.layout(), truth0, &mut key.stream("joints"));
    // the tracker's own samples (same stream and base as `CoarseToFine`)
    let mut rng = Stream::new(sequence.seed, "coarse_to_fine/initial_samples");
    let samples = sample_states(
        &distributions,
        model.layout(),
        &model.layout().neutral(),
        50,
        &mut rng,
    )
    .unwrap_or_else(|e| panic!("sampling: {e}"));
    let samples_ok = samples
        .iter()
        .filter(|q| half_turns_right(model, &joints.half_turn_joints, q, truth0))
        .count() as f64
        / samples.len() as f64;

    let variant = &Variant::all_of(CoarseToFineFamily).unwrap_or_else(|e| panic!("{e}"))[0];
    let params = CoarseToFineFamily.variants().swap_remove(0).params;
    let mut tracker = CoarseToFine::new(params).unwrap_or_else(|e| panic!("{e}"));
    tracker
        .init(&sequence.tracker_init(variant.card(), sequence.seed))
        .unwrap_or_else(|e| panic!("init: {e}"));
    let mut first = sequence.observations[0].clone();
    let detections = first
        .detections
        .as_deref()
        .unwrap_or_else(|| panic!("frame 0 has no detections"));
    if joints == suite_joints {
        assert_eq!(
            detections.joint_distributions.as_ref(),
            Some(&distributions),
            "the suite's setting reproduces the harness's frame 0"
        );
    }
    first.detections = Some(Arc::new(Detections {
        joint_distributions: Some(distributions),
        ..detections.clone()
    }));
    let observations: Vec<&Observation> = std::iter::once(&first)
        .chain(sequence.observations.iter().skip(1))
        .take(frames)
        .collect();
    let mut palm_cm = Vec::with_capacity(observations.len());
    let mut start: Option<Vec<f64>> = None;
    for (f, observation) in observations.iter().enumerate() {
        let estimate = tracker
            .track(observation)
            .unwrap_or_else(|e| panic!("track: {e}"));
        if let Some(q) = &tracker.last_frame().init_state {
            start = Some(q.clone());
        }
        let state = estimate
            .state
            .unwrap_or_else(|| truth0.iter().map(|_| f64::NAN).collect());
        palm_cm.push(palm_error_cm(model, palm, &state, &truth.frames[f].state));
    }
    let start = start.unwrap_or_else(|| panic!("no frame tracked"));
    let tail = &palm_cm[palm_cm.len().saturating_sub(5)..];
    Outcome {
        sequence: format!("{} seed {}", sequence.scenario, sequence.seed),
        samples_ok,
        start_ok: half_turns_right(model, &joints.half_turn_joints, &start, truth0),
        start_palm_cm: palm_error_cm(model, palm, &start, truth0),
        final_palm_cm: tail.iter().sum::<f64>() / tail.len() as f64,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seeds: u64 = env("SEEDS").unwrap_or(10);
    let frames: usize = env("FRAMES").unwrap_or(20);
    let converged_cm: f64 = env("CONVERGED_CM").unwrap_or(3.0);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let suite = Suite::load(&root.join("scenarios/default-suite.toml"))?;
    let only: Vec<String> = SCENARIOS.iter().map(|s| s.to_string()).collect();
    let source = SceneSource::load(&suite, Some(&only), Some(frames))?;
    let base = suite.detector.joints.clone();
    let mut outcomes: Vec<Vec<Outcome>> = SETTINGS.iter().map(|_| Vec::new()).collect();
    for (index, info) in source.scenarios().iter().enumerate() {
        for k in 0..seeds {
            let sequence = source.render(index, info.base_seed + k)?;
            for (setting, out) in SETTINGS.iter().zip(&mut outcomes) {
                let joints = JointDistributionParams {
                    half_turn_confusion: setting.0,
                    half_turn_swap_rate: setting.1,
                    ..base.clone()
                };
                out.push(run_setting(&sequence, &joints, &base, frames));
            }
        }
        eprintln!("{} done", info.name);
    }
    let n = SCENARIOS.len() as u64 * seeds;
    println!(
        "{n} sequences (4 KUKA scenarios x {seeds} seeds), {frames} frames each, keypoint-only \
         variant, converged = mean palm error of the last 5 frames < {converged_cm} cm"
    );
    println!(
        "| half_turn_confusion | half_turn_swap_rate | samples ok | start ok | start palm (cm, median) | converged | final palm (cm, median) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for ((confusion, swap), out) in SETTINGS.iter().zip(&outcomes) {
        let share = |f: &dyn Fn(&Outcome) -> bool| {
            out.iter().filter(|o| f(o)).count() as f64 / out.len() as f64
        };
        let samples_ok = out.iter().map(|o| o.samples_ok).sum::<f64>() / out.len() as f64;
        let mut start_palm: Vec<f64> = out.iter().map(|o| o.start_palm_cm).collect();
        let mut final_palm: Vec<f64> = out.iter().map(|o| o.final_palm_cm).collect();
        println!(
            "| {confusion} | {swap} | {:.0} % | {:.0} % | {:.1} | {:.0} % | {:.2} |",
            100.0 * samples_ok,
            100.0 * share(&|o| o.start_ok),
            median(&mut start_palm),
            100.0 * share(&|o| o.final_palm_cm < converged_cm),
            median(&mut final_palm),
        );
    }
    for ((confusion, swap), out) in SETTINGS.iter().zip(&outcomes) {
        let failed: Vec<String> = out
            .iter()
            .filter(|o| o.final_palm_cm >= converged_cm)
            .map(|o| format!("{} ({:.1} cm)", o.sequence, o.final_palm_cm))
            .collect();
        println!(
            "not converged at ({confusion}, {swap}): {}",
            if failed.is_empty() {
                "none".to_string()
            } else {
                failed.join(", ")
            }
        );
    }
    Ok(())
}
