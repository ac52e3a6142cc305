//! Where the CPMC particle clouds go, frame by frame, against the true face and hand boxes,
//! and how peaked the likelihood is at the true hand (a study: it reads the truth, which the
//! tracker never does). Training subjects only: choose parameters there.
//!
//!   cargo run --release -p studies --example cpmc_diagnose -- SCENARIO [VARIANT] [FRAMES] [EVERY] [SEED]
//!
//! SCENARIO is a scenario name of scenarios/cpmc-training-suite.toml (e.g. seated_t1_clap),
//! VARIANT one of cpmc, spf, mcmc_pf, mean_shift (default cpmc), SEED the scenario's own by
//! default. Every EVERY-th frame (default 10) it prints, per target: the true centre, the
//! estimate, whether the estimate lies in the true box, the share of particles inside the
//! target's own true box and inside any other target's true box, the best Bhattacharyya
//! distance; and the distance of each hand's reference on a grid around the true hand (min,
//! at the truth, and the best distance on the face and on the other hand).
use cpmc::frame::{Exclusion, Frame, SkinGate, bhattacharyya, box_at};
use cpmc::skin::SkinModel;
use cpmc::{CpmcTracker, Method, Params};
use harness::{SceneSource, SequenceSource, Suite};
use std::path::PathBuf;
use track_api::Tracker;

fn inside(b: &[f64; 4], x: f64, y: f64) -> bool {
    x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scenario = args.first().cloned().unwrap_or("seated_t1_clap".into());
    let variant = args.get(1).cloned().unwrap_or("cpmc".into());
    let frames: usize = args.get(2).map_or(120, |s| s.parse().unwrap_or(120));
    let every: usize = args.get(3).map_or(10, |s| s.parse().unwrap_or(10));
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let suite = Suite::load(&root.join("scenarios/cpmc-training-suite.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let source = SceneSource::load(&suite, Some(std::slice::from_ref(&scenario)), Some(frames))
        .unwrap_or_else(|e| panic!("{e}"));
    let seed = args
        .get(4)
        .and_then(|s| s.parse().ok())
        .unwrap_or(source.scenarios()[0].base_seed);
    let sequence = source.render(0, seed).unwrap_or_else(|e| panic!("{e}"));
    let registry = harness::Registry::standard(1.0).unwrap_or_else(|e| panic!("{e}"));
    let entry = registry
        .get(&variant)
        .unwrap_or_else(|| panic!("no {variant}"));
    let method = match variant.as_str() {
        "spf" => Method::Spf,
        "mcmc_pf" => Method::McmcPf,
        "mean_shift" => Method::MeanShift,
        _ => Method::Cpmc,
    };
    let mut params = serde_json::to_value(Params {
        method,
        ..Params::default()
    })
    .unwrap_or_else(|e| panic!("{e}"));
    // CPMC_PARAMS='{"field": value, ...}' overrides parameters (for trying values on the
    // training subjects).
    if let Ok(text) = std::env::var("CPMC_PARAMS") {
        let patch: serde_json::Value =
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("CPMC_PARAMS: {e}"));
        if let (Some(map), Some(patch)) = (params.as_object_mut(), patch.as_object()) {
            for (k, v) in patch {
                map.insert(k.clone(), v.clone());
            }
        }
    }
    let params: Params = serde_json::from_value(params).unwrap_or_else(|e| panic!("{e}"));
    let mut tracker = CpmcTracker::new(params.clone());
    tracker
        .init(&sequence.tracker_init(&entry.card, seed))
        .unwrap_or_else(|e| panic!("{e}"));
    let skin = SkinModel::shipped().unwrap_or_else(|e| panic!("{e}"));
    let truth = sequence.truth();
    let mut hits = [0usize; 3];
    let mut cpu_ms: Vec<f64> = Vec::new();
    let mut frame_ms: Vec<f64> = Vec::new();
    let mut present_frames = [0usize; 3];
    for (f, observation) in sequence.observations.iter().enumerate() {
        let started = cpu_time::ThreadTime::now();
        let estimate = tracker.track(observation).unwrap_or_else(|e| panic!("{e}"));
        if f > 0 {
            cpu_ms.push(started.elapsed().as_secs_f64() * 1000.0);
            if let Some(view) = observation.views.first()
                && let (Ok(colour), Ok(depth)) = (view.colour(), view.depth())
            {
                let started = cpu_time::ThreadTime::now();
                let frame = Frame::new(
                    colour,
                    depth,
                    params.sample_stride,
                    params.depth_near_m,
                    1.5,
                    Some(SkinGate {
                        model: &skin,
                        threshold: params.skin_ratio_threshold,
                    }),
                );
                std::hint::black_box(&frame);
                frame_ms.push(started.elapsed().as_secs_f64() * 1000.0);
            }
        }
        let tf = &truth.frames[f];
        let views = tracker.targets();
        for (k, v) in views.iter().enumerate() {
            let label = v.target.label();
            let Some(t) = tf.targets.iter().find(|t| t.label == label) else {
                continue;
            };
            let est = estimate.targets.iter().find(|e| e.label == label);
            if t.present {
                present_frames[k] += 1;
                if est.is_some_and(|e| inside(&t.bbox_px, e.centre_px[0], e.centre_px[1])) {
                    hits[k] += 1;
                }
            }
        }
        if every == 0 || f % every != 0 {
            continue;
        }
        println!("frame {f}");
        for v in &views {
            let label = v.target.label();
            let Some(t) = tf.targets.iter().find(|t| t.label == label) else {
                continue;
            };
            let n = v.particles.len().max(1) as f64;
            let own = v
                .particles
                .iter()
                .filter(|p| inside(&t.bbox_px, p.x, p.y))
                .count() as f64
                / n;
            let other = v
                .particles
                .iter()
                .filter(|p| {
                    tf.targets
                        .iter()
                        .filter(|o| o.label != label && o.present)
                        .any(|o| inside(&o.bbox_px, p.x, p.y))
                })
                .count() as f64
                / n;
            let (mx, my) = (
                v.particles.iter().map(|p| p.x).sum::<f64>() / n,
                v.particles.iter().map(|p| p.y).sum::<f64>() / n,
            );
            let sd = (v
                .particles
                .iter()
                .map(|p| (p.x - mx).powi(2) + (p.y - my).powi(2))
                .sum::<f64>()
                / n)
                .sqrt();
            println!(
                "  {label:10} truth ({:6.1},{:6.1}) present {} | est ({:6.1},{:6.1}) z {:.3} s {:.2} rep {} in-box {} | cloud sd {:5.1} own {:.2} other {:.2} | D {:.3}",
                t.centre_px[0],
                t.centre_px[1],
                t.present as u8,
                v.estimate.x,
                v.estimate.y,
                v.estimate.z,
                v.estimate.s,
                v.present as u8,
                inside(&t.bbox_px, v.estimate.x, v.estimate.y) as u8,
                sd,
                own,
                other,
                v.best_distance
            );
        }
        // The likelihood around the true hands.
        let Some(view) = observation.views.first() else {
            continue;
        };
        let (Ok(colour), Ok(depth)) = (view.colour(), view.depth()) else {
            continue;
        };
        let face_z = views
            .iter()
            .find(|v| v.target == track_api::Target::Face)
            .map_or(params.depth_far_m, |v| v.estimate.z);
        let frame = Frame::new(
            colour,
            depth,
            params.sample_stride,
            params.depth_near_m,
            (face_z + params.face_depth_margin_m).min(params.depth_far_m),
            Some(SkinGate {
                model: &skin,
                threshold: params.skin_ratio_threshold,
            }),
        )
        .with_histograms(
            vision::histogram::HsvBins::new(params.bins[0], params.bins[1], params.bins[2]),
            params.background_bin,
        );
        let face_box = views
            .iter()
            .find(|v| v.target == track_api::Target::Face)
            .map(|v| {
                (
                    box_at(
                        [v.estimate.x, v.estimate.y],
                        [v.estimate.s * v.size0[0], v.estimate.s * v.size0[1]],
                    ),
                    v.estimate.z,
                )
            });
        let exclusion = face_box
            .filter(|_| params.face_exclusion_m > 0.0)
            .map(|(bbox, z)| Exclusion {
                bbox,
                nearer_than_m: z - params.face_exclusion_m,
            });
        let mut h = Vec::new();
        for v in views.iter().filter(|v| v.target != track_api::Target::Face) {
            let label = v.target.label();
            let Some(t) = tf.targets.iter().find(|t| t.label == label && t.present) else {
                continue;
            };
            let z0 = frame.median_depth(&t.bbox_px);
            let score = |c: [f64; 2], z: Option<f64>, h: &mut Vec<f32>| {
                let b = box_at(c, v.size0);
                let (n, _) =
                    frame.histogram_and_depth(&b, z, params.depth_gate_m, exclusion.as_ref(), h);
                let need = params.min_coverage * v.reference_count as f64;
                if n < 4 || (n as f64) < need {
                    (1.0, n)
                } else {
                    (bhattacharyya(v.reference, h), n)
                }
            };
            let (at_truth, n_truth) = score(t.centre_px, z0, &mut h);
            let mut grid = String::new();
            let mut best = (f64::INFINITY, 0.0, 0.0);
            for dy in (-24..=24).step_by(8) {
                for dx in (-24..=24).step_by(8) {
                    let c = [t.centre_px[0] + dx as f64, t.centre_px[1] + dy as f64];
                    let (d, _) = score(c, z0, &mut h);
                    grid.push_str(&format!("{d:.2} "));
                    if d < best.0 {
                        best = (d, dx as f64, dy as f64);
                    }
                }
                grid.push('|');
            }
            let mut others = String::new();
            for o in tf.targets.iter().filter(|o| o.label != label && o.present) {
                let zo = frame.median_depth(&o.bbox_px);
                let mut b = f64::INFINITY;
                for dy in (-16..=16).step_by(8) {
                    for dx in (-16..=16).step_by(8) {
                        let c = [o.centre_px[0] + dx as f64, o.centre_px[1] + dy as f64];
                        b = b.min(score(c, zo, &mut h).0);
                    }
                }
                others.push_str(&format!(" best-on-{} {b:.3}", o.label));
            }
            println!(
                "  L {label:10} D@truth {at_truth:.3} (n {n_truth}, ref n {}) min {:.3} at ({:+},{:+}){others} | true-box median depth {}",
                v.reference_count,
                best.0,
                best.1,
                best.2,
                z0.map_or("-".to_string(), |z| format!("{z:.3}"))
            );
            if std::env::var("CPMC_GRID").is_ok() {
                println!("    grid {grid}");
            }
        }
    }
    cpu_ms.sort_by(f64::total_cmp);
    let median = cpu_ms.get(cpu_ms.len() / 2).copied().unwrap_or(f64::NAN);
    frame_ms.sort_by(f64::total_cmp);
    let frame_median = frame_ms
        .get(frame_ms.len() / 2)
        .copied()
        .unwrap_or(f64::NAN);
    println!(
        "centre-in-true-box (of present frames): face {}/{} left {}/{} right {}/{} cpu_ms_median {median:.3} frame_new_ms_median {frame_median:.3}",
        hits[0], present_frames[0], hits[1], present_frames[1], hits[2], present_frames[2]
    );
}
