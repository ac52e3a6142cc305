//! results.json and the per-frame CSV: round trips, incremental writing, resume.

use eval::results::{RunStatus, frames_csv, parse_frames_csv};
use eval::{FrameRecord, Metrics, Protocol, ResultsStore, RunKey, RunRecord, read_results};
use proptest::prelude::*;
use std::path::Path;

/// A fresh temporary directory, removed when dropped.
pub fn temp_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("artrack-eval-{name}-"))
        .tempdir()
        .unwrap_or_else(|e| panic!("temporary directory: {e}"))
}

pub fn run(scenario: &str, tracker: &str, seed: u64, palm: f64) -> RunRecord {
    RunRecord {
        scenario: scenario.into(),
        tracker: tracker.into(),
        seed,
        status: RunStatus::Ok,
        reason: None,
        frames: 3,
        metrics: Metrics {
            palm_err_cm_mean: Some(palm),
            pck_auc_50mm: Some(0.5),
            ms_per_frame_median: Some(2.0),
            frames_scored: Some(3),
            ..Default::default()
        },
        protocol: Protocol {
            reference: tracker == "oracle",
            paper: "test".into(),
            labels: if tracker == "oracle" {
                vec!["reference baseline".into()]
            } else {
                vec![]
            },
            floor_model: None,
            ..Protocol::default()
        },
    }
}

pub fn frames(n: usize, palm: f64) -> Vec<FrameRecord> {
    (0..n)
        .map(|f| FrameRecord {
            frame: f,
            time_s: f as f64 / 30.0,
            occluded_fraction: 0.1 * f as f64,
            palm_err_cm: Some(palm + f as f64),
            keypoint_err_mm: Some(10.0),
            crlb_palm_cm: Some(0.2),
            ms: Some(1.5),
            iterations: 4,
            ..Default::default()
        })
        .collect()
}

fn opt() -> impl Strategy<Value = Option<f64>> {
    proptest::option::of(-1e6f64..1e6)
}

prop_compose! {
    fn record()(frame in 0usize..10_000, time_s in 0.0f64..100.0, occ in 0.0f64..=1.0,
                a in opt(), b in opt(), c in opt(), d in opt(), e in opt(), f in opt(),
                g in opt(), h in opt(), i in opt(), j in opt(), lost in any::<bool>(),
                flagged in any::<bool>(), confidence in 0.0f64..=1.0, ms in opt(), ms_cpu in opt(),
                iterations in any::<u32>())
        -> FrameRecord {
        FrameRecord {
            frame, time_s, occluded_fraction: occ, joint_err_deg: a, base_translation_err_mm: b,
            base_rotation_err_deg: c, keypoint_err_mm: d, palm_err_cm: e, forearm_err_cm: f,
            reproj_err_px: g, crlb_palm_cm: h, ote_px: i, overlap: j, lost, flagged_lost: flagged,
            confidence, ms, ms_cpu, iterations,
        }
    }
}

proptest! {
    #[test]
    fn frame_csv_round_trips_exactly(records in proptest::collection::vec(record(), 0..20)) {
        let text = frames_csv(&records).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let back = parse_frames_csv(&text, Path::new("x.csv")).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(back, records);
    }
}

#[test]
fn damaged_csv_names_the_line() {
    let good = frames_csv(&frames(2, 1.0)).unwrap_or_else(|e| panic!("{e}"));
    let short = format!("{good}1,2,3\n");
    let e = parse_frames_csv(&short, Path::new("runs.csv"));
    assert!(
        matches!(e, Err(eval::EvalError::Csv { line: 4, .. })),
        "{e:?}"
    );
    let columns = eval::results::frame_columns().unwrap_or_default();
    assert_eq!(columns.first().map(String::as_str), Some("frame"));
    let lost = columns.iter().position(|c| c == "lost").unwrap_or(0);
    let mut cells: Vec<String> = vec!["0".to_string(); columns.len()];
    cells[lost] = "maybe".to_string();
    let bad_cell = format!("{}\n{}\n", columns.join(","), cells.join(","));
    let e = parse_frames_csv(&bad_cell, Path::new("runs.csv"))
        .err()
        .map(|e| e.to_string());
    assert!(
        e.as_deref()
            .is_some_and(|e| e.starts_with("runs.csv:2:") && e.contains("column lost")),
        "{e:?}"
    );
}

#[test]
fn runs_are_written_one_by_one_sorted_and_resumable() {
    let dir_dir = temp_dir("store");
    let dir = dir_dir.path();
    let mut store = ResultsStore::create(dir, "default").unwrap_or_else(|e| panic!("{e}"));
    // an empty results.json exists from the start
    assert_eq!(
        read_results(&dir.join("results.json"))
            .map(|r| r.runs.len())
            .ok(),
        Some(0)
    );
    store
        .record(run("b_scene", "oracle", 0, 0.1), frames(3, 0.1))
        .unwrap_or_else(|e| panic!("{e}"));
    store
        .record(run("a_scene", "frozen", 1, 5.0), frames(3, 5.0))
        .unwrap_or_else(|e| panic!("{e}"));
    let on_disk = read_results(&dir.join("results.json")).unwrap_or_else(|e| panic!("{e}"));
    let order: Vec<String> = on_disk.runs.iter().map(|r| r.scenario.clone()).collect();
    assert_eq!(order, ["a_scene", "b_scene"]);
    assert_eq!(on_disk.suite, "default");

    // the documented shape: top-level keys and null reasons
    let raw: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("results.json")).unwrap_or_default(),
    )
    .unwrap_or_default();
    assert!(raw["runs"][0]["reason"].is_null());
    assert_eq!(raw["runs"][0]["status"], "ok");
    assert_eq!(raw["runs"][0]["metrics"]["palm_err_cm_mean"], 5.0);

    drop(store);
    let mut resumed = ResultsStore::resume(dir, "default").unwrap_or_else(|e| panic!("{e}"));
    let key = RunKey {
        scenario: "b_scene".into(),
        tracker: "oracle".into(),
        seed: 0,
    };
    assert!(resumed.contains(&key));
    assert_eq!(
        resumed.frames(&key).map(<[FrameRecord]>::to_vec),
        Some(frames(3, 0.1))
    );
    resumed
        .record(run("c_scene", "oracle", 0, 0.2), frames(2, 0.2))
        .unwrap_or_else(|e| panic!("{e}"));
    let combined = resumed.finish().unwrap_or_else(|e| panic!("{e}"));
    let csv = std::fs::read_to_string(combined).unwrap_or_default();
    assert_eq!(csv.lines().count(), 1 + 3 + 3 + 2);
    assert!(csv.starts_with("scenario,tracker,seed,frame,"));
    // each row is the run's key and then exactly the cells of the run's own CSV
    let own = frames_csv(&frames(3, 5.0)).unwrap_or_else(|e| panic!("{e}"));
    let own_first = own.lines().nth(1).unwrap_or_default();
    assert_eq!(
        csv.lines().nth(1),
        Some(format!("a_scene,frozen,1,{own_first}").as_str())
    );

    assert!(matches!(
        ResultsStore::resume(dir, "other"),
        Err(eval::EvalError::SuiteMismatch { .. })
    ));
    // a fresh create forgets the old runs
    let fresh = ResultsStore::create(dir, "other").unwrap_or_else(|e| panic!("{e}"));
    assert!(fresh.results().runs.is_empty());
    assert_eq!(
        std::fs::read_dir(dir.join("frames"))
            .map(|d| d.count())
            .unwrap_or(9),
        0
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn other_schema_versions_are_refused() {
    let dir_dir = temp_dir("schema");
    let dir = dir_dir.path();
    std::fs::create_dir_all(dir).unwrap_or_default();
    let path = dir.join("results.json");
    std::fs::write(&path, r#"{"schema_version": 99, "suite": "x", "runs": []}"#)
        .unwrap_or_default();
    assert!(matches!(
        read_results(&path),
        Err(eval::EvalError::SchemaVersion { found: 99, .. })
    ));
    std::fs::write(
        &path,
        r#"{"schema_version": 2, "suite": "x", "runs": [{"scenario": 3}]}"#,
    )
    .unwrap_or_default();
    assert!(matches!(
        read_results(&path),
        Err(eval::EvalError::Json { .. })
    ));
    let _ = std::fs::remove_dir_all(dir);
}

proptest! {
    #[test]
    fn metrics_round_trip_exactly_through_json(a in any::<f64>(), b in -1e9f64..1e9, c in 0.0f64..1.0, n in any::<u32>()) {
        let finite = |v: f64| v.is_finite().then_some(v);
        let m = Metrics {
            palm_err_cm_mean: finite(a),
            keypoint_err_mm_mean: Some(b),
            pck_auc_50mm: Some(c),
            lost_frames: Some(u64::from(n)),
            ..Default::default()
        };
        let json = serde_json::to_string(&m).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let back: Metrics = serde_json::from_str(&json).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(back, m);
    }
}
