//! Runs a suite and prints how long it took: `cargo run --release -p harness --example
//! run_suite -- SUITE.toml OUT_DIR [THREADS]`. The timing includes loading the scenarios,
//! rendering every (scenario, seed), tracking, scoring and writing the report.

use harness::{RunOptions, run_suite};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(suite), Some(out)) = (args.first(), args.get(1)) else {
        eprintln!("usage: run_suite SUITE.toml OUT_DIR [THREADS]");
        std::process::exit(2);
    };
    let mut options = RunOptions::new(suite, out);
    options.threads = args.get(2).and_then(|t| t.parse().ok());
    options.progress = Some(harness::Progress::new(|p| {
        if p.frames_done == p.frames_total {
            eprintln!("{} / {} runs", p.runs_done, p.runs_total);
        }
    }));
    let start = Instant::now();
    match run_suite(&options) {
        Ok(outcome) => {
            println!(
                "{} runs ({} failed, {} resumed) in {:.2} s wall time",
                outcome.runs_executed,
                outcome.runs_failed,
                outcome.runs_resumed,
                start.elapsed().as_secs_f64()
            );
            for run in &outcome.results.runs {
                let main = run
                    .metrics
                    .main_error()
                    .map_or("-".to_string(), |(n, v)| format!("{n} {v:.3}"));
                println!(
                    "  {:<32} {:<12} seed {:<3} {:?} {main} ms/frame {:.2}",
                    run.scenario,
                    run.tracker,
                    run.seed,
                    run.status,
                    run.metrics.ms_per_frame_median.unwrap_or(f64::NAN)
                );
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
