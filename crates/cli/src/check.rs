//! `artrack check`: reads input files the way the command that uses them would and reports,
//! per file, `ok` with what was read or the one message that command would stop with. The
//! contract each format is held to is docs/input-contract.md; the bad-input corpus under
//! tests/bad-inputs/ runs through this command.

use anyhow::Result;
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The input formats artrack reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A scenario file (TOML; scenarios/README.md).
    Scenario,
    /// A suite file (TOML).
    Suite,
    /// A URDF robot description.
    Urdf,
    /// A DH table (`*.dh.toml`).
    Dh,
    /// An estimates file for `artrack score` (needs `--dataset`).
    Estimates,
    /// A results.json, as `compare` reads it.
    Results,
    /// A tolerances file for `compare` (TOML).
    Tolerances,
    /// A depth image of a dataset (16-bit grey PNG, millimetres).
    DepthPng,
    /// A colour image of a dataset (8-bit RGB PNG).
    RgbPng,
    /// A mask image of a dataset (8-bit grey PNG).
    MaskPng,
    /// A mesh a model refers to (.dae, .stl, .obj, .gltf, .glb), unscaled.
    Mesh,
    /// A dataset folder written by `artrack generate`.
    Dataset,
}

/// `artrack check`.
#[derive(Args)]
pub struct CheckArgs {
    /// The files (or dataset folders) to check.
    #[arg(required = true)]
    paths: Vec<PathBuf>,
    /// Their format; without it, told from the name (.urdf, .dh.toml, mesh extensions, a
    /// folder is a dataset) and required otherwise.
    #[arg(long, value_enum)]
    format: Option<Format>,
    /// The dataset estimates files are scored on.
    #[arg(long)]
    dataset: Option<PathBuf>,
}

/// Checks every path; exits non-zero when any fails.
pub fn run(args: CheckArgs) -> Result<ExitCode> {
    let mut failed = 0;
    for path in &args.paths {
        let verdict = format_of(path, args.format).and_then(|f| check(f, path, &args));
        match verdict {
            Ok(summary) => outln!("ok     {}: {summary}", path.display()),
            Err(message) => {
                failed += 1;
                // continuation lines (a TOML error's excerpt) indented under the verdict
                let message = message.trim_end().replace('\n', "\n       ");
                outln!("error  {}: {message}", path.display());
            }
        }
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The format `path` has, from `--format` or its name.
fn format_of(path: &Path, given: Option<Format>) -> Result<Format, String> {
    if let Some(f) = given {
        return Ok(f);
    }
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_default()
        .to_ascii_lowercase();
    let by_name = [
        (".urdf", Format::Urdf),
        (".dh.toml", Format::Dh),
        (".stl", Format::Mesh),
        (".obj", Format::Mesh),
        (".dae", Format::Mesh),
        (".gltf", Format::Mesh),
        (".glb", Format::Mesh),
    ];
    if path.is_dir() {
        return Ok(Format::Dataset);
    }
    by_name
        .iter()
        .find(|(ending, _)| name.ends_with(ending))
        .map(|(_, f)| *f)
        .ok_or_else(|| "cannot tell the format from the name; give --format".to_string())
}

/// Reads `path` as `format`: a one-line summary, or the error text.
fn check(format: Format, path: &Path, args: &CheckArgs) -> Result<String, String> {
    let text = |e: &dyn std::fmt::Display| e.to_string();
    match format {
        Format::Scenario => scene::Scenario::load(path)
            .map(|s| format!("scenario `{}`, {} frames", s.name(), s.frames()))
            .map_err(|e| text(&e)),
        Format::Suite => check_suite(path),
        Format::Urdf | Format::Dh => kinematics::load_model(path)
            .map(|m| format!("model `{}`, {} links", m.name(), m.links().len()))
            .map_err(|e| text(&e)),
        Format::Estimates => {
            let dataset = args
                .dataset
                .as_deref()
                .ok_or("estimates are checked against a dataset: give --dataset DIR")?;
            let options = harness::ScoreDatasetOptions::default();
            harness::score_dataset(dataset, path, &options)
                .map(|s| format!("{} frames of `{}`", s.record.frames, s.record.tracker))
                .map_err(|e| text(&e))
        }
        Format::Results => eval::read_results(path)
            .map(|r| format!("{} runs of suite `{}`", r.runs.len(), r.suite))
            .map_err(|e| text(&e)),
        Format::Tolerances => eval::Tolerances::load(path)
            .map(|_| "tolerances".to_string())
            .map_err(|e| text(&e)),
        Format::DepthPng => image_summary(vision::io::read_png::<u16>(path)),
        Format::RgbPng => image_summary(vision::io::read_png::<[u8; 3]>(path)),
        Format::MaskPng => image_summary(vision::io::read_png::<u8>(path)),
        Format::Mesh => kinematics::mesh::load_mesh(path, [1.0; 3])
            .map(|m| format!("{} triangles", m.triangles.len()))
            .map_err(|e| text(&e)),
        Format::Dataset => scene::check_dataset(path)
            .map(|d| {
                format!(
                    "{} frames x {} cameras, {} images decoded",
                    d.frames, d.cameras, d.images
                )
            })
            .map_err(|e| text(&e)),
    }
}

/// A suite file and every scenario it lists, as `artrack run` would load them.
fn check_suite(path: &Path) -> Result<String, String> {
    let suite = harness::Suite::load(path).map_err(|e| e.to_string())?;
    for (i, entry) in suite.scenarios.iter().enumerate() {
        scene::Scenario::load(&entry.path).map_err(|e| format!("scenario[{i}]: {e}"))?;
    }
    Ok(format!(
        "suite `{}`, {} scenarios",
        suite.name,
        suite.scenarios.len()
    ))
}

fn image_summary<T>(
    image: Result<vision::Image<T>, vision::io::PngError>,
) -> Result<String, String> {
    image
        .map(|i| format!("{}x{} image", i.width(), i.height()))
        .map_err(|e| e.to_string())
}
