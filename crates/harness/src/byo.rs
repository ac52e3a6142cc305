//! Bring your own tracker: scores estimates made outside artrack (a Python or C++ tracker) on
//! a dataset written by `artrack generate`, with the same metrics and results format as
//! `artrack run`. The estimates format is documented in crates/harness/ESTIMATES.md.
//!
//! The truth is read back from the dataset itself (dataset_artrack.json, and per camera
//! scene_camera.json and scene_gt_artrack.json), never regenerated, so the score is of what
//! is on disk. The body model is loaded from the file the dataset names and placed with the
//! dataset's own root-link pose; its forward kinematics must reproduce the dataset's link
//! poses, or the dataset is refused.

use crate::error::HarnessError;
use crate::scenes::AxialDepth;
use crate::suite::default_bodies;
use eval::results::RunStatus;
use eval::truth::{DepthNoise, KeypointPx, ObservationNoise, SequenceTruth, TruthFrame};
use eval::{FrameRecord, Protocol, ReportInput, ResultsStore, RunRecord, ScoreConfig, Scorer};
use kinematics::{BaseKind, Camera, Intrinsics, Model, Pose, Projection};
use nalgebra::{Matrix3, Point3, Rotation3, Translation3, Vector3};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use track_api::{Estimate, TargetEstimate};

/// The format tag of estimates files.
pub const ESTIMATES_FORMAT: &str = "artrack-estimates/1";

/// How to score a dataset.
#[derive(Clone, Debug, PartialEq)]
pub struct ScoreDatasetOptions {
    /// The body model file, when the one the dataset names cannot be found.
    pub model: Option<PathBuf>,
    /// Pixel noise of the keypoint observations the Cramér-Rao floor assumes (px).
    pub pixel_sigma_px: f64,
    /// Scoring parameters.
    pub score: ScoreConfig,
    /// Where to write results.json, the per-frame CSV and the report (`None`: nothing is
    /// written).
    pub out: Option<PathBuf>,
    /// Largest estimates file read, bytes (larger ones are refused before reading).
    pub max_estimates_bytes: u64,
}

impl Default for ScoreDatasetOptions {
    fn default() -> Self {
        Self {
            model: None,
            pixel_sigma_px: 1.5,
            score: ScoreConfig::default(),
            out: None,
            max_estimates_bytes: eval::input::MAX_JSON_BYTES,
        }
    }
}

/// A scored estimates file.
#[derive(Clone, Debug, PartialEq)]
pub struct ScoredDataset {
    /// The run, as results.json records it.
    pub record: RunRecord,
    /// Its per-frame records.
    pub frames: Vec<FrameRecord>,
}

#[derive(Deserialize)]
pub(crate) struct Header {
    pub scenario: String,
    pub model: String,
    pub model_file: PathBuf,
    pub seed: u64,
    pub frame_rate_hz: f64,
    pub cameras: Vec<CameraEntry>,
    /// Object names (the scene_gt entries after the body), when the dataset has objects.
    #[serde(default)]
    pub object_names: Vec<String>,
    /// Their roles (`occluder`, `distractor`), in datasets written since they were added.
    #[serde(default)]
    pub object_roles: Vec<String>,
}

#[derive(Deserialize)]
pub(crate) struct CameraEntry {
    pub name: String,
    pub scene_folder: String,
    /// The sensor as text (datasets of every version).
    depth_sensor: String,
    /// The depth model as data (datasets written since it was added).
    #[serde(default)]
    depth_model: Option<DepthModel>,
}

/// A dataset camera's `depth_model`.
#[derive(Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
enum DepthModel {
    Perfect,
    KinectV1(AxialDepth),
}

impl CameraEntry {
    /// The Cramér-Rao floor's depth model of this camera: the dataset's own parameters, or
    /// for datasets that predate `depth_model`, the default Kinect-v1 model when the sensor's
    /// text names it.
    fn depth_noise(&self) -> DepthNoise {
        match &self.depth_model {
            Some(DepthModel::Perfect) => DepthNoise::Unused,
            Some(DepthModel::KinectV1(p)) => p.noise(),
            None if self.depth_sensor.starts_with("KinectV1") => DepthNoise::KINECT_V1,
            None => DepthNoise::Unused,
        }
    }
}

#[derive(Deserialize)]
#[allow(non_snake_case)]
pub(crate) struct CameraJson {
    cam_K: [f64; 9],
    cam_R_w2c: [f64; 9],
    cam_t_w2c: [f64; 3],
    width: u32,
    height: u32,
    #[serde(default)]
    artrack_projection: Option<String>,
}

#[derive(Deserialize)]
struct PoseJson {
    #[serde(rename = "R")]
    r: [f64; 9],
    t_m: [f64; 3],
}

#[derive(Deserialize)]
struct Counts {
    visible_px: u64,
    unoccluded_px: u64,
}

#[derive(Deserialize)]
struct LinkJson {
    world_from_link: PoseJson,
}

#[derive(Deserialize)]
pub(crate) struct KeypointJson {
    pub world_m: [f64; 3],
    pub pixel: Option<[f64; 2]>,
    pub visible: bool,
    /// Depth in the camera (m); absent in converted datasets that do not know it.
    #[serde(default)]
    pub depth_m: Option<f64>,
    /// Whether the projection is inside the image (default: it has a pixel).
    #[serde(default)]
    pub in_image: Option<bool>,
}

#[derive(Deserialize)]
pub(crate) struct FrameJson {
    pub time_s: f64,
    pub state_raw: Vec<f64>,
    body: Counts,
    links: Vec<LinkJson>,
    pub keypoints: Vec<KeypointJson>,
}

/// The estimates file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EstimatesFile {
    format: String,
    tracker: String,
    #[serde(default)]
    paper: Option<String>,
    #[serde(default)]
    initialised_from_ground_truth: bool,
    #[serde(default)]
    uses_simulated_detector: bool,
    frames: Vec<EstimateJson>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum StateJson {
    Raw(Vec<f64>),
    Named(BTreeMap<String, f64>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EstimateJson {
    frame: usize,
    #[serde(default)]
    state: Option<StateJson>,
    #[serde(default)]
    targets: Vec<TargetEstimate>,
    #[serde(default = "one")]
    confidence: f64,
    #[serde(default)]
    lost: bool,
    #[serde(default)]
    iterations: u32,
    #[serde(default)]
    ms: Option<f64>,
}

fn one() -> f64 {
    1.0
}

/// Reads a dataset file written by `artrack generate`.
fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, HarnessError> {
    eval::input::read_json(path).map_err(|e| HarnessError::DatasetFile {
        path: path.to_path_buf(),
        message: format!("not what `artrack generate` writes: {}", e.message),
    })
}

/// Reads the estimates file within the budget of `options`.
fn read_estimates(
    path: &Path,
    options: &ScoreDatasetOptions,
    model: &Model,
    frames: usize,
) -> Result<ParsedEstimates, HarnessError> {
    let text = eval::input::read_text(path, options.max_estimates_bytes).map_err(|e| {
        HarnessError::Estimates {
            path: path.to_path_buf(),
            message: e.message,
        }
    })?;
    parse_estimates(&text, path, model, frames)
}

/// An estimates file, checked against a model and a frame count.
#[derive(Clone, Debug, PartialEq)]
pub struct ParsedEstimates {
    /// The tracker's name.
    pub tracker: String,
    /// What it implements.
    pub paper: Option<String>,
    /// Whether it was given the frame-0 state.
    pub initialised_from_ground_truth: bool,
    /// Whether it read the simulated detector.
    pub uses_simulated_detector: bool,
    /// One estimate per frame (frames the file leaves out have none).
    pub estimates: Vec<Estimate>,
    /// Per-frame times, when every frame has one.
    pub ms: Option<Vec<f64>>,
}

/// Parses estimates-file text (read from `path`) for `model` over `frames` frames, holding
/// every field to its documented range (crates/harness/ESTIMATES.md): the checks `score`
/// runs, without a dataset.
pub fn parse_estimates(
    text: &str,
    path: &Path,
    model: &Model,
    frames: usize,
) -> Result<ParsedEstimates, HarnessError> {
    let bad = |message: String| HarnessError::Estimates {
        path: path.to_path_buf(),
        message,
    };
    let file: EstimatesFile = eval::input::parse_json(text, path).map_err(|e| bad(e.message))?;
    if file.format != ESTIMATES_FORMAT {
        return Err(bad(format!(
            "format `{}` is not `{ESTIMATES_FORMAT}`",
            file.format
        )));
    }
    if file.tracker.trim().is_empty() {
        return Err(bad(
            "`tracker` is empty: name the tracker (results.json and the report use it)".into(),
        ));
    }
    let (estimates, ms) = estimates_per_frame(&file, model, frames).map_err(bad)?;
    Ok(ParsedEstimates {
        tracker: file.tracker,
        paper: file.paper,
        initialised_from_ground_truth: file.initialised_from_ground_truth,
        uses_simulated_detector: file.uses_simulated_detector,
        estimates,
        ms,
    })
}

fn pose(rows: &[f64; 9], t: Vector3<f64>) -> Pose {
    Pose::from_parts(
        Translation3::from(t),
        Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(rows)),
    )
}

/// A dataset read back: its header, per camera its frames' ground truth, and the scorer's
/// truth built from them (the body model placed and checked against the link poses).
pub(crate) struct LoadedDataset {
    pub header: Header,
    pub per_camera: Vec<BTreeMap<usize, FrameJson>>,
    pub truth: SequenceTruth,
}

/// Reads the dataset in `dataset` (after [`scene::check_dataset`]) with the palm and forearm
/// links of `bodies` (by model name).
pub(crate) fn load_dataset(
    dataset: &Path,
    options: &ScoreDatasetOptions,
    bodies: &BTreeMap<String, crate::suite::BodySection>,
) -> Result<LoadedDataset, HarnessError> {
    scene::check_dataset(dataset)?;
    let header_path = dataset.join("dataset_artrack.json");
    let header: Header = read_json(&header_path)?;
    let bad = |path: &Path, message: String| HarnessError::DatasetFile {
        path: path.to_path_buf(),
        message,
    };
    let mut cameras = Vec::new();
    let mut per_camera: Vec<BTreeMap<usize, FrameJson>> = Vec::new();
    for entry in &header.cameras {
        let folder = dataset.join(&entry.scene_folder);
        let camera_path = folder.join("scene_camera.json");
        let camera_json: BTreeMap<String, CameraJson> = read_json(&camera_path)?;
        let c = camera_json
            .values()
            .next()
            .ok_or_else(|| bad(&camera_path, "no frame in scene_camera.json".into()))?;
        cameras.push(Arc::new(
            camera_of(&entry.name, c).map_err(|m| bad(&camera_path, m))?,
        ));
        let gt_path = folder.join("scene_gt_artrack.json");
        let frames: BTreeMap<String, FrameJson> = read_json(&gt_path)?;
        let frames = frames
            .into_iter()
            .map(|(k, v)| k.parse::<usize>().map(|f| (f, v)))
            .collect::<Result<BTreeMap<_, _>, _>>()
            .map_err(|e| bad(&gt_path, format!("frame keys must be numbers: {e}")))?;
        per_camera.push(frames);
    }
    let first = per_camera
        .first()
        .ok_or_else(|| bad(&header_path, "the dataset has no camera".into()))?;
    let frame_ids: Vec<usize> = first.keys().copied().collect();
    if frame_ids.iter().enumerate().any(|(i, f)| i != *f) {
        return Err(bad(
            &header_path,
            "frames must be complete from 0 (the dataset was interrupted?); regenerate it".into(),
        ));
    }
    let model = Arc::new(place_model(dataset, &header, first, options)?);
    let frames = frame_ids
        .iter()
        .map(|&f| truth_frame(&model, &per_camera, f))
        .collect::<Result<Vec<_>, String>>()
        .map_err(|m| bad(&header_path, m))?;
    let body = bodies.get(&header.model);
    let link = |name: Option<&String>| name.and_then(|n| model.link_id(n).ok());
    let truth = SequenceTruth {
        palm_link: link(body.and_then(|b| b.palm_link.as_ref())),
        forearm_link: link(body.and_then(|b| b.forearm_link.as_ref())),
        model: model.clone(),
        cameras,
        frame_rate_hz: header.frame_rate_hz,
        frames,
        noise: ObservationNoise {
            keypoint_sigma_px: Some(options.pixel_sigma_px),
            depth: header
                .cameras
                .iter()
                .map(CameraEntry::depth_noise)
                .collect(),
        },
    };
    Ok(LoadedDataset {
        header,
        per_camera,
        truth,
    })
}

/// Scores `estimates` (an estimates file) on the dataset in `dataset`.
pub fn score_dataset(
    dataset: &Path,
    estimates: &Path,
    options: &ScoreDatasetOptions,
) -> Result<ScoredDataset, HarnessError> {
    let LoadedDataset { header, truth, .. } = load_dataset(dataset, options, &default_bodies())?;
    let model = truth.model.clone();
    let file = read_estimates(estimates, options, &model, truth.frames.len())?;
    let (list, ms) = (&file.estimates, &file.ms);
    let floor_model = truth.noise.describe();
    let scorer = Scorer::new(Arc::new(truth), options.score.clone())?;
    let score = scorer.score(list, ms.as_deref().map(eval::FrameTimes::wall))?;
    let mut labels = vec![if file.initialised_from_ground_truth {
        "initialised from ground truth".to_string()
    } else {
        "self-initialised".to_string()
    }];
    if file.uses_simulated_detector {
        labels.push("fed by a simulated detector (not a CNN)".to_string());
    }
    labels.push("scored from an estimates file (bring your own tracker)".to_string());
    let record = RunRecord {
        scenario: header.scenario.clone(),
        tracker: file.tracker.clone(),
        seed: header.seed,
        status: RunStatus::Ok,
        reason: None,
        frames: list.len(),
        metrics: score.metrics,
        protocol: Protocol {
            reference: false,
            paper: file.paper.unwrap_or_default(),
            labels,
            floor_model: Some(floor_model),
            ..Protocol::default()
        },
    };
    if let Some(out) = &options.out {
        let mut store = ResultsStore::create(out, &format!("score {}", header.scenario))?;
        store.record(record.clone(), score.frames.clone())?;
        store.finish()?;
        let report = eval::build_report(&ReportInput {
            results: store.results(),
            frames: store.all_frames(),
            overlays: &[],
            notes: &[format!(
                "Estimates {} scored on dataset {}.",
                estimates.display(),
                dataset.display()
            )],
        });
        eval::write_report(out, &report)?;
    }
    Ok(ScoredDataset {
        record,
        frames: score.frames,
    })
}

pub(crate) fn camera_of(name: &str, c: &CameraJson) -> Result<Camera, String> {
    let camera_from_world = pose(&c.cam_R_w2c, Vector3::from(c.cam_t_w2c) / 1000.0);
    let projection = match c.artrack_projection.as_deref() {
        Some("orthographic") => Projection::Orthographic,
        _ => Projection::Pinhole,
    };
    let k = &c.cam_K;
    Camera::new(
        name,
        Intrinsics {
            fx: k[0],
            fy: k[4],
            cx: k[2],
            cy: k[5],
            width: c.width,
            height: c.height,
        },
        projection,
        camera_from_world.inverse(),
    )
    .map_err(|e| e.to_string())
}

/// The model the dataset names, placed where the dataset's root link is, and checked against
/// the dataset's link poses.
fn place_model(
    dataset: &Path,
    header: &Header,
    frames: &BTreeMap<usize, FrameJson>,
    options: &ScoreDatasetOptions,
) -> Result<Model, HarnessError> {
    let file_name = header
        .model_file
        .file_name()
        .map(PathBuf::from)
        .unwrap_or_default();
    let candidates: Vec<PathBuf> = options
        .model
        .iter()
        .cloned()
        .chain([
            header.model_file.clone(),
            dataset.join(&header.model_file),
            dataset.join("..").join("robots").join(&file_name),
            PathBuf::from("robots").join(&file_name),
        ])
        .collect();
    let Some(path) = candidates.iter().find(|p| p.is_file()) else {
        return Err(HarnessError::Estimates {
            path: dataset.join("dataset_artrack.json"),
            message: format!(
                "cannot find the body model {}; tried {}; give the model file explicitly",
                header.model_file.display(),
                candidates
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        });
    };
    let model = kinematics::load_model(path).map_err(|e| HarnessError::Estimates {
        path: path.clone(),
        message: e.to_string(),
    })?;
    let fail = |message: String| HarnessError::Estimates {
        path: dataset.join("dataset_artrack.json"),
        message,
    };
    let Some(first) = frames.values().next() else {
        return Err(fail("the dataset has no frame".into()));
    };
    let root = first
        .links
        .first()
        .map(|l| pose(&l.world_from_link.r, Vector3::from(l.world_from_link.t_m)))
        .ok_or_else(|| fail("frame 0 has no link poses".into()))?;
    let placed = match model.base() {
        BaseKind::Floating => model,
        BaseKind::Fixed => model.with_world_from_base(root),
        BaseKind::Planar => {
            let q = &first.state_raw;
            let (x, y, yaw) = (q.first().copied(), q.get(1).copied(), q.get(2).copied());
            let (Some(x), Some(y), Some(yaw)) = (x, y, yaw) else {
                return Err(fail("a planar base needs x, y, yaw in the state".into()));
            };
            let local = Pose::from_parts(
                Translation3::new(x, y, 0.0),
                Rotation3::from_axis_angle(&Vector3::z_axis(), yaw),
            );
            model.with_world_from_base(root * local.inverse())
        }
    };
    // forward kinematics must reproduce the dataset's link poses
    for (f, frame) in frames {
        let poses = placed
            .forward(&frame.state_raw)
            .map_err(|e| fail(format!("frame {f}: {e}")))?;
        for (i, l) in frame.links.iter().enumerate() {
            let expected = Vector3::from(l.world_from_link.t_m);
            let got = poses.all().get(i).map(|p| p.translation.vector);
            if got.is_none_or(|g| (g - expected).norm() > 1e-6) {
                return Err(fail(format!(
                    "the model {} does not reproduce link {i} of frame {f}: give the model the dataset was generated with",
                    path.display()
                )));
            }
        }
    }
    Ok(placed)
}

fn truth_frame(
    model: &Model,
    per_camera: &[BTreeMap<usize, FrameJson>],
    f: usize,
) -> Result<TruthFrame, String> {
    let missing = || format!("frame {f} is missing from a camera's scene_gt_artrack.json");
    let first = per_camera
        .first()
        .and_then(|c| c.get(&f))
        .ok_or_else(missing)?;
    let mut keypoints_px = Vec::new();
    let (mut visible, mut unoccluded) = (0u64, 0u64);
    for camera in per_camera {
        let frame = camera.get(&f).ok_or_else(missing)?;
        keypoints_px.push(
            frame
                .keypoints
                .iter()
                .map(|k| KeypointPx {
                    pixel: k.pixel,
                    visible: k.visible,
                })
                .collect(),
        );
        visible += frame.body.visible_px;
        unoccluded += frame.body.unoccluded_px;
    }
    if first.keypoints.len() != model.keypoints().len() || first.links.len() != model.links().len()
    {
        return Err(format!(
            "frame {f}: {} keypoints and {} links, the model has {} and {}",
            first.keypoints.len(),
            first.links.len(),
            model.keypoints().len(),
            model.links().len()
        ));
    }
    Ok(TruthFrame {
        time_s: first.time_s,
        state: first.state_raw.clone(),
        world_from_link: first
            .links
            .iter()
            .map(|l| pose(&l.world_from_link.r, Vector3::from(l.world_from_link.t_m)))
            .collect(),
        keypoints_world: first
            .keypoints
            .iter()
            .map(|k| Point3::from(k.world_m))
            .collect(),
        keypoints_px,
        body_occluded_fraction: if unoccluded == 0 {
            0.0
        } else {
            (1.0 - visible as f64 / unoccluded as f64).clamp(0.0, 1.0)
        },
        targets: Vec::new(),
    })
}

/// One estimate per frame (frames the file leaves out have none) and, when every frame has
/// one, the times.
fn estimates_per_frame(
    file: &EstimatesFile,
    model: &Model,
    frames: usize,
) -> Result<(Vec<Estimate>, Option<Vec<f64>>), String> {
    let layout = model.layout();
    let mut list = vec![Estimate::default(); frames];
    let mut seen = vec![false; frames];
    let mut ms = vec![None; frames];
    for (i, e) in file.frames.iter().enumerate() {
        let f = e.frame;
        if f >= frames {
            return Err(format!(
                "frame {f} does not exist: the dataset has {frames} frames (0..{frames})"
            ));
        }
        if std::mem::replace(&mut seen[f], true) {
            return Err(format!("frame {f} appears twice"));
        }
        let state = match &e.state {
            None => None,
            Some(StateJson::Raw(v)) => {
                if v.len() != layout.len() {
                    return Err(format!(
                        "frame {f}: the state has {} values; the model {} has {} ({})",
                        v.len(),
                        model.name(),
                        layout.len(),
                        layout
                            .params()
                            .iter()
                            .map(|p| p.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
                Some(v.clone())
            }
            Some(StateJson::Named(map)) => {
                if let Some(unknown) = map.keys().find(|k| layout.index_of(k).is_none()) {
                    return Err(format!(
                        "frame {f}: `{unknown}` is not a state parameter of {}",
                        model.name()
                    ));
                }
                let values: Result<Vec<f64>, String> = layout
                    .params()
                    .iter()
                    .map(|p| {
                        map.get(&p.name)
                            .copied()
                            .ok_or_else(|| format!("frame {f}: the state lacks `{}`", p.name))
                    })
                    .collect();
                Some(values?)
            }
        };
        if let Some(s) = &state {
            layout
                .validate(s)
                .map_err(|err| format!("frame {f}: {err}"))?;
        }
        let estimate = Estimate {
            state,
            targets: e.targets.clone(),
            confidence: e.confidence,
            lost: e.lost,
            iterations: e.iterations,
        };
        if let Some(v) = estimate.first_violation() {
            return Err(format!("frames[{i}] (frame {f}): {v}"));
        }
        if let Some(t) = e.ms.filter(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(format!(
                "frames[{i}] (frame {f}): ms = {t}: allowed a finite number >= 0 (milliseconds)"
            ));
        }
        list[f] = estimate;
        ms[f] = e.ms;
    }
    let ms: Option<Vec<f64>> = ms.into_iter().collect();
    Ok((list, ms))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(json: &str) -> CameraEntry {
        serde_json::from_str(json).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn the_floor_uses_the_datasets_own_depth_model() {
        let custom = camera(
            r#"{"name": "c", "scene_folder": "000000", "depth_sensor": "KinectV1(..)",
                "depth_model": {"model": "kinect_v1", "axial_base_m": 0.002,
                "axial_quadratic": 0.003, "min_range_m": 0.5, "max_range_m": 3.0,
                "disparity_step_px": 0.25, "focal_px": 500.0, "baseline_m": 0.1}}"#,
        );
        assert_eq!(
            custom.depth_noise(),
            DepthNoise::Axial {
                base_m: 0.002,
                quadratic_per_m: 0.003,
                offset_m: 0.4,
                min_m: 0.5,
                max_m: 3.0,
                quantisation_per_m: 0.25 / (500.0 * 0.1),
            }
        );
        let perfect = camera(
            r#"{"name": "c", "scene_folder": "000000", "depth_sensor": "Perfect",
                "depth_model": {"model": "perfect"}}"#,
        );
        assert_eq!(perfect.depth_noise(), DepthNoise::Unused);
        // datasets written before `depth_model` existed: the sensor's name decides
        let legacy =
            camera(r#"{"name": "c", "scene_folder": "000000", "depth_sensor": "KinectV1(..)"}"#);
        assert_eq!(legacy.depth_noise(), DepthNoise::KINECT_V1);
    }
}
