//! `artrack mouse`: DigitEyes' 3D-mouse application (Rehg & Kanade 1993, section 6.1).
//!
//! Renders a table-top `mouse_hand` scenario, runs one tracker over it
//! (`harness::track_scenario`), maps the estimated and the true state of every frame to the
//! mouse pole (`digiteyes::MouseMapping`: base from the palm, height from the first finger's
//! tip, thumb and fourth-finger buttons) and prints the coupling between the controlled degrees
//! of freedom over the sequence's four phases (`harness::mouse::analyse`), as Markdown or JSON.

use anyhow::{Context, Result};
use clap::Args;
use digiteyes::{MouseConfig, MouseMapping, MouseState};
use harness::mouse::{MousePhases, MouseReport, PhaseReport, SeriesReport, Spread};
use serde_json::{Value, json};
use std::path::PathBuf;
use std::process::ExitCode;

/// The shipped 3D-mouse scenario.
const DEFAULT_SCENARIO: &str = "scenarios/mouse_hand_3d_mouse.toml";

/// `artrack mouse`.
#[derive(Args)]
pub struct MouseArgs {
    /// Scenario file: the reduced hand (`mouse_hand.dh.toml`) on a table seen by one camera.
    #[arg(default_value = DEFAULT_SCENARIO)]
    scenario: PathBuf,
    /// Tracker id (see `artrack list`); any tracker that supports `mouse_hand`, e.g. `oracle`
    /// for the reference (truth plus noise at the keypoint Cramér-Rao floor).
    #[arg(long, default_value = "digiteyes")]
    tracker: String,
    /// Seed of the sensor noise (default: the scenario's).
    #[arg(long)]
    seed: Option<u64>,
    /// Frames to render and track (default: the scenario's).
    #[arg(long)]
    frames: Option<usize>,
    /// Times (s) where the phases "finger raise/lower", "thumb button", "base translation" and
    /// "all together" meet: three increasing values, comma separated (default: the shipped
    /// scenario's); the last must lie before the end of the sequence.
    #[arg(long, value_delimiter = ',', default_value = "2.6,4.6,6.6")]
    phases_s: Vec<f64>,
    /// Print the report as JSON (lengths in metres) instead of Markdown (millimetres).
    #[arg(long)]
    json: bool,
}

pub fn run(args: MouseArgs) -> Result<ExitCode> {
    let tracked = harness::track_scenario(&args.scenario, &args.tracker, args.frames, args.seed)
        .with_context(|| format!("3D mouse on {}", args.scenario.display()))?;
    let model = &tracked.model;
    let mapping = MouseMapping::new(model, MouseConfig::default()).with_context(|| {
        format!(
            "scenario {} does not suit the 3D mouse (it needs the reduced hand, \
             mouse_hand.dh.toml)",
            args.scenario.display()
        )
    })?;
    let to_mouse = |states: &[&[f64]]| -> Result<Vec<MouseState>> {
        states
            .iter()
            .enumerate()
            .map(|(frame, q)| {
                mapping
                    .map(model, q)
                    .with_context(|| format!("frame {frame}: mapping the state to the mouse"))
            })
            .collect()
    };
    let truth: Vec<&[f64]> = tracked.truth_states.iter().map(Vec::as_slice).collect();
    let estimated = to_mouse(&tracked.estimated_states()?)?;
    let truth = to_mouse(&truth)?;
    let phases =
        MousePhases::from_boundaries_s(&args.phases_s, tracked.frame_rate_hz, truth.len())?;
    let report = harness::mouse::analyse(&estimated, &truth, &phases)?;
    let lost: Vec<usize> = (0..tracked.estimates.len())
        .filter(|&f| tracked.estimates[f].lost)
        .collect();
    if args.json {
        let doc = json!({
            "scenario": tracked.scenario,
            "tracker": tracked.tracker,
            "seed": tracked.seed,
            "frames": truth.len(),
            "frame_rate_hz": tracked.frame_rate_hz,
            "lost_frames": lost.len(),
            "first_lost_frame": lost.first(),
            "report": report_json(&report),
        });
        outln!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        outln!(
            "# 3D mouse: {} on {} (seed {}, {} frames at {} Hz)\n",
            tracked.tracker,
            tracked.scenario,
            tracked.seed,
            truth.len(),
            tracked.frame_rate_hz
        );
        outln!("{}", report.to_markdown());
        outln!("{}", coupling_summary(&report));
        match lost.first() {
            Some(first) => outln!("Lost: {} frames, the first at frame {first}.", lost.len()),
            None => outln!("Lost: no frame."),
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The three coupling figures of the paper's discussion, in millimetres.
fn coupling_summary(report: &MouseReport) -> String {
    let press = report
        .press_coupling_m()
        .map_or("no thumb press in the sequence".to_string(), |m| {
            format!("{:.2} mm", m * 1e3)
        });
    format!(
        "Coupling (estimated): base spread while only the height moves {:.2} mm RMS; height \
         spread while only the base moves {:.2} mm RMS; largest height change at a thumb press {press}.",
        report.base_coupling_m() * 1e3,
        report.height_coupling_m() * 1e3,
    )
}

fn report_json(report: &MouseReport) -> Value {
    json!({
        "phase_bounds": report.phases.bounds,
        "base_coupling_m": report.base_coupling_m(),
        "height_coupling_m": report.height_coupling_m(),
        "press_coupling_m": report.press_coupling_m(),
        "phases": report.per_phase.iter().map(phase_json).collect::<Vec<_>>(),
        "presses": report.presses.iter().map(|p| json!({
            "onset": p.onset,
            "estimated_change_m": p.estimated_change_m,
            "true_change_m": p.true_change_m,
        })).collect::<Vec<_>>(),
    })
}

fn phase_json(p: &PhaseReport) -> Value {
    json!({
        "phase": p.phase.name(),
        "frames": [p.frames.start, p.frames.end],
        "estimated": series_json(&p.estimated),
        "truth": series_json(&p.truth),
        "height_rmse_m": p.height_rmse_m,
        "base_rmse_m": p.base_rmse_m,
        "button_agreement": p.button_agreement,
    })
}

fn series_json(s: &SeriesReport) -> Value {
    let spread = |s: &Spread| json!({"rms_m": s.rms_m, "peak_m": s.peak_m});
    json!({
        "height": spread(&s.height),
        "base": spread(&s.base),
        "thumb_presses": s.thumb_presses,
        "fourth_presses": s.fourth_presses,
    })
}
