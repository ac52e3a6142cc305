//! `artrack wall-time`: how a suite's wall time grows with the number of runs, at each thread
//! count. The run count grows with the seeds (each seed adds every run of every scenario; the
//! seeds of a scenario share its clean renders, so the growth is sublinear); each (seeds,
//! threads) point is the whole suite through the same runner as `artrack run`, report
//! included. The grid is measured in rounds, every point once per round, so that a slow spell
//! of the host falls on all points alike; the figure draws the median over rounds with the
//! rounds' range as its band.
//!
//! Wall time is also given in units of the run's own calibration frame (the suite runner times
//! it before and between the runs; `x ref`): wall seconds x 1000 / calibration ms, which
//! compares across machines as far as the workloads scale alike.
//!
//! Writes `wall-time.json`, `wall-time.csv`, `figures/wall-time.svg` (+ CSV) and
//! `wall-time.md` to `--out`; the suites' own results go under `runs/`.

use anyhow::{Context, Result, bail};
use clap::Args;
use eval::report::svg::{LineChart, Series};
use harness::{RunOptions, run_suite};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// `artrack wall-time`.
#[derive(Args)]
pub struct WallTimeArgs {
    /// The suite file.
    #[arg(long, default_value = "scenarios/default-suite.toml")]
    suite: PathBuf,
    /// Seed counts to run, each a point of the curve (comma separated).
    #[arg(long, value_delimiter = ',', default_values_t = [1u64, 2, 3])]
    seeds: Vec<u64>,
    /// Worker thread counts, one line each (comma separated).
    #[arg(long, value_delimiter = ',', default_values_t = [1usize, 2])]
    threads: Vec<usize>,
    /// Rounds: every (seeds, threads) point is run once per round, interleaved.
    #[arg(long, default_value_t = 1)]
    rounds: usize,
    /// Only these scenarios (names, comma separated).
    #[arg(long, value_delimiter = ',')]
    scenarios: Option<Vec<String>>,
    /// Frames per scenario (overrides the suite).
    #[arg(long)]
    frames: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "results/wall-time")]
    out: PathBuf,
}

/// One measured suite invocation.
#[derive(Clone, Debug, serde::Serialize)]
struct Point {
    round: usize,
    seeds: u64,
    threads: usize,
    runs: usize,
    failed: usize,
    wall_s: f64,
    cpu_s: f64,
    calibration_ms: Option<f64>,
    /// wall_s x 1000 / calibration_ms.
    wall_x_ref: Option<f64>,
}

pub fn run(args: WallTimeArgs) -> Result<ExitCode> {
    if args.seeds.is_empty() || args.seeds.contains(&0) {
        bail!("--seeds: give seed counts of at least 1, e.g. --seeds 1,2,3");
    }
    if args.threads.is_empty() || args.threads.contains(&0) {
        bail!("--threads: give thread counts of at least 1, e.g. --threads 1,2");
    }
    if args.rounds == 0 {
        bail!("--rounds: give at least 1");
    }
    std::fs::create_dir_all(args.out.join("figures"))
        .with_context(|| format!("creating {}", args.out.display()))?;
    let mut points = Vec::new();
    for round in 0..args.rounds {
        for &seeds in &args.seeds {
            for &threads in &args.threads {
                let point = measure(&args, round, seeds, threads)?;
                eprintln!(
                    "round {round}: {seeds} seed(s), {threads} thread(s): {} runs in {:.1} s wall, {:.1} s CPU",
                    point.runs, point.wall_s, point.cpu_s
                );
                points.push(point);
                // every point so far survives an interrupted measurement
                write_outputs(&args, &points)?;
            }
        }
    }
    outln!("{}", summary_table(&points));
    outln!("wrote {}", args.out.join("wall-time.md").display());
    Ok(ExitCode::SUCCESS)
}

fn measure(args: &WallTimeArgs, round: usize, seeds: u64, threads: usize) -> Result<Point> {
    let out = args
        .out
        .join("runs")
        .join(format!("round{round}_seeds{seeds}_threads{threads}"));
    if out.exists() {
        std::fs::remove_dir_all(&out).with_context(|| format!("clearing {}", out.display()))?;
    }
    let options = RunOptions {
        suite: args.suite.clone(),
        trackers: None,
        scenarios: args.scenarios.clone(),
        frames: args.frames,
        seeds: Some(seeds),
        threads: Some(threads),
        out,
        resume: false,
        progress: None,
        shard: None,
        window_frames: None,
    };
    let cpu = cpu_time::ProcessTime::now();
    let wall = Instant::now();
    let outcome = run_suite(&options)?;
    let wall_s = wall.elapsed().as_secs_f64();
    let cpu_s = cpu.elapsed().as_secs_f64();
    let calibration_ms = outcome
        .results
        .machine
        .as_ref()
        .map(|m| m.calibration.ms_cpu_median)
        .filter(|ms| ms.is_finite() && *ms > 0.0);
    Ok(Point {
        round,
        seeds,
        threads,
        runs: outcome.runs_executed,
        failed: outcome.runs_failed,
        wall_s,
        cpu_s,
        calibration_ms,
        wall_x_ref: calibration_ms.map(|ms| wall_s * 1000.0 / ms),
    })
}

/// The (runs, seeds, threads) cells of the grid with their rounds' values of `get`.
fn cells(points: &[Point], get: fn(&Point) -> Option<f64>) -> Vec<(usize, u64, usize, Vec<f64>)> {
    let mut out: Vec<(usize, u64, usize, Vec<f64>)> = Vec::new();
    for p in points {
        let value = get(p);
        match out
            .iter_mut()
            .find(|(_, s, t, _)| *s == p.seeds && *t == p.threads)
        {
            Some(cell) => cell.3.extend(value),
            None => out.push((p.runs, p.seeds, p.threads, value.into_iter().collect())),
        }
    }
    out.sort_by_key(|(runs, seeds, threads, _)| (*threads, *seeds, *runs));
    out
}

fn chart(points: &[Point], get: fn(&Point) -> Option<f64>, y_label: &str) -> LineChart {
    let mut threads: Vec<usize> = points.iter().map(|p| p.threads).collect();
    threads.sort_unstable();
    threads.dedup();
    let grid = cells(points, get);
    let series = threads
        .iter()
        .map(|&t| {
            let mine: Vec<(f64, [f64; 3])> = grid
                .iter()
                .filter(|c| c.2 == t)
                .filter_map(|c| Some((c.0 as f64, eval::stats::median_and_range(&c.3)?)))
                .collect();
            Series {
                name: format!("{t} thread(s)"),
                points: mine.iter().map(|(x, v)| (*x, v[0])).collect(),
                band: mine.iter().map(|(_, v)| (v[1], v[2])).collect(),
                dashed: false,
            }
        })
        .collect();
    LineChart {
        title: format!("suite {y_label} vs runs"),
        x_label: "runs in the suite".into(),
        y_label: y_label.into(),
        series,
        y_from_zero: true,
        markers: true,
    }
}

fn summary_table(points: &[Point]) -> String {
    let wall = cells(points, |p| Some(p.wall_s));
    let cpu = cells(points, |p| Some(p.cpu_s));
    let xref = cells(points, |p| p.wall_x_ref);
    let mut text = String::from(
        "| runs | seeds | threads | rounds | wall s median (min-max) | CPU s median | wall x ref median |\n|---|---|---|---|---|---|---|\n",
    );
    for ((runs, seeds, threads, w), ((_, _, _, c), (_, _, _, x))) in
        wall.iter().zip(cpu.iter().zip(&xref))
    {
        let fmt = |v: Option<[f64; 3]>, d: usize| {
            v.map_or_else(|| "–".to_string(), |v| format!("{:.d$}", v[0]))
        };
        let range = eval::stats::median_and_range(w)
            .map_or_else(String::new, |v| format!(" ({:.1}-{:.1})", v[1], v[2]));
        let _ = writeln!(
            text,
            "| {runs} | {seeds} | {threads} | {} | {}{range} | {} | {} |",
            w.len(),
            fmt(eval::stats::median_and_range(w), 1),
            fmt(eval::stats::median_and_range(c), 1),
            fmt(eval::stats::median_and_range(x), 0)
        );
    }
    text
}

fn write_outputs(args: &WallTimeArgs, points: &[Point]) -> Result<()> {
    let write = |name: &str, bytes: &[u8]| -> Result<()> {
        let path = args.out.join(name);
        std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))
    };
    let machine = harness::machine::describe_machine(1);
    let doc = serde_json::json!({
        "suite": args.suite,
        "cpu_model": machine.cpu_model,
        "logical_cores": machine.logical_cores,
        "points": points,
    });
    write(
        "wall-time.json",
        serde_json::to_string_pretty(&doc)?.as_bytes(),
    )?;
    let mut csv =
        String::from("round,seeds,threads,runs,failed,wall_s,cpu_s,calibration_ms,wall_x_ref\n");
    for p in points {
        let opt = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{}",
            p.round,
            p.seeds,
            p.threads,
            p.runs,
            p.failed,
            p.wall_s,
            p.cpu_s,
            opt(p.calibration_ms),
            opt(p.wall_x_ref)
        );
    }
    write("wall-time.csv", csv.as_bytes())?;
    let wall = chart(points, |p| Some(p.wall_s), "wall time (s)");
    write("figures/wall-time.svg", wall.to_svg().as_bytes())?;
    write("figures/wall-time.csv", wall.to_csv().as_bytes())?;
    let xref = chart(points, |p| p.wall_x_ref, "wall time (x calibration frame)");
    write("figures/wall-time-xref.svg", xref.to_svg().as_bytes())?;
    write("figures/wall-time-xref.csv", xref.to_csv().as_bytes())?;
    let md = format!(
        "# Suite wall time against runs\n\nSuite {}, on {} ({} logical cores). Each point is the whole suite run by `artrack run` with that many seeds and threads, median over {} round(s) (every point once per round, interleaved); bands span the rounds.\n\n![wall time](figures/wall-time.svg)\n\n![wall time in calibration frames](figures/wall-time-xref.svg)\n\n{}",
        args.suite.display(),
        machine.cpu_model,
        machine.logical_cores,
        points.iter().map(|p| p.round).max().map_or(0, |r| r + 1),
        summary_table(points)
    );
    write("wall-time.md", md.as_bytes())
}
