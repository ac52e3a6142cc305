//! Baseline comparison and the dashboard export.

use crate::results::run;
use eval::compare::{RunChange, Verdict};
use eval::results::RunStatus;
use eval::{ResultsFile, Tolerances, compare, dashboard};
use std::path::Path;

fn file(runs: Vec<eval::RunRecord>) -> ResultsFile {
    let mut f = ResultsFile::new("default");
    for r in runs {
        f.upsert(r);
    }
    f
}

#[test]
fn identical_results_do_not_regress() {
    let base = file(vec![run("s", "t", 0, 2.0)]);
    let c = compare(&base, &base, &Tolerances::default());
    assert!(!c.regressed());
    assert!(
        c.metrics
            .iter()
            .all(|m| m.verdict == Verdict::Unchanged || m.verdict == Verdict::Changed)
    );
    assert!(c.to_string().contains("no regression"));
}

#[test]
fn worse_beyond_tolerance_regresses_and_better_is_reported() {
    let base = file(vec![run("s", "t", 0, 2.0), run("s", "u", 0, 2.0)]);
    let mut worse = run("s", "t", 0, 2.2); // +10% palm error: beyond the default 5%
    worse.metrics.pck_auc_50mm = Some(0.6); // better AUC
    let slightly = run("s", "u", 0, 2.05); // +2.5%: within
    let now = file(vec![worse, slightly]);
    let c = compare(&base, &now, &Tolerances::default());
    assert!(c.regressed());
    let verdict = |tracker: &str, metric: &str| {
        c.metrics
            .iter()
            .find(|m| m.run.tracker == tracker && m.metric == metric)
            .map(|m| m.verdict)
    };
    assert_eq!(verdict("t", "palm_err_cm_mean"), Some(Verdict::Regression));
    assert_eq!(verdict("t", "pck_auc_50mm"), Some(Verdict::Better));
    assert_eq!(
        verdict("u", "palm_err_cm_mean"),
        Some(Verdict::WorseWithinTolerance)
    );
    // a looser per-metric tolerance accepts it
    let loose = Tolerances::parse(
        "[metrics.palm_err_cm_mean]\nabsolute = 0.5\n",
        Path::new("t.toml"),
    )
    .unwrap_or_default();
    assert!(!compare(&base, &now, &loose).regressed());
    let text = c.to_string();
    assert!(text.contains("REGRESSIONS") && text.contains("palm_err_cm_mean"));
}

#[test]
fn failures_and_missing_runs_are_run_level_changes() {
    let base = file(vec![run("s", "t", 0, 2.0), run("s", "gone", 0, 1.0)]);
    let mut failed = run("s", "t", 0, 2.0);
    failed.status = RunStatus::Failed;
    failed.reason = Some("panicked at frame 3: boom".into());
    failed.metrics = Default::default();
    let now = file(vec![failed, run("s", "new", 0, 1.0)]);
    let c = compare(&base, &now, &Tolerances::default());
    assert!(c.regressed());
    assert!(
        c.runs
            .iter()
            .any(|r| matches!(r, RunChange::NowFails { reason, .. } if reason.contains("boom")))
    );
    assert!(
        c.runs
            .iter()
            .any(|r| matches!(r, RunChange::Missing(k) if k.tracker == "gone"))
    );
    assert!(
        c.runs
            .iter()
            .any(|r| matches!(r, RunChange::New(k) if k.tracker == "new"))
    );
    // missing runs can be allowed, failures cannot
    let allow =
        Tolerances::parse("allow_missing_runs = true\n", Path::new("t.toml")).unwrap_or_default();
    let only_missing = file(vec![run("s", "t", 0, 2.0)]);
    assert!(!compare(&base, &only_missing, &allow).regressed());
    assert!(compare(&base, &only_missing, &Tolerances::default()).regressed());
}

#[test]
fn runs_over_other_frame_counts_are_not_compared() {
    let base = file(vec![run("s", "t", 0, 2.0)]);
    let mut short = run("s", "t", 0, 2.0);
    short.frames = base.runs[0].frames / 2;
    let c = compare(&base, &file(vec![short]), &Tolerances::default());
    assert!(c.regressed());
    assert!(c.metrics.is_empty(), "no metric of a shorter run is judged");
    assert!(c.runs.iter().any(|r| matches!(
        r,
        RunChange::NotComparable { baseline_frames, frames, .. } if *frames == *baseline_frames / 2
    )));
    assert!(c.to_string().contains("not comparable"), "{c}");
}

#[test]
fn a_vanished_metric_is_a_regression() {
    let base = file(vec![run("s", "t", 0, 2.0)]);
    let mut now = run("s", "t", 0, 2.0);
    now.metrics.palm_err_cm_mean = None;
    assert!(compare(&base, &file(vec![now]), &Tolerances::default()).regressed());
}

#[test]
fn dashboard_splits_by_direction_and_skips_failures() {
    let mut failed = run("s", "f", 0, 9.0);
    failed.status = RunStatus::Failed;
    let d = dashboard(&file(vec![run("s", "t", 0, 2.0), failed]));
    let names: Vec<&str> = d
        .smaller_is_better
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    assert!(names.contains(&"s/t/seed0/palm_err_cm_mean"));
    assert!(names.contains(&"s/t/seed0/ms_per_frame_median"));
    assert!(!names.iter().any(|n| n.starts_with("s/f/")));
    assert!(!names.iter().any(|n| n.ends_with("frames_scored")));
    assert_eq!(d.bigger_is_better.len(), 1);
    assert_eq!(d.bigger_is_better[0].unit, "ratio");
    let json = serde_json::to_value(&d.smaller_is_better).unwrap_or_default();
    assert!(
        json[0].get("name").is_some()
            && json[0].get("unit").is_some()
            && json[0].get("value").is_some()
    );
}

#[test]
fn dashboard_files_are_combined_and_split() {
    let dir_dir = crate::results::temp_dir("dashboard");
    let dir = dir_dir.path();
    std::fs::create_dir_all(dir).unwrap_or_default();
    let paths = eval::write_dashboard(
        &dir.join("dashboard.json"),
        &file(vec![run("s", "t", 0, 2.0)]),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap_or_default()).unwrap_or_default()
    };
    let combined = read(&paths[0]);
    assert!(
        combined
            .as_array()
            .is_some_and(|a| !a.is_empty() && a.iter().all(|e| e["direction"].is_string()))
    );
    assert!(
        paths[1].ends_with("dashboard-smaller.json") && paths[2].ends_with("dashboard-bigger.json")
    );
    let smaller = read(&paths[1]);
    assert!(smaller[0].get("direction").is_none() && smaller[0]["unit"].is_string());
    let _ = std::fs::remove_dir_all(dir);
}

/// A results file of one timed run on `host` whose calibration takes `calibration_ms`, the
/// run's CPU time being `cpu_ms` a frame.
fn timed(host: &str, calibration_ms: f64, cpu_ms: f64) -> ResultsFile {
    let mut r = run("s", "t", 0, 2.0);
    r.metrics.ms_per_frame_median = Some(cpu_ms * 1.1);
    r.metrics.ms_cpu_median = Some(cpu_ms);
    eval::runtime::normalise(&mut r.metrics, calibration_ms);
    let mut f = file(vec![r]);
    f.machine = Some(eval::Machine {
        host: host.into(),
        cpu_model: "Test CPU".into(),
        logical_cores: 2,
        calibration: eval::Calibration {
            ms_cpu_median: calibration_ms,
            samples: 5,
            ..Default::default()
        },
        ..Default::default()
    });
    f
}

#[test]
fn timings_are_judged_in_milliseconds_on_one_machine_and_normalised_across_machines() {
    let t = Tolerances::default(); // timings: only a doubling regresses
    let base = timed("a", 10.0, 5.0);
    // the same machine, a tracker three times slower: flagged in milliseconds
    let c = compare(&base, &timed("a", 10.0, 15.0), &t);
    assert_eq!(c.timing_basis, eval::TimingBasis::Milliseconds);
    assert!(c.notes[0].contains("the same machine"), "{}", c.notes[0]);
    let flagged: Vec<&str> = c
        .with_verdict(Verdict::Regression)
        .map(|m| m.metric.as_str())
        .collect();
    assert!(flagged.contains(&"ms_cpu_median"), "{c}");
    assert!(
        !flagged.contains(&"xref_cpu_median"),
        "normalised figures are not judged: {c}"
    );
    assert!(!c.regressed_beyond_timing());
    // a machine 2.5 times slower, everything else equal: judged in x reference, no regression
    let c = compare(&base, &timed("b", 25.0, 12.5), &t);
    assert_eq!(c.timing_basis, eval::TimingBasis::Normalised);
    assert!(!c.regressed(), "{c}");
    assert!(c.to_string().contains("the machines differ"), "{c}");
    // and a tracker three times slower on that machine is still flagged
    let c = compare(&base, &timed("b", 25.0, 37.5), &t);
    assert!(
        c.with_verdict(Verdict::Regression)
            .any(|m| m.metric == "xref_cpu_median"),
        "{c}"
    );
    // the same machine under another load (calibration 40 % slower): normalised, and said so
    let c = compare(&base, &timed("a", 14.0, 7.0), &t);
    assert_eq!(c.timing_basis, eval::TimingBasis::Normalised);
    assert!(c.notes[0].contains("its speed moved"), "{}", c.notes[0]);
    // no machine record (an older file): milliseconds
    let mut bare = base.clone();
    bare.machine = None;
    assert_eq!(
        compare(&bare, &base, &t).timing_basis,
        eval::TimingBasis::Milliseconds
    );
}

#[test]
fn differing_fingerprints_are_reported() {
    let mut a = file(vec![run("s", "t", 0, 2.0)]);
    let mut b = a.clone();
    a.fingerprint = Some(eval::Fingerprint::of([(
        "scenario:s".to_string(),
        &b"1"[..],
    )]));
    b.fingerprint = Some(eval::Fingerprint::of([(
        "scenario:s".to_string(),
        &b"2"[..],
    )]));
    let text = compare(&a, &b, &Tolerances::default()).to_string();
    assert!(
        text.contains("the suite fingerprints differ") && text.contains("scenario:s changed"),
        "{text}"
    );
    let same = compare(&a, &a, &Tolerances::default()).to_string();
    assert!(!same.contains("fingerprints differ"), "{same}");
}
