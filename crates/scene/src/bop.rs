//! Writing a rendered sequence as a dataset in the BOP layout, extended with artrack's
//! articulated ground truth. The format is documented in `scenarios/README.md`.
//!
//! ```text
//! DIR/dataset_artrack.json              scenario, seed, names, camera -> scene folder
//! DIR/000000/                           one BOP "scene" per camera (000000 = camera 0)
//!     scene_camera.json                 cam_K, depth_scale, cam_R_w2c, cam_t_w2c (mm)
//!     scene_gt.json                     cam_R_m2c, cam_t_m2c (mm): body root (obj_id 1),
//!                                       objects (obj_id 1000 + k)
//!     scene_gt_artrack.json             state, link poses, keypoints, pixel counts, occlusion
//!     rgb/NNNNNN.png                    8-bit sRGB
//!     depth/NNNNNN.png                  16-bit, millimetres (depth_scale 1.0), 0 = no return
//!     mask_visib/NNNNNN_MMMMMM.png      visible mask of annotation M of scene_gt (0 = body)
//! ```
//!
//! Safety of what is on disk: the writer refuses a folder that already holds files (nothing
//! is overwritten); every file is written under a temporary name and renamed into place, so
//! a file either is complete or does not exist; frames are written in parallel, and if one
//! fails the JSON files are still written for every frame that completed, and the error
//! says how many did. The bytes depend only on the sequence, not on the thread count.

use crate::error::DatasetError;
use crate::rendering::RenderedSequence;
use crate::scenario::Scenario;
use crate::truth::{CameraTruth, FrameTruth, PixelCounts};
use kinematics::{Camera, Pose, Projection};
use rayon::prelude::*;
use render::scene::{link_of_label, object_label};
use serde::Serialize;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use vision::{Image, Mask};

/// BOP object id of the articulated body (its root link's pose).
pub const BODY_OBJ_ID: u32 = 1;
/// Object k of the scenario has BOP object id `OBJECT_OBJ_ID_BASE + k` (its label).
pub const OBJECT_OBJ_ID_BASE: u32 = 1000;
/// Version tag of the artrack extension files.
pub const FORMAT: &str = "artrack-bop/1";

/// What [`write_dataset`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DatasetSummary {
    /// The dataset folder.
    pub dir: PathBuf,
    /// Frames written (per camera).
    pub frames: usize,
    /// Cameras (BOP scene folders).
    pub cameras: usize,
    /// Files written in total.
    pub files: usize,
}

/// Writes `rendered` (from `scenario`) into `dir`, which must not exist or be empty.
pub fn write_dataset(
    dir: impl AsRef<Path>,
    scenario: &Scenario,
    rendered: &RenderedSequence,
) -> Result<DatasetSummary, DatasetError> {
    let dir = dir.as_ref();
    check_shape(scenario, rendered)?;
    prepare_dir(dir)?;
    let cameras = scenario.cameras().len();
    for c in 0..cameras {
        for sub in ["rgb", "depth", "mask_visib"] {
            let path = scene_dir(dir, c).join(sub);
            std::fs::create_dir_all(&path).map_err(|source| DatasetError::Io {
                path: path.clone(),
                source,
                frames_written: 0,
            })?;
        }
    }
    // Images, frame by frame in parallel; each frame's result says whether all its files made it.
    let results: Vec<Result<usize, DatasetError>> = (0..rendered.frames.len())
        .into_par_iter()
        .map(|f| write_frame_images(dir, scenario, rendered, f))
        .collect();
    let complete: Vec<usize> = results
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_ok())
        .map(|(f, _)| f)
        .collect();
    let mut files: usize = results.iter().filter_map(|r| r.as_ref().ok()).sum();
    // The JSON files cover the complete frames, even when another frame failed.
    files += write_json_files(dir, scenario, rendered, &complete)
        .map_err(|e| with_frames(e, complete.len()))?;
    if let Some(Err(e)) = results.into_iter().find(|r| r.is_err()) {
        return Err(with_frames(e, complete.len()));
    }
    Ok(DatasetSummary {
        dir: dir.to_path_buf(),
        frames: rendered.frames.len(),
        cameras,
        files,
    })
}

fn with_frames(e: DatasetError, n: usize) -> DatasetError {
    match e {
        DatasetError::Io { path, source, .. } => DatasetError::Io {
            path,
            source,
            frames_written: n,
        },
        DatasetError::Png { source, .. } => DatasetError::Png {
            source,
            frames_written: n,
        },
        other => other,
    }
}

fn check_shape(scenario: &Scenario, rendered: &RenderedSequence) -> Result<(), DatasetError> {
    let cameras = scenario.cameras().len();
    let got_cameras = rendered.frames.first().map_or(cameras, |f| f.views.len());
    let consistent = rendered.frames.len() == scenario.frames()
        && rendered.truth.frames.len() == rendered.frames.len()
        && rendered.frames.iter().all(|f| f.views.len() == cameras)
        && rendered
            .truth
            .frames
            .iter()
            .all(|f| f.cameras.len() == cameras);
    if consistent {
        Ok(())
    } else {
        Err(DatasetError::Mismatch {
            got: rendered.frames.len(),
            got_cameras,
            expected: scenario.frames(),
            expected_cameras: cameras,
        })
    }
}

/// Creates `dir`, refusing one that holds anything.
fn prepare_dir(dir: &Path) -> Result<(), DatasetError> {
    let io = |source| DatasetError::Io {
        path: dir.to_path_buf(),
        source,
        frames_written: 0,
    };
    match std::fs::read_dir(dir) {
        Ok(mut entries) => {
            if entries.next().is_some() {
                return Err(DatasetError::NotEmpty {
                    dir: dir.to_path_buf(),
                });
            }
            Ok(())
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            std::fs::create_dir_all(dir).map_err(io)
        }
        Err(e) => Err(io(e)),
    }
}

/// The BOP scene folder of camera `c`.
pub fn scene_dir(dir: &Path, camera: usize) -> PathBuf {
    dir.join(format!("{camera:06}"))
}

/// Writes `path` atomically: `write` fills `<path>.partial`, which is renamed into place
/// on success and removed on failure.
fn write_atomic(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), DatasetError>,
) -> Result<(), DatasetError> {
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!("{name}.partial"));
    let result = write(&tmp).and_then(|()| {
        std::fs::rename(&tmp, path).map_err(|source| DatasetError::Io {
            path: path.to_path_buf(),
            source,
            frames_written: 0,
        })
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn png<T: vision::io::PngPixel>(path: &Path, image: &Image<T>) -> Result<(), DatasetError> {
    write_atomic(path, |tmp| {
        vision::io::write_png(tmp, image).map_err(|source| DatasetError::Png {
            source,
            frames_written: 0,
        })
    })
}

fn text(path: &Path, contents: &str) -> Result<(), DatasetError> {
    write_atomic(path, |tmp| {
        std::fs::write(tmp, contents).map_err(|source| DatasetError::Io {
            path: tmp.to_path_buf(),
            source,
            frames_written: 0,
        })
    })
}

/// rgb, depth and masks of frame `f` for every camera; returns the number of files.
fn write_frame_images(
    dir: &Path,
    scenario: &Scenario,
    rendered: &RenderedSequence,
    f: usize,
) -> Result<usize, DatasetError> {
    let mut files = 0;
    for (c, view) in rendered.frames[f].views.iter().enumerate() {
        let scene = scene_dir(dir, c);
        png(
            &scene.join("rgb").join(format!("{f:06}.png")),
            &*view.colour,
        )?;
        let depth_path = scene.join("depth").join(format!("{f:06}.png"));
        let millimetres = depth_millimetres(&view.depth, &depth_path)?;
        png(&depth_path, &millimetres)?;
        files += 2;
        for (m, mask) in masks(scenario, &view.labels).iter().enumerate() {
            let gray = mask.map(|&v| if v { 255u8 } else { 0 });
            png(
                &scene.join("mask_visib").join(format!("{f:06}_{m:06}.png")),
                &gray,
            )?;
            files += 1;
        }
    }
    Ok(files)
}

/// Depth in whole millimetres; no return, non-finite and out-of-range values become 0 (the
/// shared vision conversion with its no-return policy, which never refuses a pixel).
fn depth_millimetres(depth: &vision::DepthImage, path: &Path) -> Result<Image<u16>, DatasetError> {
    use vision::io::{PngError, UnrepresentableDepth, depth_to_millimetres};
    depth_to_millimetres(depth, UnrepresentableDepth::NoReturn).map_err(|bad| DatasetError::Png {
        source: PngError::DepthOutOfRange {
            path: path.to_path_buf(),
            x: bad.x,
            y: bad.y,
            depth_m: bad.depth_m,
        },
        frames_written: 0,
    })
}

/// Visible masks in scene_gt order: the body (all link labels), then each object.
fn masks(scenario: &Scenario, labels: &vision::LabelImage) -> Vec<Mask> {
    let mut out = vec![labels.map(|&l| link_of_label(l).is_some())];
    for k in 0..scenario.objects().len() {
        let label = object_label(k);
        out.push(labels.map(|&l| l == label));
    }
    out
}

/// A rotation as BOP writes it: 9 numbers, row-major.
fn rotation_rows(p: &Pose) -> Vec<f64> {
    let m = p.rotation.matrix();
    (0..3)
        .flat_map(|r| (0..3).map(move |c| m[(r, c)]))
        .collect()
}

#[derive(Serialize)]
struct PoseJson {
    /// Row-major rotation.
    #[serde(rename = "R")]
    r: Vec<f64>,
    /// Translation (m).
    t_m: [f64; 3],
}

impl PoseJson {
    fn of(p: &Pose) -> Self {
        let t = p.translation.vector;
        Self {
            r: rotation_rows(p),
            t_m: [t.x, t.y, t.z],
        }
    }
}

/// A JSON object whose keys are frame numbers, written in numeric order (serde_json's map
/// would sort "10" before "2").
fn frame_map(entries: impl Iterator<Item = (usize, Value)>) -> String {
    let mut out = String::from("{\n");
    let mut first = true;
    for (f, v) in entries {
        if !first {
            out.push_str(",\n");
        }
        first = false;
        out.push_str(&format!("  \"{f}\": {v}"));
    }
    out.push_str("\n}\n");
    out
}

fn camera_json(camera: &Camera) -> Value {
    let k = camera.intrinsics();
    let world_to_camera = camera.camera_from_world();
    let t = world_to_camera.translation.vector * 1e3;
    json!({
        "cam_K": [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
        "depth_scale": 1.0,
        "cam_R_w2c": rotation_rows(world_to_camera),
        "cam_t_w2c": [t.x, t.y, t.z],
        "artrack_projection": match camera.projection() { Projection::Pinhole => "pinhole", Projection::Orthographic => "orthographic" },
        "width": k.width,
        "height": k.height,
    })
}

fn gt_json(camera: &Camera, truth: &FrameTruth) -> Value {
    let m2c = |world_from_model: &Pose| {
        let p = camera.camera_from_world() * world_from_model;
        let t = p.translation.vector * 1e3;
        (rotation_rows(&p), [t.x, t.y, t.z])
    };
    let mut list = Vec::new();
    if let Some(root) = truth.world_from_link.first() {
        let (r, t) = m2c(root);
        list.push(json!({"obj_id": BODY_OBJ_ID, "cam_R_m2c": r, "cam_t_m2c": t}));
    }
    for (k, pose) in truth.world_from_object.iter().enumerate() {
        let (r, t) = m2c(pose);
        list.push(json!({"obj_id": OBJECT_OBJ_ID_BASE + k as u32, "cam_R_m2c": r, "cam_t_m2c": t}));
    }
    Value::Array(list)
}

/// A camera's depth model as data (what scoring outside the suite runner needs to rebuild the
/// Cramér-Rao floor): `{"model": "perfect"}` or the Kinect-v1 parameters of the axial noise,
/// range and disparity quantisation.
fn depth_model_json(sensor: &render::DepthSensor) -> Value {
    match sensor {
        render::DepthSensor::Perfect => json!({"model": "perfect"}),
        render::DepthSensor::KinectV1(p) => json!({
            "model": "kinect_v1",
            "axial_base_m": p.axial_base_m,
            "axial_quadratic": p.axial_quadratic,
            "min_range_m": p.min_range_m,
            "max_range_m": p.max_range_m,
            "disparity_step_px": p.disparity_step_px,
            "focal_px": p.focal_px,
            "baseline_m": p.baseline_m,
        }),
    }
}

fn counts_json(c: &PixelCounts) -> Value {
    json!({"visible_px": c.visible_px, "unoccluded_px": c.unoccluded_px, "occlusion_ratio": c.occlusion_ratio()})
}

fn artrack_json(scenario: &Scenario, truth: &FrameTruth, camera: &CameraTruth) -> Value {
    let seq = scenario.sequence();
    let state: serde_json::Map<String, Value> = seq
        .state_names
        .iter()
        .cloned()
        .zip(truth.state.iter().map(|&v| json!(v)))
        .collect();
    let links: Vec<Value> = seq
        .link_names
        .iter()
        .zip(&truth.world_from_link)
        .zip(&camera.links)
        .map(|((name, pose), counts)| {
            let mut v = json!({"link": name, "world_from_link": PoseJson::of(pose)});
            if let (Some(obj), Value::Object(c)) = (v.as_object_mut(), counts_json(counts)) {
                obj.extend(c);
            }
            v
        })
        .collect();
    let keypoints: Vec<Value> = seq
        .keypoint_names
        .iter()
        .zip(&truth.keypoints_world)
        .zip(&camera.keypoints)
        .map(|((name, p), k)| {
            let pixel = if k.pixel.iter().all(|v| v.is_finite()) { json!(k.pixel) } else { Value::Null };
            json!({"keypoint": name, "world_m": [p.x, p.y, p.z], "pixel": pixel, "depth_m": k.depth_m, "in_image": k.in_image, "visible": k.visible})
        })
        .collect();
    let objects: Vec<Value> = seq
        .object_names
        .iter()
        .zip(&truth.world_from_object)
        .zip(&camera.object_visible_px)
        .map(|((name, pose), px)| json!({"object": name, "world_from_object": PoseJson::of(pose), "visible_px": px}))
        .collect();
    json!({
        "time_s": truth.time_s,
        "state": state,
        "state_raw": truth.state,
        "body": counts_json(&camera.body),
        "links": links,
        "keypoints": keypoints,
        "objects": objects,
    })
}

/// dataset_artrack.json and, per camera, scene_camera.json, scene_gt.json and
/// scene_gt_artrack.json over the frames `complete`. Returns the number of files.
fn write_json_files(
    dir: &Path,
    scenario: &Scenario,
    rendered: &RenderedSequence,
    complete: &[usize],
) -> Result<usize, DatasetError> {
    let seq = &rendered.truth;
    let cameras: Vec<Value> = scenario
        .cameras()
        .iter()
        .enumerate()
        .map(|(c, spec)| json!({"name": spec.camera.name(), "scene_folder": format!("{c:06}"), "depth_sensor": format!("{:?}", spec.depth), "depth_model": depth_model_json(&spec.depth), "colour_sensor": format!("{:?}", spec.colour)}))
        .collect();
    let header = json!({
        "format": FORMAT,
        "scenario": scenario.name(),
        "description": scenario.description(),
        "scenario_file": scenario.path().display().to_string(),
        "model": scenario.model().name(),
        "model_file": scenario.model_path().display().to_string(),
        "seed": scenario.seed(),
        "frame_rate_hz": scenario.frame_rate_hz(),
        "frames": rendered.frames.len(),
        "frames_complete": complete.len(),
        "sweep": scenario.sweep(),
        "state_names": seq.state_names,
        "link_names": seq.link_names,
        "link_labels": (0..seq.link_names.len()).map(render::scene::link_label).collect::<Vec<_>>(),
        "keypoint_names": seq.keypoint_names,
        "object_names": seq.object_names,
        "object_labels": (0..seq.object_names.len()).map(object_label).collect::<Vec<_>>(),
        "table_label": crate::rendering::table_label(scenario),
        "floor_label": crate::rendering::floor_label(scenario),
        "body_obj_id": BODY_OBJ_ID,
        "object_obj_id_base": OBJECT_OBJ_ID_BASE,
        "cameras": cameras,
    });
    let pretty =
        |v: &Value| serde_json::to_string_pretty(v).unwrap_or_else(|_| v.to_string()) + "\n";
    text(&dir.join("dataset_artrack.json"), &pretty(&header))?;
    let mut files = 1;
    for (c, spec) in scenario.cameras().iter().enumerate() {
        let scene = scene_dir(dir, c);
        let camera = &spec.camera;
        text(
            &scene.join("scene_camera.json"),
            &frame_map(complete.iter().map(|&f| (f, camera_json(camera)))),
        )?;
        text(
            &scene.join("scene_gt.json"),
            &frame_map(
                complete
                    .iter()
                    .map(|&f| (f, gt_json(camera, &seq.frames[f]))),
            ),
        )?;
        let artrack = frame_map(complete.iter().map(|&f| {
            let truth = &seq.frames[f];
            (f, artrack_json(scenario, truth, &truth.cameras[c]))
        }));
        text(&scene.join("scene_gt_artrack.json"), &artrack)?;
        files += 3;
    }
    Ok(files)
}
