//! `artrack tune cpmc`: the lambda search of [S] section 4.5 ([`cpmc::tune`]) on the training
//! subjects. Every scenario of the suite (scenarios/cpmc-training-suite.toml: never a test
//! subject) is rendered once and kept in memory; each point λ1..λ6 is scored by running `cpmc`
//! with those lambdas (every other parameter its default) over all of them and taking the
//! mean `tracking_accuracy` (the papers' eq. 13 score). Points are scored in parallel, one
//! (point, scenario) run per worker; the score does not depend on the thread count.
//!
//! Resumable: every scored point is appended to `--out`/search.jsonl as soon as it is known;
//! a later invocation with the same suite, frames and seed reads it back and scores only the
//! points it does not hold, so an interrupted search continues where it stopped (the search
//! is deterministic given its scores). Writes `best.json` and `tune.md` at the end.

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use cpmc::tune::{Evaluation, SearchConfig, search};
use cpmc::{CpmcTracker, Lambdas, Params};
use harness::{RenderedSequence, SceneSource, SequenceSource, Suite};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use track_api::Tracker;

/// `artrack tune`.
#[derive(Subcommand)]
pub enum TuneCommand {
    /// The CPMC lambda neighbourhood search on the training subjects.
    Cpmc(TuneCpmcArgs),
}

/// `artrack tune cpmc`.
#[derive(Args)]
pub struct TuneCpmcArgs {
    /// The suite of training scenarios (must not hold a test subject).
    #[arg(long, default_value = "scenarios/cpmc-training-suite.toml")]
    suite: PathBuf,
    /// Frames per scenario (default: the suite's).
    #[arg(long)]
    frames: Option<usize>,
    /// Random starts.
    #[arg(long, default_value_t = 5)]
    starts: usize,
    /// Iterations per start at most.
    #[arg(long, default_value_t = 20)]
    max_iterations: usize,
    /// Seed of the random starts.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (the scores do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder: search.jsonl (the log, read back to resume), best.json, tune.md.
    #[arg(long, default_value = "results/cpmc-tune")]
    out: PathBuf,
}

/// What a log was made with: a resumed search must match it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct LogHeader {
    suite: String,
    scenarios: Vec<String>,
    frames: Option<usize>,
    seed: u64,
}

/// Runs `artrack tune`.
pub fn run(cmd: TuneCommand) -> Result<ExitCode> {
    match cmd {
        TuneCommand::Cpmc(args) => tune_cpmc(&args),
    }
}

/// A test subject's scenario (scenarios/seated/seated_s*): the search must never see one.
fn is_test_subject(name: &str) -> bool {
    name.starts_with("seated_s")
}

fn tune_cpmc(args: &TuneCpmcArgs) -> Result<ExitCode> {
    if args.starts == 0 {
        bail!("--starts 0 runs no search; use 1 or more");
    }
    let suite = Suite::load(&args.suite)?;
    let source = SceneSource::load(&suite, None, args.frames)?;
    let names: Vec<String> = source.scenarios().iter().map(|s| s.name.clone()).collect();
    if let Some(test) = names.iter().find(|n| is_test_subject(n)) {
        bail!(
            "{}: scenario `{test}` is a test subject; the lambdas are chosen on the training subjects only (scenarios/cpmc-training-suite.toml)",
            args.suite.display()
        );
    }
    let header = LogHeader {
        suite: args.suite.display().to_string(),
        scenarios: names.clone(),
        frames: args.frames,
        seed: args.seed,
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let log_path = args.out.join("search.jsonl");
    let mut memo = read_log(&log_path, &header)?;
    let resumed = memo.len();
    eprintln!(
        "rendering {} training scenarios{}",
        names.len(),
        if resumed > 0 {
            format!(
                " ({resumed} points already scored in {})",
                log_path.display()
            )
        } else {
            String::new()
        }
    );
    let sequences: Vec<RenderedSequence> = (0..names.len())
        .map(|i| source.render(i, source.scenarios()[i].base_seed))
        .collect::<Result<_, _>>()?;
    let registry = harness::Registry::standard(1.0)?;
    let card = registry
        .get("cpmc")
        .map(|e| e.card.clone())
        .context("the registry has no `cpmc` variant")?;
    let threads = args.threads.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    let mut log = open_log(&log_path, &header, resumed == 0)?;
    let config = SearchConfig {
        starts: args.starts,
        max_iterations: args.max_iterations,
        step: 1.5,
        seed: args.seed,
    };
    let mut scored: Vec<Evaluation> = Vec::new();
    let started = std::time::Instant::now();
    let mut objective = |batch: &[[f64; 6]]| -> Result<Vec<f64>> {
        let missing: Vec<[f64; 6]> = batch
            .iter()
            .filter(|p| !memo.contains_key(&key(p)))
            .copied()
            .collect();
        let scores = score_points(&missing, &sequences, &card, threads)?;
        for (p, s) in missing.iter().zip(scores) {
            memo.insert(key(p), s);
            let line = serde_json::to_string(&LogLine::Point {
                lambdas: *p,
                score: s,
            })?;
            writeln!(log, "{line}").with_context(|| format!("writing {}", log_path.display()))?;
        }
        log.flush()
            .with_context(|| format!("writing {}", log_path.display()))?;
        Ok(batch.iter().map(|p| memo[&key(p)]).collect())
    };
    let outcome = search(&config, &mut objective, &mut |e| {
        eprintln!(
            "start {} iteration {:>2}: accuracy {:.4} at {}",
            e.start,
            e.iteration,
            e.score,
            lambdas_text(&e.lambdas)
        );
        scored.push(e.clone());
    })?;
    let best = Lambdas::from_array(outcome.best.lambdas);
    let best_json = serde_json::json!({
        "lambdas": best,
        "tracking_accuracy": outcome.best.score,
        "default_tracking_accuracy": score_points(&[Lambdas::default().as_array()], &sequences, &card, threads)?[0],
        "suite": header.suite,
        "scenarios": names,
        "frames": args.frames,
        "seed": args.seed,
        "starts": args.starts,
        "evaluations": outcome.evaluations,
    });
    let best_path = args.out.join("best.json");
    std::fs::write(&best_path, serde_json::to_string_pretty(&best_json)? + "\n")
        .with_context(|| format!("writing {}", best_path.display()))?;
    let md_path = args.out.join("tune.md");
    std::fs::write(&md_path, report(&outcome, &best_json, &scored))
        .with_context(|| format!("writing {}", md_path.display()))?;
    eprintln!(
        "best accuracy {:.4} at {} ({} points, {:.0} s); wrote {}, {}, {}",
        outcome.best.score,
        lambdas_text(&outcome.best.lambdas),
        outcome.evaluations,
        started.elapsed().as_secs_f64(),
        log_path.display(),
        best_path.display(),
        md_path.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// One line of search.jsonl: the header first, then every scored point.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum LogLine {
    Header(LogHeader),
    Point { lambdas: [f64; 6], score: f64 },
}

/// The memo key of a point: its exact bits.
fn key(p: &[f64; 6]) -> [u64; 6] {
    p.map(f64::to_bits)
}

/// The scored points of an existing log (none when there is no log); refuses a log made
/// with another suite, frame count or seed, naming the line.
fn read_log(path: &Path, header: &LogHeader) -> Result<HashMap<[u64; 6], f64>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(HashMap::new()),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    let mut memo = HashMap::new();
    for (i, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let parsed: LogLine = serde_json::from_str(line).with_context(|| {
            format!(
                "{} line {}: not a search log line; delete the file or choose another --out",
                path.display(),
                i + 1
            )
        })?;
        match parsed {
            LogLine::Header(h) if &h != header => bail!(
                "{} line {}: the log was made with {h:?}, this search is {header:?}; use another --out or the same options",
                path.display(),
                i + 1
            ),
            LogLine::Header(_) => {}
            LogLine::Point { lambdas, score } => {
                memo.insert(key(&lambdas), score);
            }
        }
    }
    Ok(memo)
}

fn open_log(path: &Path, header: &LogHeader, fresh: bool) -> Result<std::fs::File> {
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("opening {}", path.display()))?;
    if fresh {
        writeln!(
            file,
            "{}",
            serde_json::to_string(&LogLine::Header(header.clone()))?
        )
        .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(file)
}

/// The mean tracking accuracy of `cpmc` with each point's lambdas over `sequences`.
fn score_points(
    points: &[[f64; 6]],
    sequences: &[RenderedSequence],
    card: &track_api::VariantCard,
    threads: usize,
) -> Result<Vec<f64>> {
    let jobs: Vec<(usize, usize)> = (0..points.len())
        .flat_map(|p| (0..sequences.len()).map(move |s| (p, s)))
        .collect();
    let scores = crate::workers::map_ordered(&jobs, threads, |&(p, s)| {
        accuracy(&points[p], &sequences[s], card)
    })?;
    let mut sums = vec![0.0; points.len()];
    for (&(p, _), a) in jobs.iter().zip(scores) {
        sums[p] += a;
    }
    Ok(sums
        .into_iter()
        .map(|s| s / sequences.len().max(1) as f64)
        .collect())
}

/// `cpmc`'s tracking accuracy with `lambdas` on one sequence.
fn accuracy(
    lambdas: &[f64; 6],
    sequence: &RenderedSequence,
    card: &track_api::VariantCard,
) -> Result<f64> {
    let params = Params {
        lambdas: Lambdas::from_array(*lambdas),
        ..Params::default()
    };
    let mut tracker = CpmcTracker::new(params);
    tracker
        .init(&sequence.tracker_init(card, sequence.seed))
        .with_context(|| format!("{}: starting cpmc", sequence.scenario))?;
    let estimates = sequence
        .observations
        .iter()
        .map(|o| tracker.track(o))
        .collect::<Result<Vec<_>, _>>()
        .with_context(|| format!("{}: tracking", sequence.scenario))?;
    let score = sequence
        .scorer
        .score(&estimates, None)
        .with_context(|| format!("{}: scoring", sequence.scenario))?;
    score
        .metrics
        .tracking_accuracy
        .with_context(|| format!("{}: the truth has no hands to score", sequence.scenario))
}

fn lambdas_text(p: &[f64; 6]) -> String {
    format!(
        "λ = [{}]",
        p.iter()
            .map(|v| format!("{v:.4e}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// tune.md: the best point, each start's path.
fn report(
    outcome: &cpmc::tune::SearchOutcome,
    best: &serde_json::Value,
    scored: &[Evaluation],
) -> String {
    let mut md =
        String::from("# `artrack tune cpmc`: the lambda search on the training subjects\n\n");
    let _ = writeln!(
        md,
        "Best: tracking accuracy {:.4} (the shipped defaults score {:.4} on the same runs), {} points scored.\n",
        outcome.best.score,
        best["default_tracking_accuracy"]
            .as_f64()
            .unwrap_or(f64::NAN),
        outcome.evaluations
    );
    md.push_str("| start | iterations | accuracy | λ1 colour | λ2 image repulsion | λ3 inertia | λ4 depth repulsion | λ5 direction | λ6 speed |\n|---|---|---|---|---|---|---|---|---|\n");
    for e in &outcome.per_start {
        let iterations = scored
            .iter()
            .filter(|s| s.start == e.start)
            .map(|s| s.iteration)
            .max()
            .unwrap_or(0);
        let _ = write!(md, "| {} | {} | {:.4} |", e.start, iterations, e.score);
        for v in e.lambdas {
            let _ = write!(md, " {v:.4e} |");
        }
        md.push('\n');
    }
    md
}
