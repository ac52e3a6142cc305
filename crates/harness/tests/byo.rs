//! Bring your own tracker: a dataset written by the scene crate, estimates as JSON, scored.

use crate::fixtures::temp_dir;
use harness::{ScoreDatasetOptions, score_dataset};
use std::path::PathBuf;

fn dataset(dir: &std::path::Path) -> scene::RenderedSequence {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/mouse_hand_3d_mouse.toml");
    let scenario = scene::Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let scenario = scenario.with_frames(4).unwrap_or_else(|e| panic!("{e}"));
    let rendered = scene::render_sequence(&scenario, &scene::RenderSettings::default())
        .unwrap_or_else(|e| panic!("{e}"));
    scene::write_dataset(dir, &scenario, &rendered).unwrap_or_else(|e| panic!("{e}"));
    rendered
}

#[test]
fn true_states_score_zero_and_mistakes_are_named() {
    let dir_dir = temp_dir("byo");
    let dir = dir_dir.path();
    let data = dir.join("dataset");
    let rendered = dataset(&data);
    let names = rendered.truth.state_names.clone();
    // frame 0 as an array, frame 1 by name, frame 2 left out, frame 3 without a state
    let frames = vec![
        serde_json::json!({"frame": 0, "state": rendered.truth.frames[0].state, "ms": 1.0}),
        serde_json::json!({"frame": 1, "state": names.iter().cloned().zip(rendered.truth.frames[1].state.iter().map(|v| serde_json::json!(v))).collect::<serde_json::Map<String, serde_json::Value>>()}),
        serde_json::json!({"frame": 3, "state": null, "lost": true}),
    ];
    let file =
        serde_json::json!({"format": "artrack-estimates/1", "tracker": "mine", "frames": frames});
    let estimates = dir.join("estimates.json");
    std::fs::write(&estimates, file.to_string()).unwrap_or_default();
    let out = dir.join("out");
    let options = ScoreDatasetOptions {
        out: Some(out.clone()),
        ..Default::default()
    };
    let scored = score_dataset(&data, &estimates, &options).unwrap_or_else(|e| panic!("{e}"));
    let m = &scored.record.metrics;
    assert_eq!(m.frames_scored, Some(2));
    assert_eq!(m.lost_frames, Some(2));
    assert!(
        m.keypoint_err_mm_mean.unwrap_or(1.0) < 1e-6,
        "{:?}",
        m.keypoint_err_mm_mean
    );
    assert!(m.joint_err_deg_mean.unwrap_or(1.0) < 1e-9);
    assert!(
        m.ms_per_frame_median.is_none(),
        "not every frame has a time"
    );
    assert!(
        scored
            .record
            .protocol
            .labels
            .iter()
            .any(|l| l.contains("bring your own"))
    );
    assert!(out.join("results.json").exists() && out.join("report.html").exists());
    // mistakes name the frame and the fix
    let bad = serde_json::json!({"format": "artrack-estimates/1", "tracker": "mine", "frames": [
        {"frame": 0, "state": [0.0, 1.0]}]});
    std::fs::write(&estimates, bad.to_string()).unwrap_or_default();
    let e = score_dataset(&data, &estimates, &ScoreDatasetOptions::default())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("frame 0") && e.contains("values"), "{e}");
    let twice = serde_json::json!({"format": "artrack-estimates/1", "tracker": "mine", "frames": [{"frame": 1}, {"frame": 1}]});
    std::fs::write(&estimates, twice.to_string()).unwrap_or_default();
    let e = score_dataset(&data, &estimates, &ScoreDatasetOptions::default())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("twice"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}
