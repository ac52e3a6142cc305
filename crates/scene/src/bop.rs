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
//!     scene_gt_info.json                bbox_obj, bbox_visib, px_count_all/valid/visib,
//!                                       visib_fract per scene_gt entry
//!     rgb/NNNNNN.png                    8-bit sRGB
//!     depth/NNNNNN.png                  16-bit, millimetres (depth_scale 1.0), 0 = no return
//!     mask/NNNNNN_MMMMMM.png            full (unoccluded) mask of annotation M: the object alone
//!     mask_visib/NNNNNN_MMMMMM.png      visible mask of annotation M of scene_gt (0 = body)
//! DIR/models/obj_NNNNNN.ply             one model per obj_id (mm), models_info.json
//! DIR/camera.json                       camera 0 (fx, fy, cx, cy, width, height, depth_scale)
//! DIR/dataset_params.json               what the toolkit's dataset_params.py would say
//! DIR/test_targets_bop19.json           every visible object of every image
//! ```
//!
//! With [`DatasetOptions::bop_links`] every link with visual shapes is also a BOP object
//! (obj_id 100 + link index) after the body and the scenario objects: see [`crate::bop_objects`].
//!
//! Safety of what is on disk: the writer refuses a folder that already holds files (nothing
//! is overwritten); every file is written under a temporary name and renamed into place, so
//! a file either is complete or does not exist; frames are written in parallel, and if one
//! fails the JSON files are still written for every frame that completed, and the error
//! says how many did. The bytes depend only on the sequence, not on the thread count.

use crate::bop_objects::{
    BopEntry, DatasetOptions, GtInfo, bop_entries, camera_params_json, model_info, model_mesh,
    object_masks, ply_text,
};
use crate::error::DatasetError;
use crate::rendering::{RenderedSequence, SceneAssets};
use crate::scenario::Scenario;
use crate::truth::{CameraTruth, FrameTruth, PixelCounts};
use kinematics::{Camera, Pose, Projection};
use rayon::prelude::*;
use render::scene::object_label;
use serde::Serialize;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use vision::Image;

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

/// Writes `rendered` (from `scenario`) into `dir`, which must not exist or be empty, with the
/// default [`DatasetOptions`] (no per-link objects).
pub fn write_dataset(
    dir: impl AsRef<Path>,
    scenario: &Scenario,
    rendered: &RenderedSequence,
) -> Result<DatasetSummary, DatasetError> {
    write_dataset_with(dir, scenario, rendered, &DatasetOptions::default())
}

/// Per frame, per camera, the `scene_gt_info.json` entries.
type FrameInfos = Vec<Vec<GtInfo>>;

/// [`write_dataset`] with options (per-link BOP objects, the tessellation of the models).
pub fn write_dataset_with(
    dir: impl AsRef<Path>,
    scenario: &Scenario,
    rendered: &RenderedSequence,
    options: &DatasetOptions,
) -> Result<DatasetSummary, DatasetError> {
    let dir = dir.as_ref();
    check_shape(scenario, rendered)?;
    prepare_dir(dir)?;
    let assets = SceneAssets::new(scenario, &options.tessellation);
    let bop = Bop {
        scenario,
        rendered,
        assets: &assets,
        entries: bop_entries(scenario, options.bop_links),
    };
    let cameras = scenario.cameras().len();
    for c in 0..cameras {
        for sub in ["rgb", "depth", "mask", "mask_visib"] {
            let path = scene_dir(dir, c).join(sub);
            std::fs::create_dir_all(&path).map_err(|source| DatasetError::Io {
                path: path.clone(),
                source,
                frames_written: 0,
            })?;
        }
    }
    // Images, frame by frame in parallel; each frame's result says whether all its files made it.
    let results: Vec<Result<(usize, FrameInfos), DatasetError>> = (0..rendered.frames.len())
        .into_par_iter()
        .map_init(
            || render::Renderer::new(1, 1),
            |renderer, f| write_frame_images(dir, &bop, f, renderer),
        )
        .collect();
    let complete: Vec<usize> = results
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_ok())
        .map(|(f, _)| f)
        .collect();
    let mut files: usize = results
        .iter()
        .filter_map(|r| r.as_ref().ok().map(|(n, _)| n))
        .sum();
    let infos: Vec<Option<&FrameInfos>> = results
        .iter()
        .map(|r| r.as_ref().ok().map(|(_, i)| i))
        .collect();
    // The JSON files cover the complete frames, even when another frame failed.
    files += write_json_files(dir, &bop, &complete)
        .and_then(|n| Ok(n + write_bop_files(dir, &bop, &complete, &infos)?))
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

/// What the writer works from.
struct Bop<'a> {
    scenario: &'a Scenario,
    rendered: &'a RenderedSequence,
    assets: &'a SceneAssets,
    /// The BOP objects in scene_gt order.
    entries: Vec<BopEntry>,
}

/// rgb, depth and masks of frame `f` for every camera; returns the number of files and the
/// scene_gt_info entries per camera.
fn write_frame_images(
    dir: &Path,
    bop: &Bop<'_>,
    f: usize,
    renderer: &mut render::Renderer,
) -> Result<(usize, FrameInfos), DatasetError> {
    let mut files = 0;
    let mut infos = Vec::new();
    let truth = &bop.rendered.truth.frames[f];
    for (c, view) in bop.rendered.frames[f].views.iter().enumerate() {
        let scene = scene_dir(dir, c);
        png(
            &scene.join("rgb").join(format!("{f:06}.png")),
            &*view.colour,
        )?;
        let depth_path = scene.join("depth").join(format!("{f:06}.png"));
        let millimetres = depth_millimetres(&view.depth, &depth_path)?;
        png(&depth_path, &millimetres)?;
        files += 2;
        let camera = &bop.scenario.cameras()[c].camera;
        let masks = object_masks(
            bop.assets,
            &bop.entries,
            camera,
            truth,
            &view.labels,
            &millimetres,
            renderer,
        );
        for (m, mask) in masks.iter().enumerate() {
            let name = format!("{f:06}_{m:06}.png");
            let grey = |mask: &vision::Mask| mask.map(|&v| if v { 255u8 } else { 0 });
            png(&scene.join("mask").join(&name), &grey(&mask.full))?;
            png(&scene.join("mask_visib").join(&name), &grey(&mask.visible))?;
            files += 2;
        }
        infos.push(masks.iter().map(|m| m.info).collect());
    }
    Ok((files, infos))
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

fn gt_json(entries: &[BopEntry], camera: &Camera, truth: &FrameTruth) -> Value {
    let list = entries
        .iter()
        .filter_map(|e| {
            let p = camera.camera_from_world() * e.world_from_model(truth)?;
            let t = p.translation.vector * 1e3;
            Some(json!({"obj_id": e.obj_id, "cam_R_m2c": rotation_rows(&p), "cam_t_m2c": [t.x, t.y, t.z]}))
        })
        .collect();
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
fn write_json_files(dir: &Path, bop: &Bop<'_>, complete: &[usize]) -> Result<usize, DatasetError> {
    let (scenario, rendered) = (bop.scenario, bop.rendered);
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
        "object_roles": scenario.objects().iter().map(|o| match o.role {
            crate::ObjectRole::Occluder => "occluder",
            crate::ObjectRole::Distractor => "distractor",
        }).collect::<Vec<_>>(),
        "object_labels": (0..seq.object_names.len()).map(object_label).collect::<Vec<_>>(),
        "table_label": crate::rendering::table_label(scenario),
        "floor_label": crate::rendering::floor_label(scenario),
        "body_obj_id": BODY_OBJ_ID,
        "object_obj_id_base": OBJECT_OBJ_ID_BASE,
        "link_obj_ids": bop.entries.iter().filter_map(|e| match e.kind {
            crate::bop_objects::BopKind::Link(i) => Some(json!({"link": seq.link_names.get(i), "obj_id": e.obj_id})),
            _ => None,
        }).collect::<Vec<_>>(),
        "cameras": cameras,
    });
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
                    .map(|&f| (f, gt_json(&bop.entries, camera, &seq.frames[f]))),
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

fn pretty(v: &Value) -> String {
    serde_json::to_string_pretty(v).unwrap_or_else(|_| v.to_string()) + "\n"
}

/// The files only the BOP toolkit reads: per camera scene_gt_info.json over the frames
/// `complete`; models/, models_info.json, camera.json, dataset_params.json and
/// test_targets_bop19.json. Returns the number of files.
fn write_bop_files(
    dir: &Path,
    bop: &Bop<'_>,
    complete: &[usize],
    infos: &[Option<&FrameInfos>],
) -> Result<usize, DatasetError> {
    let mut files = 0;
    let cameras = bop.scenario.cameras();
    for c in 0..cameras.len() {
        let per_frame = complete.iter().filter_map(|&f| {
            let list = infos.get(f).copied().flatten()?.get(c)?;
            Some((f, Value::Array(list.iter().map(GtInfo::to_json).collect())))
        });
        text(
            &scene_dir(dir, c).join("scene_gt_info.json"),
            &frame_map(per_frame),
        )?;
        files += 1;
    }
    let models = dir.join("models");
    std::fs::create_dir_all(&models).map_err(|source| DatasetError::Io {
        path: models.clone(),
        source,
        frames_written: 0,
    })?;
    let mut models_info = serde_json::Map::new();
    if let Some(first) = bop.rendered.truth.frames.first() {
        for entry in &bop.entries {
            let mesh = model_mesh(bop.assets, entry, first);
            text(
                &models.join(format!("obj_{:06}.ply", entry.obj_id)),
                &ply_text(&mesh),
            )?;
            models_info.insert(
                entry.obj_id.to_string(),
                model_info(bop.scenario, entry, &mesh),
            );
            files += 1;
        }
    }
    text(
        &models.join("models_info.json"),
        &pretty(&Value::Object(models_info.clone())),
    )?;
    if let Some(spec) = cameras.first() {
        text(
            &dir.join("camera.json"),
            &pretty(&camera_params_json(&spec.camera)),
        )?;
        files += 1;
    }
    let symmetric: Vec<u32> = bop
        .entries
        .iter()
        .filter(|e| {
            models_info.get(&e.obj_id.to_string()).is_some_and(|i| {
                i.get("symmetries_discrete").is_some() || i.get("symmetries_continuous").is_some()
            })
        })
        .map(|e| e.obj_id)
        .collect();
    let depth_range = depth_range_mm(bop.rendered);
    let params = json!({
        "format": FORMAT,
        "name": bop.scenario.name(),
        "split": "test",
        "split_path": ".",
        "obj_ids": bop.entries.iter().map(|e| e.obj_id).collect::<Vec<_>>(),
        "symmetric_obj_ids": symmetric,
        "scene_ids": (0..cameras.len()).collect::<Vec<_>>(),
        "im_ids": complete,
        "im_size": cameras.first().map(|c| [c.camera.intrinsics().width, c.camera.intrinsics().height]),
        "depth_range": depth_range,
        "azimuth_range": Value::Null,
        "elev_range": Value::Null,
        "model_tpath": "models/obj_{obj_id:06d}.ply",
        "models_info_path": "models/models_info.json",
        "scene_gt_tpath": "{scene_id:06d}/scene_gt.json",
        "scene_gt_info_tpath": "{scene_id:06d}/scene_gt_info.json",
        "scene_camera_tpath": "{scene_id:06d}/scene_camera.json",
        "rgb_tpath": "{scene_id:06d}/rgb/{im_id:06d}.png",
        "depth_tpath": "{scene_id:06d}/depth/{im_id:06d}.png",
        "mask_tpath": "{scene_id:06d}/mask/{im_id:06d}_{gt_id:06d}.png",
        "mask_visib_tpath": "{scene_id:06d}/mask_visib/{im_id:06d}_{gt_id:06d}.png",
    });
    text(&dir.join("dataset_params.json"), &pretty(&params))?;
    text(
        &dir.join("test_targets_bop19.json"),
        &pretty(&test_targets(bop, complete, infos)),
    )?;
    Ok(files + 3)
}

/// The smallest and largest depth reading over every image (mm), `null` without any.
fn depth_range_mm(rendered: &RenderedSequence) -> Value {
    let readings = rendered
        .frames
        .iter()
        .flat_map(|f| &f.views)
        .flat_map(|v| v.depth.as_slice().iter().copied())
        .filter(|d| d.is_finite() && *d > 0.0);
    let range = readings.fold(None, |acc: Option<(f32, f32)>, d| {
        Some(acc.map_or((d, d), |(lo, hi)| (lo.min(d), hi.max(d))))
    });
    range.map_or(Value::Null, |(lo, hi)| {
        json!([(f64::from(lo) * 1e3).floor(), (f64::from(hi) * 1e3).ceil()])
    })
}

/// test_targets_bop19.json: per image, every object with a visible pixel and its instance
/// count.
fn test_targets(bop: &Bop<'_>, complete: &[usize], infos: &[Option<&FrameInfos>]) -> Value {
    let mut out = Vec::new();
    for c in 0..bop.scenario.cameras().len() {
        for &f in complete {
            let Some(list) = infos.get(f).copied().flatten().and_then(|i| i.get(c)) else {
                continue;
            };
            let mut counts: std::collections::BTreeMap<u32, usize> = Default::default();
            for (entry, info) in bop.entries.iter().zip(list) {
                if info.px_count_visib > 0 {
                    *counts.entry(entry.obj_id).or_default() += 1;
                }
            }
            out.extend(counts.into_iter().map(
                |(obj_id, n)| json!({"im_id": f, "inst_count": n, "obj_id": obj_id, "scene_id": c}),
            ));
        }
    }
    Value::Array(out)
}
