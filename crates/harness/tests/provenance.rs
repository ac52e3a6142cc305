//! What results.json says about how it was made (CPU times, the machine record with its
//! calibration, the fingerprint), what `--resume` refuses, timing comparisons across machines,
//! and sharded runs merged back into one.

use crate::fixtures::*;
use harness::{HarnessError, Registry, RunOptions, SuiteOutcome, merge_shards, run_suite_with};
use std::path::{Path, PathBuf};

const SUITE: &str = "[[scenario]]\npath = \"a.toml\"\n";

fn options(out: &Path) -> RunOptions {
    let mut o = RunOptions::new("/nonexistent/test-suite.toml", out);
    o.threads = Some(2);
    o
}

fn run(registry: &Registry, source: &SyntheticSource, o: &RunOptions) -> SuiteOutcome {
    run_suite_with(&suite(SUITE), registry, source, o).unwrap_or_else(|e| panic!("{e}"))
}

/// The tolerances the nightly job uses.
fn committed_tolerances() -> eval::Tolerances {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../results/tolerances.toml");
    eval::Tolerances::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn results_carry_cpu_times_the_machine_and_the_fingerprint() {
    let dir = temp_dir("provenance");
    let source = SyntheticSource::new(&[("a", 6), ("b", 4)]);
    let registry = registry(&[("busy", Behaviour::BusyMs(2))]);
    let outcome = run(&registry, &source, &options(dir.path()));
    let busy = outcome
        .results
        .runs
        .iter()
        .find(|r| r.tracker == "busy")
        .unwrap_or_else(|| panic!("no busy run"));
    // the injected delay is CPU time of the tracker's thread: at least 2 ms a frame
    assert!(busy.metrics.ms_cpu_median.unwrap_or(0.0) >= 2.0);
    assert!(busy.metrics.ms_per_frame_median.unwrap_or(0.0) >= 2.0);
    let machine = outcome.results.machine.clone().unwrap_or_default();
    assert!(!machine.cpu_model.is_empty() && machine.logical_cores >= 1);
    assert_eq!(machine.threads, 2);
    assert!(machine.rustc.starts_with("rustc "), "{}", machine.rustc);
    let c = &machine.calibration;
    // before the runs, and once per (scenario, seed) group
    assert_eq!(c.samples, harness::machine::SAMPLES_BEFORE_RUNS + 2);
    assert!(
        c.ms_cpu_min > 0.0 && c.ms_cpu_min <= c.ms_cpu_median && c.ms_cpu_median <= c.ms_cpu_max
    );
    let xref = busy.metrics.xref_cpu_median.unwrap_or(0.0);
    let expected = busy.metrics.ms_cpu_median.unwrap_or(0.0) / c.ms_cpu_median;
    assert!(
        (xref - expected).abs() <= 1e-12 * expected,
        "{xref} vs {expected}"
    );
    let fingerprint = outcome.results.fingerprint.clone().unwrap_or_default();
    for part in [
        "suite",
        "detector",
        "scoring",
        "artrack_version",
        "scenario:a",
        "tracker:busy",
    ] {
        assert!(
            fingerprint.parts.contains_key(part),
            "{part}: {fingerprint:?}"
        );
    }
    // and the file says so too
    let file =
        eval::read_results(&dir.path().join("results.json")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(file.machine, outcome.results.machine);
    assert_eq!(file.fingerprint, outcome.results.fingerprint);
}

#[test]
fn resume_refuses_results_of_another_fingerprint() {
    let dir = temp_dir("fingerprint");
    let source = SyntheticSource::new(&[("a", 4)]);
    let mut first = options(dir.path());
    first.trackers = Some(vec!["oracle".into()]);
    run(&registry(&[("t", Behaviour::Noisy)]), &source, &first);
    let mut again = options(dir.path());
    again.resume = true;
    // the same tracker id with other parameters
    let changed = registry(&[("t", Behaviour::BusyMs(1))]);
    let e = run_suite_with(&suite(SUITE), &changed, &source, &again)
        .err()
        .unwrap_or_else(|| panic!("mixed two fingerprints"));
    assert!(matches!(e, HarnessError::FingerprintMismatch { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("tracker:t changed") && text.contains("without --resume"),
        "{text}"
    );
    // the same inputs resume fine
    let resumed = run(&registry(&[("t", Behaviour::Noisy)]), &source, &again);
    assert_eq!(resumed.runs_resumed, 1);
}

/// `results` as if run on a machine `factor` times slower per core: the calibration and every
/// timing scaled alike, another host.
fn on_slower_machine(results: &eval::ResultsFile, factor: f64) -> eval::ResultsFile {
    let mut slow = results.clone();
    if let Some(m) = slow.machine.as_mut() {
        m.host = format!("{}-slower", m.host);
        let c = &mut m.calibration;
        for v in [
            &mut c.ms_cpu_median,
            &mut c.ms_cpu_min,
            &mut c.ms_cpu_max,
            &mut c.ms_wall_median,
        ] {
            *v *= factor;
        }
    }
    for r in &mut slow.runs {
        let m = &mut r.metrics;
        for v in [
            &mut m.ms_per_frame_median,
            &mut m.ms_per_frame_p95,
            &mut m.ms_cpu_median,
            &mut m.ms_cpu_p95,
        ]
        .into_iter()
        .flatten()
        {
            *v *= factor;
        }
        m.fps = m.fps.map(|f| f / factor);
    }
    slow
}

#[test]
fn a_three_times_slower_tracker_is_flagged_a_slower_machine_is_not() {
    let source = SyntheticSource::new(&[("a", 6)]);
    let tolerances = committed_tolerances();
    let base_dir = temp_dir("timing-base");
    let baseline = run(
        &registry(&[("work", Behaviour::BusyMs(4))]),
        &source,
        &options(base_dir.path()),
    )
    .results;
    // the same tracker with an injected delay three times as long
    let slow_dir = temp_dir("timing-slow");
    let slower_tracker = run(
        &registry(&[("work", Behaviour::BusyMs(12))]),
        &source,
        &options(slow_dir.path()),
    )
    .results;
    // judged in CPU milliseconds (same machine record): the injected CPU time is exact, so
    // the ratio is 3 whatever the load of the test machine
    let mut slower_tracker = slower_tracker;
    slower_tracker.machine = baseline.machine.clone();
    let c = eval::compare(&baseline, &slower_tracker, &tolerances);
    let flagged: Vec<&eval::compare::MetricChange> = c
        .with_verdict(eval::compare::Verdict::Regression)
        .filter(|m| m.is_timing())
        .collect();
    assert!(
        flagged
            .iter()
            .any(|m| m.run.tracker == "work" && m.metric.contains("cpu_median")),
        "{c}"
    );
    assert!(flagged.iter().all(|m| m.run.tracker == "work"), "{c}");
    assert!(!c.regressed_beyond_timing(), "{c}");
    // the whole run on a machine 2.5 times slower: judged in x reference, nothing regresses
    let c = eval::compare(&baseline, &on_slower_machine(&baseline, 2.5), &tolerances);
    assert_eq!(c.timing_basis, eval::TimingBasis::Normalised, "{c}");
    assert!(!c.regressed(), "{c}");
    assert!(c.notes[0].contains("the machines differ"), "{}", c.notes[0]);
    // while in milliseconds the same figures would be flagged
    let mut same_host = on_slower_machine(&baseline, 2.5);
    same_host.machine = baseline.machine.clone();
    assert!(eval::compare(&baseline, &same_host, &tolerances).regressed());
}

/// Every file of a results directory that must not depend on sharding: the runs without
/// timings and the per-frame table without its timing columns.
fn comparable(dir: &Path) -> (Vec<eval::RunRecord>, Vec<String>) {
    let results = eval::read_results(&dir.join("results.json")).unwrap_or_else(|e| panic!("{e}"));
    let csv = std::fs::read_to_string(dir.join("frames.csv")).unwrap_or_else(|e| panic!("{e}"));
    (
        results.runs.into_iter().map(without_timings).collect(),
        without_timing_columns(&csv),
    )
}

#[test]
fn sharded_and_merged_equals_unsharded() {
    let source = SyntheticSource::new(&[("a", 5), ("b", 4), ("c", 3)]);
    let registry = registry(&[
        ("noisy", Behaviour::Noisy),
        ("panicky", Behaviour::PanicAt(2)),
    ]);
    let text = "seeds = 2\n[[scenario]]\npath = \"a\"\n";
    let suite = suite(text);
    let whole_dir = temp_dir("unsharded");
    run_suite_with(&suite, &registry, &source, &options(whole_dir.path()))
        .unwrap_or_else(|e| panic!("{e}"));
    let shard_dirs: Vec<tempfile::TempDir> =
        (0..3).map(|i| temp_dir(&format!("shard{i}"))).collect();
    let mut planned = 0;
    for (i, dir) in shard_dirs.iter().enumerate() {
        let mut o = options(dir.path());
        o.shard = Some(eval::Shard { index: i, count: 3 });
        let outcome =
            run_suite_with(&suite, &registry, &source, &o).unwrap_or_else(|e| panic!("{e}"));
        // 6 (scenario, seed) groups of 4 runs: two groups per shard
        assert_eq!(outcome.runs_executed, 8, "shard {i}");
        planned += outcome.runs_executed;
    }
    assert_eq!(planned, 3 * 2 * 4);
    let paths: Vec<PathBuf> = shard_dirs
        .iter()
        .rev()
        .map(|d| d.path().to_path_buf())
        .collect();
    let merged_dir = temp_dir("merged");
    let merged = merge_shards(&paths, merged_dir.path()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(merged.shards, 3);
    assert_eq!(comparable(merged_dir.path()), comparable(whole_dir.path()));
    let report = |dir: &Path| std::fs::read_to_string(dir.join("report.md")).unwrap_or_default();
    assert!(report(merged_dir.path()).contains("Merged from 3 shards"));
    // a missing shard, a shard given twice and another suite's shard are refused
    let e = merge_shards(&paths[..2], merged_dir.path())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("shard(s) 0/3 missing"), "{e}");
    let twice = [paths[0].clone(), paths[0].clone(), paths[1].clone()];
    let e = merge_shards(&twice, merged_dir.path())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("given twice"), "{e}");
    let e = merge_shards(&[whole_dir.path().to_path_buf()], merged_dir.path())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("not a shard"), "{e}");
    let other_dir = temp_dir("other-shard");
    let mut o = options(other_dir.path());
    o.shard = Some(eval::Shard { index: 0, count: 3 });
    run_suite_with(&suite, &registry_with_other_noisy(), &source, &o)
        .unwrap_or_else(|e| panic!("{e}"));
    let mixed = [
        other_dir.path().to_path_buf(),
        paths[0].clone(),
        paths[1].clone(),
    ];
    let e = merge_shards(&mixed, merged_dir.path())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("another suite fingerprint") && e.contains("tracker:noisy changed"),
        "{e}"
    );
}

fn registry_with_other_noisy() -> Registry {
    registry(&[
        ("noisy", Behaviour::BusyMs(0)),
        ("panicky", Behaviour::PanicAt(2)),
    ])
}
