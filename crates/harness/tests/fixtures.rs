//! A synthetic sequence source (forward kinematics, small blank images) and test trackers, so
//! that the runner can be tested without rendering.

use detector::{
    CameraTruth, Detector, DetectorFrame, DetectorTruth, FrameKey, KeypointTruth,
    SimulatedDetector, SimulatedDetectorParams,
};
use eval::truth::{DepthNoise, KeypointPx, ObservationNoise, SequenceTruth, TruthFrame};
use eval::{ScoreConfig, Scorer};
use harness::{OverlayFrame, RenderedSequence, ScenarioInfo, SequenceSource};
use kinematics::{Camera, Intrinsics, Model, Projection};
use nalgebra::{Point3, Vector3};
use std::path::PathBuf;
use std::sync::Arc;
use track_api::{
    Estimate, Estimates, Family, FamilyCard, InitProtocol, Inputs, Observation, ParamError,
    TrackError, Tracker, TrackerInit, Variant, VariantSpec, View,
};
use vision::{DepthImage, GrayF32, Rgb8};

pub fn kuka() -> Arc<Model> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/kuka_lwr4_sdh2.urdf");
    Arc::new(kinematics::load_model(&path).unwrap_or_else(|e| panic!("{e}")))
}

fn camera(name: &str, eye: [f64; 3]) -> Arc<Camera> {
    Arc::new(
        Camera::look_at(
            name,
            Intrinsics::from_fov(160, 120, 60.0),
            Projection::Pinhole,
            Point3::from(eye),
            Point3::new(0.0, 0.0, 0.6),
            Vector3::z(),
        )
        .unwrap_or_else(|e| panic!("{e}")),
    )
}

/// The arm waving its first two joints; the occluded fraction ramps from 0 to 0.6.
pub fn states(model: &Model, frames: usize) -> Vec<Vec<f64>> {
    (0..frames)
        .map(|f| {
            let mut q = model.layout().neutral();
            let t = f as f64 / 10.0;
            q[0] = 0.5 * t.sin();
            q[1] = 0.3 + 0.2 * (1.3 * t).cos();
            q[3] = -0.8;
            q
        })
        .collect()
}

/// Scenarios of the synthetic source: names and frame counts.
pub struct SyntheticSource {
    pub infos: Vec<ScenarioInfo>,
    pub model: Arc<Model>,
    pub cameras: Vec<Arc<Camera>>,
    /// Score the body as one without a palm link (the divergence check falls back to keypoints).
    pub without_palm: bool,
}

impl SyntheticSource {
    pub fn new(scenarios: &[(&str, usize)]) -> Self {
        let model = kuka();
        Self {
            infos: scenarios
                .iter()
                .map(|(name, frames)| ScenarioInfo {
                    name: name.to_string(),
                    model: model.name().to_string(),
                    frames: *frames,
                    base_seed: 0,
                    trackers: None,
                    dof: model.layout().tangent_len(),
                    image_sizes: vec![[160, 120], [160, 120]],
                })
                .collect(),
            model,
            cameras: vec![
                camera("front", [2.0, 0.3, 0.8]),
                camera("side", [0.4, 2.0, 1.0]),
            ],
            without_palm: false,
        }
    }
}

impl SequenceSource for SyntheticSource {
    fn scenarios(&self) -> &[ScenarioInfo] {
        &self.infos
    }

    fn render(&self, index: usize, seed: u64) -> Result<RenderedSequence, harness::HarnessError> {
        let info = &self.infos[index];
        let model = &self.model;
        let detector = SimulatedDetector::new(SimulatedDetectorParams::default())?;
        let mut frames = Vec::new();
        let mut observations = Vec::new();
        for (f, state) in states(model, info.frames).into_iter().enumerate() {
            let poses = model.forward(&state).unwrap_or_else(|e| panic!("{e}"));
            let keypoints_world: Vec<Point3<f64>> = model
                .keypoints()
                .iter()
                .map(|k| poses.point_in_world(k.link, &k.point_in_link))
                .collect();
            let keypoints_px: Vec<Vec<KeypointPx>> = self
                .cameras
                .iter()
                .map(|c| {
                    keypoints_world
                        .iter()
                        .map(|p| {
                            let px = c.project(p);
                            KeypointPx {
                                pixel: px.map(|q| [q.x, q.y]),
                                visible: px.is_some_and(|q| c.in_image(&q)),
                            }
                        })
                        .collect()
                })
                .collect();
            let views: Vec<View> = self
                .cameras
                .iter()
                .map(|c| View {
                    camera: c.clone(),
                    depth: Some(Arc::new(DepthImage::new(160, 120, 1.5))),
                    colour: Some(Arc::new(Rgb8::new(160, 120, [40, 40, 40]))),
                    grey: Some(Arc::new(GrayF32::new(160, 120, 0.15))),
                })
                .collect();
            let detector_truth = DetectorTruth {
                state: state.clone(),
                keypoints_world: keypoints_world.clone(),
                cameras: self
                    .cameras
                    .iter()
                    .zip(&keypoints_px)
                    .map(|(c, row)| CameraTruth {
                        keypoints: row
                            .iter()
                            .zip(&keypoints_world)
                            .map(|(kp, p)| KeypointTruth {
                                view: render::KeypointView {
                                    pixel: kp.pixel.unwrap_or([f64::NAN; 2]),
                                    depth_m: c.point_in_camera(p).z,
                                    in_image: kp.visible,
                                    visible: kp.visible,
                                },
                                occluded_fraction: if kp.visible { 0.0 } else { 1.0 },
                                self_occluded_fraction: 0.0,
                            })
                            .collect(),
                        distractor_pixels: Vec::new(),
                    })
                    .collect(),
            };
            let detections = detector.detect(&DetectorFrame {
                key: FrameKey {
                    seed,
                    scenario: &info.name,
                    frame: f,
                },
                model,
                views: &views,
                truth: Some(&detector_truth),
            })?;
            observations.push(Observation {
                frame: f,
                time_s: f as f64 / 10.0,
                views,
                detections: Some(Arc::new(detections)),
            });
            frames.push(TruthFrame {
                time_s: f as f64 / 10.0,
                state,
                world_from_link: poses.all().to_vec(),
                keypoints_world,
                keypoints_px,
                body_occluded_fraction: 0.6 * f as f64 / info.frames.max(1) as f64,
                targets: Vec::new(),
            });
        }
        let truth = SequenceTruth {
            model: model.clone(),
            cameras: self.cameras.clone(),
            frame_rate_hz: 10.0,
            frames,
            palm_link: model
                .link_id("sdh2_palm_link")
                .ok()
                .filter(|_| !self.without_palm),
            forearm_link: model.link_id("lwr_arm_5_link").ok(),
            noise: ObservationNoise {
                keypoint_sigma_px: Some(1.5),
                depth: vec![DepthNoise::KINECT_V1; 2],
            },
        };
        let scorer = Scorer::new(Arc::new(truth), ScoreConfig::default())?;
        Ok(RenderedSequence {
            scenario: info.name.clone(),
            seed,
            model: model.clone(),
            cameras: self.cameras.clone(),
            frame_rate_hz: 10.0,
            overlay: Some(OverlayFrame {
                frame: info.frames / 2,
                colour: observations[info.frames / 2].views[0]
                    .colour
                    .clone()
                    .unwrap_or_else(|| panic!("the fixture renders colour")),
            }),
            observations,
            scorer: Arc::new(scorer),
            detector_label: Some(detector.name()),
        })
    }
}

/// How a test tracker misbehaves.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Behaviour {
    /// Returns the neutral state plus seeded noise (deterministic per seed).
    Noisy,
    /// Panics at this frame.
    PanicAt(usize),
    /// Returns NaN at this frame.
    NanAt(usize),
    /// Returns an error at this frame.
    ErrorAt(usize),
    /// Reads the detector's keypoints (declares the keypoints input).
    UsesDetector,
    /// Declares no input, and reports in its state whether it was handed detector output or
    /// images anyway (state value 6: 1 if so, else 0).
    ReportsDetections,
    /// Like `Noisy`, after spending this many milliseconds of its thread's CPU time per frame
    /// (an injected delay that the CPU clock sees whatever the load).
    BusyMs(u32),
}

pub struct TestTracker {
    pub behaviour: Behaviour,
    layout_len: usize,
    neutral: Vec<f64>,
    rng: Option<seeded::Stream>,
}

impl TestTracker {
    pub fn new(behaviour: Behaviour) -> Self {
        Self {
            behaviour,
            layout_len: 0,
            neutral: Vec::new(),
            rng: None,
        }
    }
}

/// The test trackers' family: one parameter, the behaviour.
pub struct TestFamily;

/// The test trackers' parameters.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TestParams {
    /// How it misbehaves.
    pub behaviour: Behaviour,
}

impl Family for TestFamily {
    type Params = TestParams;

    fn card(&self) -> FamilyCard {
        FamilyCard {
            name: "test",
            paper: "test tracker",
            bodies: &["kuka_lwr4_sdh2"],
            init: InitProtocol::SelfInitialised,
            estimates: Estimates::state(),
            reference: false,
        }
    }

    fn variants(&self) -> Vec<VariantSpec<TestParams>> {
        Vec::new()
    }

    fn inputs(&self, params: &TestParams) -> Inputs {
        match params.behaviour {
            Behaviour::UsesDetector => Inputs::KEYPOINTS,
            Behaviour::ReportsDetections => Inputs::empty(),
            _ => Inputs::GREY | Inputs::DEPTH,
        }
    }

    fn validate(&self, _: &TestParams) -> Result<(), ParamError> {
        Ok(())
    }

    fn build(&self, params: &TestParams) -> Box<dyn Tracker> {
        Box::new(TestTracker::new(params.behaviour))
    }
}

impl Tracker for TestTracker {
    fn init(&mut self, init: &TrackerInit) -> Result<(), TrackError> {
        assert!(
            init.initial_state.is_none(),
            "a self-initialised tracker must not get the truth"
        );
        self.layout_len = init.model.layout().len();
        self.neutral = init.model.layout().neutral();
        self.rng = Some(seeded::Stream::new(init.seed, "test-tracker"));
        Ok(())
    }

    fn track(&mut self, observation: &Observation) -> Result<Estimate, TrackError> {
        let f = observation.frame;
        let mut state = self.neutral.clone();
        if let Some(rng) = self.rng.as_mut() {
            for v in state.iter_mut().take(7) {
                *v += rng.gaussian(0.0, 0.05);
            }
        }
        match self.behaviour {
            Behaviour::PanicAt(k) if k == f => panic!("test tracker gave up at frame {f}"),
            Behaviour::NanAt(k) if k == f => state[2] = f64::NAN,
            Behaviour::ErrorAt(k) if k == f => return Err(TrackError::Diverged("lost it".into())),
            Behaviour::BusyMs(ms) => burn_cpu_ms(f64::from(ms)),
            Behaviour::UsesDetector => {
                let n = observation
                    .detections
                    .as_ref()
                    .map_or(0, |d| d.keypoints[0].len());
                state[6] = n as f64 * 0.01;
            }
            Behaviour::ReportsDetections => {
                let images = observation
                    .views
                    .iter()
                    .any(|v| v.depth.is_some() || v.colour.is_some() || v.grey.is_some());
                state[6] = if observation.detections.is_some() || images {
                    1.0
                } else {
                    0.0
                };
            }
            _ => {}
        }
        Ok(Estimate {
            state: Some(state),
            targets: Vec::new(),
            confidence: 0.5,
            lost: false,
            iterations: 2,
        })
    }
}

/// Spins until this thread has spent `ms` more milliseconds of CPU time.
fn burn_cpu_ms(ms: f64) {
    let until = harness::machine::thread_cpu_ms() + ms;
    let mut x = 0u64;
    while harness::machine::thread_cpu_ms() < until {
        x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
    }
}

/// The baselines plus test trackers.
pub fn registry(trackers: &[(&'static str, Behaviour)]) -> harness::Registry {
    let mut r = harness::Registry::baselines(1.5).unwrap_or_else(|e| panic!("{e}"));
    let family = Arc::new(TestFamily);
    for &(id, behaviour) in trackers {
        let spec = VariantSpec {
            id,
            summary: "a test tracker",
            params: TestParams { behaviour },
        };
        r.add(Variant::of_family(&family, spec).unwrap_or_else(|e| panic!("{e}")));
    }
    r
}

/// A fresh temporary directory, removed when dropped.
pub fn temp_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("artrack-harness-{name}-"))
        .tempdir()
        .unwrap_or_else(|e| panic!("temporary directory: {e}"))
}

pub fn suite(text: &str) -> harness::Suite {
    harness::Suite::parse(text, &PathBuf::from("/nonexistent/test-suite.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A run record without its timing metrics (the only thing allowed to differ between runs of
/// the same suite).
pub fn without_timings(mut r: eval::RunRecord) -> eval::RunRecord {
    let m = &mut r.metrics;
    for v in [
        &mut m.ms_per_frame_median,
        &mut m.ms_per_frame_p95,
        &mut m.ms_cpu_median,
        &mut m.ms_cpu_p95,
        &mut m.xref_cpu_median,
        &mut m.xref_cpu_p95,
        &mut m.fps,
    ] {
        *v = None;
    }
    r
}

/// A per-frame CSV's lines without its timing columns (`ms`, `ms_cpu`).
pub fn without_timing_columns(csv: &str) -> Vec<String> {
    let header: Vec<&str> = csv.lines().next().unwrap_or("").split(',').collect();
    let keep: Vec<bool> = header
        .iter()
        .map(|c| !matches!(*c, "ms" | "ms_cpu"))
        .collect();
    csv.lines()
        .map(|l| {
            l.split(',')
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(c, _)| c)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}
