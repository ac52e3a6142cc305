//! The runner: failures recorded while other runs go on, independence of the thread count and
//! of the streaming window, resume.

use crate::fixtures::*;
use eval::results::RunStatus;
use harness::{RunOptions, run_suite_with};

const SUITE: &str = "[[scenario]]\npath = \"a.toml\"\n[[scenario]]\npath = \"b.toml\"\n";

fn options(out: &std::path::Path, threads: usize) -> RunOptions {
    let mut o = RunOptions::new("/nonexistent/test-suite.toml", out);
    o.threads = Some(threads);
    o
}

#[test]
fn failures_are_recorded_and_the_other_runs_go_on() {
    let out_dir = temp_dir("failures");
    let out = out_dir.path();
    let source = SyntheticSource::new(&[("a", 8), ("b", 6)]);
    let registry = registry(&[
        ("noisy", Behaviour::Noisy),
        ("panicky", Behaviour::PanicAt(2)),
        ("nan", Behaviour::NanAt(1)),
        ("error", Behaviour::ErrorAt(3)),
        ("detector_user", Behaviour::UsesDetector),
    ]);
    let outcome = run_suite_with(&suite(SUITE), &registry, &source, &options(out, 2))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(outcome.runs_executed, 2 * 7);
    assert_eq!(outcome.runs_failed, 2 * 3);
    let reason = |tracker: &str| {
        outcome
            .results
            .runs
            .iter()
            .find(|r| r.scenario == "a" && r.tracker == tracker)
            .map(|r| (r.status, r.reason.clone().unwrap_or_default(), r.frames))
    };
    let (status, why, frames) = reason("panicky").unwrap_or_else(|| panic!("no run"));
    assert_eq!(status, RunStatus::Failed);
    assert!(
        why.contains("panicked at frame 2") && why.contains("gave up"),
        "{why}"
    );
    assert_eq!(frames, 2);
    let (_, why, _) = reason("nan").unwrap_or_else(|| panic!("no run"));
    assert!(
        why.contains("NaN") && why.contains("frame 1") && why.contains("lwr_a3_joint"),
        "{why}"
    );
    let (_, why, _) = reason("error").unwrap_or_else(|| panic!("no run"));
    assert!(
        why.contains("error at frame 3") && why.contains("lost it"),
        "{why}"
    );
    for ok in ["oracle", "frozen", "noisy", "detector_user"] {
        let (status, why, frames) = reason(ok).unwrap_or_else(|| panic!("no run"));
        assert_eq!((status, frames), (RunStatus::Ok, 8), "{ok}: {why}");
    }
    // labels: references, ground-truth start, detector
    let protocol = |tracker: &str| {
        outcome
            .results
            .runs
            .iter()
            .find(|r| r.tracker == tracker)
            .map(|r| r.protocol.clone())
            .unwrap_or_default()
    };
    assert!(protocol("oracle").reference && protocol("frozen").reference);
    assert!(
        protocol("frozen")
            .labels
            .iter()
            .any(|l| l == "initialised from ground truth")
    );
    assert!(
        protocol("detector_user")
            .labels
            .iter()
            .any(|l| l.contains("simulated detector (not a CNN)"))
    );
    assert!(
        !protocol("noisy")
            .labels
            .iter()
            .any(|l| l.contains("detector"))
    );
    // every file of the results directory
    let on_disk = eval::read_results(&out.join("results.json")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(on_disk.runs.len(), 14);
    for f in [
        "frames.csv",
        "report.md",
        "report.html",
        "figures/runtime.svg",
        "overlays/000.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap_or_default();
    assert!(html.contains("panicked at frame 2") && html.contains("oracle (reference)"));
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn results_do_not_depend_on_the_thread_count_or_the_window() {
    let source = SyntheticSource::new(&[("a", 7), ("b", 5), ("c", 4)]);
    let registry = registry(&[
        ("noisy", Behaviour::Noisy),
        ("panicky", Behaviour::PanicAt(3)),
    ]);
    let suite = suite("seeds = 2\n[[scenario]]\npath = \"a\"\n");
    let run = |threads: usize, window: usize| {
        let out_dir = temp_dir(&format!("threads{threads}-window{window}"));
        let out = out_dir.path();
        let mut o = options(out, threads);
        o.window_frames = Some(window);
        let outcome =
            run_suite_with(&suite, &registry, &source, &o).unwrap_or_else(|e| panic!("{e}"));
        let csv = std::fs::read_to_string(out.join("frames.csv"))
            .unwrap_or_else(|e| panic!("frames.csv: {e}"));
        let _ = std::fs::remove_dir_all(out);
        let csv = without_timing_columns(&csv);
        let runs: Vec<eval::RunRecord> = outcome
            .results
            .runs
            .into_iter()
            .map(without_timings)
            .collect();
        (runs, csv)
    };
    // one frame at a time, windows that cut the panic's frame off from frame 0, the whole
    let (runs1, csv1) = run(1, 1);
    let (runs2, csv2) = run(2, 3);
    let (runs3, csv3) = run(2, 100);
    assert_eq!(runs1.len(), 3 * 2 * 4);
    assert_eq!(runs1, runs2);
    assert_eq!(runs1, runs3);
    assert_eq!(csv1, csv3);
    // a header plus one line per frame of every run that got past its first frame
    assert!(csv1.len() > 3 * 2 * 4, "{} CSV lines", csv1.len());
    assert_eq!(csv1, csv2);
    // and the seeds differ from each other
    let palm = |seed: u64| {
        runs1
            .iter()
            .find(|r| r.tracker == "noisy" && r.seed == seed)
            .and_then(|r| r.metrics.palm_err_cm_mean)
    };
    assert_ne!(palm(0), palm(1));
}

#[test]
fn resume_completes_an_interrupted_suite() {
    let out_dir = temp_dir("resume");
    let out = out_dir.path();
    let source = SyntheticSource::new(&[("a", 5), ("b", 5)]);
    let registry = registry(&[("noisy", Behaviour::Noisy)]);
    let suite = suite(SUITE);
    // "interrupted": only the oracle ran
    let mut first = options(out, 2);
    first.trackers = Some(vec!["oracle".into()]);
    let partial =
        run_suite_with(&suite, &registry, &source, &first).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(partial.results.runs.len(), 2);
    let mut resume = options(out, 2);
    resume.resume = true;
    let done =
        run_suite_with(&suite, &registry, &source, &resume).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(done.runs_resumed, 2);
    assert_eq!(done.runs_executed, 4);
    assert_eq!(done.results.runs.len(), 6);
    // the resumed oracle runs are the recorded ones, untouched
    for r in &partial.results.runs {
        assert_eq!(done.results.run(&r.key()), Some(r));
    }
    // resuming a complete suite runs nothing
    let again =
        run_suite_with(&suite, &registry, &source, &resume).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((again.runs_executed, again.runs_resumed), (0, 6));
    // runs of another frame count are run again, not mixed in
    let mut shorter = resume.clone();
    shorter.frames = Some(3);
    let short_source = SyntheticSource::new(&[("a", 3), ("b", 3)]);
    let redone = run_suite_with(&suite, &registry, &short_source, &shorter)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((redone.runs_executed, redone.runs_resumed), (6, 0));
    assert!(redone.results.runs.iter().all(|r| r.frames == 3));
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn divergence_and_unknown_trackers() {
    let out_dir = temp_dir("divergence");
    let out = out_dir.path();
    let source = SyntheticSource::new(&[("a", 4)]);
    let registry = registry(&[("noisy", Behaviour::Noisy)]);
    let strict = suite("[runner]\ndivergence_m = 0.05\n[[scenario]]\npath = \"a\"\n");
    let noisy_run = |source: &SyntheticSource| {
        let outcome = run_suite_with(&strict, &registry, source, &options(out, 1))
            .unwrap_or_else(|e| panic!("{e}"));
        let run = outcome.results.runs.iter().find(|r| r.tracker == "noisy");
        run.map(|r| (r.status, r.reason.clone().unwrap_or_default()))
            .unwrap_or_else(|| panic!("no run"))
    };
    let (status, reason) = noisy_run(&source);
    assert_eq!(status, RunStatus::Failed);
    assert!(reason.contains("diverged at frame 0: link"), "{reason}");
    // without a palm link the mean keypoint is checked
    let mut palmless = SyntheticSource::new(&[("a", 4)]);
    palmless.without_palm = true;
    let (status, reason) = noisy_run(&palmless);
    assert_eq!(status, RunStatus::Failed);
    assert!(
        reason.contains("diverged at frame 0: the mean keypoint"),
        "{reason}"
    );
    let mut bad = options(out, 1);
    bad.trackers = Some(vec!["nope".into()]);
    let e = run_suite_with(&strict, &registry, &source, &bad)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("nope") && e.contains("oracle, frozen, noisy"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn suites_that_would_silently_change_the_benchmark_are_refused() {
    let out_dir = temp_dir("refused");
    let results = out_dir.path().join("results");
    let out = results.as_path();
    let registry = registry(&[("noisy", Behaviour::Noisy)]);
    // a typo in a scenario's own tracker list
    let mut source = SyntheticSource::new(&[("a", 3), ("b", 3)]);
    source.infos[1].trackers = Some(vec!["noisy".to_string(), "noisey".to_string()]);
    match run_suite_with(&suite(SUITE), &registry, &source, &options(out, 1)) {
        Err(harness::HarnessError::SuiteInvalid { field, value, .. }) => {
            assert_eq!(
                (field.as_str(), value.as_str()),
                ("trackers of scenario `b`", "noisey")
            );
        }
        other => panic!("{:?}", other.map(|o| o.runs_executed)),
    }
    // two scenarios of the same name would overwrite each other's results
    let twice = SyntheticSource::new(&[("a", 3), ("a", 4)]);
    match run_suite_with(&suite(SUITE), &registry, &twice, &options(out, 1)) {
        Err(harness::HarnessError::SuiteInvalid { field, value, .. }) => {
            assert_eq!((field.as_str(), value.as_str()), ("scenario.name", "a"));
        }
        other => panic!("{:?}", other.map(|o| o.runs_executed)),
    }
    assert!(!out.exists(), "nothing is written for a refused suite");
}

#[test]
fn a_body_link_the_model_lacks_is_refused() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let text = "[[scenario]]\npath = \"mouse_hand_3d_mouse.toml\"\n\
                [bodies.mouse_hand]\npalm_link = \"palmm\"\n";
    let suite = harness::Suite::parse(text, &root.join("test-suite.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    match harness::SceneSource::load(&suite, None, Some(2)) {
        Err(harness::HarnessError::SuiteInvalid {
            field, value, fix, ..
        }) => {
            assert_eq!(
                (field.as_str(), value.as_str()),
                ("bodies.mouse_hand.palm_link", "palmm")
            );
            assert!(fix.contains("palm"), "{fix}");
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("a missing palm link was accepted"),
    }
}

#[test]
fn the_real_pipeline_gives_the_same_results_at_any_thread_count_and_window() {
    // scene rendering, sensor noise, the simulated detector and every published tracker
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let text = "frames = 3\noverlays = false\n\
                [[scenario]]\npath = \"mouse_hand_3d_mouse.toml\"\n\
                [[scenario]]\npath = \"kuka_grasp_box.toml\"\n";
    let suite = harness::Suite::parse(text, &root.join("determinism-suite.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let source = harness::SceneSource::load(&suite, None, None).unwrap_or_else(|e| panic!("{e}"));
    let registry = harness::Registry::standard(suite.detector.keypoints.pixel_sigma_px)
        .unwrap_or_else(|e| panic!("{e}"));
    let run = |threads: usize, window: Option<usize>| {
        let out_dir = temp_dir(&format!("real-threads{threads}-{window:?}"));
        let out = out_dir.path();
        let mut o = options(out, threads);
        o.progress = None;
        o.window_frames = window;
        let outcome =
            run_suite_with(&suite, &registry, &source, &o).unwrap_or_else(|e| panic!("{e}"));
        let _ = std::fs::remove_dir_all(out);
        outcome
            .results
            .runs
            .into_iter()
            .map(without_timings)
            .collect::<Vec<_>>()
    };
    // frame by frame on one thread; windows of 2 (the last one short) and the default on two
    let (one, two, default) = (run(1, Some(1)), run(2, Some(2)), run(2, None));
    let trackers = |runs: &[eval::RunRecord]| {
        let mut ids: Vec<String> = runs.iter().map(|r| r.tracker.clone()).collect();
        ids.sort();
        ids.dedup();
        ids
    };
    assert!(
        ["digiteyes", "coarse_to_fine", "coarse_to_fine_kp"]
            .iter()
            .all(|t| trackers(&one).iter().any(|id| id == t)),
        "{:?}",
        trackers(&one)
    );
    assert!(one.iter().all(|r| r.status == RunStatus::Ok), "{one:?}");
    assert_eq!(one, two);
    assert_eq!(one, default);
}

#[test]
fn a_suites_own_variants_image_sizes_and_sweeps_run_and_reach_the_report() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let text = "frames = 3\noverlays = false\n\
                trackers = [\"digiteyes\", \"digiteyes_it1\", \"digiteyes_it2\", \"frozen\"]\n\
                [[variant]]\nid = \"digiteyes_it1\"\nof = \"digiteyes\"\nparams = { iterations = 1 }\n\
                [[variant]]\nid = \"digiteyes_it2\"\nof = \"digiteyes\"\nparams = { iterations = 2 }\n\
                scenarios = [\"mouse_small\"]\n\
                [[sweep]]\nname = \"its\"\nparameter = \"iterations\"\nvalues = [1, 4]\n\
                trackers = [\"digiteyes_it1\", \"digiteyes\"]\n\
                [[sweep]]\nname = \"size\"\nparameter = \"image_width_px\"\nvalues = [160, 640]\n\
                scenarios = [\"mouse_small\", \"mouse_hand_3d_mouse\"]\n\
                [[scenario]]\npath = \"mouse_hand_3d_mouse.toml\"\n\
                [[scenario]]\npath = \"mouse_hand_3d_mouse.toml\"\nname = \"mouse_small\"\n\
                resolution = [160, 120]\n";
    let suite = harness::Suite::parse(text, &root.join("scaling-test-suite.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let source = harness::SceneSource::load(&suite, None, None).unwrap_or_else(|e| panic!("{e}"));
    let registry = harness::Registry::for_suite(&suite).unwrap_or_else(|e| panic!("{e}"));
    let out_dir = temp_dir("scaling");
    let mut o = options(out_dir.path(), 2);
    o.progress = None;
    let outcome = run_suite_with(&suite, &registry, &source, &o).unwrap_or_else(|e| panic!("{e}"));
    let runs = &outcome.results.runs;
    // digiteyes, digiteyes_it1 and frozen on both scenarios, digiteyes_it2 on its one
    assert_eq!(runs.len(), 7, "{runs:?}");
    assert!(
        runs.iter()
            .filter(|r| r.tracker == "digiteyes_it2")
            .all(|r| r.scenario == "mouse_small")
    );
    assert!(runs.iter().all(|r| r.status == RunStatus::Ok), "{runs:?}");
    let it1 = runs.iter().find(|r| r.tracker == "digiteyes_it1");
    assert!(
        it1.is_some_and(|r| r.protocol.parameters["iterations"] == 1),
        "{it1:?}"
    );
    let sizes: Vec<(String, usize, Vec<[u32; 2]>)> = outcome
        .results
        .scenarios
        .iter()
        .map(|s| (s.name.clone(), s.dof, s.image_sizes.clone()))
        .collect();
    assert_eq!(
        sizes,
        vec![
            (
                "mouse_hand_3d_mouse".to_string(),
                sizes[0].1,
                vec![[640, 480]]
            ),
            ("mouse_small".to_string(), sizes[0].1, vec![[160, 120]]),
        ]
    );
    assert!(sizes[0].1 > 0);
    let report = std::fs::read_to_string(out_dir.path().join("report.md")).unwrap_or_default();
    for needle in [
        "## Scaling",
        "its: against iterations",
        "size: against image_width_px",
        "figures/sweep_its_cost.svg",
        "figures/sweep_size.svg",
        // digiteyes_it2 ran on one member of the size sweep: a point, not a curve
        "Left out, a single member each: digiteyes_it2.",
    ] {
        assert!(report.contains(needle), "{needle} missing from\n{report}");
    }
    // one body: no DOF curve, and the report says nothing about one
    assert!(!report.contains("degrees of freedom"), "{report}");
    // a variant restricted to a scenario the suite does not have is refused
    let typo = text.replace(
        "scenarios = [\"mouse_small\"]",
        "scenarios = [\"mouse_smal\"]",
    );
    let suite = harness::Suite::parse(&typo, &root.join("scaling-test-suite.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let e = harness::SceneSource::load(&suite, None, None)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("variant[1].scenarios") && e.contains("mouse_smal"),
        "{e}"
    );
}

#[test]
fn a_suites_own_variants_are_validated_and_named_in_errors() {
    let parse = |text: &str| {
        harness::Suite::parse(
            &format!("{text}\n[[scenario]]\npath = \"a.toml\"\n"),
            std::path::Path::new("s.toml"),
        )
        .unwrap_or_else(|e| panic!("{e}"))
    };
    let cases = [
        ("[[variant]]\nid = \"x\"\nof = \"nope\"", "variant[0].of"),
        ("[[variant]]\nid = \"x\"\nof = \"oracle\"", "not a tracker"),
        (
            "[[variant]]\nid = \"x\"\nof = \"digiteyes\"\nparams = { iterationz = 1 }",
            "iterationz",
        ),
        (
            "[[variant]]\nid = \"digiteyes\"\nof = \"digiteyes\"",
            "registered already",
        ),
        (
            "[[variant]]\nid = \"Bad Id\"\nof = \"digiteyes\"",
            "lower-case",
        ),
    ];
    for (text, needle) in cases {
        let e = harness::Registry::for_suite(&parse(text))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains(needle), "{text}: {e}");
    }
    // a tracker sweep naming no registered tracker is refused before anything runs
    let out_dir = temp_dir("sweep-refused");
    let source = SyntheticSource::new(&[("a", 3)]);
    let registry = registry(&[("noisy", Behaviour::Noisy)]);
    let bad = suite(
        "[[sweep]]\nname = \"s\"\nparameter = \"p\"\nvalues = [1, 2]\ntrackers = [\"noisy\", \"nosy\"]\n[[scenario]]\npath = \"a\"\n",
    );
    let e = run_suite_with(&bad, &registry, &source, &options(out_dir.path(), 1))
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("sweep[0].trackers") && e.contains("nosy"), "{e}");
}
