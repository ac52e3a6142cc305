//! Tracks the renderer's reference KUKA scene (static, noise-free) from a perturbed sampled
//! start with both variants and prints, per frame, the palm and joint errors, the stage, the
//! cues, the edge counts and the wall time. It shows convergence and cost, not accuracy under
//! noise (the harness measures that on the KUKA scenarios).
//!
//! `RAYON_NUM_THREADS=1 cargo run --release -p studies --example coarse_to_fine_reference_run`
//!
//! Environment knobs: `SEED` (default 1) for the sampled start, `SCALE` for
//! `render_scale`, `VISIBLE_ONLY=1` to detect only the visible keypoints (hidden ones then
//! score 0.3 and are rejected, as with the simulated detector's defaults), `FRAMES` (default
//! 30), `VARIANT` to run one variant only, `QUIET=1` to print the summaries only.

use coarse_to_fine::CoarseToFine;
use render::reference::ReferenceScene;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use track_api::{Detections, Observation, Tracker, TrackerInit, View};

/// Offsets of the sampled start from the true state (rad).
const OFFSETS: [f64; 14] = [
    0.12, -0.1, 0.15, 0.1, -0.12, 0.1, 0.15, 0.1, -0.1, 0.1, 0.1, -0.1, 0.1, 0.1,
];

fn env<T: std::str::FromStr>(name: &str) -> Option<T> {
    std::env::var(name).ok().and_then(|s| s.parse().ok())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let reference = ReferenceScene::kuka(&robots)?;
    let model = Arc::new(reference.model.clone());
    let frame = reference.render_at(&reference.state)?;
    let view = View::new(
        Arc::new(reference.camera.clone()),
        Arc::new(frame.depth),
        Arc::new(frame.colour),
    );
    let truth = reference.state.clone();
    let visible_only = std::env::var_os("VISIBLE_ONLY").is_some();
    let hidden_score = if visible_only { 0.3 } else { 0.95 };
    let keypoints = track_api::testing::perfect_keypoints(&model, &truth, &view, hidden_score)?;
    let start: Vec<f64> = truth.iter().zip(OFFSETS).map(|(q, o)| q + o).collect();
    let distributions = track_api::testing::single_bin_distributions(&model, &start, 0.0);
    let palm = model.link_id("sdh2_palm_link")?;
    let palm_true = model
        .forward(&truth)?
        .world_from_link(palm)
        .translation
        .vector;
    let only: Option<String> = env("VARIANT");
    let quiet = std::env::var_os("QUIET").is_some();
    for variant in track_api::Family::variants(&coarse_to_fine::CoarseToFineFamily) {
        if only.as_ref().is_some_and(|id| id != variant.id) {
            continue;
        }
        let mut params = variant.params.clone();
        if let Some(scale) = env("SCALE") {
            params.render_scale = scale;
        }
        let mut tracker = CoarseToFine::new(params)?;
        tracker.init(&TrackerInit {
            model: Arc::clone(&model),
            cameras: vec![Arc::clone(&view.camera)],
            initial_state: None,
            frame_rate_hz: 30.0,
            seed: env("SEED").unwrap_or(1),
        })?;
        let mut times = Vec::new();
        for f in 0..env("FRAMES").unwrap_or(30) {
            let observation = Observation {
                frame: f,
                time_s: f as f64 / 30.0,
                views: vec![view.clone()],
                detections: Some(Arc::new(Detections {
                    detector: "perfect detections (test input)".into(),
                    keypoints: vec![keypoints.clone()],
                    joint_distributions: Some(distributions.clone()),
                })),
            };
            let t0 = Instant::now();
            let estimate = tracker.track(&observation)?;
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            times.push(ms);
            let q = estimate.state.clone().unwrap_or_default();
            let palm_err = model
                .forward(&q)
                .map(|p| (p.world_from_link(palm).translation.vector - palm_true).norm())
                .unwrap_or(f64::NAN);
            let joint_err = q
                .iter()
                .zip(&truth)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let r = tracker.last_frame();
            if quiet {
                continue;
            }
            println!(
                "{:18} frame {f:2}: palm {:6.2} mm, max joint error {:.4} rad, keypoint error {:.2} mm, {:?}, {} links on edges, {} edge tasks, lost {}, {ms:.2} ms",
                variant.id,
                palm_err * 1e3,
                joint_err,
                r.keypoint_error_m.unwrap_or(f64::NAN) * 1e3,
                r.stage,
                r.links_on_edges,
                r.edge_tasks,
                estimate.lost,
            );
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{}: wall time per frame median {:.2} ms, p95 {:.2} ms",
            variant.id,
            times[times.len() / 2],
            times[(times.len() * 95) / 100]
        );
    }
    Ok(())
}
