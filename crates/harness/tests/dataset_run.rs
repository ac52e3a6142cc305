//! `run --dataset`: a scenario written as a dataset and read back feeds trackers and the
//! scorer what the scenario run directly does, and scores the same.

use crate::fixtures::temp_dir;
use harness::{DatasetSource, Registry, RunOptions, SceneSource, SequenceSource, Suite};
use std::path::{Path, PathBuf};
use track_api::{Detections, Inputs};

const SCENARIO: &str = "kuka_grasp_behind_occluder.toml";
const FRAMES: usize = 4;

/// A suite of the one scenario, cut to [`FRAMES`], with `trackers`.
fn suite_file(dir: &Path, trackers: &[&str]) -> PathBuf {
    let scenario = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(SCENARIO);
    let list: Vec<String> = trackers.iter().map(|t| format!("\"{t}\"")).collect();
    let text = format!(
        "name = \"dataset-run\"\ntrackers = [{}]\nframes = {FRAMES}\noverlays = false\n[bodies.kuka_lwr4_sdh2]\npalm_link = \"sdh2_palm_link\"\nforearm_link = \"lwr_arm_5_link\"\n[[scenario]]\npath = \"{}\"\n",
        list.join(", "),
        scenario.display()
    );
    let path = dir.join("suite.toml");
    std::fs::write(&path, text).unwrap_or_else(|e| panic!("{e}"));
    path
}

/// The suite's scenario written as a dataset in `dir/dataset`, as `artrack generate` does.
fn write_dataset(suite: &Suite, dir: &Path) -> PathBuf {
    let source = SceneSource::load(suite, None, None).unwrap_or_else(|e| panic!("{e}"));
    let scenario = &source.loaded()[0];
    let rendered = scene::render_sequence(scenario, &scene::RenderSettings::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let data = dir.join("dataset");
    scene::write_dataset(&data, scenario, &rendered).unwrap_or_else(|e| panic!("{e}"));
    data
}

/// Depth on disk is in whole millimetres: readings may differ by half a millimetre.
const DEPTH_STEP_M: f64 = 5e-4 + 1e-6;

/// The detector saw the same occlusions and distractors: the same detections, pixels and
/// scores exactly, the depth read at each pixel within the millimetre rounding.
fn same_detections(a: Option<&Detections>, b: Option<&Detections>, frame: usize) {
    let (Some(a), Some(b)) = (a, b) else {
        panic!("frame {frame}: both sources run the detector");
    };
    assert_eq!(a.detector, b.detector);
    assert_eq!(
        a.joint_distributions, b.joint_distributions,
        "frame {frame}"
    );
    assert_eq!(a.keypoints.len(), b.keypoints.len());
    for (ca, cb) in a.keypoints.iter().zip(&b.keypoints) {
        assert_eq!(ca.len(), cb.len(), "frame {frame}: detections per camera");
        for (ka, kb) in ca.iter().zip(cb) {
            assert_eq!(
                (ka.keypoint, ka.pixel, ka.score),
                (kb.keypoint, kb.pixel, kb.score),
                "frame {frame}"
            );
            match (ka.depth_m, kb.depth_m) {
                (Some(x), Some(y)) => {
                    assert!((x - y).abs() <= DEPTH_STEP_M, "frame {frame}: {x} vs {y}")
                }
                (x, y) => assert_eq!(x.is_some(), y.is_some(), "frame {frame}"),
            }
        }
    }
}

#[test]
fn a_dataset_feeds_trackers_and_the_scorer_what_its_scenario_does() {
    let tmp = temp_dir("dataset-source");
    let suite = Suite::load(&suite_file(tmp.path(), &["frozen"])).unwrap_or_else(|e| panic!("{e}"));
    let data = write_dataset(&suite, tmp.path());
    let scene = SceneSource::load(&suite, None, None).unwrap_or_else(|e| panic!("{e}"));
    let dataset = DatasetSource::load(&data, &suite).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.scenarios(), dataset.scenarios());
    let seed = scene.scenarios()[0].base_seed;
    let direct = scene.render(0, seed).unwrap_or_else(|e| panic!("{e}"));
    let read = dataset.render(0, seed).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(read.frames(), FRAMES);
    let mut occluded = 0;
    for (a, b) in direct.observations.iter().zip(&read.observations) {
        assert_eq!(a.time_s, b.time_s);
        same_detections(a.detections.as_deref(), b.detections.as_deref(), a.frame);
        occluded += direct.truth().frames[a.frame]
            .keypoints_px
            .iter()
            .flatten()
            .filter(|k| !k.visible)
            .count();
        for (va, vb) in a.views.iter().zip(&b.views) {
            assert_eq!(va.colour, vb.colour, "colour is stored losslessly");
            let (da, db) = match (&va.depth, &vb.depth) {
                (Some(a), Some(b)) => (a.as_slice(), b.as_slice()),
                _ => panic!("both sources have depth"),
            };
            for (x, y) in da.iter().zip(db) {
                // depth on disk is in whole millimetres; 0 (no return) stays 0
                let (x, y) = (f64::from(*x), f64::from(*y));
                assert!(
                    (x - y).abs() <= DEPTH_STEP_M || (!x.is_finite() && y == 0.0),
                    "{x} vs {y}"
                );
            }
        }
    }
    assert!(
        occluded > 0,
        "the occluder hides some keypoints, so the masks are exercised"
    );
    let (ta, tb) = (direct.truth(), read.truth());
    for (fa, fb) in ta.frames.iter().zip(&tb.frames) {
        assert_eq!(fa.state, fb.state);
        for (pa, pb) in fa.keypoints_world.iter().zip(&fb.keypoints_world) {
            assert!((pa - pb).norm() < 1e-9);
        }
        assert!((fa.body_occluded_fraction - fb.body_occluded_fraction).abs() < 1e-9);
    }
    assert_eq!(ta.palm_link, tb.palm_link);
    // another seed than the dataset's is refused, naming the file and the fix
    let wrong = dataset
        .render(0, seed + 1)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        wrong.contains("dataset_artrack.json") && wrong.contains("generate another"),
        "{wrong}"
    );
}

/// Accuracy metrics compared between the two runs (timings are not).
const ACCURACY: [&str; 7] = [
    "joint_err_deg_mean",
    "keypoint_err_mm_mean",
    "palm_err_cm_mean",
    "base_translation_err_mm_mean",
    "reproj_err_px_mean",
    "frames_scored",
    "lost_frames",
];

/// Relative difference allowed between the two runs of a tracker that reads depth (measured:
/// coarse_to_fine_kp 3.776 vs 3.768 deg joint error, 0.2 %, on this scenario).
const DEPTH_TRACKER_REL: f64 = 0.02;

#[test]
fn run_dataset_gives_the_accuracy_of_the_scenario_run_directly() {
    let tmp = temp_dir("dataset-run");
    // frozen and the oracle read no image; coarse_to_fine reads depth and the detector
    let trackers = ["frozen", "oracle", "coarse_to_fine_kp"];
    let suite_path = suite_file(tmp.path(), &trackers);
    let suite = Suite::load(&suite_path).unwrap_or_else(|e| panic!("{e}"));
    let data = write_dataset(&suite, tmp.path());
    let options = |out: &str| RunOptions {
        threads: Some(1),
        ..RunOptions::new(&suite_path, tmp.path().join(out))
    };
    let direct = harness::run_suite(&options("direct")).unwrap_or_else(|e| panic!("{e}"));
    let read = harness::run_dataset(&data, &options("read")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(direct.results.runs.len(), trackers.len());
    assert_eq!(read.results.runs.len(), trackers.len());
    let registry = Registry::standard(suite.detector.keypoints.pixel_sigma_px)
        .unwrap_or_else(|e| panic!("{e}"));
    for a in &direct.results.runs {
        let b = read
            .results
            .runs
            .iter()
            .find(|b| b.tracker == a.tracker)
            .unwrap_or_else(|| panic!("{} missing from the dataset run", a.tracker));
        assert_eq!(
            (&a.scenario, a.seed, &a.status),
            (&b.scenario, b.seed, &b.status)
        );
        let (ma, mb) = (
            serde_json::to_value(&a.metrics).unwrap_or_default(),
            serde_json::to_value(&b.metrics).unwrap_or_default(),
        );
        // a tracker that reads depth sees it rounded to millimetres from the dataset
        let reads_depth = registry
            .get(&a.tracker)
            .is_some_and(|e| e.inputs().contains(Inputs::DEPTH));
        let tolerance = if reads_depth {
            DEPTH_TRACKER_REL
        } else {
            1e-12
        };
        for key in ACCURACY {
            let (x, y) = (ma[key].as_f64(), mb[key].as_f64());
            match (x, y) {
                (Some(x), Some(y)) => assert!(
                    (x - y).abs() <= tolerance * x.abs().max(1.0),
                    "{} {key}: direct {x}, from the dataset {y}",
                    a.tracker
                ),
                (x, y) => assert_eq!(x.is_some(), y.is_some(), "{} {key}", a.tracker),
            }
        }
    }
}
