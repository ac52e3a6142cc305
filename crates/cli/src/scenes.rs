//! `artrack generate` and `artrack export-gltf`: datasets and glTF snapshots of a scenario.

use anyhow::{Context, Result};
use clap::Args;
use scene::{
    DatasetOptions, RenderSettings, Scenario, export_gltf, render_sequence_with_progress,
    write_dataset_with,
};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};

/// `artrack generate`.
#[derive(Args)]
pub struct GenerateArgs {
    /// The scenario file (scenarios/*.toml).
    scenario: PathBuf,
    /// Output folder (BOP layout); must not exist or be empty.
    #[arg(long)]
    out: PathBuf,
    /// Render only the first N frames.
    #[arg(long)]
    frames: Option<usize>,
    /// Seed of the sensor noise and physics (default: the scenario's).
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (the bytes written do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
    /// Also write every link with shapes as a BOP object of its own (obj_id 100 + link
    /// index: pose in scene_gt.json, model, masks, scene_gt_info), after the whole-body and
    /// object entries, so 6-D pose methods and the BOP pose errors run per link.
    #[arg(long)]
    bop_links: bool,
}

/// `artrack export-gltf`.
#[derive(Args)]
pub struct ExportArgs {
    /// The scenario file (scenarios/*.toml).
    scenario: PathBuf,
    /// Frame to export (0-based).
    #[arg(long, default_value_t = 0)]
    frame: usize,
    /// Output .glb file.
    #[arg(long)]
    out: PathBuf,
}

fn load(path: &PathBuf, frames: Option<usize>, seed: Option<u64>) -> Result<Scenario> {
    let mut scenario = Scenario::load(path)?;
    if let Some(n) = frames {
        scenario = scenario.with_frames(n)?;
    }
    if let Some(s) = seed {
        scenario = scenario.with_seed(s);
    }
    Ok(scenario)
}

pub fn generate(args: GenerateArgs) -> Result<ExitCode> {
    let started = std::time::Instant::now();
    let scenario = load(&args.scenario, args.frames, args.seed)?;
    let total = scenario.frames() * scenario.cameras().len();
    let bar = crate::progress::bar(total as u64, "rendering");
    let done = AtomicUsize::new(0);
    let settings = RenderSettings {
        threads: args.threads,
        ..RenderSettings::default()
    };
    let rendered = render_sequence_with_progress(&scenario, &settings, &|_| {
        bar.set_position(done.fetch_add(1, Ordering::Relaxed) as u64 + 1);
    })
    .with_context(|| format!("rendering {}", args.scenario.display()))?;
    bar.finish_and_clear();
    let options = DatasetOptions {
        bop_links: args.bop_links,
        tessellation: settings.tessellation,
    };
    let summary = write_dataset_with(&args.out, &scenario, &rendered, &options)?;
    outln!(
        "wrote {} ({} frames x {} cameras, {} files, seed {}) in {:.1} s",
        summary.dir.display(),
        summary.frames,
        summary.cameras,
        summary.files,
        scenario.seed(),
        started.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}

pub fn export(args: ExportArgs) -> Result<ExitCode> {
    let scenario = load(&args.scenario, None, None)?;
    export_gltf(&scenario, args.frame, &args.out)?;
    outln!(
        "wrote {} (frame {} of {})",
        args.out.display(),
        args.frame,
        scenario.name()
    );
    Ok(ExitCode::SUCCESS)
}
