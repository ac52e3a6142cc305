//! `artrack generate`, `export-gltf`, `run`, `score`, `compare` end to end on small inputs.

use crate::{artrack, ok, temp};
use serde_json::{Value, json};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

#[test]
fn generate_writes_a_bop_dataset_that_score_reads_back() {
    let dir_dir = temp("generate");
    let dir = dir_dir.path();
    let out = ok(&[
        "generate",
        "scenarios/mouse_hand_3d_mouse.toml",
        "--out",
        s(dir),
        "--frames",
        "4",
        "--seed",
        "3",
    ]);
    assert!(out.contains("4 frames x 1 cameras"), "{out}");
    let scene = dir.join("000000");
    for f in [
        "scene_camera.json",
        "scene_gt.json",
        "rgb/000000.png",
        "depth/000003.png",
    ] {
        assert!(scene.join(f).exists(), "{f} missing");
    }
    // Score the ground truth itself, written as external estimates: zero joint error.
    let header: Value =
        serde_json::from_slice(&std::fs::read(dir.join("dataset_artrack.json")).expect("header"))
            .expect("json");
    assert_eq!(header["seed"], 3);
    let gt: Value =
        serde_json::from_slice(&std::fs::read(scene.join("scene_gt_artrack.json")).expect("gt"))
            .expect("json");
    let frames: Vec<Value> = (0..4)
        .map(|f| json!({"frame": f, "state": gt[f.to_string()]["state"].clone()}))
        .collect();
    let estimates = dir.join("estimates.json");
    std::fs::write(
        &estimates,
        json!({"format": "artrack-estimates/1", "tracker": "truth_as_estimate", "frames": frames})
            .to_string(),
    )
    .expect("write");
    let out = ok(&["score", s(dir), s(&estimates)]);
    let line = out
        .lines()
        .find(|l| l.trim_start().starts_with("joint_err_deg_mean"))
        .expect("joint error reported");
    let value: f64 = line
        .split_whitespace()
        .nth(1)
        .expect("value")
        .parse()
        .expect("number");
    assert!(value.abs() < 1e-6, "{out}");
    let again = artrack(&[
        "generate",
        "scenarios/mouse_hand_3d_mouse.toml",
        "--out",
        s(dir),
    ]);
    assert!(
        !again.status.success(),
        "a non-empty output folder is refused"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn export_gltf_writes_a_glb() {
    let dir_dir = temp("gltf");
    let dir = dir_dir.path();
    std::fs::create_dir_all(dir).expect("dir");
    let file = dir.join("scene.glb");
    ok(&[
        "export-gltf",
        "scenarios/kuka_grasp_box.toml",
        "--frame",
        "3",
        "--out",
        s(&file),
    ]);
    let bytes = std::fs::read(&file).expect("glb written");
    assert_eq!(&bytes[..4], b"glTF");
    let e = artrack(&[
        "export-gltf",
        "scenarios/kuka_grasp_box.toml",
        "--frame",
        "100000",
        "--out",
        s(&file),
    ]);
    assert!(!e.status.success());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn run_then_compare_against_itself_and_a_worse_copy() {
    let dir_dir = temp("run");
    let dir = dir_dir.path();
    let run = [
        "run",
        "--scenarios",
        "mouse_hand_3d_mouse",
        "--trackers",
        "frozen,oracle",
        "--frames",
        "6",
        "--out",
        s(dir),
        "--quiet",
    ];
    let out = ok(&run);
    // 2 trackers x the default suite's 3 seeds
    assert!(out.contains("6 runs done (0 failed"), "{out}");
    let results = dir.join("results.json");
    let doc: Value =
        serde_json::from_slice(&std::fs::read(&results).expect("results.json")).expect("json");
    assert_eq!(doc["runs"].as_array().expect("runs").len(), 6);
    for run in doc["runs"].as_array().expect("runs") {
        assert_eq!(run["status"], "ok");
        assert!(run["metrics"]["joint_err_deg_mean"].is_number());
    }
    for f in ["report.md", "report.html", "frames.csv"] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    ok(&["compare", s(&results), s(&results)]);
    // A baseline where the oracle was twice as good: the current results regress.
    let mut better = doc.clone();
    for run in better["runs"].as_array_mut().expect("runs") {
        if run["tracker"] == "oracle" {
            let m = &mut run["metrics"]["joint_err_deg_mean"];
            *m = json!(m.as_f64().expect("number") * 0.5);
        }
    }
    let baseline = dir.join("baseline.json");
    std::fs::write(&baseline, better.to_string()).expect("write");
    let dashboard = dir.join("dashboard.json");
    let out = artrack(&[
        "compare",
        s(&baseline),
        s(&results),
        "--dashboard",
        s(&dashboard),
    ]);
    assert!(
        !out.status.success(),
        "a regression exits non-zero: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("joint_err_deg_mean"));
    let dash: Value =
        serde_json::from_slice(&std::fs::read(&dashboard).expect("dashboard")).expect("json");
    assert!(dash.as_array().is_some_and(|a| {
        a.iter()
            .all(|e| e["name"].is_string() && e["unit"].is_string())
    }));
    // --resume keeps every run and runs nothing new.
    let out = ok(&[&run[..], &["--resume"]].concat());
    assert!(out.contains("0 runs done (0 failed, 6 kept"), "{out}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn list_names_scenarios_trackers_and_models() {
    let out = ok(&["list"]);
    for needle in [
        "kuka_grasp_box",
        "digiteyes",
        "coarse_to_fine",
        "oracle",
        "reference baseline",
        "hand27.dh.toml",
    ] {
        assert!(out.contains(needle), "{needle} missing from:\n{out}");
    }
}

#[test]
fn list_json_describes_every_tracker_from_its_card() {
    let out = ok(&["list", "--json"]);
    let doc: serde_json::Value =
        serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"));
    let trackers = doc["trackers"].as_array().cloned().unwrap_or_default();
    assert_eq!(
        trackers.len(),
        22,
        "oracle, frozen, sixteen variants (3 DigitEyes, 3 coarse-to-fine, 6 shading flow, 4 CPMC) and the default suite's four scaling variants"
    );
    let own: Vec<&serde_json::Value> = trackers
        .iter()
        .filter(|t| {
            t["summary"]
                .as_str()
                .is_some_and(|s| s.ends_with("(a variant of this suite)"))
        })
        .collect();
    assert_eq!(own.len(), 4, "{own:?}");
    assert!(
        own.iter()
            .any(|t| t["id"] == "cpmc_p25" && t["parameters"]["particles"] == 25),
        "{own:?}"
    );
    for t in &trackers {
        for key in [
            "id",
            "family",
            "paper",
            "inputs",
            "estimates",
            "parameters",
            "reference",
        ] {
            assert!(t.get(key).is_some(), "{key} missing from {t}");
        }
        let reference = t["id"] == "oracle" || t["id"] == "frozen";
        assert_eq!(t["reference"], reference, "{t}");
    }
    let kp = trackers.iter().find(|t| t["id"] == "coarse_to_fine_kp");
    assert!(kp.is_some_and(|t| t["parameters"]["edge_weight"] == 0.0
        && t["inputs"] == serde_json::json!(["depth", "keypoints", "joint_distributions"])));
    let de = trackers.iter().find(|t| t["id"] == "digiteyes");
    assert!(de.is_some_and(
        |t| t["inputs"] == serde_json::json!(["grey"]) && t["estimates"]["state"] == true
    ));
    let cpmc = trackers.iter().find(|t| t["id"] == "cpmc");
    assert!(
        cpmc.is_some_and(|t| t["inputs"] == serde_json::json!(["colour", "depth"])
            && t["estimates"]["state"] == false
            && t["estimates"]["targets"] == serde_json::json!(["face", "left_hand", "right_hand"]))
    );
    assert!(doc["scenarios"].as_array().is_some_and(|s| !s.is_empty()));
    assert!(doc["models"].as_array().is_some_and(|m| !m.is_empty()));
}

#[test]
fn bad_suite_and_scenario_input_is_one_clear_message() {
    let out = artrack(&[
        "run",
        "--suite",
        "scenarios/nope.toml",
        "--out",
        "/tmp/never",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("nope.toml") && !err.contains("panicked"),
        "{err}"
    );
    let out = artrack(&[
        "run",
        "--trackers",
        "no_such_tracker",
        "--out",
        "/tmp/never",
        "--quiet",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no_such_tracker"));
    let out = artrack(&["generate", "robots/hand27.dh.toml", "--out", "/tmp/never"]);
    assert!(!out.status.success());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
}

/// The BOP19 results rows of the true object poses of a dataset's scene 0 (scene_gt.json).
fn truth_as_bop19_csv(scene: &Path) -> String {
    let gt: Value =
        serde_json::from_slice(&std::fs::read(scene.join("scene_gt.json")).expect("scene_gt"))
            .expect("json");
    let join = |v: &Value| {
        v.as_array()
            .expect("numbers")
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut csv = String::from("scene_id,im_id,obj_id,score,R,t,time\n");
    let frames = gt.as_object().expect("frames");
    for (im_id, objects) in frames {
        for o in objects.as_array().expect("objects") {
            csv += &format!(
                "0,{im_id},{},1,{},{},-1\n",
                o["obj_id"],
                join(&o["cam_R_m2c"]),
                join(&o["cam_t_m2c"])
            );
        }
    }
    csv
}

#[test]
fn run_dataset_tracks_a_generated_folder_and_score_reads_a_bop19_csv() {
    let tmp = temp("dataset");
    let data = tmp.path().join("data");
    ok(&[
        "generate",
        "scenarios/kuka_grasp_box.toml",
        "--out",
        s(&data),
        "--frames",
        "3",
        "--seed",
        "2",
        "--bop-links",
    ]);
    let out_dir = tmp.path().join("out");
    let out = ok(&[
        "run",
        "--dataset",
        s(&data),
        "--trackers",
        "oracle,frozen",
        "--out",
        s(&out_dir),
        "--quiet",
    ]);
    assert!(out.contains("2 runs done (0 failed"), "{out}");
    let results: Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("results.json")).expect("results.json"))
            .expect("json");
    let runs = results["runs"].as_array().cloned().unwrap_or_default();
    assert_eq!(runs.len(), 2, "{results}");
    assert!(runs.iter().all(|r| r["frames"] == 3), "{results}");
    // A dataset run refuses the suite-only options.
    let clash = artrack(&["run", "--dataset", s(&data), "--frames", "2"]);
    assert!(!clash.status.success());

    // True link poses as BOP19 results: every object's ADD is zero and its recall 1.
    let csv = tmp.path().join("truth.csv");
    let rows = truth_as_bop19_csv(&data.join("000000"));
    std::fs::write(&csv, &rows).expect("write csv");
    let bop_out = tmp.path().join("scored");
    let out = ok(&["score", s(&data), s(&csv), "--out", s(&bop_out)]);
    let table: Vec<&str> = out
        .lines()
        .skip_while(|l| !l.contains("obj_id"))
        .skip(1)
        .take_while(|l| !l.contains("VSD"))
        .collect();
    assert!(table.len() > 1, "one row per link object:\n{out}");
    for row in &table {
        let cells: Vec<&str> = row.split_whitespace().collect();
        let add: f64 = cells[cells.len() - 6].parse().expect("ADD");
        let recall: f64 = cells[cells.len() - 5].parse().expect("recall");
        assert!(add.abs() < 0.01 && recall == 1.0, "{row}\n{out}");
    }
    assert!(bop_out.join("bop_pose_errors.csv").exists());
    // Two CSV files at once are refused by name.
    let e = artrack(&["score", s(&data), s(&csv), s(&csv)]);
    assert!(!e.status.success());
    assert!(String::from_utf8_lossy(&e.stderr).contains("at most one"));
}
