//! Datasets as a [`SequenceSource`]: [`run_dataset`] runs the suite's trackers over
//! a folder in artrack's dataset layout (what `artrack generate` writes, or a recording
//! converted to it: docs/datasets.md) with the body model it names, scored with the same
//! metrics and report as a rendered scenario.
//!
//! What trackers see is read from the files: per frame and camera the colour (`rgb/`) and
//! depth (`depth/`, millimetres) images, the camera of `scene_camera.json`, and the simulated
//! detector's output made from the keypoint truth of `scene_gt_artrack.json`, with the
//! occluder and distractor pixels of the objects' `mask_visib/` masks, exactly as the scene
//! source makes it from the renderer's labels. The scorer's truth is read as `artrack score`
//! reads it ([`crate::byo`]). A dataset holds one seed (its header's); the suite's `seeds`
//! do not apply.
//!
//! The one difference from running the scenario directly: depth on disk is in whole
//! millimetres, so trackers that read depth see it quantised (the others see the same bytes).

use crate::byo::{LoadedDataset, ScoreDatasetOptions, load_dataset};
use crate::error::HarnessError;
use crate::registry::Registry;
use crate::runner::{RunOptions, ScenarioInfo, SequenceSource, SuiteOutcome, run_suite_with};
use crate::sequence::{FrameStream, RenderedSequence, SequenceHeader};
use crate::suite::Suite;
use detector::{Detector, DetectorFrame, DetectorTruth, FrameKey, SimulatedDetector};
use eval::{ScoreConfig, Scorer, SequenceTruth};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use track_api::{Observation, View};
use vision::LabelImage;

/// Runs the suite's trackers (or `options.trackers`) on the dataset in `dir`, with the
/// suite's detector and scoring parameters (the command-line flag `artrack run --dataset`
/// is not wired yet).
pub fn run_dataset(dir: &Path, options: &RunOptions) -> Result<SuiteOutcome, HarnessError> {
    let suite = Suite::load(&options.suite)?;
    let registry = Registry::for_suite(&suite)?;
    let source = DatasetSource::load(dir, &suite)?;
    let options = RunOptions {
        seeds: Some(1),
        scenarios: None,
        frames: None,
        ..options.clone()
    };
    run_suite_with(&suite, &registry, &source, &options)
}

/// A dataset folder, its truth read once; images are read when the runner asks for them.
pub struct DatasetSource {
    dir: PathBuf,
    loaded: LoadedDataset,
    infos: Vec<ScenarioInfo>,
    inputs: Vec<(String, Vec<u8>)>,
    detector: SimulatedDetector,
    score: ScoreConfig,
}

impl DatasetSource {
    /// Reads and checks the dataset in `dir` with the detector, scoring and body sections
    /// of `suite`.
    pub fn load(dir: &Path, suite: &Suite) -> Result<Self, HarnessError> {
        let options = ScoreDatasetOptions {
            pixel_sigma_px: suite.detector.keypoints.pixel_sigma_px,
            ..ScoreDatasetOptions::default()
        };
        let loaded = load_dataset(dir, &options, &suite.bodies)?;
        let header = &loaded.header;
        let infos = vec![ScenarioInfo {
            name: header.scenario.clone(),
            model: header.model.clone(),
            frames: loaded.truth.frames.len(),
            base_seed: header.seed,
            trackers: None,
            dof: loaded.truth.model.layout().tangent_len(),
            image_sizes: loaded
                .truth
                .cameras
                .iter()
                .map(|c| [c.intrinsics().width, c.intrinsics().height])
                .collect(),
        }];
        let header_path = dir.join("dataset_artrack.json");
        let bytes = std::fs::read(&header_path).map_err(|e| HarnessError::io(&header_path, e))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            inputs: vec![(header.scenario.clone(), bytes)],
            infos,
            loaded,
            detector: SimulatedDetector::new(suite.detector.clone())?,
            score: suite.scoring.score_config(),
        })
    }

    fn file_error(&self, path: &Path, message: String) -> HarnessError {
        HarnessError::DatasetFile {
            path: path.to_path_buf(),
            message,
        }
    }

    /// The segmentation the detector reads: each object's label (`1000 + k`) where its
    /// `mask_visib` mask (scene_gt entry `1 + k`) is set, 0 elsewhere.
    fn object_labels(
        &self,
        folder: &Path,
        frame: usize,
        size: (usize, usize),
    ) -> Result<LabelImage, HarnessError> {
        let mut labels = LabelImage::new(size.0, size.1, 0);
        for k in 0..self.loaded.header.object_names.len() {
            let path = folder
                .join("mask_visib")
                .join(format!("{frame:06}_{:06}.png", k + 1));
            let mask =
                vision::io::read_mask(&path).map_err(|e| self.file_error(&path, e.to_string()))?;
            if mask.size() != size {
                return Err(self.file_error(
                    &path,
                    format!("{:?} pixels, the camera has {size:?}", mask.size()),
                ));
            }
            let label = render::scene::object_label(k);
            for (l, &m) in labels.as_mut_slice().iter_mut().zip(mask.as_slice()) {
                if m {
                    *l = label;
                }
            }
        }
        Ok(labels)
    }

    /// Object k is a distractor (datasets without roles: none is).
    fn is_distractor(&self, label: u16) -> bool {
        let roles = &self.loaded.header.object_roles;
        (0..roles.len())
            .any(|k| roles[k] == "distractor" && render::scene::object_label(k) == label)
    }

    fn is_object(&self, label: u16) -> bool {
        (0..self.loaded.header.object_names.len()).any(|k| render::scene::object_label(k) == label)
    }

    /// The views and the detector's truth of frame `f`.
    fn frame_inputs(&self, f: usize) -> Result<(Vec<View>, DetectorTruth), HarnessError> {
        let truth = &self.loaded.truth;
        let mut views = Vec::new();
        let mut cameras = Vec::new();
        for ((entry, camera), frames) in self
            .loaded
            .header
            .cameras
            .iter()
            .zip(&truth.cameras)
            .zip(&self.loaded.per_camera)
        {
            let folder = self.dir.join(&entry.scene_folder);
            let read_err =
                |path: &Path, e: vision::io::PngError| self.file_error(path, e.to_string());
            let rgb = folder.join("rgb").join(format!("{f:06}.png"));
            let colour = vision::io::read_rgb8(&rgb).map_err(|e| read_err(&rgb, e))?;
            let dpath = folder.join("depth").join(format!("{f:06}.png"));
            let depth = vision::io::read_depth_mm(&dpath).map_err(|e| read_err(&dpath, e))?;
            let labels = self.object_labels(&folder, f, colour.size())?;
            let k = camera.intrinsics();
            let frame = frames.get(&f).ok_or_else(|| {
                self.file_error(
                    &folder.join("scene_gt_artrack.json"),
                    format!("no frame {f}"),
                )
            })?;
            let keypoints = frame
                .keypoints
                .iter()
                .map(|kp| {
                    let pixel = kp.pixel.unwrap_or([f64::NAN; 2]);
                    let inside = pixel[0] >= 0.0
                        && pixel[1] >= 0.0
                        && pixel[0] < f64::from(k.width)
                        && pixel[1] < f64::from(k.height);
                    let view = render::KeypointView {
                        pixel,
                        depth_m: kp.depth_m.unwrap_or(f64::NAN),
                        in_image: kp.in_image.unwrap_or(inside),
                        visible: kp.visible,
                    };
                    detector::KeypointTruth::from_labels(
                        view,
                        &labels,
                        |l| self.is_object(l),
                        detector::OcclusionProbe::default().radius_px,
                    )
                })
                .collect();
            cameras.push(detector::CameraTruth {
                keypoints,
                distractor_pixels: detector::truth::distractor_pixels(&labels, |l| {
                    self.is_distractor(l)
                }),
            });
            views.push(View::new(camera.clone(), Arc::new(depth), Arc::new(colour)));
        }
        let t = &truth.frames[f];
        Ok((
            views,
            DetectorTruth {
                state: t.state.clone(),
                keypoints_world: t.keypoints_world.clone(),
                cameras,
            },
        ))
    }
}

impl SequenceSource for DatasetSource {
    fn scenarios(&self) -> &[ScenarioInfo] {
        &self.infos
    }

    fn scenario_inputs(&self) -> Vec<(String, Vec<u8>)> {
        self.inputs.clone()
    }

    fn render(&self, index: usize, seed: u64) -> Result<RenderedSequence, HarnessError> {
        RenderedSequence::from_stream(self.open(index, seed)?)
    }

    fn open(&self, _index: usize, seed: u64) -> Result<Box<dyn FrameStream + '_>, HarnessError> {
        let header = &self.loaded.header;
        if seed != header.seed {
            return Err(self.file_error(
                &self.dir.join("dataset_artrack.json"),
                format!("the dataset holds seed {} only, not {seed}; generate another dataset for another seed", header.seed),
            ));
        }
        let truth = &self.loaded.truth;
        let frames = truth.frames.len();
        Ok(Box::new(DatasetStream {
            source: self,
            header: SequenceHeader {
                scenario: header.scenario.clone(),
                seed,
                model: truth.model.clone(),
                cameras: truth.cameras.clone(),
                frame_rate_hz: header.frame_rate_hz,
                frames,
                detector_label: Some(self.detector.name()),
                overlay_frame: (frames > 0).then_some(frames / 2),
            },
            next: 0,
        }))
    }
}

/// A dataset's frames read from disk a window at a time (its truth is read up front).
struct DatasetStream<'s> {
    source: &'s DatasetSource,
    header: SequenceHeader,
    next: usize,
}

impl DatasetStream<'_> {
    /// What trackers see of frame `f`: its images and the detector's output.
    fn observation(&self, f: usize) -> Result<Observation, HarnessError> {
        let source = self.source;
        let (views, detector_truth) = source.frame_inputs(f)?;
        let detections = source.detector.detect(&DetectorFrame {
            key: FrameKey {
                seed: self.header.seed,
                scenario: &self.header.scenario,
                frame: f,
            },
            model: &self.header.model,
            views: &views,
            truth: Some(&detector_truth),
        })?;
        Ok(Observation {
            frame: f,
            time_s: source.loaded.truth.frames[f].time_s,
            views,
            detections: Some(Arc::new(detections)),
        })
    }
}

impl FrameStream for DatasetStream<'_> {
    fn header(&self) -> &SequenceHeader {
        &self.header
    }

    fn truth(&self) -> &SequenceTruth {
        &self.source.loaded.truth
    }

    fn next_frames(&mut self, max: usize) -> Result<Vec<Observation>, HarnessError> {
        let end = (self.next + max).min(self.header.frames);
        let window = (self.next..end)
            .map(|f| self.observation(f))
            .collect::<Result<Vec<_>, _>>()?;
        self.next = end;
        Ok(window)
    }

    fn finish(self: Box<Self>) -> Result<Arc<Scorer>, HarnessError> {
        let truth = Arc::new(self.source.loaded.truth.clone());
        Ok(Arc::new(Scorer::new(truth, self.source.score.clone())?))
    }
}
