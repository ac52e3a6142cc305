//! Reference baselines. They frame every plot and are labelled as references everywhere.
//!
//! - **oracle**: the ground truth plus calibrated noise, the accuracy of an efficient
//!   estimator fed by the keypoint observation model (not a bound on trackers that use other
//!   cues: DigitEyes' edges on noise-free images score below it). It is the only
//!   component besides the scorer that reads ground truth, and for that reason it is *not* a
//!   [`track_api::Tracker`] (a `Tracker` only ever sees observations): the type system keeps
//!   the separation. Its noise is calibrated to the observation model: in every frame it
//!   draws a tangent-space offset from `N(0, I^+)`, the inverse Fisher information of that
//!   frame's keypoint and depth observations (see `eval::crlb`), i.e. the error of an efficient
//!   unbiased estimator, so its `crlb_ratio` is about 1 by construction. Directions the
//!   observations do not constrain get no noise (in a frame with no observation at all the
//!   oracle is exact). Multi-target truth gets isotropic pixel noise
//!   of the detector's sigma on the box centres.
//! - **frozen**: holds the frame-0 state for the whole sequence: what not tracking at all
//!   scores, the level any tracker must beat. It *is* a `Tracker` and gets the frame-0 state the regular way,
//!   through `TrackerInit` with the ground-truth-start protocol.

use eval::SequenceTruth;
use eval::crlb::FisherInformation;
use kinematics::Poses;
use seeded::Stream;
use std::time::Instant;
use track_api::{
    Estimate, Estimates, Family, FamilyCard, InitProtocol, Inputs, Observation, ParamError, Target,
    TargetEstimate, TrackError, Tracker, TrackerInit, VariantCard, VariantSpec,
};

/// Id of the oracle baseline.
pub const ORACLE: &str = "oracle";
/// Id of the frozen baseline.
pub const FROZEN: &str = "frozen";

/// The oracle's parameters, as its card and reports print them.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct OracleParams {
    /// The noise model of the articulated state.
    pub noise: &'static str,
    /// Isotropic pixel noise of multi-target centres and boxes (the detector's sigma).
    pub target_sigma_px: f64,
}

/// The oracle's card (it is not a `Tracker`, so not a `Variant` either: it reads the truth).
pub fn oracle_card(pixel_sigma_px: f64) -> Result<VariantCard, crate::HarnessError> {
    let params = OracleParams {
        noise: "N(0, inverse Fisher information) per frame",
        target_sigma_px: pixel_sigma_px,
    };
    let parameters = serde_json::to_value(&params).map_err(|e| crate::HarnessError::Registry {
        message: format!("oracle parameters: {e}"),
    })?;
    Ok(VariantCard {
        id: ORACLE.to_string(),
        family: "reference_baselines".to_string(),
        paper: "reference baseline: ground truth plus noise at the keypoint Cramér-Rao floor"
            .to_string(),
        summary: "the truth plus noise of an efficient estimator fed by the keypoints".to_string(),
        bodies: Vec::new(),
        init: InitProtocol::GroundTruthStart,
        inputs: Inputs::empty(),
        estimates: Estimates {
            state: true,
            targets: Target::ALL.to_vec(),
        },
        reference: true,
        parameters,
    })
}

/// The oracle's estimates for every frame of `truth` (of scenario `scenario`: its noise
/// streams are named after it), with the time spent per frame (ms).
pub fn oracle_estimates(
    truth: &SequenceTruth,
    scenario: &str,
    seed: u64,
    pixel_sigma_px: f64,
) -> (Vec<Estimate>, Vec<f64>) {
    let layout = truth.model.layout();
    let mut poses = Poses::for_model(&truth.model);
    let mut estimates = Vec::with_capacity(truth.frames.len());
    let mut ms = Vec::with_capacity(truth.frames.len());
    for (f, frame) in truth.frames.iter().enumerate() {
        let start = Instant::now();
        let mut rng = Stream::new(seed, &format!("oracle/{scenario}/frame/{f}"));
        let state = match FisherInformation::at_frame(truth, f, &mut poses) {
            Some(fisher) => layout.integrate(&frame.state, &fisher.sample_offset(&mut rng), 1.0),
            None => frame.state.clone(),
        };
        let targets = frame
            .targets
            .iter()
            .filter(|t| t.present)
            .map(|t| {
                let du = rng.gaussian(0.0, pixel_sigma_px);
                let dv = rng.gaussian(0.0, pixel_sigma_px);
                let b = t.bbox_px;
                TargetEstimate {
                    label: t.label.clone(),
                    centre_px: [t.centre_px[0] + du, t.centre_px[1] + dv],
                    position_m: t.position_m,
                    bbox_px: [b[0] + du, b[1] + dv, b[2] + du, b[3] + dv],
                }
            })
            .collect();
        estimates.push(Estimate {
            state: Some(state),
            targets,
            confidence: 1.0,
            lost: false,
            iterations: 0,
        });
        ms.push(start.elapsed().as_secs_f64() * 1000.0);
    }
    (estimates, ms)
}

/// Holds the frame-0 state.
#[derive(Clone, Debug, Default)]
pub struct Frozen {
    state: Option<Vec<f64>>,
}

/// The frozen baseline has no parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrozenParams {}

/// The family of the `frozen` reference baseline (a `Tracker` like any other, labelled as a
/// reference everywhere).
#[derive(Clone, Copy, Debug, Default)]
pub struct FrozenFamily;

impl Family for FrozenFamily {
    type Params = FrozenParams;

    fn card(&self) -> FamilyCard {
        FamilyCard {
            name: "reference_baselines",
            paper: "reference baseline: the frame-0 state held still",
            bodies: &[],
            init: InitProtocol::GroundTruthStart,
            estimates: Estimates::state(),
            reference: true,
        }
    }

    fn variants(&self) -> Vec<VariantSpec<FrozenParams>> {
        vec![VariantSpec {
            id: FROZEN,
            summary: "holds the frame-0 state: what not tracking at all scores",
            params: FrozenParams {},
        }]
    }

    fn inputs(&self, _: &FrozenParams) -> Inputs {
        Inputs::empty()
    }

    fn validate(&self, _: &FrozenParams) -> Result<(), ParamError> {
        Ok(())
    }

    fn build(&self, _: &FrozenParams) -> Box<dyn Tracker> {
        Box::new(Frozen::default())
    }
}

impl Tracker for Frozen {
    fn init(&mut self, init: &TrackerInit) -> Result<(), TrackError> {
        self.state = Some(init.initial_state.clone().ok_or_else(|| {
            TrackError::Unsupported("frozen needs the frame-0 state (ground-truth start)".into())
        })?);
        Ok(())
    }

    fn track(&mut self, _observation: &Observation) -> Result<Estimate, TrackError> {
        Ok(Estimate {
            state: self.state.clone(),
            targets: Vec::new(),
            confidence: 0.0,
            lost: false,
            iterations: 0,
        })
    }
}
