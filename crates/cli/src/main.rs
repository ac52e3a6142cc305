//! `artrack`: the one binary of the workspace.
//!
//! Subcommands map one to one onto library entry points; this file only parses arguments,
//! calls the libraries and prints. The CLI is the only room that draws on a terminal (one
//! progress-bar style, `progress.rs`); the libraries report progress through callbacks. Errors are reported once, here, as one message naming the
//! file, the element and the fix, with a non-zero exit code (never a panic or a backtrace).

/// Prints a line to standard output; a closed pipe (`artrack ... | head`) ends the program
/// quietly instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::emit(&format!("{}\n", format_args!($($arg)*)))?
    };
}

mod check;
mod datasets;
mod gestures;
mod kin;
mod mouse;
mod progress;
mod scenes;
mod studies;
mod suite;
mod tune;
mod walltime;
mod workers;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Articulated-tracker benchmark: reproducible synthetic scenes of hands and a KUKA LWR4 +
/// SDH2 arm, the trackers of four published families run on one harness, and one set of scores.
///
/// Start with `artrack list` to see what is here, `artrack run` to run the default suite (results
/// in results/latest/), or `artrack kin info robots/hand27.dh.toml` to look at a model.
#[derive(Parser)]
#[command(name = "artrack", version, about, long_about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Kinematics tools: inspect models, forward kinematics, Jacobians, finite-difference checks.
    #[command(subcommand)]
    Kin(kin::KinCommand),
    /// Render a scenario and write it as a dataset (BOP layout plus joint states, link poses,
    /// keypoints and occlusion ratios).
    Generate(scenes::GenerateArgs),
    /// Write one frame of a scenario as binary glTF 2.0 (.glb), viewable in any glTF viewer.
    ExportGltf(scenes::ExportArgs),
    /// Run every tracker on every scenario of a suite (default: the built-in default suite)
    /// and write results.json, a per-frame CSV, report.md and report.html.
    Run(suite::RunArgs),
    /// List the suite's scenarios, the registered trackers and the shipped models.
    List(suite::ListArgs),
    /// Score estimates produced outside artrack on a dataset written by `artrack generate`.
    Score(suite::ScoreArgs),
    /// Compare results with a baseline; exits non-zero on a regression beyond tolerance.
    Compare(suite::CompareArgs),
    /// Paired comparison of two trackers on the frames they share: mean difference with a
    /// block-bootstrap CI, Wilcoxon signed-rank p, effect sizes, win/tie/loss per scenario.
    CompareTrackers(studies::CompareTrackersArgs),
    /// Run a study file (a suite with `[[comparison]]` tables: trackers, scenarios or sweeps,
    /// seeds, and the paired comparisons wanted) through the suite runner, resumable, and write
    /// one report with a table per requested comparison.
    Study(studies::StudyArgs),
    /// Check input files (scenarios, suites, models, estimates, results, tolerances, images,
    /// meshes, dataset folders) against their contract (docs/input-contract.md): `ok` or
    /// the message the command reading them would stop with.
    Check(check::CheckArgs),
    /// Check a dataset folder: the artrack layout (what `score` and `run --dataset` read) and
    /// the files the BOP toolkit's scripts read (scene_gt_info, mask/, models/, camera.json).
    CheckDataset(datasets::CheckDatasetArgs),
    /// Join the result directories of `artrack run --shard I/N` into one results directory.
    Merge(suite::MergeArgs),
    /// The committed baseline: `artrack baseline update` rewrites results/baseline.json from a
    /// run and prints which metrics moved.
    #[command(subcommand)]
    Baseline(suite::BaselineCommand),
    /// DigitEyes' 3D mouse: track the table-top hand of a scenario, map estimated and true
    /// states to the mouse pole and report the coupling between its controlled degrees of
    /// freedom over the four phases of the paper's sequence.
    Mouse(mouse::MouseArgs),
    /// Gesture recognition (CPMC papers): CONDENSATION and four baselines under
    /// cross-validation by subject or one-shot learning; results.json and report.md.
    Gestures(gestures::GesturesArgs),
    /// How a suite's wall time grows with the number of runs (seeds) at each thread count:
    /// the whole suite per point, interleaved rounds; wall-time.md, .json, .csv and figures.
    WallTime(walltime::WallTimeArgs),
    /// Parameter searches on training data: `tune cpmc` runs the CPMC papers' lambda
    /// neighbourhood search on the training subjects (seeded, resumable).
    #[command(subcommand)]
    Tune(tune::TuneCommand),
}

/// Writes `text` to standard output. A reader that went away (broken pipe) is not an error
/// worth reporting: exit successfully.
pub(crate) fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        other => Ok(other?),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Kin(cmd) => kin::run(cmd),
        Command::Generate(args) => scenes::generate(args),
        Command::ExportGltf(args) => scenes::export(args),
        Command::Run(args) => suite::run(args),
        Command::List(args) => suite::list(args),
        Command::Score(args) => suite::score(args),
        Command::Compare(args) => suite::compare(args),
        Command::CompareTrackers(args) => studies::compare(args),
        Command::Study(args) => studies::study(args),
        Command::Check(args) => check::run(args),
        Command::CheckDataset(args) => datasets::check(args),
        Command::Merge(args) => suite::merge(args),
        Command::Baseline(cmd) => suite::baseline(cmd),
        Command::Mouse(args) => mouse::run(args),
        Command::Gestures(args) => gestures::run(args),
        Command::WallTime(args) => walltime::run(args),
        Command::Tune(cmd) => tune::run(cmd),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", error_text(&e));
            ExitCode::FAILURE
        }
    }
}

/// An error with its causes, each cause once: our error types already spell their cause out in
/// their message (so that a library user printing only the top error sees it), so a cause whose
/// text the message so far contains is skipped rather than printed twice.
fn error_text(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1).map(|c| c.to_string()) {
        if !text.contains(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
        }
    }
    text
}
