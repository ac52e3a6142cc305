//! Kill -9 in the middle of a suite, then `--resume`: the results equal an uninterrupted run's
//! apart from timings and the machine record. results.json is rewritten atomically after every
//! run, so a killed process leaves a complete file of the runs that finished.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_artrack");

/// Three trackers on three scenarios, one seed, one worker thread: nine runs, in three groups
/// one after the other (a scenario's runs advance together and end together), long enough to
/// be killed between two groups.
fn run_args(out: &Path) -> Vec<String> {
    [
        "run",
        "--scenarios",
        "mouse_hand_3d_mouse,hand27_two_cameras,hand27_two_cameras_noisy",
        "--trackers",
        "digiteyes,digiteyes_tangent,frozen",
        "--frames",
        "16",
        "--seeds",
        "1",
        "--threads",
        "1",
        "--quiet",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect()
}

fn run_to_end(args: &[String]) -> String {
    let out = Command::new(BIN)
        .args(args)
        .current_dir(crate::repo())
        .output()
        .unwrap_or_else(|e| panic!("artrack: {e}"));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{args:?}: {stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// Runs recorded in `dir/results.json` so far (0 while it does not parse yet).
fn recorded_runs(dir: &Path) -> usize {
    std::fs::read(dir.join("results.json"))
        .ok()
        .and_then(|b| serde_json::from_slice::<Value>(&b).ok())
        .and_then(|d| d["runs"].as_array().map(Vec::len))
        .unwrap_or(0)
}

fn is_timing(name: &str) -> bool {
    name.starts_with("ms") || name.starts_with("xref") || name == "fps"
}

/// results.json without the machine record and the timing metrics.
fn comparable_results(dir: &Path) -> Value {
    let bytes = std::fs::read(dir.join("results.json")).unwrap_or_else(|e| panic!("{e}"));
    let mut doc: Value = serde_json::from_slice(&bytes).unwrap_or_else(|e| panic!("{e}"));
    if let Some(top) = doc.as_object_mut() {
        top.remove("machine");
    }
    for run in doc["runs"].as_array_mut().into_iter().flatten() {
        if let Some(metrics) = run["metrics"].as_object_mut() {
            metrics.retain(|name, _| !is_timing(name));
        }
    }
    doc
}

/// frames.csv without its timing columns.
fn comparable_frames(dir: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("frames.csv")).unwrap_or_else(|e| panic!("{e}"));
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    let keep: Vec<bool> = rows
        .first()
        .map(|header| header.iter().map(|h| !is_timing(h)).collect())
        .unwrap_or_default();
    rows.iter()
        .map(|row| {
            row.iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(v, _)| v.to_string())
                .collect()
        })
        .collect()
}

#[test]
fn a_suite_killed_mid_way_resumes_to_the_uninterrupted_results() {
    let whole = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let killed = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    run_to_end(&run_args(whole.path()));
    let total = recorded_runs(whole.path());
    assert_eq!(total, 9, "3 trackers x 3 scenarios");

    let mut child = Command::new(BIN)
        .args(run_args(killed.path()))
        .current_dir(crate::repo())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("artrack: {e}"));
    let deadline = Instant::now() + Duration::from_secs(600);
    while recorded_runs(killed.path()) < 2 {
        let exited = child.try_wait().unwrap_or_else(|e| panic!("{e}"));
        assert!(exited.is_none(), "the suite ended before it was killed");
        assert!(Instant::now() < deadline, "no run recorded in 10 minutes");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap_or_else(|e| panic!("SIGKILL: {e}"));
    child.wait().unwrap_or_else(|e| panic!("{e}"));
    let kept = recorded_runs(killed.path());
    assert!(
        (2..total).contains(&kept),
        "killed after {kept} of {total} runs: kill it earlier or make the suite longer"
    );

    let mut resume = run_args(killed.path());
    resume.push("--resume".into());
    let stdout = run_to_end(&resume);
    assert!(
        stdout.contains(&format!("{kept} kept")),
        "the resumed suite keeps the {kept} finished runs: {stdout}"
    );
    assert_eq!(
        comparable_results(killed.path()),
        comparable_results(whole.path())
    );
    assert_eq!(
        comparable_frames(killed.path()),
        comparable_frames(whole.path())
    );
}
