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
    /// Run only slice I of N of the planned (scenario, seed) groups (0 <= I < N), rendering
    /// only the sequences that slice needs; join the N result directories with `artrack merge`.
    /// For a Slurm array: `--shard $SLURM_ARRAY_TASK_ID/N`; a Kubernetes Indexed Job:
    /// `--shard $JOB_COMPLETION_INDEX/N`.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    shard: Option<eval::Shard>,
    /// Run the trackers over this dataset folder (artrack's layout: what `generate` writes, or a
    /// recording converted to it, docs/datasets.md) instead of the suite's scenarios; the
    /// suite gives the trackers, detector and scoring parameters.
    #[arg(long, conflicts_with_all = ["scenarios", "frames", "seeds", "shard"])]
    dataset: Option<PathBuf>,
    /// Frames rendered and tracked at a time per sequence (default 8): memory grows with it,
    /// results do not change.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    window_frames: Option<u32>,
}

/// `I/N` as a shard.
fn parse_shard(text: &str) -> Result<eval::Shard, String> {
    let fix = "give I/N with 0 <= I < N, e.g. 0/4";
    let (i, n) = text
        .split_once('/')
        .ok_or_else(|| format!("`{text}` is not I/N: {fix}"))?;
    let number = |v: &str| {
        v.trim()
            .parse::<usize>()
            .map_err(|_| format!("`{v}` in `{text}` is not a whole number: {fix}"))
    };
    let shard = eval::Shard {
        index: number(i)?,
        count: number(n)?,
    };
    if shard.count == 0 || shard.index >= shard.count {
        return Err(format!("`{text}` is out of range: {fix}"));
    }
    Ok(shard)
}

/// `artrack merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// The --out directories of `artrack run --shard I/N`, one per shard (any order).
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// Where the merged results.json, frames.csv and report go.
    #[arg(long, default_value = "results/latest")]
    out: PathBuf,
}

/// `artrack baseline`.
#[derive(clap::Subcommand)]
pub enum BaselineCommand {
    /// Rewrite the committed baseline from a run's results and print which metrics moved (for
    /// the pull request that changes it).
    Update(BaselineUpdateArgs),
}

/// `artrack baseline update`.
#[derive(Args)]
pub struct BaselineUpdateArgs {
    /// The results to become the baseline.
    #[arg(long, default_value = "results/latest/results.json")]
    results: PathBuf,
    /// The baseline file to rewrite.
    #[arg(long, default_value = "results/baseline.json")]
    baseline: PathBuf,
    /// Tolerances that classify the moves (default: results/tolerances.toml when present).
    #[arg(long)]
    tolerances: Option<PathBuf>,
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
    /// Estimates produced outside artrack: an estimates file (`.json`, format:
    /// crates/harness/ESTIMATES.md) for the articulated metrics, and/or a BOP19 results file
    /// (`.csv`: scene_id,im_id,obj_id,score,R,t,time) for the BOP pose errors per object
    /// (per link in `generate --bop-links` datasets); one of each at most.
    #[arg(required = true, num_args = 1..=2)]
    estimates: Vec<PathBuf>,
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
    /// Also write the scores of RESULTS as benchmark-dashboard JSON to this file (and the
    /// github-action-benchmark `customSmallerIsBetter` / `customBiggerIsBetter` lists beside
    /// it: `<stem>-smaller.json`, `<stem>-bigger.json`).
    #[arg(long)]
    dashboard: Option<PathBuf>,
    /// What a timing regression does: `fail` (exit non-zero, the default) or `warn` (printed;
    /// the exit code follows accuracy and failed runs only).
    #[arg(long, value_enum, default_value_t = TimingGate::Fail)]
    timing: TimingGate,
}

/// What a timing regression does to `compare`'s exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TimingGate {
    /// Exit non-zero.
    Fail,
    /// Print it only.
    Warn,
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
        shard: args.shard,
        window_frames: args.window_frames.map(|n| n as usize),
    };
    let outcome = match &args.dataset {
        Some(dir) => harness::run_dataset(dir, &options)?,
        None => run_suite(&options)?,
    };
    print_outcome(&outcome)?;
    for run in &outcome.results.runs {
        let main = run
            .metrics
            .main_error()
            .map_or("-".to_string(), |(name, v)| format!("{name} {v:.3}"));
        let fixed =
            |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |v| format!("{v:.digits$}"));
        let ms = format!(
            "{} (CPU {}, {} x ref)",
            fixed(run.metrics.ms_per_frame_median, 2),
            fixed(run.metrics.ms_cpu_median, 2),
            fixed(run.metrics.xref_cpu_median, 4)
        );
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

/// The one line that says what a suite invocation did.
pub(crate) fn print_outcome(outcome: &harness::SuiteOutcome) -> Result<()> {
    outln!(
        "{} runs done ({} failed, {} kept from an earlier run) in {:.1} s; results in {}",
        outcome.runs_executed,
        outcome.runs_failed,
        outcome.runs_resumed,
        outcome.elapsed_s,
        outcome.out.display()
    );
    Ok(())
}

/// The suite's progress as one bar on stderr.
pub(crate) fn progress_callback() -> harness::Progress {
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
    let registry = Registry::for_suite(&suite)?;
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
    let (csv, json): (Vec<&PathBuf>, Vec<&PathBuf>) = args
        .estimates
        .iter()
        .partition(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")));
    if csv.len() > 1 || json.len() > 1 {
        bail!(
            "give at most one estimates file (.json) and one BOP19 results file (.csv), not {}",
            args.estimates
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let max_bytes = args.max_input_mb.saturating_mul(1 << 20);
    if let Some(estimates) = json.first() {
        score_articulated(&args, estimates, max_bytes)?;
    }
    if let Some(csv) = csv.first() {
        score_bop(&args, csv, max_bytes)?;
    }
    if let Some(out) = &args.out {
        outln!("wrote {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// The articulated metrics of an estimates file.
fn score_articulated(args: &ScoreArgs, estimates: &Path, max_bytes: u64) -> Result<()> {
    let options = harness::ScoreDatasetOptions {
        model: args.model.clone(),
        out: args.out.clone(),
        max_estimates_bytes: max_bytes,
        ..Default::default()
    };
    let scored = harness::score_dataset(&args.dataset, estimates, &options)?;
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
    Ok(())
}

/// The BOP pose errors per object of a BOP19 results file (and `bop_pose_errors.csv` in
/// `--out`).
fn score_bop(args: &ScoreArgs, csv: &Path, max_bytes: u64) -> Result<()> {
    let score = harness::score_bop_csv(&args.dataset, csv, max_bytes)?;
    outln!(
        "BOP pose errors of {} ({} rows, {} of no target); ADD/MSSD mm, MSPD px, recalls as BOP19:",
        csv.display(),
        score.rows,
        score.rows_ignored
    );
    outln!(
        "  {:>6}  {:<28} {:>7} {:>9} {:>8} {:>6} {:>8} {:>6} {:>8} {:>6}",
        "obj_id",
        "object",
        "targets",
        "estimated",
        "ADD",
        "<0.1d",
        "MSSD",
        "AR",
        "MSPD",
        "AR"
    );
    let cell = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.2}"));
    for o in &score.objects {
        outln!(
            "  {:>6}  {:<28} {:>7} {:>9} {:>8} {:>6.3} {:>8} {:>6.3} {:>8} {:>6.3}",
            o.obj_id,
            o.name,
            o.targets,
            o.estimated,
            cell(o.add_mm_mean),
            o.add_recall,
            cell(o.mssd_mm_mean),
            o.mssd_ar,
            cell(o.mspd_px_mean),
            o.mspd_ar
        );
    }
    outln!("  (VSD is not computed: it needs the models rendered as depth maps at each pose)");
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        let path = out.join("bop_pose_errors.csv");
        std::fs::write(&path, score.to_csv())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

fn read(path: &Path) -> Result<eval::ResultsFile> {
    eval::read_results(path).with_context(|| format!("reading {}", path.display()))
}

/// The tolerances named, else the committed ones when present, else the built-in ones.
fn load_tolerances(named: Option<&Path>) -> Result<eval::Tolerances> {
    let committed = Path::new(COMMITTED_TOLERANCES);
    match named.or_else(|| committed.is_file().then_some(committed)) {
        Some(path) => {
            outln!("tolerances: {}", path.display());
            Ok(eval::Tolerances::load(path)?)
        }
        None => {
            outln!("tolerances: built-in (no --tolerances, no {COMMITTED_TOLERANCES})");
            Ok(eval::Tolerances::default())
        }
    }
}

pub fn compare(args: CompareArgs) -> Result<ExitCode> {
    let baseline = read(&args.baseline)?;
    let results = read(&args.results)?;
    let tolerances = load_tolerances(args.tolerances.as_deref())?;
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
    if comparison.regressed_beyond_timing() {
        outln!("regression beyond tolerance");
        return Ok(ExitCode::FAILURE);
    }
    if comparison.regressed() {
        if args.timing == TimingGate::Fail {
            outln!("timing regression beyond tolerance");
            return Ok(ExitCode::FAILURE);
        }
        outln!("warning: timing regression beyond tolerance (--timing warn: not failing)");
    }
    Ok(ExitCode::SUCCESS)
}

pub fn merge(args: MergeArgs) -> Result<ExitCode> {
    let outcome = harness::merge_shards(&args.shards, &args.out)?;
    outln!(
        "{} runs of {} shards merged into {}",
        outcome.results.runs.len(),
        outcome.shards,
        args.out.display()
    );
    for file in &outcome.files {
        outln!("wrote {}", file.display());
    }
    Ok(ExitCode::SUCCESS)
}

pub fn baseline(command: BaselineCommand) -> Result<ExitCode> {
    let BaselineCommand::Update(args) = command;
    let results = read(&args.results)?;
    if results.runs.is_empty() {
        bail!(
            "{} holds no runs; run the suite first (`artrack run`)",
            args.results.display()
        );
    }
    let tolerances = load_tolerances(args.tolerances.as_deref())?;
    match args.baseline.is_file().then(|| read(&args.baseline)) {
        Some(Ok(old)) => {
            let moved = eval::compare(&old, &results, &tolerances);
            outln!(
                "changes from {} to the new baseline:",
                args.baseline.display()
            );
            outln!("{moved}");
        }
        Some(Err(e)) => outln!(
            "the old baseline is not comparable ({}); replacing it whole",
            crate::error_text(&e)
        ),
        None => outln!("no baseline at {} yet", args.baseline.display()),
    }
    std::fs::copy(&args.results, &args.baseline).with_context(|| {
        format!(
            "copying {} to {}",
            args.results.display(),
            args.baseline.display()
        )
    })?;
    outln!(
        "wrote {} ({} runs); commit it in a pull request with the lines above",
        args.baseline.display(),
        results.runs.len()
    );
    Ok(ExitCode::SUCCESS)
}
