//! BOP19 results scored per link: the true link poses score zero, a known shift scores its
//! length, a missing estimate is a miss.

use crate::fixtures::temp_dir;
use harness::bop_score::{bop19_csv, truth_as_bop_rows};
use harness::score_bop_csv;
use nalgebra::Vector3;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A `--bop-links` dataset of three frames of the 3D-mouse hand.
fn links_dataset(dir: &Path) -> PathBuf {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/mouse_hand_3d_mouse.toml");
    let scenario = scene::Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let scenario = scenario.with_frames(3).unwrap_or_else(|e| panic!("{e}"));
    let rendered = scene::render_sequence(&scenario, &scene::RenderSettings::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let data = dir.join("dataset");
    let options = scene::DatasetOptions {
        bop_links: true,
        ..Default::default()
    };
    scene::write_dataset_with(&data, &scenario, &rendered, &options)
        .unwrap_or_else(|e| panic!("{e}"));
    data
}

fn write(path: &Path, text: &str) -> PathBuf {
    std::fs::write(path, text).unwrap_or_else(|e| panic!("{e}"));
    path.to_path_buf()
}

#[test]
fn true_link_poses_score_zero_and_a_shift_scores_its_length() {
    let tmp = temp_dir("bop-score");
    let data = links_dataset(tmp.path());
    let truth = truth_as_bop_rows(&data).unwrap_or_else(|e| panic!("{e}"));
    let links = truth
        .iter()
        .filter(|r| (100..1000).contains(&r.obj_id))
        .count();
    assert!(links > 0, "the dataset has link objects");
    let csv = write(&tmp.path().join("truth.csv"), &bop19_csv(&truth));
    let score = score_bop_csv(&data, &csv, 1 << 30).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((score.rows, score.rows_ignored), (truth.len(), 0));
    assert!(score.objects.iter().any(|o| o.name.starts_with("link ")));
    for o in &score.objects {
        assert_eq!(o.estimated, o.targets, "{}", o.name);
        for e in [o.add_mm_mean, o.mssd_mm_mean, o.mspd_px_mean] {
            assert!(e.is_some_and(|e| e < 1e-6), "{}: {e:?}", o.name);
        }
        assert_eq!(
            (o.add_recall, o.mssd_ar, o.mspd_ar),
            (1.0, 1.0, 1.0),
            "{}",
            o.name
        );
    }

    // every estimate 3 mm right and 4 mm down in the camera: ADD 5 mm; MSSD 5 mm for
    // objects without symmetries (at most 5 with them); the recalls follow the diameters
    let shift = Vector3::new(3.0, 4.0, 0.0);
    let mut shifted = truth.clone();
    for r in &mut shifted {
        r.pose.t += shift;
    }
    let csv = write(&tmp.path().join("shifted.csv"), &bop19_csv(&shifted));
    let score = score_bop_csv(&data, &csv, 1 << 30).unwrap_or_else(|e| panic!("{e}"));
    let infos: Value = serde_json::from_slice(
        &std::fs::read(data.join("models/models_info.json")).unwrap_or_default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    for o in &score.objects {
        let info = &infos[o.obj_id.to_string()];
        let symmetric = info.get("symmetries_discrete").is_some()
            || info.get("symmetries_continuous").is_some();
        let add = o.add_mm_mean.unwrap_or(f64::NAN);
        let mssd = o.mssd_mm_mean.unwrap_or(f64::NAN);
        assert!((add - 5.0).abs() < 1e-6, "{}: ADD {add}", o.name);
        assert!(mssd <= 5.0 + 1e-6, "{}: MSSD {mssd}", o.name);
        let d = info["diameter"].as_f64().unwrap_or(f64::NAN);
        assert_eq!(
            o.add_recall,
            if 5.0 < 0.1 * d { 1.0 } else { 0.0 },
            "{}",
            o.name
        );
        if !symmetric {
            assert!((mssd - 5.0).abs() < 1e-6, "{}: MSSD {mssd}", o.name);
            let passed = (1..=10).filter(|&k| 5.0 < k as f64 * 0.05 * d).count();
            assert!(
                (o.mssd_ar - passed as f64 / 10.0).abs() < 1e-12,
                "{}",
                o.name
            );
        }
        assert!(o.mspd_px_mean.is_some_and(|e| e > 0.0), "{}", o.name);
    }

    // one link left out in frame 1 and a row for an object that is no target
    let gone = truth
        .iter()
        .find(|r| r.im_id == 1 && (100..1000).contains(&r.obj_id))
        .map(|r| r.obj_id)
        .unwrap_or_default();
    let mut partial: Vec<_> = truth
        .iter()
        .filter(|r| !(r.im_id == 1 && r.obj_id == gone))
        .cloned()
        .collect();
    let mut stray = truth[0].clone();
    stray.obj_id = 999;
    partial.push(stray);
    let csv = write(&tmp.path().join("partial.csv"), &bop19_csv(&partial));
    let score = score_bop_csv(&data, &csv, 1 << 30).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(score.rows_ignored, 1);
    let o = score
        .objects
        .iter()
        .find(|o| o.obj_id == gone)
        .unwrap_or_else(|| panic!("obj {gone} scored"));
    assert_eq!(o.estimated + 1, o.targets);
    let expected = (o.targets - 1) as f64 / o.targets as f64;
    assert!((o.mssd_ar - expected).abs() < 1e-12 && (o.add_recall - expected).abs() < 1e-12);
}

#[test]
fn datasets_without_bop_files_and_bad_rows_are_refused_with_the_file() {
    let tmp = temp_dir("bop-refused");
    let data = links_dataset(tmp.path());
    let bad = write(
        &tmp.path().join("bad.csv"),
        "scene_id,im_id,obj_id,score,R,t,time\n0,0,101,1,1 0 0 0 1 0 0 0 1,0 0,1\n",
    );
    let e = score_bop_csv(&data, &bad, 1 << 30)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("bad.csv") && e.contains("line 2") && e.contains("t has 2 numbers"),
        "{e}"
    );
    std::fs::remove_file(data.join("test_targets_bop19.json")).unwrap_or_else(|e| panic!("{e}"));
    let good = write(
        &tmp.path().join("good.csv"),
        "scene_id,im_id,obj_id,score,R,t,time\n",
    );
    let e = score_bop_csv(&data, &good, 1 << 30)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("test_targets_bop19.json") && e.contains("--bop-links"),
        "{e}"
    );
}
