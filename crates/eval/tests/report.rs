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

/// The report of `store`'s results, without overlays or notes.
fn report_of(store: &ResultsStore) -> eval::Report {
    build_report(&ReportInput {
        results: store.results(),
        frames: store.all_frames(),
        overlays: &[],
        notes: &[],
    })
}

/// The text of the file `name` the report writes beside itself (a figure's CSV, a table).
fn written(report: &eval::Report, name: &str) -> String {
    report
        .files
        .iter()
        .find(|(f, _)| f == name)
        .map(|(_, b)| String::from_utf8_lossy(b).to_string())
        .unwrap_or_else(|| panic!("{name} not written"))
}

/// A two-scenario sweep and one other scenario, three trackers at three seeds: tracker `good`
/// is 1 cm better than `bad` on every frame.
fn study_store(dir: &std::path::Path) -> ResultsStore {
    let mut store = ResultsStore::create(dir, "study").unwrap_or_else(|e| panic!("{e}"));
    store
        .set_sweeps(vec![eval::Sweep {
            name: "post".into(),
            parameter: "radius_m".into(),
            values: vec![0.0, 0.05],
            scenarios: vec!["post_0".into(), "post_1".into()],
            trackers: Vec::new(),
        }])
        .unwrap_or_else(|e| panic!("{e}"));
    for scenario in ["post_0", "post_1", "grasp"] {
        for seed in 1..=3u64 {
            for (tracker, palm) in [("oracle", 0.1), ("good", 1.0), ("bad", 2.0)] {
                let level = palm + seed as f64 * 0.1;
                store
                    .record(run(scenario, tracker, seed, level), frames(12, level))
                    .unwrap_or_else(|e| panic!("{e}"));
            }
        }
    }
    store
}

#[test]
fn a_study_report_opens_with_the_overview_and_draws_the_sweep_as_one_curve() {
    let tmp = temp_dir("study");
    let store = study_store(tmp.path());
    let report = report_of(&store);
    let md = &report.markdown;
    let at = |needle: &str| {
        md.find(needle)
            .unwrap_or_else(|| panic!("{needle} missing:\n{md}"))
    };
    // the overview figure comes first, then the leaderboards, then the details
    assert!(at("figures/overview.svg") < at("## Leaderboards"));
    assert!(at("## Leaderboards") < at("## Pairwise comparisons"));
    assert!(at("## Pairwise comparisons") < at("## Summary"));
    assert!(at("![figures/sweep_post.svg]") < at("## Summary"));
    // `good` ranks first among the non-reference trackers in both groups, `oracle` unranked
    assert!(md.contains("| 1 | good | 2/2 |"), "{md}");
    assert!(md.contains("| 1 | good | 1/1 |"), "{md}");
    assert!(md.contains("| ref | oracle (reference) |"), "{md}");
    // good beats bad on both sweep members, bad loses both
    assert!(
        md.contains("| good | 2/0/0 |") || md.contains("| good | 2/0/0"),
        "{md}"
    );
    // every figure has its data, every table its CSV and LaTeX
    let file = |name: &str| written(&report, name);
    let sweep_csv = file("figures/sweep_post.csv");
    assert!(sweep_csv.starts_with("series,x,y,lo,hi\n"), "{sweep_csv}");
    // good at radius 0.05: mean over 3 seeds x 12 frames of (1 + 0.1 s + f) = 1.2 + 5.5
    assert!(sweep_csv.contains("good,0.05,6.7"), "{sweep_csv}");
    let overview = file("figures/overview.csv");
    assert!(overview.lines().count() > 9, "{overview}");
    let tex = file("tables/summary.tex");
    assert!(
        tex.contains("\\toprule") && tex.contains("\\bottomrule"),
        "{tex}"
    );
    assert!(file("tables/summary.csv").starts_with("scenario,tracker,seeds ok,"));
    let detail = file("tables/pairwise_detail.csv");
    assert!(
        detail.contains(",post_1,bad,good,palm_err_cm,cm,36,3,"),
        "{detail}"
    );
    // CIs over seeds and frames: the summary's main error carries an interval
    assert!(md.contains("seeds and blocks of frames"), "{md}");
    // same input, same bytes
    let again = report_of(&store);
    assert_eq!(again, report);
}

#[test]
fn single_point_plots_are_left_out_with_a_note() {
    let tmp = temp_dir("single-point");
    let mut store = ResultsStore::create(tmp.path(), "one").unwrap_or_else(|e| panic!("{e}"));
    let mut one = run("still", "good", 1, 1.0);
    one.frames = 1;
    store
        .record(one, frames(1, 1.0))
        .unwrap_or_else(|e| panic!("{e}"));
    let report = report_of(&store);
    assert!(
        report
            .markdown
            .contains("Left out, as a single point is no curve")
            && report
                .markdown
                .contains("still: palm error over time (seed 1)"),
        "{}",
        report.markdown
    );
    assert!(
        !report
            .files
            .iter()
            .any(|(f, _)| f.contains("still_error_over_time"))
    );
}

#[test]
fn the_scaling_section_draws_cost_and_error_against_dof_and_each_sweep() {
    let tmp = temp_dir("scaling");
    let mut store = ResultsStore::create(tmp.path(), "scaling").unwrap_or_else(|e| panic!("{e}"));
    store
        .set_sweeps(vec![eval::Sweep {
            name: "iters".into(),
            parameter: "iterations".into(),
            values: vec![1.0, 4.0],
            scenarios: Vec::new(),
            trackers: vec!["gn_1".into(), "gn".into()],
        }])
        .unwrap_or_else(|e| panic!("{e}"));
    let summary = |name: &str, model: &str, dof: usize| eval::ScenarioSummary {
        name: name.into(),
        model: model.into(),
        dof,
        frames: 6,
        image_sizes: vec![[640, 480]],
    };
    store
        .set_scenarios(&[summary("arm", "kuka", 7), summary("hand", "hand27", 27)])
        .unwrap_or_else(|e| panic!("{e}"));
    for (scenario, scale) in [("arm", 1.0), ("hand", 2.0)] {
        for seed in 1..=2u64 {
            for (tracker, cost, error) in [
                ("gn_1", 1.0, 20.0),
                ("gn", 4.0, 10.0),
                ("oracle", 0.01, 1.0),
            ] {
                let mut r = run(scenario, tracker, seed, error / 10.0);
                r.metrics.keypoint_err_mm_mean = Some(error * scale);
                r.metrics.xref_cpu_median = Some(cost * scale * seed as f64);
                store
                    .record(r, frames(6, error / 10.0))
                    .unwrap_or_else(|e| panic!("{e}"));
            }
        }
    }
    let report = report_of(&store);
    let md = &report.markdown;
    for needle in [
        "## Scaling",
        "Against the body's degrees of freedom",
        "kuka (7), hand27 (27)",
        "![figures/scaling_dof_cost.svg]",
        "![figures/scaling_dof_error.svg]",
        "iters: against iterations",
        "![figures/sweep_iters.svg]",
        "![figures/sweep_iters_cost.svg]",
        "CPU per frame (x reference frame)",
    ] {
        assert!(md.contains(needle), "{needle} missing:\n{md}");
    }
    let file = |name: &str| written(&report, name);
    // cost: the median over seeds (4 x 1, 4 x 2 on the arm; twice that on the hand)
    let dof_cost = file("figures/scaling_dof_cost.csv");
    assert!(
        dof_cost.contains("gn,7,6,") && dof_cost.contains("gn,27,12,"),
        "{dof_cost}"
    );
    assert!(
        !dof_cost.contains("oracle"),
        "references carry no cost: {dof_cost}"
    );
    let dof_error = file("figures/scaling_dof_error.csv");
    assert!(
        dof_error.contains("gn_1,27,40,") && dof_error.contains("oracle,7,1,"),
        "{dof_error}"
    );
    // the tracker sweep: one line per scenario, cost band = the seeds' range
    let sweep_cost = file("figures/sweep_iters_cost.csv");
    assert!(
        sweep_cost.contains("arm,1,1.5,1,2") && sweep_cost.contains("hand,4,12,8,16"),
        "{sweep_cost}"
    );
    assert!(file("tables/scaling_dof.csv").starts_with("tracker,DOF,scenarios,"));
}
