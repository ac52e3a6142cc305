//! `artrack mouse`: the 3D-mouse coupling report, end to end on a shortened sequence.

use crate::artrack;
use crate::kin::{failure, ok_json};

/// The shipped scenario cut to 2 s (60 frames at 30 Hz), with the phase boundaries moved in.
const SHORT: [&str; 5] = ["mouse", "--frames", "60", "--phases-s", "0.5,1.0,1.5"];

#[test]
fn mouse_reports_coupling_per_phase_and_refuses_bad_input_clearly() {
    let args: Vec<&str> = SHORT.iter().copied().chain(["--json"]).collect();
    let doc = ok_json(&args);
    assert_eq!(doc["tracker"], "digiteyes");
    assert_eq!(doc["scenario"], "mouse_hand_3d_mouse");
    assert_eq!(doc["frames"], 60);
    let report = &doc["report"];
    assert_eq!(
        report["phase_bounds"],
        serde_json::json!([0, 15, 30, 45, 60])
    );
    let phases = report["phases"].as_array().expect("phases");
    assert_eq!(phases.len(), 4);
    // The finger rises in the first phase: the true pole height spreads, the true base not.
    let first = &phases[0];
    assert!(first["truth"]["height"]["rms_m"].as_f64().expect("height") > 1e-3);
    assert!(first["truth"]["base"]["rms_m"].as_f64().expect("base") < 1e-9);
    // DigitEyes follows the height to within a few millimetres on this short start.
    let height_rmse = first["height_rmse_m"].as_f64().expect("rmse");
    assert!(height_rmse < 5e-3, "{height_rmse}");

    let markdown = artrack(&SHORT);
    let text = String::from_utf8_lossy(&markdown.stdout);
    assert!(markdown.status.success(), "{text}");
    for row in [
        "finger raise/lower",
        "thumb button",
        "base translation",
        "all together",
    ] {
        assert!(text.contains(&format!("| {row} |")), "{text}");
    }
    assert!(text.contains("Coupling (estimated)"), "{text}");

    let err = failure(&["mouse", "--tracker", "no_such_tracker", "--frames", "4"]);
    assert!(err.contains("unknown tracker `no_such_tracker`"), "{err}");
    let err = failure(&["mouse", "scenarios/does_not_exist.toml"]);
    assert!(err.contains("does_not_exist.toml"), "{err}");
    let err = failure(&["mouse", "--frames", "60", "--phases-s", "1.5,1.0,0.5"]);
    assert!(err.contains("increasing"), "{err}");
    let err = failure(&[
        "mouse",
        "scenarios/hand27_two_cameras.toml",
        "--frames",
        "2",
        "--tracker",
        "oracle",
    ]);
    assert!(err.contains("index_tip") || err.contains("mouse"), "{err}");
}
