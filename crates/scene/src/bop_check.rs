//! Whether a dataset has every file the BOP toolkit's evaluation and visualisation scripts
//! read beyond what [`crate::check_dataset`] checks (the artrack layout): `camera.json`,
//! `models/models_info.json` and one `models/obj_NNNNNN.ply` per obj_id of `scene_gt.json`,
//! per camera folder `scene_gt_info.json` with one entry (bbox_obj, bbox_visib, px_count_all,
//! px_count_valid, px_count_visib, visib_fract) per `scene_gt` entry, and `mask/` PNGs beside
//! `mask_visib/` ones; `test_targets_bop19.json`. Datasets written before these files existed
//! pass the artrack check and fail this one, naming what is missing.

use crate::dataset_check::{DatasetDamage, DatasetProblem};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// What the BOP check found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BopFiles {
    /// The obj_ids of scene_gt.json that have a model.
    pub obj_ids: Vec<u32>,
    /// scene_gt entries with an info entry and both masks.
    pub annotations: usize,
}

const INFO_KEYS: [&str; 6] = [
    "bbox_obj",
    "bbox_visib",
    "px_count_all",
    "px_count_valid",
    "px_count_visib",
    "visib_fract",
];

struct Problems(Vec<DatasetProblem>);

impl Problems {
    fn add(&mut self, path: &Path, message: impl Into<String>) {
        self.0.push(DatasetProblem {
            path: path.to_path_buf(),
            message: message.into(),
        });
    }

    /// The JSON in `path`, or a problem.
    fn json(&mut self, path: &Path, what: &str) -> Option<Value> {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) => {
                self.add(path, format!("{what} cannot be read ({e}); regenerate the dataset with `artrack generate`, which writes it"));
                return None;
            }
        };
        match serde_json::from_str(&text) {
            Ok(v) => Some(v),
            Err(e) => {
                self.add(path, format!("not valid JSON: {e}"));
                None
            }
        }
    }
}

/// The scene folders the artrack header lists (`000000`, ...), or every six-digit folder.
fn scene_folders(dir: &Path) -> Vec<PathBuf> {
    let mut folders: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.is_dir()
                        && p.file_name()
                            .and_then(|n| n.to_str())
                            .is_some_and(|n| n.len() == 6 && n.bytes().all(|b| b.is_ascii_digit()))
                })
                .collect()
        })
        .unwrap_or_default();
    folders.sort();
    folders
}

/// Checks the BOP toolkit's files of the dataset in `dir` (see the module docs).
pub fn check_bop_files(dir: impl AsRef<Path>) -> Result<BopFiles, DatasetDamage> {
    let dir = dir.as_ref();
    let mut p = Problems(Vec::new());
    if let Some(cam) = p.json(&dir.join("camera.json"), "camera.json") {
        for key in ["fx", "fy", "cx", "cy", "width", "height"] {
            if !cam[key].is_number() {
                p.add(
                    &dir.join("camera.json"),
                    format!("`{key}` is missing or not a number"),
                );
            }
        }
    }
    let info_path = dir.join("models").join("models_info.json");
    let models_info = p.json(&info_path, "models_info.json");
    p.json(
        &dir.join("test_targets_bop19.json"),
        "test_targets_bop19.json",
    );
    let mut obj_ids = BTreeSet::new();
    let mut annotations = 0;
    let folders = scene_folders(dir);
    if folders.is_empty() {
        p.add(dir, "no scene folder (000000, ...)");
    }
    for folder in &folders {
        let Some(gt) = p.json(&folder.join("scene_gt.json"), "scene_gt.json") else {
            continue;
        };
        let info_file = folder.join("scene_gt_info.json");
        let info = p
            .json(&info_file, "scene_gt_info.json")
            .unwrap_or(Value::Null);
        for (im, entries) in gt.as_object().into_iter().flatten() {
            let entries = entries.as_array().map(Vec::as_slice).unwrap_or_default();
            let infos = info[im.as_str()]
                .as_array()
                .map(Vec::as_slice)
                .unwrap_or_default();
            if !info.is_null() && infos.len() != entries.len() {
                p.add(
                    &info_file,
                    format!(
                        "frame {im}: {} entries, scene_gt.json has {}",
                        infos.len(),
                        entries.len()
                    ),
                );
            }
            for (gt_id, e) in entries.iter().enumerate() {
                if let Some(id) = e["obj_id"].as_u64().and_then(|v| u32::try_from(v).ok()) {
                    obj_ids.insert(id);
                }
                if let Some(i) = infos.get(gt_id) {
                    for key in INFO_KEYS.iter().filter(|k| i.get(**k).is_none()) {
                        p.add(&info_file, format!("frame {im}, entry {gt_id}: no `{key}`"));
                    }
                }
                let Ok(im_id) = im.parse::<usize>() else {
                    continue;
                };
                let name = format!("{im_id:06}_{gt_id:06}.png");
                for sub in ["mask", "mask_visib"] {
                    let path = folder.join(sub).join(&name);
                    if !path.is_file() {
                        p.add(&path, "missing");
                    }
                }
                annotations += 1;
            }
        }
    }
    for id in &obj_ids {
        let ply = dir.join("models").join(format!("obj_{id:06}.ply"));
        if !std::fs::read(&ply).is_ok_and(|b| b.starts_with(b"ply")) {
            p.add(
                &ply,
                format!("no PLY model for obj_id {id} of scene_gt.json"),
            );
        }
        if let Some(info) = &models_info
            && !info[id.to_string()]["diameter"].is_number()
        {
            p.add(&info_path, format!("obj_id {id}: no `diameter`"));
        }
    }
    if p.0.is_empty() {
        Ok(BopFiles {
            obj_ids: obj_ids.into_iter().collect(),
            annotations,
        })
    } else {
        Err(DatasetDamage {
            dir: dir.to_path_buf(),
            problems: p.0,
        })
    }
}
