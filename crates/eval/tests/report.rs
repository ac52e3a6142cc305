//! Reports: both documents from the same results, self-contained HTML, protocol labels.

use crate::results::{frames, run, temp_dir};
use eval::results::RunStatus;
use eval::{Overlay, ReportInput, ResultsStore, build_report, write_report};

#[test]
fn reports_label_protocols_and_embed_everything() {
    let dir_dir = temp_dir("report");
    let dir = dir_dir.path();
    let mut store = ResultsStore::create(dir, "default").unwrap_or_else(|e| panic!("{e}"));
    let mut gt_init = run("grasp", "digiteyes", 0, 1.2);
    gt_init.protocol.labels = vec!["initialised from ground truth".into()];
    let mut failed = run("grasp", "broken", 0, 0.0);
    failed.status = RunStatus::Failed;
    failed.reason = Some("returned NaN at frame 2".into());
    failed.metrics = Default::default();
    for (r, f) in [
        (run("grasp", "oracle", 0, 0.1), frames(5, 0.1)),
        (gt_init, frames(5, 1.2)),
        (failed, Vec::new()),
    ] {
        store.record(r, f).unwrap_or_else(|e| panic!("{e}"));
    }
    let overlays = [Overlay {
        scenario: "grasp".into(),
        tracker: "digiteyes".into(),
        caption: "frame 0".into(),
        png: vec![0x89, b'P', b'N', b'G'],
    }];
    let notes = ["2 threads".to_string()];
    let report = build_report(&ReportInput {
        results: store.results(),
        frames: store.all_frames(),
        overlays: &overlays,
        notes: &notes,
    });
    for doc in [&report.markdown, &report.html] {
        assert!(
            doc.contains("oracle (reference)"),
            "reference label missing"
        );
        assert!(doc.contains("digiteyes (GT init)"), "GT init label missing");
        assert!(doc.contains("returned NaN at frame 2"));
        assert!(doc.contains("2 threads"));
    }
    // self-contained: inline SVG, data URIs, nothing fetched
    assert!(report.html.contains("<svg") && report.html.contains("data:image/png;base64,iVBORw=="));
    assert!(
        !report.html.contains("src=\"http")
            && !report.html.contains("<link")
            && !report.html.contains("<script")
    );
    assert!(report.markdown.contains("| scenario | tracker |"));
    assert!(
        report
            .markdown
            .contains("](figures/grasp_error_over_time.svg)")
    );
    let written = write_report(dir, &report).unwrap_or_else(|e| panic!("{e}"));
    assert!(written.iter().any(|p| p.ends_with("report.html")));
    assert!(dir.join("figures/runtime.svg").exists());
    assert!(dir.join("overlays/000.png").exists());
    let _ = std::fs::remove_dir_all(dir);
}
