//! Scoring 6-D pose estimates of a dataset's BOP objects (a BOP19 results CSV) with the BOP
//! toolkit's pose errors ([`crate::bop_errors`]), per object: in `--bop-links` datasets each
//! rigid link of the body is one (obj_id 100 + link index), so a 6-D pose method is scored
//! link by link beside the articulated metrics of [`crate::score_dataset`].
//!
//! What is evaluated is what BOP19 evaluates: the targets of `test_targets_bop19.json` (every
//! object with a visible pixel in an image). Each artrack image holds each object once, so a
//! target's estimate is the highest-scoring row of its (scene_id, im_id, obj_id) (the first
//! such row on a tie); a target without one is a miss, counted in the recalls and left out of
//! the mean errors. Rows of no target are counted and ignored. Recalls follow BOP19: MSSD
//! below `k * 0.05 * diameter` and MSPD below `k * 5 * width / 640` px for k = 1..10, each
//! averaged over the ten thresholds (AR); ADD below 0.1 diameter (the classic ADD-0.1d).
//!
//! Truth is read from the dataset: scene_gt.json (cam_R_m2c, cam_t_m2c), scene_camera.json
//! (the camera that projects for MSPD), models/models_info.json (diameter, symmetries) and
//! models/obj_NNNNNN.ply (the points).

use crate::bop_errors::{
    BopEstimate, MAX_SYM_DISC_STEP, ModelInfo, RigidMm, add, mspd, mssd, parse_bop19_csv,
    read_ply_vertices, symmetry_transformations,
};
use crate::byo::{CameraJson, camera_of};
use crate::error::HarnessError;
use kinematics::Camera;
use nalgebra::Point3;
use rayon::prelude::*;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::collections::btree_map::Entry;
use std::path::Path;

/// Thresholds per recall (BOP19: ten).
const THRESHOLDS: usize = 10;

/// The BOP errors of one object over every image it is a target in.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectErrors {
    /// BOP object id.
    pub obj_id: u32,
    /// What it is: `link <name>`, `body (root link)` or `object <name>`.
    pub name: String,
    /// Targets (images the object is visible in).
    pub targets: usize,
    /// Targets with an estimate.
    pub estimated: usize,
    /// Model diameter (mm).
    pub diameter_mm: f64,
    /// Mean ADD over estimated targets (mm).
    pub add_mm_mean: Option<f64>,
    /// Fraction of targets with ADD below 0.1 diameter.
    pub add_recall: f64,
    /// Mean MSSD over estimated targets (mm).
    pub mssd_mm_mean: Option<f64>,
    /// BOP19 average recall of MSSD.
    pub mssd_ar: f64,
    /// Mean MSPD over estimated targets (px).
    pub mspd_px_mean: Option<f64>,
    /// BOP19 average recall of MSPD.
    pub mspd_ar: f64,
}

/// A scored BOP19 results file.
#[derive(Clone, Debug, PartialEq)]
pub struct BopScore {
    /// Per object, by obj_id.
    pub objects: Vec<ObjectErrors>,
    /// Rows read.
    pub rows: usize,
    /// Rows of no target (an object not visible in that image, or an unknown one).
    pub rows_ignored: usize,
}

impl BopScore {
    /// The table as CSV (one row per object; empty cells where nothing was estimated).
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "obj_id,name,targets,estimated,diameter_mm,add_mm_mean,add_recall_0.1d,mssd_mm_mean,mssd_ar,mspd_px_mean,mspd_ar\n",
        );
        let cell = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.4}"));
        for o in &self.objects {
            out.push_str(&format!(
                "{},{},{},{},{:.3},{},{:.4},{},{:.4},{},{:.4}\n",
                o.obj_id,
                o.name,
                o.targets,
                o.estimated,
                o.diameter_mm,
                cell(o.add_mm_mean),
                o.add_recall,
                cell(o.mssd_mm_mean),
                o.mssd_ar,
                cell(o.mspd_px_mean),
                o.mspd_ar
            ));
        }
        out
    }
}

#[derive(Deserialize)]
struct HeaderJson {
    cameras: Vec<HeaderCamera>,
    #[serde(default)]
    link_names: Vec<String>,
    #[serde(default)]
    object_names: Vec<String>,
}

#[derive(Deserialize)]
struct HeaderCamera {
    name: String,
    scene_folder: String,
}

#[derive(Deserialize)]
#[allow(non_snake_case)]
struct GtJson {
    obj_id: u32,
    cam_R_m2c: [f64; 9],
    cam_t_m2c: [f64; 3],
}

#[derive(Deserialize)]
struct TargetJson {
    scene_id: usize,
    im_id: usize,
    obj_id: u32,
}

/// An object's model as the errors use it.
struct ObjectModel {
    points: Vec<Point3<f64>>,
    symmetries: Vec<RigidMm>,
    diameter: f64,
}

/// Per scene: per image, the true poses by obj_id and the camera.
struct SceneTruth {
    poses: BTreeMap<usize, BTreeMap<u32, RigidMm>>,
    cameras: BTreeMap<usize, Camera>,
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path, what: &str) -> Result<T, HarnessError> {
    eval::input::read_json(path).map_err(|e| HarnessError::DatasetFile {
        path: path.to_path_buf(),
        message: format!(
            "{}; BOP scoring needs {what} (`artrack generate --bop-links` writes it)",
            e.message
        ),
    })
}

fn frame_number(key: &str, path: &Path) -> Result<usize, HarnessError> {
    key.parse().map_err(|_| HarnessError::DatasetFile {
        path: path.to_path_buf(),
        message: format!("image key `{key}` is not a number"),
    })
}

/// The scene_gt.json and scene_camera.json of one camera folder.
fn scene_truth(folder: &Path, camera_name: &str) -> Result<SceneTruth, HarnessError> {
    let gt_path = folder.join("scene_gt.json");
    let gt: BTreeMap<String, Vec<GtJson>> = read_json(&gt_path, "the true poses")?;
    let mut poses = BTreeMap::new();
    for (key, list) in gt {
        let by_obj = list
            .iter()
            .map(|g| (g.obj_id, RigidMm::from_rows(&g.cam_R_m2c, &g.cam_t_m2c)))
            .collect();
        poses.insert(frame_number(&key, &gt_path)?, by_obj);
    }
    let camera_path = folder.join("scene_camera.json");
    let cameras_json: BTreeMap<String, CameraJson> = read_json(&camera_path, "the cameras")?;
    let mut cameras = BTreeMap::new();
    for (key, c) in &cameras_json {
        let camera = camera_of(camera_name, c).map_err(|message| HarnessError::DatasetFile {
            path: camera_path.clone(),
            message: format!("image {key}: {message}"),
        })?;
        cameras.insert(frame_number(key, &camera_path)?, camera);
    }
    Ok(SceneTruth { poses, cameras })
}

/// The model of `obj_id` from models/.
fn object_model(
    models: &Path,
    infos: &BTreeMap<String, ModelInfo>,
    obj_id: u32,
) -> Result<ObjectModel, HarnessError> {
    let info_path = models.join("models_info.json");
    let info = infos
        .get(&obj_id.to_string())
        .ok_or_else(|| HarnessError::DatasetFile {
            path: info_path.clone(),
            message: format!("no entry for obj_id {obj_id}, which test_targets_bop19.json lists"),
        })?;
    let symmetries = symmetry_transformations(info, MAX_SYM_DISC_STEP).map_err(|message| {
        HarnessError::DatasetFile {
            path: info_path.clone(),
            message: format!("obj_id {obj_id}: {message}"),
        }
    })?;
    let ply = models.join(format!("obj_{obj_id:06}.ply"));
    let text = std::fs::read_to_string(&ply).map_err(|e| HarnessError::io(&ply, e))?;
    Ok(ObjectModel {
        points: read_ply_vertices(&text, &ply)?,
        symmetries,
        diameter: info.diameter,
    })
}

/// What obj_id stands for in an artrack dataset.
fn object_name(obj_id: u32, header: &HeaderJson) -> String {
    let named = |list: &[String], base: u32| {
        obj_id
            .checked_sub(base)
            .and_then(|i| list.get(i as usize))
            .cloned()
    };
    if obj_id == scene::bop::BODY_OBJ_ID {
        return "body (root link)".into();
    }
    if let Some(n) = named(&header.object_names, scene::bop::OBJECT_OBJ_ID_BASE) {
        return format!("object {n}");
    }
    match named(&header.link_names, scene::bop_objects::LINK_OBJ_ID_BASE) {
        Some(n) if obj_id < scene::bop::OBJECT_OBJ_ID_BASE => format!("link {n}"),
        _ => format!("obj {obj_id}"),
    }
}

/// The errors of one target: `None` when it has no estimate.
struct TargetErrors {
    obj_id: u32,
    /// ADD, MSSD, MSPD.
    errors: Option<[f64; 3]>,
    /// MSPD thresholds scale with the image width.
    width: u32,
}

/// Scores the BOP19 results file `csv` on the dataset in `dataset` (module docs), reading at
/// most `max_bytes` of it.
pub fn score_bop_csv(dataset: &Path, csv: &Path, max_bytes: u64) -> Result<BopScore, HarnessError> {
    let text = eval::input::read_text(csv, max_bytes).map_err(|e| HarnessError::Estimates {
        path: csv.to_path_buf(),
        message: e.message,
    })?;
    let rows = parse_bop19_csv(&text, csv)?;
    score_bop_estimates(dataset, &rows)
}

/// [`score_bop_csv`] on rows already parsed.
pub fn score_bop_estimates(dataset: &Path, rows: &[BopEstimate]) -> Result<BopScore, HarnessError> {
    let header: HeaderJson = read_json(&dataset.join("dataset_artrack.json"), "the header")?;
    let scenes = header
        .cameras
        .iter()
        .map(|c| scene_truth(&dataset.join(&c.scene_folder), &c.name))
        .collect::<Result<Vec<_>, _>>()?;
    let targets_path = dataset.join("test_targets_bop19.json");
    let targets: Vec<TargetJson> = read_json(&targets_path, "the BOP19 targets")?;
    let models = dataset.join("models");
    let infos: BTreeMap<String, ModelInfo> =
        read_json(&models.join("models_info.json"), "the model descriptions")?;
    let mut objects = BTreeMap::new();
    for t in &targets {
        if let Entry::Vacant(slot) = objects.entry(t.obj_id) {
            slot.insert(object_model(&models, &infos, t.obj_id)?);
        }
    }
    let best = best_rows(rows);
    let per_target = targets
        .par_iter()
        .map(|t| target_errors(t, &scenes, &objects, &best, &targets_path))
        .collect::<Result<Vec<_>, _>>()?;
    let keys: std::collections::BTreeSet<_> = targets
        .iter()
        .map(|t| (t.scene_id, t.im_id, t.obj_id))
        .collect();
    let rows_ignored = rows
        .iter()
        .filter(|r| !keys.contains(&(r.scene_id, r.im_id, r.obj_id)))
        .count();
    Ok(BopScore {
        objects: objects
            .iter()
            .map(|(&id, model)| aggregate(id, object_name(id, &header), model, &per_target))
            .collect(),
        rows: rows.len(),
        rows_ignored,
    })
}

/// The highest-scoring row of each (scene_id, im_id, obj_id); the first on a tie.
fn best_rows(rows: &[BopEstimate]) -> BTreeMap<(usize, usize, u32), &BopEstimate> {
    let mut best: BTreeMap<(usize, usize, u32), &BopEstimate> = BTreeMap::new();
    for r in rows {
        let key = (r.scene_id, r.im_id, r.obj_id);
        if best.get(&key).is_none_or(|b| r.score > b.score) {
            best.insert(key, r);
        }
    }
    best
}

fn target_errors(
    t: &TargetJson,
    scenes: &[SceneTruth],
    objects: &BTreeMap<u32, ObjectModel>,
    best: &BTreeMap<(usize, usize, u32), &BopEstimate>,
    targets_path: &Path,
) -> Result<TargetErrors, HarnessError> {
    let missing = |what: &str| HarnessError::DatasetFile {
        path: targets_path.to_path_buf(),
        message: format!(
            "target scene {} image {} obj_id {}: {what}; regenerate the dataset",
            t.scene_id, t.im_id, t.obj_id
        ),
    };
    let scene = scenes
        .get(t.scene_id)
        .ok_or_else(|| missing("no such scene"))?;
    let camera = scene
        .cameras
        .get(&t.im_id)
        .ok_or_else(|| missing("no camera in scene_camera.json"))?;
    let gt = scene
        .poses
        .get(&t.im_id)
        .and_then(|p| p.get(&t.obj_id))
        .ok_or_else(|| missing("no pose in scene_gt.json"))?;
    let model = objects.get(&t.obj_id).ok_or_else(|| missing("no model"))?;
    let errors = best.get(&(t.scene_id, t.im_id, t.obj_id)).map(|e| {
        let project = |p: &Point3<f64>| camera.project_camera_point(p);
        [
            add(&e.pose, gt, &model.points),
            mssd(&e.pose, gt, &model.points, &model.symmetries),
            mspd(&e.pose, gt, &model.points, &model.symmetries, project),
        ]
    });
    Ok(TargetErrors {
        obj_id: t.obj_id,
        errors,
        width: camera.intrinsics().width,
    })
}

/// Mean of the values (`None` for none).
fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// One object's row from its targets' errors.
fn aggregate(
    obj_id: u32,
    name: String,
    model: &ObjectModel,
    per_target: &[TargetErrors],
) -> ObjectErrors {
    let mine: Vec<&TargetErrors> = per_target.iter().filter(|t| t.obj_id == obj_id).collect();
    let n = mine.len().max(1) as f64;
    let estimated: Vec<&TargetErrors> = mine
        .iter()
        .copied()
        .filter(|t| t.errors.is_some())
        .collect();
    let column = |i: usize| {
        estimated
            .iter()
            .filter_map(|t| t.errors.map(|e| e[i]))
            .collect::<Vec<_>>()
    };
    let d = model.diameter;
    // fraction of the targets whose error i is below the threshold at the image width
    let recall = |i: usize, threshold: &dyn Fn(u32) -> f64| {
        estimated
            .iter()
            .filter(|t| t.errors.is_some_and(|e| e[i] < threshold(t.width)))
            .count() as f64
            / n
    };
    let average_recall = |i: usize, threshold: &dyn Fn(f64, u32) -> f64| {
        (1..=THRESHOLDS)
            .map(|k| recall(i, &|w| threshold(k as f64, w)))
            .sum::<f64>()
            / THRESHOLDS as f64
    };
    ObjectErrors {
        obj_id,
        name,
        targets: mine.len(),
        estimated: estimated.len(),
        diameter_mm: d,
        add_mm_mean: mean(&column(0)),
        add_recall: recall(0, &|_| 0.1 * d),
        mssd_mm_mean: mean(&column(1)),
        mssd_ar: average_recall(1, &|k, _| k * 0.05 * d),
        mspd_px_mean: mean(&column(2)),
        mspd_ar: average_recall(2, &|k, w| k * 5.0 * f64::from(w) / 640.0),
    }
}

/// The BOP19 rows of the true poses of every target of `dataset` (score 1, time -1): what a
/// perfect 6-D method would write; tests and users check the scorer with it.
pub fn truth_as_bop_rows(dataset: &Path) -> Result<Vec<BopEstimate>, HarnessError> {
    let header: HeaderJson = read_json(&dataset.join("dataset_artrack.json"), "the header")?;
    let targets: Vec<TargetJson> = read_json(
        &dataset.join("test_targets_bop19.json"),
        "the BOP19 targets",
    )?;
    let mut out = Vec::with_capacity(targets.len());
    let mut scenes: BTreeMap<usize, SceneTruth> = BTreeMap::new();
    for t in &targets {
        if let Entry::Vacant(slot) = scenes.entry(t.scene_id) {
            let camera =
                header
                    .cameras
                    .get(t.scene_id)
                    .ok_or_else(|| HarnessError::DatasetFile {
                        path: dataset.join("test_targets_bop19.json"),
                        message: format!("scene {} is not a camera of the dataset", t.scene_id),
                    })?;
            slot.insert(scene_truth(
                &dataset.join(&camera.scene_folder),
                &camera.name,
            )?);
        }
        if let Some(pose) = scenes
            .get(&t.scene_id)
            .and_then(|s| s.poses.get(&t.im_id))
            .and_then(|p| p.get(&t.obj_id))
        {
            out.push(BopEstimate {
                scene_id: t.scene_id,
                im_id: t.im_id,
                obj_id: t.obj_id,
                score: 1.0,
                pose: *pose,
                time_s: -1.0,
            });
        }
    }
    Ok(out)
}

/// Rows as a BOP19 results file.
pub fn bop19_csv(rows: &[BopEstimate]) -> String {
    let mut out = format!("{}\n", crate::bop_errors::BOP19_HEADER);
    for r in rows {
        let m = &r.pose.r;
        let rot: Vec<String> = (0..3)
            .flat_map(|i| (0..3).map(move |j| format!("{:.17e}", m[(i, j)])))
            .collect();
        out.push_str(&format!(
            "{},{},{},{},{},{:.17e} {:.17e} {:.17e},{}\n",
            r.scene_id,
            r.im_id,
            r.obj_id,
            r.score,
            rot.join(" "),
            r.pose.t.x,
            r.pose.t.y,
            r.pose.t.z,
            r.time_s
        ));
    }
    out
}
