//! Runs a suite through `harness::run_suite` (the code path of `artrack run`, without the
//! command-line front end) and prints the CPMC scores of every run: the measurement of the
//! issue 11 closing note.
//!
//!   cargo run -p studies --example cpmc_run -- SUITE OUT [SCENARIOS] [FRAMES] [SEEDS]
//!
//! SCENARIOS is a comma-separated list of scenario names (`-` for all).
use harness::{RunOptions, run_suite};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [suite, out, rest @ ..] = &args[..] else {
        panic!("usage: cpmc_run SUITE OUT [SCENARIOS] [FRAMES] [SEEDS]");
    };
    let mut options = RunOptions::new(suite, out);
    options.scenarios = rest
        .first()
        .filter(|s| s.as_str() != "-")
        .map(|s| s.split(',').map(str::to_string).collect());
    let number = |k: usize| {
        rest.get(k).map(|s| {
            s.parse::<u64>()
                .unwrap_or_else(|e| panic!("argument `{s}`: {e}"))
        })
    };
    options.frames = number(1).map(|v| v as usize);
    options.seeds = number(2);
    let outcome = run_suite(&options).unwrap_or_else(|e| panic!("cpmc_run: {e}"));
    let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    let n = |v: Option<u64>| v.map_or("-".to_string(), |v| v.to_string());
    println!(
        "scenario | tracker | seed | tracking_accuracy | accuracy | ote_px | msor | false_merge_ratio | false_labels | interactions | mota | idf1 | id_switches | ms/frame | cpu ms/frame"
    );
    for run in &outcome.results.runs {
        let m = &run.metrics;
        println!(
            "{} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}{}",
            run.scenario,
            run.tracker,
            run.seed,
            f(m.tracking_accuracy),
            f(m.accuracy),
            f(m.ote_px),
            f(m.msor),
            f(m.false_merge_ratio),
            n(m.false_labels),
            n(m.interactions),
            f(m.mota),
            f(m.idf1),
            n(m.id_switches),
            f(m.ms_per_frame_median),
            f(m.ms_cpu_median),
            run.reason
                .as_ref()
                .map_or(String::new(), |r| format!(" FAILED: {r}")),
        );
    }
    println!(
        "{} runs in {:.1} s",
        outcome.runs_executed, outcome.elapsed_s
    );
}
