//! `artrack compare-trackers`: paired statistics of two trackers on the frames they share,
//! read from a results folder (results.json and frames/*.csv).

use anyhow::{Context, Result};
use clap::Args;
use eval::inference::Bootstrap;
use eval::pairwise::{PairwiseRequest, compare_trackers};
use std::path::PathBuf;
use std::process::ExitCode;

/// `artrack compare-trackers`.
#[derive(Args)]
pub struct CompareTrackersArgs {
    /// Tracker A (id as in results.json).
    a: String,
    /// Tracker B.
    b: String,
    /// Results folder written by `artrack run`.
    #[arg(long, default_value = "results/latest")]
    results: PathBuf,
    /// Only these scenarios (comma separated; default: every scenario both ran).
    #[arg(long, value_delimiter = ',')]
    scenarios: Vec<String>,
    /// Per-frame metric (a frames CSV column such as palm_err_cm, keypoint_err_mm, ote_px,
    /// joint_err_deg, overlap, ms_cpu), or `main`: each scenario's main error.
    #[arg(long, default_value = "main")]
    metric: String,
    /// Frames whose values differ by at most this count as ties (metric units).
    #[arg(long, default_value_t = 0.0)]
    tie: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn compare(args: CompareTrackersArgs) -> Result<ExitCode> {
    let path = args.results.join("results.json");
    let results =
        eval::read_results(&path).with_context(|| format!("reading {}", path.display()))?;
    let store = eval::ResultsStore::resume(&args.results, &results.suite)
        .with_context(|| format!("reading the per-frame CSVs of {}", args.results.display()))?;
    let request = PairwiseRequest {
        a: &args.a,
        b: &args.b,
        scenarios: &args.scenarios,
        metric: Some(&args.metric),
        tie_tolerance: args.tie,
        bootstrap: Bootstrap::default(),
    };
    let comparison = compare_trackers(&results, store.all_frames(), &request)
        .with_context(|| format!("comparing in {}", args.results.display()))?;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&comparison)?);
    } else {
        outln!("{comparison}");
    }
    Ok(ExitCode::SUCCESS)
}
