//! A dataset read back the way the BOP toolkit's loaders read it (bop_toolkit_lib/inout.py and
//! dataset_params.py): the JSON keys and array shapes, 16-bit depth times depth_scale in
//! millimetres, masks named `{im_id:06d}_{gt_id:06d}.png`, one PLY and one models_info entry
//! per obj_id; per-link objects round-trip with scene_gt_artrack.json. The opt-in test at the
//! end runs the toolkit itself (`ARTRACK_BOP_TOOLKIT` = a checkout holding bop_toolkit_lib/).

use crate::common::{scenario, scratch};
use crate::rendering::{render, small_scene};
use serde_json::Value;
use std::path::Path;

fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn numbers(v: &Value, len: usize, what: &str) -> Vec<f64> {
    let Some(list) = v.as_array() else {
        panic!("{what}: not an array: {v}")
    };
    assert_eq!(list.len(), len, "{what}: {v}");
    list.iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("{what}: {x} is not a number"))
        })
        .collect()
}

fn ints(v: &Value, what: &str) -> Vec<i64> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what}: not an array"))
        .iter()
        .map(|x| {
            x.as_i64()
                .unwrap_or_else(|| panic!("{what}: {x} is not an integer"))
        })
        .collect()
}

/// A 4-frame, 2-camera hand scene with an occluder, written with per-link objects.
fn links_dataset() -> (scene::Scenario, tempfile::TempDir) {
    let s = scenario(&small_scene(true)).unwrap_or_else(|e| panic!("scenario: {e}"));
    let r = render(&s, 2);
    let dir = scratch("bop-links");
    let options = scene::DatasetOptions {
        bop_links: true,
        ..Default::default()
    };
    scene::write_dataset_with(dir.path(), &s, &r, &options)
        .unwrap_or_else(|e| panic!("writes: {e}"));
    (s, dir)
}

fn mask(path: &Path) -> Vec<bool> {
    let m = vision::io::read_gray8(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        m.as_slice().iter().all(|&v| v == 0 || v == 255),
        "{}: a mask is 0 or 255",
        path.display()
    );
    m.as_slice().iter().map(|&v| v > 0).collect()
}

#[test]
fn a_bop_links_dataset_has_what_the_toolkit_loaders_and_eval_scripts_read() {
    let (s, dir) = links_dataset();
    let dir = dir.path();
    let cam = json(&dir.join("camera.json"));
    for key in ["cx", "cy", "fx", "fy", "width", "height", "depth_scale"] {
        assert!(cam[key].is_number(), "camera.json lacks {key}");
    }
    let models_info = json(&dir.join("models/models_info.json"));
    let params = json(&dir.join("dataset_params.json"));
    let obj_ids = ints(&params["obj_ids"], "obj_ids");
    let links_with_shapes = s
        .model()
        .links()
        .iter()
        .filter(|l| !l.visuals.is_empty())
        .count();
    assert_eq!(obj_ids.len(), 1 + s.objects().len() + links_with_shapes);
    for id in &obj_ids {
        let info = &models_info[id.to_string()];
        assert!(
            info["diameter"].as_f64().is_some_and(|d| d > 1.0),
            "obj {id}: {info}"
        );
        for key in ["min_x", "min_y", "min_z", "size_x", "size_y", "size_z"] {
            assert!(info[key].is_number(), "obj {id} lacks {key}");
        }
        let ply = std::fs::read_to_string(dir.join(format!("models/obj_{id:06}.ply")))
            .unwrap_or_else(|e| panic!("obj {id}: {e}"));
        let count = |element: &str| {
            ply.lines()
                .find_map(|l| l.strip_prefix(&format!("element {element} ")))
                .and_then(|n| n.parse::<usize>().ok())
                .unwrap_or(0)
        };
        let body_lines = ply.lines().skip_while(|l| *l != "end_header").count() - 1;
        assert!(count("vertex") > 0 && count("face") > 0, "obj {id}");
        assert_eq!(body_lines, count("vertex") + count("face"), "obj {id}");
    }
    // the box occluder (obj 1000) has the three half turns of a box with unequal sides
    assert_eq!(
        models_info["1000"]["symmetries_discrete"]
            .as_array()
            .map(Vec::len),
        Some(3)
    );
    for scene_id in ["000000", "000001"] {
        let folder = dir.join(scene_id);
        let cameras = json(&folder.join("scene_camera.json"));
        let gt = json(&folder.join("scene_gt.json"));
        let info = json(&folder.join("scene_gt_info.json"));
        for im_id in 0..4 {
            let key = im_id.to_string();
            let c = &cameras[&key];
            numbers(&c["cam_K"], 9, "cam_K");
            numbers(&c["cam_R_w2c"], 9, "cam_R_w2c");
            numbers(&c["cam_t_w2c"], 3, "cam_t_w2c");
            let scale = c["depth_scale"].as_f64().unwrap_or(0.0);
            let depth = vision::io::read_gray16(folder.join(format!("depth/{im_id:06}.png")))
                .unwrap_or_else(|e| panic!("depth: {e}"));
            let mm: Vec<f64> = depth
                .as_slice()
                .iter()
                .map(|&d| f64::from(d) * scale)
                .collect();
            assert!(
                mm.iter().any(|&d| (200.0..2000.0).contains(&d)),
                "depth in mm"
            );
            let entries = gt[&key].as_array().cloned().unwrap_or_default();
            let infos = info[&key].as_array().cloned().unwrap_or_default();
            assert_eq!(entries.len(), obj_ids.len());
            assert_eq!(infos.len(), entries.len(), "one info per gt entry");
            for (gt_id, (e, i)) in entries.iter().zip(&infos).enumerate() {
                assert!(obj_ids.contains(&e["obj_id"].as_i64().unwrap_or(-1)));
                numbers(&e["cam_R_m2c"], 9, "cam_R_m2c");
                numbers(&e["cam_t_m2c"], 3, "cam_t_m2c");
                let full = mask(&folder.join(format!("mask/{im_id:06}_{gt_id:06}.png")));
                let visib = mask(&folder.join(format!("mask_visib/{im_id:06}_{gt_id:06}.png")));
                let n = |m: &[bool]| m.iter().filter(|&&v| v).count() as i64;
                let px = |k: &str| i[k].as_i64().unwrap_or(-1);
                assert_eq!(
                    px("px_count_visib"),
                    n(&visib),
                    "{scene_id} {im_id} {gt_id}"
                );
                assert!(
                    px("px_count_all") >= n(&full),
                    "all counts beyond the image too"
                );
                let valid = full
                    .iter()
                    .zip(&mm)
                    .filter(|(f, d)| **f && **d > 0.0)
                    .count();
                assert_eq!(px("px_count_valid"), valid as i64);
                let outside = visib.iter().zip(&full).filter(|(v, f)| **v && !**f).count();
                assert!(
                    outside * 50 <= n(&visib) as usize + 1,
                    "visible pixels lie in the full mask: {outside} outside"
                );
                let fract = i["visib_fract"].as_f64().unwrap_or(-1.0);
                assert!((0.0..=1.0).contains(&fract), "visib_fract {fract}");
                let bbox = ints(&i["bbox_visib"], "bbox_visib");
                assert_eq!(bbox.len(), 4);
                assert_eq!(bbox[0] < 0, n(&visib) == 0, "no visible pixel, no box");
                assert_eq!(ints(&i["bbox_obj"], "bbox_obj").len(), 4);
            }
        }
    }
    let targets = json(&dir.join("test_targets_bop19.json"));
    let targets = targets.as_array().cloned().unwrap_or_default();
    assert!(!targets.is_empty());
    for t in &targets {
        assert!(obj_ids.contains(&t["obj_id"].as_i64().unwrap_or(-1)), "{t}");
        assert!(t["inst_count"].as_i64().is_some_and(|n| n >= 1));
        assert!(t["scene_id"].as_i64().is_some_and(|n| n < 2));
    }
}

fn pose_rows(r: &[f64], t: &[f64]) -> nalgebra::Isometry3<f64> {
    let m = nalgebra::Matrix3::from_row_slice(r);
    nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(t[0], t[1], t[2]),
        nalgebra::UnitQuaternion::from_matrix(&m),
    )
}

#[test]
fn per_link_poses_in_scene_gt_are_the_link_poses_of_scene_gt_artrack() {
    let (s, dir) = links_dataset();
    let dir = dir.path();
    let header = json(&dir.join("dataset_artrack.json"));
    let link_ids = header["link_obj_ids"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    assert!(!link_ids.is_empty());
    let mut compared = 0;
    for scene_id in ["000000", "000001"] {
        let folder = dir.join(scene_id);
        let cameras = json(&folder.join("scene_camera.json"));
        let gt = json(&folder.join("scene_gt.json"));
        let art = json(&folder.join("scene_gt_artrack.json"));
        for im_id in 0..4 {
            let key = im_id.to_string();
            let c = &cameras[&key];
            let camera_from_world = pose_rows(
                &numbers(&c["cam_R_w2c"], 9, "R"),
                &numbers(&c["cam_t_w2c"], 3, "t"),
            );
            let entries = gt[&key].as_array().cloned().unwrap_or_default();
            assert_eq!(entries[0]["obj_id"], 1, "the whole body stays entry 0");
            assert_eq!(entries[1]["obj_id"], 1000, "then the objects");
            for link in &link_ids {
                let obj_id = link["obj_id"].as_i64().unwrap_or(-1);
                let name = link["link"].as_str().unwrap_or("");
                let i = s.model().link_id(name).unwrap_or_else(|e| panic!("{e}")).0;
                assert_eq!(obj_id, 100 + i as i64);
                let entry = entries
                    .iter()
                    .find(|e| e["obj_id"].as_i64() == Some(obj_id))
                    .unwrap_or_else(|| panic!("obj {obj_id} missing from frame {im_id}"));
                let w = &art[&key]["links"][i]["world_from_link"];
                assert_eq!(art[&key]["links"][i]["link"], name);
                let t_mm: Vec<f64> = numbers(&w["t_m"], 3, "t_m")
                    .iter()
                    .map(|v| v * 1e3)
                    .collect();
                let world_from_link = pose_rows(&numbers(&w["R"], 9, "R"), &t_mm);
                let expected = camera_from_world * world_from_link;
                let got = pose_rows(
                    &numbers(&entry["cam_R_m2c"], 9, "cam_R_m2c"),
                    &numbers(&entry["cam_t_m2c"], 3, "cam_t_m2c"),
                );
                let dt = (expected.translation.vector - got.translation.vector).norm();
                let dr = expected.rotation.angle_to(&got.rotation);
                assert!(
                    dt < 1e-6 && dr < 1e-9,
                    "{name} frame {im_id}: {dt} mm, {dr} rad"
                );
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 2 * 4 * link_ids.len());
}

#[test]
fn an_occluder_lowers_the_bodys_visible_fraction_and_not_its_full_mask() {
    let write = |occluder: bool| {
        let s = scenario(&small_scene(occluder)).unwrap_or_else(|e| panic!("{e}"));
        let dir = scratch("bop-occ");
        scene::write_dataset(dir.path(), &s, &render(&s, 2)).unwrap_or_else(|e| panic!("{e}"));
        let info = json(&dir.path().join("000000/scene_gt_info.json"));
        (0..4)
            .map(|f| {
                let body = &info[f.to_string()][0];
                (
                    body["px_count_all"].as_i64().unwrap_or(-1),
                    body["visib_fract"].as_f64().unwrap_or(-1.0),
                )
            })
            .collect::<Vec<_>>()
    };
    let (clear, hidden) = (write(false), write(true));
    for ((all_a, fract_a), (all_b, fract_b)) in clear.iter().zip(&hidden) {
        assert_eq!(all_a, all_b, "the full silhouette ignores the occluder");
        assert!(*fract_a > 0.99, "nothing hides the clear hand: {fract_a}");
        assert!(fract_b <= fract_a);
    }
    assert!(hidden.iter().any(|(_, f)| *f < 0.95), "{hidden:?}");
}

/// Runs the BOP toolkit's own loaders on a generated dataset: set `ARTRACK_BOP_TOOLKIT` to a
/// folder holding `bop_toolkit_lib/` (python3 with numpy, scipy, imageio, pypng).
#[test]
#[ignore = "needs the BOP toolkit and python3 (ARTRACK_BOP_TOOLKIT)"]
fn the_bop_toolkit_loads_a_generated_dataset() {
    let Ok(toolkit) = std::env::var("ARTRACK_BOP_TOOLKIT") else {
        panic!("set ARTRACK_BOP_TOOLKIT to a folder holding bop_toolkit_lib/");
    };
    let (_, dir) = links_dataset();
    let script = crate::common::manifest_dir().join("tests/bop_toolkit_load.py");
    let out = std::process::Command::new("python3")
        .arg(&script)
        .arg(dir.path())
        .env("PYTHONPATH", &toolkit)
        .output()
        .unwrap_or_else(|e| panic!("python3: {e}"));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("toolkit ok"), "{stdout}");
}
