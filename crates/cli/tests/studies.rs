//! `artrack compare-trackers` end to end: a small run of two trackers over two seeds, then the
//! paired statistics as a table and as JSON, and the errors for names that are not there.

use crate::{artrack, ok, temp};
use serde_json::Value;

#[test]
fn compare_trackers_pairs_the_frames_of_shared_seeds() {
    let dir = temp("compare-trackers");
    let out_dir = dir.path().to_str().unwrap_or_else(|| panic!("utf-8 path"));
    let run = ok(&[
        "run",
        "--scenarios",
        "mouse_hand_3d_mouse",
        "--trackers",
        "frozen,oracle",
        "--frames",
        "8",
        "--seeds",
        "2",
        "--out",
        out_dir,
        "--quiet",
    ]);
    assert!(run.contains("4 runs done (0 failed"), "{run}");

    let json = ok(&[
        "compare-trackers",
        "oracle",
        "frozen",
        "--results",
        out_dir,
        "--json",
    ]);
    let v: Value = serde_json::from_str(&json).unwrap_or_else(|e| panic!("{e}: {json}"));
    assert_eq!(v["a"], "oracle");
    let scenarios = v["scenarios"].as_array().map_or(0, Vec::len);
    assert_eq!(scenarios, 1, "{json}");
    let c = &v["scenarios"][0];
    assert_eq!(c["scenario"], "mouse_hand_3d_mouse");
    assert_eq!(c["seeds"].as_array().map(Vec::len), Some(2), "{json}");
    let r = &c["result"];
    // 2 seeds x 8 frames, every frame scored for both trackers.
    assert_eq!(r["n"], 16, "{json}");
    let (a, b) = (r["mean_a"].as_f64(), r["mean_b"].as_f64());
    let diff = &r["mean_difference"];
    let (est, lo, hi) = (
        diff["estimate"].as_f64(),
        diff["lo"].as_f64(),
        diff["hi"].as_f64(),
    );
    let (Some(a), Some(b), Some(est), Some(lo), Some(hi)) = (a, b, est, lo, hi) else {
        panic!("numbers missing: {json}")
    };
    assert!((est - (a - b)).abs() < 1e-9, "{json}");
    assert!(lo <= est && est <= hi, "{json}");
    let record = &r["record"];
    let count = |k: &str| record[k].as_u64().unwrap_or(u64::MAX);
    assert_eq!(
        count("wins") + count("ties") + count("losses"),
        16,
        "{json}"
    );
    let p = r["wilcoxon"]["p_value"].as_f64().unwrap_or(-1.0);
    assert!((0.0..=1.0).contains(&p), "{json}");
    let rb = r["rank_biserial"].as_f64().unwrap_or(9.0);
    assert!((-1.0..=1.0).contains(&rb), "{json}");

    let table = ok(&[
        "compare-trackers",
        "oracle",
        "frozen",
        "--results",
        out_dir,
        "--metric",
        "joint_err_deg",
    ]);
    assert!(
        table.contains("mouse_hand_3d_mouse") && table.contains("joint_err_deg (deg)"),
        "{table}"
    );
    assert!(table.contains("Wilcoxon"), "{table}");

    for (args, needle) in [
        (vec!["nobody", "frozen"], "nobody"),
        (vec!["oracle", "frozen", "--metric", "speed"], "speed"),
        (
            vec!["oracle", "frozen", "--scenarios", "kuka_grasp_box"],
            "kuka_grasp_box",
        ),
    ] {
        let mut full = vec!["compare-trackers"];
        full.extend(args);
        full.extend(["--results", out_dir]);
        let out = artrack(&full);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(needle) && !err.contains("panicked"),
            "{err}"
        );
    }
}

#[test]
fn the_default_suites_sweep_is_one_curve_in_the_report() {
    let dir = temp("sweep");
    let out_dir = dir.path().to_str().unwrap_or_else(|| panic!("utf-8 path"));
    ok(&[
        "run",
        "--scenarios",
        "kuka_occlusion_sweep_0,kuka_occlusion_sweep_1",
        "--trackers",
        "frozen,oracle",
        "--frames",
        "3",
        "--seeds",
        "2",
        "--out",
        out_dir,
        "--quiet",
    ]);
    let results = std::fs::read_to_string(dir.path().join("results.json"))
        .unwrap_or_else(|e| panic!("results.json: {e}"));
    let v: Value = serde_json::from_str(&results).unwrap_or_else(|e| panic!("{e}"));
    let sweeps = v["sweeps"].as_array().cloned().unwrap_or_default();
    assert!(
        sweeps.iter().any(|s| s["name"] == "kuka_occlusion_sweep"),
        "{results}"
    );
    let md = std::fs::read_to_string(dir.path().join("report.md"))
        .unwrap_or_else(|e| panic!("report.md: {e}"));
    assert!(
        md.contains("![figures/sweep_kuka_occlusion_sweep.svg]"),
        "{md}"
    );
    let csv = std::fs::read_to_string(dir.path().join("figures/sweep_kuka_occlusion_sweep.csv"))
        .unwrap_or_else(|e| panic!("sweep CSV: {e}"));
    // one line per tracker and member: x is the swept radius
    assert!(
        csv.lines()
            .any(|l| l.starts_with("frozen (reference),0.02,")),
        "{csv}"
    );
    assert!(dir.path().join("figures/overview.svg").is_file());
    assert!(dir.path().join("tables/summary.tex").is_file());
}

#[test]
fn a_sweep_member_outside_the_suite_is_refused_with_the_fix() {
    let dir = temp("bad-sweep");
    let scenario = crate::repo().join("scenarios/mouse_hand_3d_mouse.toml");
    let suite = dir.path().join("suite.toml");
    std::fs::write(
        &suite,
        format!(
            "[[sweep]]\nname = \"s\"\nparameter = \"r_m\"\nvalues = [0.0, 1.0]\nscenarios = [\"mouse_hand_3d_mouse\", \"nowhere\"]\n[[scenario]]\npath = {:?}\n",
            scenario.display().to_string()
        ),
    )
    .unwrap_or_else(|e| panic!("suite: {e}"));
    let out = artrack(&[
        "run",
        "--suite",
        suite.to_str().unwrap_or_else(|| panic!("utf-8 path")),
        "--out",
        dir.path()
            .join("out")
            .to_str()
            .unwrap_or_else(|| panic!("utf-8")),
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && err.contains("sweep[0].scenarios")
            && err.contains("nowhere")
            && err.contains("mouse_hand_3d_mouse")
            && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn a_study_file_runs_and_reports_its_comparisons() {
    let dir = temp("study");
    let study = dir.path().join("tiny-study.toml");
    let scenario = crate::repo().join("scenarios/mouse_hand_3d_mouse.toml");
    let text = format!(
        "name = \"tiny\"\ntrackers = [\"frozen\", \"oracle\"]\nseeds = 2\nframes = 6\noverlays = false\n\
         [[comparison]]\na = \"oracle\"\nb = \"frozen\"\n\
         [[comparison]]\na = \"oracle\"\nb = \"frozen\"\nmetric = \"keypoint_err_mm\"\n\
         [[scenario]]\npath = {:?}\n",
        scenario.display().to_string()
    );
    std::fs::write(&study, text).unwrap_or_else(|e| panic!("{e}"));
    let out = dir.path().join("out");
    let args = |extra: &[&str]| {
        let mut a = vec![
            "study",
            study.to_str().unwrap_or_else(|| panic!("utf-8 path")),
            "--out",
            out.to_str().unwrap_or_else(|| panic!("utf-8 path")),
            "--quiet",
        ];
        a.extend_from_slice(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let first = args(&[]);
    let printed = ok(&first.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(printed.contains("4 runs done (0 failed"), "{printed}");
    assert!(printed.contains("A = oracle, B = frozen"), "{printed}");
    assert!(printed.contains("keypoint_err_mm"), "{printed}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap_or_else(|e| panic!("{e}"));
    assert!(report.contains("## Requested comparisons"), "{report}");
    assert!(
        report.contains("oracle against frozen (keypoint_err_mm)"),
        "{report}"
    );
    let results =
        std::fs::read_to_string(out.join("results.json")).unwrap_or_else(|e| panic!("{e}"));
    assert!(results.contains("\"comparisons\""), "{results}");
    // resumable: a second invocation keeps every run
    let again = args(&["--resume"]);
    let printed = ok(&again.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        printed.contains("0 runs done (0 failed, 4 kept"),
        "{printed}"
    );
    // a comparison naming an unknown tracker is refused with the field and the fix
    let bad = format!(
        "[[comparison]]\na = \"oracle\"\nb = \"nonesuch\"\n[[scenario]]\npath = {:?}\n",
        scenario.display().to_string()
    );
    std::fs::write(&study, bad).unwrap_or_else(|e| panic!("{e}"));
    let refused = crate::artrack(&first.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success(), "{err}");
    assert!(
        err.contains("comparison[0]") && err.contains("nonesuch") && err.contains("oracle"),
        "{err}"
    );
}

#[test]
fn wall_time_measures_every_seed_and_thread_count_and_refuses_zero() {
    let dir = temp("wall-time");
    let out_dir = dir.path().to_str().unwrap_or_else(|| panic!("utf-8 path"));
    let printed = ok(&[
        "wall-time",
        "--scenarios",
        "mouse_hand_3d_mouse",
        "--frames",
        "3",
        "--seeds",
        "1,2",
        "--threads",
        "1,2",
        "--out",
        out_dir,
    ]);
    assert!(printed.contains("| runs | seeds | threads |"), "{printed}");
    let csv = std::fs::read_to_string(dir.path().join("wall-time.csv")).unwrap_or_default();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4, "{csv}");
    // round, seeds, threads, runs: two seeds run twice the runs of one, at either thread count
    let runs = |seeds: &str, threads: &str| {
        rows.iter()
            .find(|r| r[1] == seeds && r[2] == threads)
            .and_then(|r| r[3].parse::<usize>().ok())
            .unwrap_or_else(|| panic!("no row for {seeds} seeds, {threads} threads: {csv}"))
    };
    assert!(runs("1", "1") > 0);
    assert_eq!(runs("2", "1"), 2 * runs("1", "1"), "{csv}");
    assert_eq!(runs("2", "2"), runs("2", "1"), "{csv}");
    for file in [
        "wall-time.md",
        "wall-time.json",
        "figures/wall-time.svg",
        "figures/wall-time-xref.csv",
    ] {
        assert!(dir.path().join(file).is_file(), "{file} missing");
    }
    let refused = artrack(&["wall-time", "--seeds", "0", "--out", out_dir]);
    assert!(!refused.status.success());
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(message.contains("--seeds"), "{message}");
}

/// A suite of one seated scenario (`subject_activity`, e.g. `t1_clap`), 4 frames, in `dir`.
fn seated_suite(dir: &std::path::Path, subject_activity: &str) -> String {
    let scenario = crate::repo().join(format!("scenarios/seated/seated_{subject_activity}.toml"));
    let path = dir.join(format!("{subject_activity}.toml"));
    std::fs::write(
        &path,
        format!(
            "frames = 4\ntrackers = [\"cpmc\"]\n[[scenario]]\npath = \"{}\"\n",
            scenario.display()
        ),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    path.display().to_string()
}

#[test]
fn tune_cpmc_logs_every_point_resumes_from_the_log_and_refuses_test_subjects() {
    let dir = temp("tune");
    let suite = seated_suite(dir.path(), "t1_clap");
    let out = dir.path().join("tune");
    let out_dir = out.to_str().unwrap_or_else(|| panic!("utf-8 path"));
    let args = [
        "tune",
        "cpmc",
        "--suite",
        &suite,
        "--starts",
        "1",
        "--max-iterations",
        "1",
        "--threads",
        "2",
        "--out",
        out_dir,
    ];
    ok(&args);
    let log = std::fs::read_to_string(out.join("search.jsonl")).unwrap_or_default();
    let lines: Vec<Value> = log
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect();
    assert_eq!(lines[0]["kind"], "header", "{log}");
    let points = lines.iter().filter(|l| l["kind"] == "point").count();
    // the start, then its 12 neighbours (one iteration); none clamped at a start's bound
    assert!((12..=13).contains(&points), "{log}");
    for l in &lines[1..] {
        let score = l["score"].as_f64().unwrap_or(-1.0);
        assert!((0.0..=1.0).contains(&score), "{l}");
    }
    let best: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("best.json")).unwrap_or_default())
            .unwrap_or_else(|e| panic!("best.json: {e}"));
    let best_score = best["tracking_accuracy"].as_f64().unwrap_or(-1.0);
    let max_logged = lines[1..]
        .iter()
        .filter_map(|l| l["score"].as_f64())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(best_score, max_logged, "the best point is the best logged");
    assert!(out.join("tune.md").is_file());

    // resumed: every point comes from the log, none is scored (or logged) again
    let again = artrack(&args);
    assert!(again.status.success());
    let message = String::from_utf8_lossy(&again.stderr);
    assert!(
        message.contains(&format!("{points} points already scored")),
        "{message}"
    );
    let log_again = std::fs::read_to_string(out.join("search.jsonl")).unwrap_or_default();
    assert_eq!(
        log_again, log,
        "a resumed search adds nothing it already holds"
    );

    // another seed is another search: the log's header refuses it
    let mut other_seed = args.to_vec();
    other_seed.extend(["--seed", "2"]);
    let refused = artrack(&other_seed);
    assert!(!refused.status.success());
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(message.contains("search.jsonl line 1"), "{message}");

    // a test subject is never tuned on
    let test_suite = seated_suite(dir.path(), "s1_clap");
    let refused = artrack(&["tune", "cpmc", "--suite", &test_suite, "--out", out_dir]);
    assert!(!refused.status.success());
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(message.contains("test subject"), "{message}");
}
