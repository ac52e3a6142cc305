//! The DigitEyes tracker behind `track_api::Tracker`, its configuration, and the variants the
//! harness registers.
//!
//! One frame (section 5): starting from the previous estimate, the local trackers measure every
//! link and tip in every used camera ([`crate::measure`]), then Gauss-Newton with the diagonal
//! stabiliser fits the state to those measurements ([`crate::solve`]). With
//! `measurement_passes > 1` the features are measured again at the refined state and the fit
//! repeated. The default is two passes, our choice (the paper's cycle measures once per frame):
//! a single pass measures at the previous frame's estimate, and while a finger flexes towards
//! the cameras its distal links foreshorten and drop out, the estimate lags, and the next
//! frame's local trackers start too far off and lock onto a neighbouring finger's edge. The
//! second pass searches again from the refined state, where the edges are within the window.
//! On `hand27_two_cameras` (noise-free) this took the mean joint error from 3.1 to 0.6 degrees
//! (the middle finger had drifted by 10 degrees) for 0.7 instead of 0.4 ms per frame.
//!
//! The fit down-weights residuals beyond `huber_px` = 1 px (Huber loss, our choice, see
//! [`crate::solve`]): on `hand27_two_cameras_noisy` two of nine noise seeds lost a finger
//! (2.7 and 7.3 degrees mean joint error: one short distal link's line fitted across a
//! neighbour's edge bent the finger, and its features then fell out of their windows); with
//! the Huber weights all nine stay between 0.52 and 0.56 degrees, at no measurable cost in time.
//!
//! Protocol: `InitProtocol::GroundTruthStart`, the paper's known start (section 2: the user
//! places the hand in a known pose). The tracker never re-initialises itself: when too few
//! features are found or the fit leaves large residuals it reports `lost = true` and carries on
//! from its estimate (the paper has no recovery either). A step that produces an invalid state
//! is discarded; `TrackError::Diverged` is returned only if even the held state cannot be
//! evaluated.

use crate::error::DigitEyesError;
use crate::features::FeatureModel;
use crate::measure::{Contrast, MeasureSettings, Measurer, ViewInput, ViewMeasurements};
use crate::occlusion::OcclusionMap;
use crate::residual::{ResidualContext, link_point_fractions};
use crate::solve::{GaussNewton, SolveReport, SolveSettings, Stabiliser};
use kinematics::{Camera, Model, Poses, Wrt};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use track_api::{
    Estimate, Estimates, Family, FamilyCard, InitProtocol, Inputs, Observation, ParamError,
    TrackError, Tracker, TrackerInit, VariantSpec,
};
use vision::GrayF32;
use vision::profile::Polarity;

/// The paper, as reports name it.
pub const PAPER: &str = "Rehg & Kanade 1993, DigitEyes";
/// The bodies DigitEyes is set up and tested for.
pub const BODIES: [&str; 2] = ["hand27", "mouse_hand"];

/// Which of the harness's cameras a variant uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CameraUse {
    /// Every camera, residuals concatenated (section 5.3).
    All,
    /// The first camera only.
    First,
}

/// Everything that can be tuned (serialised as reports and results.json print it; unknown
/// fields are refused when a variant is made from data).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Which cameras to use.
    pub cameras: CameraUse,
    /// Palm-rotation parameterisation of the Gauss-Newton step: the paper's raw quaternion
    /// ([`Wrt::Raw`]) or a tangent-space rotation vector ([`Wrt::Tangent`]).
    pub wrt: Wrt,
    /// Gauss-Newton steps per measurement pass.
    pub iterations: u32,
    /// Stop a pass early when no step component exceeds this (rad, m, quaternion units).
    pub step_tolerance: f64,
    /// Stop a pass early when a step lowers the squared residual by less than this fraction.
    pub cost_tolerance: f64,
    /// Measure-then-fit passes per frame.
    pub measurement_passes: u32,
    /// The local trackers' parameters (search window, slices, rays, gradient threshold).
    pub measure: MeasureSettings,
    /// Expected contrast of the body against its surroundings.
    pub contrast: Contrast,
    /// Skip slices whose predicted edge is self-occluded (analytic, see
    /// [`crate::occlusion`]).
    pub self_occlusion: bool,
    /// The diagonal stabiliser `S` of eq. 5.
    pub stabiliser: Stabiliser,
    /// Residual rows beyond this (px) are down-weighted with the Huber loss (a mismeasured
    /// feature pulls less); `None` for the paper's plain least squares.
    pub huber_px: Option<f64>,
    /// Points along each link axis where link residuals are taken (2: its two ends).
    pub link_residual_points: usize,
    /// Below this share of predicted features measured, the frame is reported lost.
    pub lost_min_found_fraction: f64,
    /// Above this RMS residual (px) after the fit, the frame is reported lost.
    pub lost_max_rms_px: f64,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            cameras: CameraUse::All,
            wrt: Wrt::Raw,
            iterations: 4,
            step_tolerance: 1e-5,
            cost_tolerance: 1e-3,
            measurement_passes: 2,
            measure: MeasureSettings::default(),
            contrast: Contrast::Auto,
            self_occlusion: true,
            stabiliser: Stabiliser::default(),
            huber_px: Some(1.0),
            link_residual_points: 2,
            lost_min_found_fraction: 0.3,
            lost_max_rms_px: 3.0,
        }
    }
}

impl Config {
    /// Checks every value; the error names the field (dotted for nested ones).
    pub fn validate(&self) -> Result<(), ParamError> {
        type E = ParamError;
        let m = &self.measure;
        E::check(
            m.search_window_px.is_finite() && m.search_window_px >= 1.0,
            "measure.search_window_px",
            m.search_window_px,
            "use at least 1 px",
        )?;
        E::positive("measure.search_window_radii", m.search_window_radii)?;
        E::at_least("measure.slices_per_link", m.slices_per_link, 2)?;
        E::at_least("measure.tip_rays", m.tip_rays, 2)?;
        E::non_negative("measure.min_gradient", f64::from(m.min_gradient))?;
        E::positive("measure.line_outlier_px", m.line_outlier_px)?;
        E::non_negative("measure.min_link_length_px", m.min_link_length_px)?;
        E::within("measure.min_foreshortening", m.min_foreshortening, 0.0, 1.0)?;
        E::positive("measure.max_width_change", m.max_width_change)?;
        E::at_least("iterations", self.iterations as usize, 1)?;
        E::at_least("measurement_passes", self.measurement_passes as usize, 1)?;
        E::non_negative("step_tolerance", self.step_tolerance)?;
        E::non_negative("cost_tolerance", self.cost_tolerance)?;
        let s = &self.stabiliser;
        for (field, value) in [
            ("stabiliser.angle", s.angle),
            ("stabiliser.translation", s.translation),
            ("stabiliser.quaternion", s.quaternion),
            ("stabiliser.rotation", s.rotation),
        ] {
            // every diagonal entry of S must be positive: it makes J^T J + S invertible
            E::positive(field, value)?;
        }
        if let Some(h) = self.huber_px {
            E::positive("huber_px", h)?;
        }
        E::at_least("link_residual_points", self.link_residual_points, 2)?;
        E::within(
            "lost_min_found_fraction",
            self.lost_min_found_fraction,
            0.0,
            1.0,
        )?;
        E::positive("lost_max_rms_px", self.lost_max_rms_px)
    }
}

/// What the tracker did on the last frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameReport {
    /// The last pass's Gauss-Newton report.
    pub solve: SolveReport,
    /// Gauss-Newton steps over all passes.
    pub iterations: u32,
    /// Features predicted in view, over the used cameras (last pass).
    pub predicted: usize,
    /// Features measured (last pass).
    pub measured: usize,
    /// Whether the frame was reported lost.
    pub lost: bool,
}

impl FrameReport {
    /// Share of predicted features that were measured.
    pub fn found_fraction(&self) -> f64 {
        if self.predicted == 0 {
            0.0
        } else {
            self.measured as f64 / self.predicted as f64
        }
    }
}

/// Per-sequence state, created by `init`.
struct Run {
    model: Arc<Model>,
    features: FeatureModel,
    cameras: Vec<Arc<Camera>>,
    /// Per used camera, the outward edge polarity (None until learned for `Contrast::Auto`).
    polarity: Vec<Option<Polarity>>,
    link_points: Vec<f64>,
    q: Vec<f64>,
    /// The estimate at the start of the frame, restored if the frame fails.
    held: Vec<f64>,
    predicted_poses: Poses,
    occlusion: OcclusionMap,
    measurer: Measurer,
    measurements: Vec<ViewMeasurements>,
    solver: GaussNewton,
    last: FrameReport,
}

/// The DigitEyes tracker.
pub struct DigitEyes {
    config: Config,
    run: Option<Run>,
}

impl DigitEyes {
    /// A tracker with this configuration (refused, naming the field, if invalid).
    pub fn new(config: Config) -> Result<Self, ParamError> {
        config.validate()?;
        Ok(Self { config, run: None })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The current estimate (after `init`).
    pub fn state(&self) -> Option<&[f64]> {
        self.run.as_ref().map(|r| r.q.as_slice())
    }

    /// The features measured on the last frame, per used camera (for overlays).
    pub fn measurements(&self) -> &[ViewMeasurements] {
        self.run.as_ref().map_or(&[], |r| r.measurements.as_slice())
    }

    /// The feature model (after `init`).
    pub fn features(&self) -> Option<&FeatureModel> {
        self.run.as_ref().map(|r| &r.features)
    }

    /// The report of the last frame.
    pub fn last_report(&self) -> Option<FrameReport> {
        self.run.as_ref().map(|r| r.last)
    }

    /// Sets up for a sequence (the fallible part of [`Tracker::init`]).
    pub fn start(&mut self, init: &TrackerInit) -> Result<(), DigitEyesError> {
        let model = Arc::clone(&init.model);
        if !BODIES.contains(&model.name()) {
            return Err(DigitEyesError::UnsupportedBody {
                model: model.name().to_string(),
            });
        }
        let features = FeatureModel::of_model(&model)?;
        let cameras: Vec<Arc<Camera>> = match self.config.cameras {
            CameraUse::All => init.cameras.clone(),
            CameraUse::First => init.cameras.iter().take(1).cloned().collect(),
        };
        if cameras.is_empty() {
            return Err(DigitEyesError::NoCamera {
                detail: "TrackerInit::cameras is empty".into(),
            });
        }
        let mut q = init
            .initial_state
            .clone()
            .ok_or(DigitEyesError::MissingInitialState)?;
        let state_error = |source| DigitEyesError::State {
            model: model.name().to_string(),
            source,
        };
        model.layout().validate(&q).map_err(state_error)?;
        model.layout().project(&mut q);
        let fixed = match self.config.contrast {
            Contrast::Auto => None,
            c => Some(c.outward_polarity()),
        };
        self.run = Some(Run {
            polarity: vec![fixed; cameras.len()],
            link_points: link_point_fractions(self.config.link_residual_points),
            predicted_poses: Poses::for_model(&model),
            occlusion: OcclusionMap::new(&model),
            measurer: Measurer::default(),
            measurements: vec![ViewMeasurements::for_features(&features); cameras.len()],
            solver: GaussNewton::new(&model),
            last: FrameReport::default(),
            model,
            features,
            cameras,
            held: q.clone(),
            q,
        });
        Ok(())
    }

    /// Tracks one frame (the fallible part of [`Tracker::track`]).
    pub fn step(&mut self, observation: &Observation) -> Result<Estimate, TrackError> {
        let config = self.config;
        let run = self
            .run
            .as_mut()
            .ok_or_else(|| TrackError::Other("DigitEyes: track() called before init()".into()))?;
        let greys = run.greys(observation)?;
        run.held.clone_from(&run.q);
        let mut report = FrameReport::default();
        let mut failed = false;
        for _ in 0..config.measurement_passes {
            if run.measure_all(&greys, &config).is_err() {
                failed = true;
                break;
            }
            match run.fit(&config) {
                Ok(solve) => {
                    report.iterations += solve.iterations;
                    report.solve = solve;
                }
                Err(_) => {
                    failed = true;
                    break;
                }
            }
        }
        if failed || !run.q.iter().all(|v| v.is_finite()) {
            run.q.clone_from(&run.held);
            if run
                .model
                .forward_into(&run.q, &mut run.predicted_poses)
                .is_err()
            {
                return Err(TrackError::Diverged(format!(
                    "DigitEyes: frame {}: the held estimate is not a valid state",
                    observation.frame
                )));
            }
        }
        report.predicted = run.measurements.iter().map(|m| m.predicted()).sum();
        report.measured = run.measurements.iter().map(|m| m.measured()).sum();
        let rms = report.solve.rms_px();
        report.lost = failed
            || report.predicted == 0
            || report.found_fraction() < config.lost_min_found_fraction
            || rms > config.lost_max_rms_px;
        run.last = report;
        let confidence = if report.lost {
            0.0
        } else {
            report.found_fraction() * (-(rms / config.lost_max_rms_px).powi(2)).exp()
        };
        Ok(Estimate {
            state: Some(run.q.clone()),
            targets: Vec::new(),
            confidence,
            lost: report.lost,
            iterations: report.iterations,
        })
    }
}

impl Run {
    /// The grey image of every used camera, checked against the cameras of `init`.
    fn greys<'o>(&self, observation: &'o Observation) -> Result<Vec<&'o GrayF32>, TrackError> {
        let mismatch = |detail: String| {
            TrackError::Unsupported(
                DigitEyesError::ObservationMismatch {
                    frame: observation.frame,
                    detail,
                }
                .to_string(),
            )
        };
        if observation.views.len() < self.cameras.len() {
            return Err(mismatch(format!(
                "{} views but DigitEyes was initialised with {} cameras; pass one view per camera",
                observation.views.len(),
                self.cameras.len()
            )));
        }
        let mut greys = Vec::with_capacity(self.cameras.len());
        for (k, (view, camera)) in observation.views.iter().zip(&self.cameras).enumerate() {
            let grey = view.grey()?;
            let (w, h) = camera.size();
            if grey.size() != (w as usize, h as usize) {
                return Err(mismatch(format!(
                    "view {k}: grey image is {}x{} but camera \"{}\" is {w}x{h}",
                    grey.width(),
                    grey.height(),
                    camera.name()
                )));
            }
            greys.push(grey);
        }
        Ok(greys)
    }

    /// Measures every feature in every used camera at the current estimate.
    fn measure_all(
        &mut self,
        greys: &[&GrayF32],
        config: &Config,
    ) -> Result<(), kinematics::StateError> {
        self.model
            .forward_into(&self.q, &mut self.predicted_poses)?;
        for (k, camera) in self.cameras.iter().enumerate() {
            let occlusion = if config.self_occlusion {
                self.occlusion.place(camera, &self.predicted_poses);
                Some(&self.occlusion)
            } else {
                None
            };
            let view = ViewInput {
                camera,
                grey: greys[k],
                occlusion,
            };
            let polarity = match self.polarity[k] {
                Some(p) => p,
                None => {
                    // Contrast::Auto on the first frame: search for either sign at the known
                    // start and keep the majority sign of the edges found.
                    self.measurer.measure(
                        &view,
                        &self.features,
                        &self.predicted_poses,
                        &config.measure,
                        Polarity::Either,
                        &mut self.measurements[k],
                    );
                    let learned = majority_polarity(&self.measurements[k]);
                    self.polarity[k] = Some(learned);
                    learned
                }
            };
            self.measurer.measure(
                &view,
                &self.features,
                &self.predicted_poses,
                &config.measure,
                polarity,
                &mut self.measurements[k],
            );
        }
        Ok(())
    }

    /// Gauss-Newton on the current measurements from the current estimate.
    fn fit(&mut self, config: &Config) -> Result<SolveReport, kinematics::StateError> {
        let ctx = ResidualContext {
            model: &self.model,
            features: &self.features,
            cameras: &self.cameras,
            measurements: &self.measurements,
            link_points: &self.link_points,
            wrt: config.wrt,
        };
        let settings = SolveSettings {
            wrt: config.wrt,
            iterations: config.iterations,
            step_tolerance: config.step_tolerance,
            cost_tolerance: config.cost_tolerance,
            stabiliser: config.stabiliser,
            huber_px: config.huber_px.unwrap_or(f64::INFINITY),
        };
        self.solver.run(&ctx, &settings, &mut self.q)
    }
}

/// The outward polarity most edges had ([`Polarity::Falling`]: the body is brighter).
fn majority_polarity(measured: &ViewMeasurements) -> Polarity {
    let darker = measured.edges.iter().filter(|e| e.gradient > 0.0).count();
    if 2 * darker > measured.edges.len() {
        Polarity::Rising
    } else {
        Polarity::Falling
    }
}

impl Tracker for DigitEyes {
    fn init(&mut self, init: &TrackerInit) -> Result<(), TrackError> {
        self.start(init)
            .map_err(|e| TrackError::Unsupported(e.to_string()))
    }

    fn track(&mut self, observation: &Observation) -> Result<Estimate, TrackError> {
        self.step(observation)
    }
}

/// The DigitEyes family: its card and the variants the harness compares, in a stable order:
///
/// * `digiteyes`: the paper's method with every camera (default configuration);
/// * `digiteyes_1cam`: the same with the first camera only (one versus two cameras);
/// * `digiteyes_tangent`: the palm rotation stepped in the tangent space instead of the raw
///   quaternion (a comparison the paper does not make).
///
/// ```
/// let variants = track_api::Variant::all_of(digiteyes::DigitEyesFamily)?;
/// assert_eq!(variants[0].id(), "digiteyes");
/// assert!(variants.iter().all(|v| v.card().supports("hand27")));
/// # Ok::<(), track_api::VariantError>(())
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct DigitEyesFamily;

impl Family for DigitEyesFamily {
    type Params = Config;

    fn card(&self) -> FamilyCard {
        FamilyCard {
            name: "digiteyes",
            paper: PAPER,
            bodies: &BODIES,
            init: InitProtocol::GroundTruthStart,
            estimates: Estimates::state(),
            reference: false,
        }
    }

    fn variants(&self) -> Vec<VariantSpec<Config>> {
        let base = Config::default();
        vec![
            VariantSpec {
                id: "digiteyes",
                summary: "all cameras, raw-quaternion Gauss-Newton",
                params: base,
            },
            VariantSpec {
                id: "digiteyes_1cam",
                summary: "first camera only",
                params: Config {
                    cameras: CameraUse::First,
                    ..base
                },
            },
            VariantSpec {
                id: "digiteyes_tangent",
                summary: "all cameras, tangent-space rotation step",
                params: Config {
                    wrt: Wrt::Tangent,
                    ..base
                },
            },
        ]
    }

    fn inputs(&self, _: &Config) -> Inputs {
        Inputs::GREY
    }

    fn validate(&self, params: &Config) -> Result<(), ParamError> {
        params.validate()
    }

    fn build(&self, params: &Config) -> Box<dyn Tracker> {
        Box::new(DigitEyes {
            config: *params,
            run: None,
        })
    }
}
