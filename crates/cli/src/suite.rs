//! `artrack run`, `artrack list`, `artrack score` and `artrack compare`: the benchmark suite,
//! what it contains, bring-your-own-tracker scoring, and regression checks against a baseline.

use anyhow::{Context, Result, bail};
use clap::Args;
use harness::{Registry, RunOptions, Suite, run_suite};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The suite `artrack run` uses when none is named.
const DEFAULT_SUITE: &str = "scenarios/default-suite.toml";

/// `artrack run`.
#[derive(Args)]
pub struct RunArgs {
    /// Suite file.
    #[arg(long, default_value = DEFAULT_SUITE)]
    suite: PathBuf,
    /// Only these trackers (ids, comma separated; see `artrack list`).
    #[arg(long, value_delimiter = ',')]
    trackers: Option<Vec<String>>,
    /// Only these scenarios (names, comma separated).
    #[arg(long, value_delimiter = ',')]
    scenarios: Option<Vec<String>>,
    /// Frames per scenario (default: the suite's).
    #[arg(long)]
    frames: Option<usize>,
    /// Seeds per scenario (default: the suite's).
    #[arg(long)]
    seeds: Option<u64>,
    /// Worker threads (default: every core). Results do not depend on it, timings aside.
    #[arg(long)]
    threads: Option<usize>,
    /// Results directory (results.json, per-frame CSV, report.md, report.html).
    #[arg(long, default_value = "results/latest")]
    out: PathBuf,
    /// Keep the runs already in --out that finished ok over the same frame count; run the
    /// missing ones, the failed ones and those of another --frames.
    #[arg(long)]
    resume: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// `artrack list`.
#[derive(Args)]
pub struct ListArgs {
    /// Suite file whose scenarios are listed.
    #[arg(long, default_value = DEFAULT_SUITE)]
    suite: PathBuf,
    /// Print `{"trackers": [...], "scenarios": [...], "models": [...]}` as JSON: per tracker
    /// its id, family, paper, inputs, estimates, parameters, reference flag, bodies and init.
    #[arg(long)]
    json: bool,
}

/// `artrack score`.
#[derive(Args)]
pub struct ScoreArgs {
    /// A dataset written by `artrack generate`.
    dataset: PathBuf,
    /// Estimates produced outside artrack (format: crates/harness/ESTIMATES.md).
    estimates: PathBuf,
    /// Write results.json, the per-frame CSV and a report here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The body model, if the one the dataset names cannot be found.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Largest estimates file read, MiB (larger ones are refused before reading).
    #[arg(long, default_value_t = eval::input::MAX_JSON_BYTES >> 20)]
    max_input_mb: u64,
}

/// The nightly job's tolerances, used by `compare` when none are named.
const COMMITTED_TOLERANCES: &str = "results/tolerances.toml";

/// `artrack compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// The baseline results.json (e.g. results/baseline.json).
    baseline: PathBuf,
    /// The results to check (e.g. results/latest/results.json).
    results: PathBuf,
    /// Per-metric tolerances (TOML; format in crates/eval/RESULTS.md). Default:
    /// results/tolerances.toml when it exists in the working directory (the committed
    /// nightly tolerances), else every metric at the built-in tolerance.
    #[arg(long)]
    tolerances: Option<PathBuf>,
    /// Also write the scores of RESULTS as benchmark-dashboard JSON to this file.
    #[arg(long)]
    dashboard: Option<PathBuf>,
}

pub fn run(args: RunArgs) -> Result<ExitCode> {
    let options = RunOptions {
        suite: args.suite,
        trackers: args.trackers,
        scenarios: args.scenarios,
        frames: args.frames,
        seeds: args.seeds,
        threads: args.threads,
        out: args.out,
        resume: args.resume,
        progress: (!args.quiet).then(progress_callback),
    };
    let outcome = run_suite(&options)?;
    outln!(
        "{} runs done ({} failed, {} kept from an earlier run) in {:.1} s; results in {}",
        outcome.runs_executed,
        outcome.runs_failed,
        outcome.runs_resumed,
        outcome.elapsed_s,
        outcome.out.display()
    );
    for run in &outcome.results.runs {
        let main = run
            .metrics
            .main_error()
            .map_or("-".to_string(), |(name, v)| format!("{name} {v:.3}"));
        let ms = run
            .metrics
            .ms_per_frame_median
            .map_or("-".to_string(), |v| format!("{v:.2}"));
        let status = match &run.reason {
            Some(reason) => format!("FAILED: {reason}"),
            None => main,
        };
        outln!(
            "  {:<30} {:<20} seed {:<3} {status}  ms/frame {ms}",
            run.scenario,
            run.tracker,
            run.seed
        );
    }
    for file in &outcome.files {
        outln!("wrote {}", file.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// The suite's progress as one bar on stderr.
fn progress_callback() -> harness::Progress {
    let bar = crate::progress::bar(0, "tracking");
    harness::Progress::new(move |p| {
        bar.set_length(p.frames_total);
        bar.set_position(p.frames_done);
        bar.set_message(format!("tracking (runs {}/{})", p.runs_done, p.runs_total));
        if p.runs_done == p.runs_total {
            bar.finish_and_clear();
        }
    })
}

pub fn list(args: ListArgs) -> Result<ExitCode> {
    let suite = Suite::load(&args.suite)?;
    let registry = Registry::standard(suite.detector.keypoints.pixel_sigma_px)?;
    let models = crate::kin::shipped_models()?;
    if args.json {
        let doc = serde_json::json!({
            "trackers": registry.entries().iter().map(|e| &e.card).collect::<Vec<_>>(),
            "scenarios": suite.scenarios.iter().map(|s| serde_json::json!({
                "path": s.path,
                "frames": s.frames,
                "trackers": s.trackers,
                "description": s.description,
            })).collect::<Vec<_>>(),
            "models": models,
        });
        outln!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(ExitCode::SUCCESS);
    }
    outln!("scenarios in {} ({}):", suite.name, args.suite.display());
    for s in &suite.scenarios {
        outln!("  {}", s.path.display());
    }
    outln!("\ntrackers:");
    for e in registry.entries() {
        let card = &e.card;
        let tags = [
            card.reference.then(|| "reference baseline".to_string()),
            Some(card.init.label().to_string()),
            Some(format!("reads {}", card.inputs.label())),
            Some(format!("estimates {}", card.estimates.label())),
        ];
        let tags: Vec<String> = tags.into_iter().flatten().collect();
        outln!(
            "  {:<20} {} ({})\n  {:<20} bodies: {}; {}",
            card.id,
            card.paper,
            card.summary,
            "",
            card.bodies_label(),
            tags.join(", ")
        );
    }
    outln!("\nmodels:");
    for m in &models {
        outln!("  {}", m.display());
    }
    Ok(ExitCode::SUCCESS)
}

pub fn score(args: ScoreArgs) -> Result<ExitCode> {
    let options = harness::ScoreDatasetOptions {
        model: args.model,
        out: args.out.clone(),
        max_estimates_bytes: args.max_input_mb.saturating_mul(1 << 20),
        ..Default::default()
    };
    let scored = harness::score_dataset(&args.dataset, &args.estimates, &options)?;
    let record = &scored.record;
    outln!(
        "{} on {} (seed {}): {} frames",
        record.tracker,
        record.scenario,
        record.seed,
        record.frames
    );
    let metrics = serde_json::to_value(&record.metrics)?;
    if let Some(map) = metrics.as_object() {
        for (name, value) in map.iter().filter(|(_, v)| v.is_number()) {
            outln!("  {name:<24} {value}");
        }
    }
    if let Some(out) = &args.out {
        outln!("wrote {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn read(path: &Path) -> Result<eval::ResultsFile> {
    eval::read_results(path).with_context(|| format!("reading {}", path.display()))
}

pub fn compare(args: CompareArgs) -> Result<ExitCode> {
    let baseline = read(&args.baseline)?;
    let results = read(&args.results)?;
    let committed = Path::new(COMMITTED_TOLERANCES);
    let tolerances_file = args
        .tolerances
        .as_deref()
        .or_else(|| committed.is_file().then_some(committed));
    let tolerances = match tolerances_file {
        Some(path) => {
            outln!("tolerances: {}", path.display());
            eval::Tolerances::load(path)?
        }
        None => {
            outln!("tolerances: built-in (no --tolerances, no {COMMITTED_TOLERANCES})");
            eval::Tolerances::default()
        }
    };
    if baseline.runs.is_empty() {
        bail!(
            "{} holds no runs; regenerate it with `artrack run --out ...`",
            args.baseline.display()
        );
    }
    let comparison = eval::compare(&baseline, &results, &tolerances);
    outln!("{comparison}");
    if let Some(path) = &args.dashboard {
        for file in eval::write_dashboard(path, &results)? {
            outln!("wrote {}", file.display());
        }
    }
    if comparison.regressed() {
        outln!("regression beyond tolerance");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
