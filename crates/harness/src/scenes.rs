//! The scene crate as a [`SequenceSource`]: scenario files loaded once, each (scenario, seed)
//! rendered a window of frames at a time by `scene::SequenceRenderer` (a [`FrameStream`]; the
//! runner drops each window once its runs have tracked it), and the two halves of the result
//! kept apart.
//!
//! - What trackers see: per frame, one `track_api::View` per camera (the observed, noisy depth
//!   and colour, and the colour as grey levels) plus the simulated detector's output, computed
//!   here from the ground truth because the harness is the one room allowed to read it.
//! - What the scorer knows: an [`eval::SequenceTruth`] converted from the scene's truth (state,
//!   link poses, keypoints and their per-camera projections and visibility, the body's
//!   occluded fraction over every camera, the noise model of the Cramér-Rao floor).
//!
//! The segmentation images are read for ground truth only (keypoint occlusion by objects,
//! distractor pixels for the detector's outliers) and then dropped.

use crate::error::HarnessError;
use crate::registry::Registry;
use crate::runner::{RunOptions, ScenarioInfo, SequenceSource, SuiteOutcome, run_suite_with};
use crate::sequence::{FrameStream, RenderedSequence, SequenceHeader};
use crate::suite::{BodySection, Suite};
use detector::{Detector, DetectorFrame, DetectorTruth, FrameKey, SimulatedDetector};
use eval::truth::{DepthNoise, KeypointPx, ObservationNoise, SequenceTruth, TruthFrame};
use eval::{ScoreConfig, Scorer};
use kinematics::Model;
use render::DepthSensor;
use scene::{ObjectRole, Scenario};
use std::sync::{Arc, Mutex};
use track_api::{Observation, View};

/// Runs a suite file with the standard registry (baselines + `trackers::registry()`) on
/// scenes rendered by the scene crate: the entry point behind `artrack run`.
pub fn run_suite(options: &RunOptions) -> Result<SuiteOutcome, HarnessError> {
    let suite = Suite::load(&options.suite)?;
    let registry = Registry::for_suite(&suite)?;
    let source = SceneSource::load(&suite, options.scenarios.as_deref(), options.frames)?;
    run_suite_with(&suite, &registry, &source, options)
}

/// Scenarios of a suite, loaded and validated, rendered on demand.
pub struct SceneSource {
    scenarios: Vec<Scenario>,
    /// Each scenario file's bytes, by scenario name, for every scenario of the suite (those a
    /// `--scenarios` selection leaves out too): the suite fingerprint.
    inputs: Vec<(String, Vec<u8>)>,
    infos: Vec<ScenarioInfo>,
    bodies: Vec<BodySection>,
    detector: SimulatedDetector,
    score: ScoreConfig,
}

impl SceneSource {
    /// Loads the suite's scenarios (only those named in `only`, when given), each cut to the
    /// frame count the suite or `frames` asks for.
    pub fn load(
        suite: &Suite,
        only: Option<&[String]>,
        frames: Option<usize>,
    ) -> Result<Self, HarnessError> {
        let mut scenarios = Vec::new();
        let mut inputs = Vec::new();
        for entry in &suite.scenarios {
            let scenario = entry_scenario(suite, entry, frames)?;
            if let Some((first, _)) = scenarios
                .iter()
                .find(|(s, _): &&(Scenario, _)| s.name() == scenario.name())
            {
                return Err(HarnessError::SuiteInvalid {
                    path: suite.path.clone(),
                    field: "scenario.name".into(),
                    value: scenario.name().to_string(),
                    fix: format!(
                        "{} and {} both run under this name; give one entry a `name` of its own",
                        first.path().display(),
                        entry.path.display()
                    ),
                });
            }
            let bytes = std::fs::read(&entry.path).map_err(|e| HarnessError::io(&entry.path, e))?;
            inputs.push((scenario.name().to_string(), bytes));
            scenarios.push((scenario, entry.trackers.clone()));
        }
        check_sweeps(suite, scenarios.iter().map(|(s, _)| s))?;
        check_variant_scenarios(suite, scenarios.iter().map(|(s, _)| s.name()))?;
        if let Some(only) = only {
            for name in only {
                if !scenarios.iter().any(|(s, _)| s.name() == name) {
                    return Err(HarnessError::UnknownScenario {
                        name: name.clone(),
                        known: scenarios
                            .iter()
                            .map(|(s, _)| s.name().to_string())
                            .collect::<Vec<_>>()
                            .join(", "),
                    });
                }
            }
            scenarios.retain(|(s, _)| only.iter().any(|n| n == s.name()));
        }
        let infos = scenarios
            .iter()
            .map(|(s, trackers)| ScenarioInfo {
                name: s.name().to_string(),
                model: s.model().name().to_string(),
                frames: s.frames(),
                base_seed: s.seed(),
                trackers: trackers.clone(),
                dof: s.model().layout().tangent_len(),
                image_sizes: s
                    .cameras()
                    .iter()
                    .map(|c| [c.camera.intrinsics().width, c.camera.intrinsics().height])
                    .collect(),
            })
            .collect();
        let bodies = scenarios
            .iter()
            .map(|(s, _)| body_section(suite, s.model()))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            scenarios: scenarios.into_iter().map(|(s, _)| s).collect(),
            inputs,
            infos,
            bodies,
            detector: SimulatedDetector::new(suite.detector.clone())?,
            score: suite.scoring.score_config(),
        })
    }

    /// The loaded scenarios.
    pub fn loaded(&self) -> &[Scenario] {
        &self.scenarios
    }
}

/// The scenario of a suite entry with the entry's overrides: its name, image size and frame
/// count (the command line's `frames` first).
fn entry_scenario(
    suite: &Suite,
    entry: &crate::suite::SuiteScenario,
    frames: Option<usize>,
) -> Result<Scenario, HarnessError> {
    let mut scenario = Scenario::load(&entry.path)?;
    if let Some(name) = &entry.name {
        scenario = scenario.with_name(name);
    }
    if let Some([width, height]) = entry.resolution {
        scenario = scenario.with_resolution(width, height)?;
    }
    Ok(match suite.frames_of(entry, frames) {
        Some(n) if n != scenario.frames() => scenario.with_frames(n)?,
        _ => scenario,
    })
}

/// Every scenario a suite variant is restricted to is a scenario of the suite (a typo would
/// silently run the variant nowhere).
fn check_variant_scenarios<'s>(
    suite: &Suite,
    names: impl Iterator<Item = &'s str> + Clone,
) -> Result<(), HarnessError> {
    for (i, v) in suite.variants.iter().enumerate() {
        for name in v.scenarios.iter().flatten() {
            if !names.clone().any(|n| n == name) {
                return Err(HarnessError::SuiteInvalid {
                    path: suite.path.clone(),
                    field: format!("variant[{i}].scenarios"),
                    value: name.clone(),
                    fix: format!(
                        "name a scenario of this suite: {}",
                        names.clone().collect::<Vec<_>>().join(", ")
                    ),
                });
            }
        }
    }
    Ok(())
}

/// Checks the suite's sweeps against its scenarios: every member (and every scenario a
/// tracker sweep names) is a scenario of the suite, and a member whose file names the same
/// family in its `[sweep]` table has the declared value there.
fn check_sweeps<'s>(
    suite: &Suite,
    scenarios: impl Iterator<Item = &'s Scenario> + Clone,
) -> Result<(), HarnessError> {
    for (i, sweep) in suite.sweeps.iter().enumerate() {
        let values = sweep.values.iter().map(|v| Some(*v));
        let named: Vec<(Option<f64>, &String)> = if sweep.over_trackers() {
            sweep.scenarios.iter().map(|s| (None, s)).collect()
        } else {
            values.zip(&sweep.scenarios).collect()
        };
        for (value, member) in named {
            let invalid = |fix: String| HarnessError::SuiteInvalid {
                path: suite.path.clone(),
                field: format!("sweep[{i}].scenarios"),
                value: member.clone(),
                fix,
            };
            let Some(scenario) = scenarios.clone().find(|s| s.name() == member) else {
                let known: Vec<&str> = scenarios.clone().map(|s| s.name()).collect();
                return Err(invalid(format!(
                    "name a scenario of this suite: {}",
                    known.join(", ")
                )));
            };
            if let (Some(own), Some(value)) =
                (scenario.sweep().filter(|own| own.name == sweep.name), value)
                && (own.value - value).abs() > 1e-12 * value.abs().max(1.0)
            {
                return Err(invalid(format!(
                    "its scenario file says {} = {}, the sweep {value}; make them agree",
                    own.parameter, own.value
                )));
            }
        }
    }
    Ok(())
}

/// The suite's `[bodies.<model>]` section for `model` (no palm, no forearm when absent); a
/// link name the model does not have is an error, not a silently missing score.
fn body_section(suite: &Suite, model: &Model) -> Result<BodySection, HarnessError> {
    let Some(body) = suite.bodies.get(model.name()) else {
        return Ok(BodySection {
            palm_link: None,
            forearm_link: None,
        });
    };
    for (field, link) in [
        ("palm_link", &body.palm_link),
        ("forearm_link", &body.forearm_link),
    ] {
        if let Some(name) = link.as_deref().filter(|n| model.link_id(n).is_err()) {
            let links: Vec<&str> = model.links().iter().map(|l| l.name.as_str()).collect();
            return Err(HarnessError::SuiteInvalid {
                path: suite.path.clone(),
                field: format!("bodies.{}.{field}", model.name()),
                value: name.to_string(),
                fix: format!("name a link of {}: {}", model.name(), links.join(", ")),
            });
        }
    }
    Ok(body.clone())
}

impl SequenceSource for SceneSource {
    fn scenarios(&self) -> &[ScenarioInfo] {
        &self.infos
    }

    fn scenario_inputs(&self) -> Vec<(String, Vec<u8>)> {
        self.inputs.clone()
    }

    fn render(&self, index: usize, seed: u64) -> Result<RenderedSequence, HarnessError> {
        RenderedSequence::from_stream(self.open(index, seed)?)
    }

    fn open(&self, index: usize, seed: u64) -> Result<Box<dyn FrameStream + '_>, HarnessError> {
        let renderer = self.shared_renderer(index, 1)?;
        Ok(Box::new(SceneStream::new(self, index, seed, renderer)))
    }

    fn open_seeds(
        &self,
        index: usize,
        seeds: &[u64],
    ) -> Result<Vec<Box<dyn FrameStream + '_>>, HarnessError> {
        let renderer = self.shared_renderer(index, seeds.len())?;
        Ok(seeds
            .iter()
            .map(|&seed| {
                let stream = SceneStream::new(self, index, seed, Arc::clone(&renderer));
                Box::new(stream) as Box<dyn FrameStream + '_>
            })
            .collect())
    }
}

impl SceneSource {
    /// A renderer of scenario `index` for the streams of its seeds to share.
    fn shared_renderer(
        &self,
        index: usize,
        readers: usize,
    ) -> Result<Arc<SharedRenderer>, HarnessError> {
        let renderer = scene::SequenceRenderer::new(
            self.scenarios[index].clone(),
            &scene::RenderSettings::default(),
        )?;
        Ok(Arc::new(SharedRenderer {
            renderer,
            readers,
            window: Mutex::new(None),
        }))
    }
}

/// The renderer of one scenario shared by its seeds' streams, with the last window of clean
/// (noise-free, seed-independent) frames: the first stream to ask for a window renders it,
/// the others add their own noise to the same clean frames, and the last one to take it
/// drops it.
struct SharedRenderer {
    renderer: scene::SequenceRenderer,
    /// Streams reading this renderer.
    readers: usize,
    window: Mutex<Option<CleanWindow>>,
}

/// A window of clean frames: where it starts and ends, the frames, and how many readers have
/// still to take it.
struct CleanWindow {
    range: std::ops::Range<usize>,
    frames: Arc<Vec<scene::CleanFrame>>,
    waiting: usize,
}

impl SharedRenderer {
    /// The clean frames of `range`, rendered unless they are the last window rendered. The
    /// lock is never held while rendering (rendering runs on rayon; a worker that waits there
    /// may take up other work).
    fn clean(&self, range: std::ops::Range<usize>) -> Arc<Vec<scene::CleanFrame>> {
        {
            let mut slot = self.lock();
            if let Some(window) = slot.as_mut().filter(|w| w.range == range) {
                let frames = Arc::clone(&window.frames);
                window.waiting = window.waiting.saturating_sub(1);
                if window.waiting == 0 {
                    *slot = None;
                }
                return frames;
            }
        }
        let frames = Arc::new(self.renderer.render_clean(range.clone(), &|_| {}));
        if self.readers > 1 {
            *self.lock() = Some(CleanWindow {
                range,
                frames: Arc::clone(&frames),
                waiting: self.readers - 1,
            });
        }
        frames
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<CleanWindow>> {
        // the slot holds a cache only: a panic elsewhere cannot leave it inconsistent
        self.window.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// One (scenario, seed) of a [`SceneSource`], rendered a window of frames at a time.
struct SceneStream<'s> {
    source: &'s SceneSource,
    header: SequenceHeader,
    renderer: Arc<SharedRenderer>,
    /// The truth of the frames rendered so far.
    truth: SequenceTruth,
    /// Labels of the scenario's distractors and of all its objects (the detector's truth).
    distractor: Vec<u16>,
    occluders: Vec<u16>,
    next: usize,
}

impl<'s> SceneStream<'s> {
    fn new(
        source: &'s SceneSource,
        index: usize,
        seed: u64,
        renderer: Arc<SharedRenderer>,
    ) -> Self {
        // nothing read here depends on the seed: the shared renderer's scenario serves every
        // seed (a `with_seed` copy would clone the whole truth sequence per seed)
        let scenario = renderer.renderer.scenario();
        let model = scenario.model().clone();
        let cameras: Vec<_> = scenario
            .cameras()
            .iter()
            .map(|c| c.camera.clone())
            .collect();
        let body = &source.bodies[index];
        let link = |name: &Option<String>| name.as_deref().and_then(|n| model.link_id(n).ok());
        let frames = scenario.frames();
        let truth = SequenceTruth {
            palm_link: link(&body.palm_link),
            forearm_link: link(&body.forearm_link),
            model: model.clone(),
            cameras: cameras.clone(),
            frame_rate_hz: scenario.frame_rate_hz(),
            frames: Vec::with_capacity(frames),
            noise: observation_noise(scenario, source.detector.params().keypoints.pixel_sigma_px),
        };
        let header = SequenceHeader {
            scenario: scenario.name().to_string(),
            seed,
            model,
            cameras,
            frame_rate_hz: scenario.frame_rate_hz(),
            frames,
            detector_label: Some(source.detector.name()),
            overlay_frame: (frames > 0).then_some(frames / 2),
        };
        Self {
            source,
            header,
            distractor: distractor_labels(scenario),
            occluders: object_labels(scenario),
            renderer,
            truth,
            next: 0,
        }
    }

    /// What trackers see of one rendered frame (views and the detector's output), and the
    /// scorer's truth of it.
    fn frame(
        &self,
        images: &scene::RenderedFrame,
        truth: &scene::truth::FrameTruth,
    ) -> Result<(Observation, TruthFrame), HarnessError> {
        let scenario = self.renderer.renderer.scenario();
        let views: Vec<View> = self
            .header
            .cameras
            .iter()
            .zip(&images.views)
            .map(|(camera, v)| View::new(camera.clone(), v.depth.clone(), v.colour.clone()))
            .collect();
        let detector_truth = self.detector_truth(images, truth);
        let detections = self.source.detector.detect(&DetectorFrame {
            key: FrameKey {
                seed: self.header.seed,
                scenario: scenario.name(),
                frame: truth.frame,
            },
            model: &self.header.model,
            views: &views,
            truth: Some(&detector_truth),
        })?;
        let observation = Observation {
            frame: truth.frame,
            time_s: truth.time_s,
            views,
            detections: Some(Arc::new(detections)),
        };
        let mut frame = truth_frame(truth);
        frame.targets = target_truth(scenario, truth, images);
        Ok((observation, frame))
    }

    /// The simulated detector's view of the truth of one frame (keypoint occlusion by
    /// objects, distractor pixels), read from the segmentation images.
    fn detector_truth(
        &self,
        images: &scene::RenderedFrame,
        truth: &scene::truth::FrameTruth,
    ) -> DetectorTruth {
        DetectorTruth {
            state: truth.state.clone(),
            keypoints_world: truth.keypoints_world.clone(),
            cameras: truth
                .cameras
                .iter()
                .zip(&images.views)
                .map(|(camera_truth, v)| detector::CameraTruth {
                    keypoints: camera_truth
                        .keypoints
                        .iter()
                        .map(|k| {
                            let view = render::KeypointView {
                                pixel: k.pixel,
                                depth_m: k.depth_m,
                                in_image: k.in_image,
                                visible: k.visible,
                            };
                            detector::KeypointTruth::from_labels(
                                view,
                                &v.labels,
                                |l| self.occluders.contains(&l),
                                detector::OcclusionProbe::default().radius_px,
                            )
                        })
                        .collect(),
                    distractor_pixels: detector::truth::distractor_pixels(&v.labels, |l| {
                        self.distractor.contains(&l)
                    }),
                })
                .collect(),
        }
    }
}

impl FrameStream for SceneStream<'_> {
    fn header(&self) -> &SequenceHeader {
        &self.header
    }

    fn truth(&self) -> &SequenceTruth {
        &self.truth
    }

    fn next_frames(&mut self, max: usize) -> Result<Vec<Observation>, HarnessError> {
        let end = (self.next + max).min(self.header.frames);
        let clean = self.renderer.clean(self.next..end);
        let rendered = self.renderer.renderer.observe(&clean, self.header.seed);
        self.next = end;
        let mut observations = Vec::with_capacity(rendered.len());
        for (images, truth) in &rendered {
            let (observation, frame) = self.frame(images, truth)?;
            observations.push(observation);
            self.truth.frames.push(frame);
        }
        Ok(observations)
    }

    fn finish(self: Box<Self>) -> Result<Arc<Scorer>, HarnessError> {
        Ok(Arc::new(Scorer::new(
            Arc::new(self.truth),
            self.source.score.clone(),
        )?))
    }
}

/// The scorer's truth of one frame.
fn truth_frame(truth: &scene::truth::FrameTruth) -> TruthFrame {
    let (visible, unoccluded) = truth.cameras.iter().fold((0u64, 0u64), |(v, u), c| {
        (
            v + u64::from(c.body.visible_px),
            u + u64::from(c.body.unoccluded_px),
        )
    });
    let body_occluded_fraction = if unoccluded == 0 {
        0.0
    } else {
        (1.0 - visible as f64 / unoccluded as f64).clamp(0.0, 1.0)
    };
    TruthFrame {
        time_s: truth.time_s,
        state: truth.state.clone(),
        world_from_link: truth.world_from_link.clone(),
        keypoints_world: truth.keypoints_world.clone(),
        keypoints_px: truth
            .cameras
            .iter()
            .map(|c| {
                c.keypoints
                    .iter()
                    .map(|k| KeypointPx {
                        pixel: (k.pixel[0].is_finite() && k.pixel[1].is_finite())
                            .then_some(k.pixel),
                        visible: k.visible,
                    })
                    .collect()
            })
            .collect(),
        body_occluded_fraction,
        targets: Vec::new(),
    }
}

/// The multi-target truth of one frame (first camera), empty without a `[targets]` table.
fn target_truth(
    scenario: &Scenario,
    truth: &scene::truth::FrameTruth,
    images: &scene::RenderedFrame,
) -> Vec<eval::TargetTruth> {
    let (Some(spec), Some(camera), Some(view)) = (
        scenario.targets(),
        scenario.cameras().first(),
        images.views.first(),
    ) else {
        return Vec::new();
    };
    scene::targets::frame_targets(spec, truth, &camera.camera, &view.labels)
        .into_iter()
        .map(|t| eval::TargetTruth {
            label: t.label,
            present: t.present,
            centre_px: t.centre_px,
            bbox_px: t.bbox_px,
            position_m: Some(t.position_m),
        })
        .collect()
}

/// Labels of the scenario's objects (occluders and distractors).
fn object_labels(scenario: &Scenario) -> Vec<u16> {
    (0..scenario.objects().len())
        .map(render::scene::object_label)
        .collect()
}

/// Labels of the scenario's distractor objects.
fn distractor_labels(scenario: &Scenario) -> Vec<u16> {
    scenario
        .objects()
        .iter()
        .enumerate()
        .filter(|(_, o)| o.role == ObjectRole::Distractor)
        .map(|(k, _)| render::scene::object_label(k))
        .collect()
}

/// The Cramér-Rao floor's observation model of a scenario: the detector's pixel noise and
/// each camera's depth model (a perfect depth sensor has no finite information and is left
/// out; the floor then comes from the keypoints alone).
fn observation_noise(scenario: &Scenario, pixel_sigma_px: f64) -> ObservationNoise {
    ObservationNoise {
        keypoint_sigma_px: Some(pixel_sigma_px),
        depth: scenario
            .cameras()
            .iter()
            .map(|c| match c.depth {
                DepthSensor::Perfect => DepthNoise::Unused,
                DepthSensor::KinectV1(p) => AxialDepth {
                    axial_base_m: p.axial_base_m,
                    axial_quadratic: p.axial_quadratic,
                    min_range_m: p.min_range_m,
                    max_range_m: p.max_range_m,
                    disparity_step_px: p.disparity_step_px,
                    focal_px: p.focal_px,
                    baseline_m: p.baseline_m,
                }
                .noise(),
            })
            .collect(),
    }
}

/// The parameters of a Kinect-v1 depth model the Cramér-Rao floor uses (the scenario's
/// `render::KinectV1Params`, or a dataset's `depth_model` entry when scoring estimates made
/// outside artrack), so that both paths build the same floor.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
pub(crate) struct AxialDepth {
    pub axial_base_m: f64,
    pub axial_quadratic: f64,
    pub min_range_m: f64,
    pub max_range_m: f64,
    pub disparity_step_px: f64,
    pub focal_px: f64,
    pub baseline_m: f64,
}

impl AxialDepth {
    /// The floor's axial noise model: `sigma_z = base + quadratic (z - 0.4)^2` within range,
    /// plus disparity quantisation.
    pub(crate) fn noise(&self) -> DepthNoise {
        DepthNoise::Axial {
            base_m: self.axial_base_m,
            quadratic_per_m: self.axial_quadratic,
            offset_m: 0.4,
            min_m: self.min_range_m,
            max_m: self.max_range_m,
            quantisation_per_m: if self.disparity_step_px > 0.0 {
                self.disparity_step_px / (self.focal_px * self.baseline_m)
            } else {
                0.0
            },
        }
    }
}
