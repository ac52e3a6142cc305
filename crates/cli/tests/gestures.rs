//! `artrack gestures`: a reduced cross-validation end to end, and bad input refused clearly.

use crate::artrack;
use crate::kin::failure;

#[test]
fn gestures_writes_results_json_and_refuses_bad_input() {
    let out_dir = tempfile::tempdir().expect("temporary directory");
    let out = out_dir.path().join("gestures");
    let out_arg = out.display().to_string();
    let run = artrack(&[
        "gestures",
        "--subjects",
        "3",
        "--repetitions",
        "2",
        "--folds",
        "3",
        "--windows",
        "none",
        "--methods",
        "condensation,dtw_nn",
        "--channels",
        "xy",
        "--out",
        &out_arg,
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).expect("results.json"))
            .expect("json");
    assert_eq!(doc["protocol"], "cv");
    assert_eq!(doc["source"], "truth");
    assert_eq!(doc["channels"], "xy");
    assert_eq!(doc["methods"][0]["method"], "condensation");
    assert_eq!(doc["methods"][1]["method"], "dtw_nn");
    let accuracy = doc["methods"][0]["accuracy"].as_f64().expect("accuracy");
    assert!((0.0..=1.0).contains(&accuracy));
    assert!(out.join("report.md").exists());
    let _ = std::fs::remove_dir_all(&out);
    assert!(failure(&["gestures", "--protocol", "leave-one-out"]).contains("unknown protocol"));
    assert!(
        failure(&["gestures", "--source", "digiteyes"])
            .contains("not a tracker of the seated user")
    );
    assert!(
        failure(&["gestures", "--source", "cpmc", "--resolution", "640"]).contains("WIDTHxHEIGHT")
    );
    assert!(
        failure(&["gestures", "--protocol", "robot", "--source", "cpmc"])
            .contains("ground-truth trajectories only")
    );
    assert!(failure(&["gestures", "--methods", "svm"]).contains("unknown method"));
    assert!(failure(&["gestures", "--subjects", "0"]).contains("subjects"));
    assert!(failure(&["gestures", "--channels", "xz"]).contains("unknown feature channels"));
}

/// `--params`: a file that is not TOML, a parameter the tracker does not have and a value out
/// of range are each refused before anything is rendered, naming the file (and the field).
#[test]
fn gesture_source_parameters_are_validated_before_rendering() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let write = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).expect("write");
        path.display().to_string()
    };
    let refused = |path: &str| {
        failure(&[
            "gestures",
            "--source",
            "cpmc",
            "--params",
            path,
            "--out",
            &dir.path().join("out").display().to_string(),
        ])
    };
    for (name, text, says) in [
        ("broken.toml", "surround = [", "not a TOML table"),
        ("unknown.toml", "surroundd = 1.0\n", "surroundd"),
        ("range.toml", "particles = 0\n", "particles"),
        ("nested.toml", "[lambdas]\ncolour = -1.0\n", "colour"),
    ] {
        let path = write(name, text);
        let message = refused(&path);
        assert!(message.contains(&path), "{name}: {message}");
        assert!(message.contains(says), "{name}: {message}");
    }
    let missing = dir.path().join("missing.toml").display().to_string();
    assert!(refused(&missing).contains(&missing));
    let fine = write("fine.toml", "surround = 0.0\n");
    assert!(failure(&["gestures", "--params", &fine]).contains("need a tracker source"));
    assert!(!dir.path().join("out").join("results.json").exists());
}
