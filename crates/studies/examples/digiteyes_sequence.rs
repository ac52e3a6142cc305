//! Tracks a rendered whole-hand (or 3D-mouse) sequence with DigitEyes and prints per-frame
//! errors, per-joint mean errors and the time per frame (median and p95).
//!
//! ```text
//! cargo run --release -p studies --example digiteyes_sequence -- [hand|mouse] [frames] [pinhole|ortho] [noise_sigma] [variant]
//! ```
//!
//! Environment overrides for experiments: `DIGITEYES_ITERATIONS`, `DIGITEYES_PASSES`,
//! `DIGITEYES_WINDOW_PX`, `DIGITEYES_WINDOW_RADII`, `DIGITEYES_SLICES`, `DIGITEYES_S_ANGLE`, `DIGITEYES_MIN_GRADIENT`, `DIGITEYES_WIDTH` (image width, 4:3); `DIGITEYES_OCCLUDER=1` sweeps a board
//! between the cameras and the hand; `DIGITEYES_DEBUG=1` lists
//! the features not measured, `DIGITEYES_DUMP=dir` writes the first frame (or
//! `DIGITEYES_DUMP_FRAME`) with the edges found.
//!
//! The hand sequence moves the palm and flexes the fingers slowly (section 6.2 style, no
//! occlusion between fingers); the mouse sequence follows the paper's four phases (finger
//! raise/lower, thumb button, base translation, all together) and prints the coupling report.

use digiteyes::DigitEyes;
use digiteyes::DigitEyesFamily;
use digiteyes::mouse::{MouseConfig, MouseMapping};
use digiteyes::synthetic::{SyntheticRig, hand27_rig, hand27_start, mouse_rig};
use harness::mouse::{MousePhases, analyse};
use kinematics::{Model, ParamKind, Projection};
use std::error::Error;
use std::sync::Arc;
use std::time::Instant;
use track_api::{Family, Tracker};

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or_else(|| default.to_string());
    let body = arg(0, "hand");
    let frames: usize = arg(1, "60").parse()?;
    let projection = match arg(2, "pinhole").as_str() {
        "ortho" | "orthographic" => Projection::Orthographic,
        _ => Projection::Pinhole,
    };
    let sigma: f32 = arg(3, "0").parse()?;
    let variant_id = arg(4, "digiteyes");
    let variant = DigitEyesFamily
        .variants()
        .into_iter()
        .find(|v| v.id == variant_id)
        .ok_or_else(|| format!("no variant {variant_id}"))?;
    let robots = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let mut config = variant.params;
    let env = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<f64>().ok());
    if let Some(v) = env("DIGITEYES_ITERATIONS") {
        config.iterations = v as u32;
    }
    if let Some(v) = env("DIGITEYES_PASSES") {
        config.measurement_passes = v as u32;
    }
    if let Some(v) = env("DIGITEYES_WINDOW_PX") {
        config.measure.search_window_px = v;
    }
    if let Some(v) = env("DIGITEYES_WINDOW_RADII") {
        config.measure.search_window_radii = v;
    }
    if let Some(v) = env("DIGITEYES_SLICES") {
        config.measure.slices_per_link = v as usize;
    }
    if let Some(v) = env("DIGITEYES_MIN_GRADIENT") {
        config.measure.min_gradient = v as f32;
    }
    if let Some(v) = env("DIGITEYES_S_ANGLE") {
        config.stabiliser.angle = v;
    }
    let mut tracker = DigitEyes::new(config)?;
    match body.as_str() {
        "mouse" => {
            let model = Arc::new(kinematics::load_model(robots.join("mouse_hand.dh.toml"))?);
            let mut rig = mouse_rig(Arc::clone(&model), projection)?;
            if sigma > 0.0 {
                rig.colour_noise = Some((sigma, 7));
            }
            let truths: Vec<Vec<f64>> = (0..frames)
                .map(|f| mouse_motion(&model, f, frames))
                .collect();
            let estimates = run(&mut rig, &mut tracker, &truths)?;
            let mapping = MouseMapping::new(&model, MouseConfig::default())?;
            let est = estimates
                .iter()
                .map(|q| mapping.map(&model, q))
                .collect::<Result<Vec<_>, _>>()?;
            let tru = truths
                .iter()
                .map(|q| mapping.map(&model, q))
                .collect::<Result<Vec<_>, _>>()?;
            let report = analyse(&est, &tru, &MousePhases::paper(frames))?;
            println!("{}", report.to_markdown());
        }
        _ => {
            let model = Arc::new(kinematics::load_model(robots.join("hand27.dh.toml"))?);
            let mut rig = hand27_rig(Arc::clone(&model), projection)?;
            if let Some(width) = env("DIGITEYES_WIDTH") {
                rig = rig.with_resolution(width as u32, (width * 0.75) as u32)?;
            }
            if sigma > 0.0 {
                rig.colour_noise = Some((sigma, 7));
            }
            let start = hand27_start(&model);
            let truths: Vec<Vec<f64>> = (0..frames)
                .map(|f| hand_motion(&model, &start, f))
                .collect();
            let estimates = run(&mut rig, &mut tracker, &truths)?;
            per_joint(&model, &estimates, &truths);
        }
    }
    Ok(())
}

/// Tracks every frame; prints per-frame errors and timing; returns the estimates.
fn run(
    rig: &mut SyntheticRig,
    tracker: &mut DigitEyes,
    truths: &[Vec<f64>],
) -> Result<Vec<Vec<f64>>, Box<dyn Error>> {
    let model = Arc::clone(&rig.model);
    tracker.init(&rig.tracker_init(&truths[0], 15.0))?;
    let mut times = Vec::new();
    let mut estimates = Vec::new();
    for (f, truth) in truths.iter().enumerate() {
        if std::env::var("DIGITEYES_OCCLUDER").is_ok() {
            rig.objects = vec![occluder(f as f64 / truths.len() as f64)];
        }
        let observation = rig.observe(f, f as f64 / 15.0, truth)?;
        let t0 = Instant::now();
        let estimate = tracker.track(&observation)?;
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        let q = estimate.state.ok_or("no state")?;
        let report = tracker.last_report().ok_or("no report")?;
        println!(
            "frame {f:3}: joints {:5.2} deg  base {:6.2} mm  rms {:.2} px  found {}/{}  lost {}",
            joint_error_deg(&model, &q, truth),
            base_error_mm(&model, &q, truth),
            report.solve.rms_px(),
            report.measured,
            report.predicted,
            estimate.lost
        );
        if std::env::var("DIGITEYES_DEBUG").is_ok() {
            print_missing(tracker);
        }
        let dump_frame = std::env::var("DIGITEYES_DUMP_FRAME")
            .ok()
            .and_then(|v| v.parse().ok());
        if let (Ok(dir), true) = (
            std::env::var("DIGITEYES_DUMP"),
            f == dump_frame.unwrap_or(0),
        ) {
            dump(&dir, &observation, tracker)?;
        }
        estimates.push(q);
    }
    times.sort_by(f64::total_cmp);
    let pick = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
    println!(
        "time per frame: median {:.3} ms, p95 {:.3} ms",
        pick(0.5),
        pick(0.95)
    );
    Ok(estimates)
}

/// A dark board (3 mm x 8 cm x 30 cm) standing between the cameras and the hand, swept across
/// the view from -25 cm to +25 cm in y over the sequence (`progress` from 0 to 1).
fn occluder(progress: f64) -> render::Instance {
    let board = kinematics::ShapeKind::Box {
        half_extents: nalgebra::Vector3::new(0.0015, 0.04, 0.15),
    };
    let y = -0.25 + 0.5 * progress;
    render::Instance {
        label: render::scene::object_label(0),
        mesh: Arc::new(render::tessellate(&board, &render::Tessellation::default())),
        world_from_mesh: kinematics::pose::translation(nalgebra::Vector3::new(0.25, y, 0.1)),
        surface: render::Surface::plain([0.05, 0.12, 0.35]),
        casts_shadows: true,
    }
}

/// Writes each camera's colour image with the edges found marked in green.
fn dump(
    dir: &str,
    observation: &track_api::Observation,
    tracker: &DigitEyes,
) -> Result<(), Box<dyn Error>> {
    for (k, (view, m)) in observation
        .views
        .iter()
        .zip(tracker.measurements())
        .enumerate()
    {
        let mut image = view.colour()?.clone();
        for e in &m.edges {
            let (x, y) = (e.point_px.x.round() as i64, e.point_px.y.round() as i64);
            if image.contains(x, y) {
                *image.at_mut(x as usize, y as usize) = [0, 255, 0];
            }
            let (x, y) = (
                e.predicted_px.x.round() as i64,
                e.predicted_px.y.round() as i64,
            );
            if image.contains(x, y) {
                *image.at_mut(x as usize, y as usize) = [255, 0, 255];
            }
        }
        vision::io::write_rgb8(format!("{dir}/cam{k}.png"), &image)?;
    }
    Ok(())
}

/// Lists the features the last frame did not measure, per camera, with the search counts.
fn print_missing(tracker: &DigitEyes) {
    let Some(features) = tracker.features() else {
        return;
    };
    for (k, m) in tracker.measurements().iter().enumerate() {
        let links: Vec<&str> = features
            .links
            .iter()
            .zip(&m.lines)
            .filter(|(_, l)| l.is_none())
            .map(|(f, _)| f.name.as_str())
            .collect();
        let tips: Vec<&str> = features
            .tips
            .iter()
            .zip(&m.tips)
            .filter(|(_, t)| t.is_none())
            .map(|(f, _)| f.name.as_str())
            .collect();
        println!(
            "    cam{k}: {:?}; missing links {links:?} tips {tips:?}",
            m.counts
        );
    }
}

fn joint_error_deg(model: &Model, q: &[f64], truth: &[f64]) -> f64 {
    let errors: Vec<f64> = model
        .layout()
        .params()
        .iter()
        .zip(q.iter().zip(truth))
        .filter(|(p, _)| matches!(p.kind, ParamKind::JointAngle(_)))
        .map(|(_, (a, b))| (a - b).abs().to_degrees())
        .collect();
    errors.iter().sum::<f64>() / errors.len() as f64
}

fn base_error_mm(model: &Model, q: &[f64], truth: &[f64]) -> f64 {
    let n = match model.layout().base() {
        kinematics::BaseKind::Floating => 3,
        _ => 2,
    };
    (0..n)
        .map(|k| (q[k] - truth[k]).powi(2))
        .sum::<f64>()
        .sqrt()
        * 1e3
}

fn per_joint(model: &Model, estimates: &[Vec<f64>], truths: &[Vec<f64>]) {
    for (i, p) in model.layout().params().iter().enumerate() {
        let mean = estimates
            .iter()
            .zip(truths)
            .map(|(e, t)| (e[i] - t[i]).abs())
            .sum::<f64>()
            / truths.len() as f64;
        let shown = if p.kind.is_angle() {
            mean.to_degrees()
        } else if p.kind.is_base() && matches!(p.kind, ParamKind::BaseQuaternion(_)) {
            mean
        } else {
            mean * 1e3
        };
        println!("  {:16} mean |error| {shown:8.3}", p.name);
    }
}

/// The whole-hand motion: a slow palm drift and turn with finger flexion waves.
fn hand_motion(model: &Model, start: &[f64], f: usize) -> Vec<f64> {
    let layout = model.layout();
    let t = f as f64 / 15.0;
    let mut delta = vec![0.0; layout.tangent_len()];
    delta[0] = 0.02 * (0.5 * t).sin();
    delta[1] = 0.015 * (0.4 * t).sin();
    delta[2] = 0.01 * (0.3 * t).sin();
    delta[5] = 0.15 * (0.35 * t).sin();
    delta[3] = 0.08 * (0.25 * t).sin();
    let mut q = layout.integrate(start, &delta, 1.0);
    for (k, p) in layout.params().iter().enumerate() {
        if let ParamKind::JointAngle(_) = p.kind {
            let amplitude = if p.name.ends_with("abd") { 0.05 } else { 0.25 };
            q[k] += amplitude * (0.6 * t + k as f64).sin();
        }
    }
    layout.project(&mut q);
    q
}

/// The paper's 3D-mouse sequence, scaled to `frames`: finger raised and lowered twice, thumb
/// button, base translation, then everything together.
fn mouse_motion(model: &Model, f: usize, frames: usize) -> Vec<f64> {
    let layout = model.layout();
    let phases = MousePhases::paper(frames);
    let param = |name: &str| layout.index_of(name).unwrap_or(0);
    let mut q = layout.neutral();
    let b = phases.bounds;
    let phase_t = |k: usize| {
        ((f.saturating_sub(b[k])) as f64 / (b[k + 1] - b[k]).max(1) as f64).clamp(0.0, 1.0)
    };
    let lift = |s: f64| 0.5 * (1.0 - (std::f64::consts::TAU * s).cos());
    let (raise, thumb, base) = if f < b[1] {
        (lift(2.0 * phase_t(0)), 0.0, [0.0, 0.0])
    } else if f < b[2] {
        (0.6, lift(phase_t(1)), [0.0, 0.0])
    } else if f < b[3] {
        let s = std::f64::consts::TAU * phase_t(2);
        (0.6, 0.0, [0.04 * s.sin(), 0.03 * (1.0 - s.cos())])
    } else {
        let s = std::f64::consts::TAU * phase_t(3);
        (
            0.6 + 0.3 * s.sin(),
            lift(2.0 * phase_t(3)),
            [-0.03 * s.sin(), 0.02 * s.sin()],
        )
    };
    q[0] = base[0];
    q[1] = base[1];
    q[param("index_mcp")] = 0.05 + 0.6 * raise;
    q[param("index_pip")] = -0.3 * raise;
    q[param("index_dip")] = -0.2 * raise;
    q[param("thumb_abd")] = 0.05 + 0.45 * thumb;
    layout.project(&mut q);
    q
}
