//! Rendering and writing datasets: same seed, same bytes at any thread count; occluders raise
//! occlusion ratios; the BOP writer writes what it promises, refuses to overwrite, and
//! reports inconsistent input; glTF export.

use crate::common::{scenario, scratch};
use scene::{RenderSettings, RenderedSequence, Scenario};
use std::hash::Hasher;

pub(crate) fn small_scene(occluder: bool) -> String {
    let object = if occluder {
        r#"
[[object]]
name = "card"
role = "occluder"
shape = { type = "box", size = [0.06, 0.004, 0.08] }
colour_srgb = [0.2, 0.3, 0.8]
motion = "path"

[[object.waypoint]]
t_s = 0.0
xyz = [-0.08, -0.12, 0.31]

[[object.waypoint]]
t_s = 0.3
xyz = [0.06, -0.12, 0.31]
"#
    } else {
        ""
    };
    format!(
        r#"
name = "small"
description = "a small hand scene for rendering tests"
frames = 4
frame_rate_hz = 10.0
seed = 5

[body]
model = "hand20.dh.toml"
base = {{ xyz = [0, 0, 0.3], quaternion_wxyz = [0.5, 0.5, -0.5, 0.5] }}

[[motion.script]]
type = "finger_flexion"
joints = ["index_j2", "middle_j2"]
target = [40, 40]
start_s = 0.0
duration_s = 0.3

{object}

[table]
top_z = 0.2
size = [0.6, 0.6]
texture = {{ type = "checker", colours_srgb = [[0.9, 0.9, 0.9], [0.2, 0.2, 0.2]], cell_m = 0.05 }}

[background]
texture = {{ type = "noise", colours_srgb = [[0.1, 0.1, 0.1], [0.5, 0.5, 0.5]], cell_m = 0.3 }}

[[light]]
direction = [0.3, 1.0, -0.6]

[[camera]]
name = "front"
resolution = [48, 36]
horizontal_fov = 50
look_at = {{ eye = [0.0, -0.55, 0.40], target = [0.0, 0.0, 0.36] }}
depth = {{ model = "kinect_v1" }}
colour = {{ noise_sigma = 3.0 }}

[[camera]]
name = "side"
resolution = [40, 30]
horizontal_fov = 45
look_at = {{ eye = [0.5, -0.3, 0.5], target = [0.0, 0.0, 0.36] }}
"#
    )
}

fn hash(rendered: &RenderedSequence) -> u64 {
    let mut h = fnv::FnvHasher::default();
    for frame in &rendered.frames {
        for v in &frame.views {
            for d in v.depth.as_slice() {
                h.write(&d.to_le_bytes());
            }
            for c in v.colour.as_slice() {
                h.write(c);
            }
            for l in v.labels.as_slice() {
                h.write(&l.to_le_bytes());
            }
        }
    }
    h.write(format!("{:?}", rendered.truth).as_bytes());
    h.finish()
}

pub(crate) fn render(s: &Scenario, threads: usize) -> RenderedSequence {
    scene::render_sequence(
        s,
        &RenderSettings {
            threads: Some(threads),
            ..RenderSettings::default()
        },
    )
    .expect("renders")
}

#[test]
fn same_seed_same_bytes_at_one_and_two_threads() {
    let s = scenario(&small_scene(true)).expect("valid scenario");
    let one = render(&s, 1);
    let two = render(&s, 2);
    assert_eq!(hash(&one), hash(&two));
    let other_seed = render(&s.with_seed(6), 2);
    assert_ne!(
        hash(&one),
        hash(&other_seed),
        "the seed must reach the sensor noise"
    );
    // the truth does not depend on the seed
    assert_eq!(one.truth.frames, other_seed.truth.frames);
}

#[test]
fn frames_rendered_in_windows_are_the_whole_sequence_frame_for_frame() {
    let s = scenario(&small_scene(true)).expect("valid scenario");
    let whole = render(&s, 2);
    let renderer =
        scene::SequenceRenderer::new(s.clone(), &RenderSettings::default()).expect("renderer");
    assert_eq!(renderer.frames(), whole.frames.len());
    // uneven windows, one past the end (cut to the sequence), then nothing
    let mut windows = Vec::new();
    for range in [0..1, 1..3, 3..10, 10..12] {
        windows.extend(renderer.render(range, &|_| {}));
    }
    assert_eq!(windows.len(), whole.frames.len());
    for ((images, truth), (whole_images, whole_truth)) in windows
        .iter()
        .zip(whole.frames.iter().zip(&whole.truth.frames))
    {
        assert_eq!(images, whole_images, "frame {}", truth.frame);
        assert_eq!(truth, whole_truth, "frame {}", truth.frame);
    }
}

#[test]
fn every_frame_and_camera_has_images_and_truth() {
    let s = scenario(&small_scene(false)).expect("valid scenario");
    let r = render(&s, 2);
    assert_eq!(r.frames.len(), 4);
    for (frame, truth) in r.frames.iter().zip(&r.truth.frames) {
        assert_eq!(frame.views.len(), 2);
        assert_eq!(truth.cameras.len(), 2);
        assert_eq!(frame.views[0].depth.size(), (48, 36));
        assert_eq!(frame.views[1].colour.size(), (40, 30));
        let c = &truth.cameras[0];
        assert_eq!(c.links.len(), s.model().links().len());
        assert_eq!(c.keypoints.len(), s.model().keypoints().len());
        assert!(
            c.body.visible_px > 0 && c.body.visible_px == c.body.unoccluded_px,
            "no occluder, no occlusion: {:?}",
            c.body
        );
        let summed: u32 = c.links.iter().map(|l| l.visible_px).sum();
        assert_eq!(summed, c.body.visible_px);
    }
}

#[test]
fn an_occluder_in_front_raises_the_occlusion_ratio() {
    let clear = render(&scenario(&small_scene(false)).expect("valid"), 2);
    let hidden = render(&scenario(&small_scene(true)).expect("valid"), 2);
    let ratio = |r: &RenderedSequence| {
        r.truth
            .frames
            .iter()
            .map(|f| f.cameras[0].body.occlusion_ratio().unwrap_or(0.0))
            .sum::<f64>()
    };
    assert_eq!(ratio(&clear), 0.0);
    assert!(ratio(&hidden) > 0.05, "occlusion {}", ratio(&hidden));
    let visible = |r: &RenderedSequence| {
        r.truth
            .frames
            .iter()
            .map(|f| f.cameras[0].keypoints.iter().filter(|k| k.visible).count())
            .sum::<usize>()
    };
    assert!(
        visible(&hidden) < visible(&clear),
        "{} vs {}",
        visible(&hidden),
        visible(&clear)
    );
    // unoccluded counts do not see the occluder
    for (a, b) in clear.truth.frames.iter().zip(&hidden.truth.frames) {
        assert_eq!(
            a.cameras[0].body.unoccluded_px,
            b.cameras[0].body.unoccluded_px
        );
    }
}

#[test]
fn datasets_are_written_in_the_bop_layout() {
    let s = scenario(&small_scene(true)).expect("valid scenario");
    let r = render(&s, 2);
    let dir_dir = scratch("bop");
    let dir = dir_dir.path();
    let summary = scene::write_dataset(dir, &s, &r).expect("writes");
    assert_eq!((summary.frames, summary.cameras), (4, 2));
    // 2 cameras x 4 frames x (rgb + depth + 2 x (mask + mask_visib)) + 1 + 2 x 3 JSON files
    // + 2 scene_gt_info.json + 2 models + camera.json + models_info.json, dataset_params.json,
    // test_targets_bop19.json
    assert_eq!(summary.files, 2 * 4 * 6 + 1 + 6 + 2 + 2 + 1 + 3);
    for c in ["000000", "000001"] {
        let scene_dir = dir.join(c);
        for f in [
            "scene_camera.json",
            "scene_gt.json",
            "scene_gt_artrack.json",
        ] {
            let text = std::fs::read_to_string(scene_dir.join(f)).expect("json file");
            let v: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
            assert_eq!(
                v.as_object().map(|o| o.len()),
                Some(4),
                "{f}: one entry per frame"
            );
        }
        assert!(scene_dir.join("rgb/000003.png").is_file());
        assert!(scene_dir.join("mask_visib/000003_000001.png").is_file());
        let depth =
            vision::io::read_gray16(scene_dir.join("depth/000000.png")).expect("16-bit depth");
        assert!(
            depth.as_slice().iter().any(|&mm| mm > 200 && mm < 2000),
            "depth in millimetres"
        );
    }
    let gt: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("000000/scene_gt.json")).expect("gt"),
    )
    .expect("json");
    let first = &gt["0"][0];
    assert_eq!(first["obj_id"], 1);
    assert_eq!(first["cam_R_m2c"].as_array().map(Vec::len), Some(9));
    assert_eq!(gt["0"][1]["obj_id"], 1000);
    let art: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("000000/scene_gt_artrack.json")).expect("artrack"),
    )
    .expect("json");
    let f0 = &art["0"];
    assert!(f0["state"]["index_j2"].is_number());
    assert_eq!(
        f0["links"].as_array().map(Vec::len),
        Some(s.model().links().len())
    );
    assert!(f0["keypoints"][0]["visible"].is_boolean());
    assert!(f0["body"]["occlusion_ratio"].is_number());
    let header: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("dataset_artrack.json")).expect("header"),
    )
    .expect("json");
    assert_eq!(header["scenario"], "small");
    assert_eq!(header["cameras"][1]["name"], "side");
    // Writing again into the same folder is refused and changes nothing.
    let before = std::fs::read(dir.join("000000/rgb/000000.png")).expect("png");
    let again = scene::write_dataset(dir, &s, &r)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(again.contains("already holds files"), "{again}");
    assert_eq!(
        std::fs::read(dir.join("000000/rgb/000000.png")).expect("png"),
        before
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn datasets_are_the_same_bytes_at_any_thread_count() {
    let s = scenario(&small_scene(true)).expect("valid scenario");
    let r = render(&s, 1);
    let digest = |dir: &std::path::Path| {
        let mut files = Vec::new();
        let mut stack = vec![dir.to_path_buf()];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).expect("folder").flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p)
                } else {
                    files.push(p)
                }
            }
        }
        files.sort();
        let mut h = fnv::FnvHasher::default();
        for f in files {
            h.write(
                f.strip_prefix(dir)
                    .expect("inside")
                    .to_string_lossy()
                    .as_bytes(),
            );
            h.write(&std::fs::read(&f).expect("file"));
        }
        h.finish()
    };
    let (a_dir, b_dir) = (scratch("bytes-1"), scratch("bytes-2"));
    let (a, b) = (a_dir.path(), b_dir.path());
    let pool = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("pool")
    };
    pool(1)
        .install(|| scene::write_dataset(a, &s, &r))
        .expect("writes");
    pool(2)
        .install(|| scene::write_dataset(b, &s, &render(&s, 2)))
        .expect("writes");
    assert_eq!(digest(a), digest(b));
    let _ = std::fs::remove_dir_all(a);
    let _ = std::fs::remove_dir_all(b);
}

#[test]
fn a_frame_that_cannot_be_written_keeps_the_others() {
    let s = scenario(&small_scene(false)).expect("valid scenario");
    let mut r = render(&s, 2);
    // An empty image cannot be a PNG: frame 2 of camera 0 fails, the rest must be kept.
    r.frames[2].views[0].colour = std::sync::Arc::new(vision::Rgb8::new(0, 0, [0; 3]));
    let dir_dir = scratch("partial");
    let dir = dir_dir.path();
    let e = scene::write_dataset(dir, &s, &r).expect_err("frame 2 fails");
    let message = e.to_string();
    assert!(
        message.contains("000002.png") && message.contains("3 frame(s) were written"),
        "{message}"
    );
    let gt: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("000000/scene_gt_artrack.json")).expect("written"),
    )
    .expect("valid JSON");
    let frames: Vec<&String> = gt.as_object().expect("object").keys().collect();
    assert_eq!(frames, ["0", "1", "3"]);
    assert!(dir.join("000000/rgb/000003.png").is_file());
    assert!(!dir.join("000000/rgb/000002.png").exists());
    assert!(!dir.join("000000/rgb/000002.png.partial").exists());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_sequence_from_another_scenario_is_refused() {
    let s = scenario(&small_scene(false)).expect("valid scenario");
    let shorter = s.with_frames(2).expect("shorter");
    let r = render(&shorter, 1);
    let dir_dir = scratch("mismatch");
    let dir = dir_dir.path();
    let e = scene::write_dataset(dir, &s, &r)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("render it from this scenario"), "{e}");
    assert!(
        !dir.exists()
            || std::fs::read_dir(dir)
                .map(|mut d| d.next().is_none())
                .unwrap_or(true)
    );
}

#[test]
fn gltf_export_writes_a_binary_gltf() {
    let s = scenario(&small_scene(true)).expect("valid scenario");
    let dir_dir = scratch("gltf");
    let dir = dir_dir.path();
    std::fs::create_dir_all(dir).expect("folder");
    let path = dir.join("frame.glb");
    scene::export_gltf(&s, 2, &path).expect("exports");
    let bytes = std::fs::read(&path).expect("file");
    assert_eq!(&bytes[..4], b"glTF");
    let e = scene::export_gltf(&s, 9, dir.join("none.glb"))
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("frame 9 does not exist"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn mesh_objects_and_orthographic_cameras_render() {
    let text = small_scene(false)
        .replace(
            "[table]",
            r#"[[object]]
name = "wedge"
role = "distractor"
shape = { type = "mesh", path = "meshes/wedge.obj", scale = [2, 2, 2] }
pose = { xyz = [0.05, -0.05, 0.2] }
colour_srgb = [0.8, 0.3, 0.2]

[table]"#,
        )
        .replace(
            "name = \"side\"",
            "name = \"side\"\nprojection = \"orthographic\"\npixels_per_m = 150",
        )
        .replace("horizontal_fov = 45\n", "");
    let s = scenario(&text).expect("valid scenario");
    let r = render(&s, 2);
    let f = &r.truth.frames[0];
    assert!(f.cameras[0].object_visible_px[0] > 0, "the wedge is seen");
    assert!(
        f.cameras[1].body.visible_px > 0,
        "the orthographic camera sees the hand"
    );
}

#[test]
fn scenarios_and_rendered_sequences_can_be_shared_between_threads() {
    fn shareable<T: Send + Sync>() {}
    shareable::<Scenario>();
    shareable::<RenderedSequence>();
    shareable::<scene::ScenarioError>();
    shareable::<scene::DatasetError>();
}
