//! The per-run contract: [`Tracker::init`] once with a [`TrackerInit`], then
//! [`Tracker::track`] once per frame, answering an [`Estimate`] or a [`TrackError`].

use crate::capabilities::Inputs;
use kinematics::{Camera, Model};
use std::sync::Arc;

/// How a tracker obtains its first state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitProtocol {
    /// The harness hands it the frame-0 ground-truth state (reports label it so).
    GroundTruthStart,
    /// It initialises itself from the observations.
    SelfInitialised,
}

impl InitProtocol {
    /// The label reports print.
    pub fn label(self) -> &'static str {
        match self {
            InitProtocol::GroundTruthStart => "initialised from ground truth",
            InitProtocol::SelfInitialised => "self-initialised",
        }
    }
}

/// What the harness hands a tracker before the first frame.
#[derive(Clone, Debug)]
pub struct TrackerInit {
    /// The body model (the same one that generated the data: model error is not studied).
    pub model: Arc<Model>,
    /// The cameras, in `Observation::views` order.
    pub cameras: Vec<Arc<Camera>>,
    /// Frame-0 state, only for trackers with [`InitProtocol::GroundTruthStart`].
    pub initial_state: Option<Vec<f64>>,
    /// Frame rate of the sequence (Hz).
    pub frame_rate_hz: f64,
    /// Seed for any randomness in the tracker (particle filters, sampled starts).
    pub seed: u64,
}

/// An estimated target (for the multi-target particle-filter family).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TargetEstimate {
    /// Target label ([`crate::Target::label`]: `face`, `left_hand`, `right_hand`).
    pub label: String,
    /// Image position of the target centre (pixels, first camera).
    pub centre_px: [f64; 2],
    /// 3-D position (metres, world), where estimated.
    pub position_m: Option<[f64; 3]>,
    /// Bounding box (u_min, v_min, u_max, v_max) in pixels.
    pub bbox_px: [f64; 4],
}

/// A tracker's answer for one frame.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimate {
    /// The full raw state (model layout order), where the tracker estimates one.
    pub state: Option<Vec<f64>>,
    /// Per-target estimates.
    pub targets: Vec<TargetEstimate>,
    /// Confidence in [0, 1].
    pub confidence: f64,
    /// The tracker believes it has lost the target.
    pub lost: bool,
    /// Optimiser iterations (or particles x steps) spent on this frame.
    pub iterations: u32,
}

impl Estimate {
    /// The first number of the estimate outside its documented range (state values finite,
    /// confidence in [0, 1], target labels known, target geometry finite, boxes ordered);
    /// `None` when the estimate keeps the contract. The harness, the conformance kit and
    /// `artrack score` all hold estimates to this one check.
    pub fn first_violation(&self) -> Option<EstimateViolation> {
        let state = self.state.iter().flatten().enumerate();
        let state = state.map(|(i, v)| finite(format!("state[{i}]"), *v));
        let confidence = within_unit(self.confidence);
        let targets = self.targets.iter().enumerate();
        state
            .chain(std::iter::once(confidence))
            .chain(targets.flat_map(|(k, t)| t.violations(&format!("targets[{k}]"))))
            .flatten()
            .next()
    }
}

impl TargetEstimate {
    /// Every check of this target, in field order (`prefix` names it, e.g. `targets[0]`).
    fn violations(&self, prefix: &str) -> Vec<Option<EstimateViolation>> {
        let known = crate::Target::from_label(&self.label).is_some();
        let mut checks = vec![(!known).then(|| EstimateViolation {
            field: format!("{prefix}.label"),
            value: format!("`{}`", self.label),
            allowed: "one of face, left_hand, right_hand",
        })];
        let position = self.position_m.as_ref().map_or(&[][..], |p| &p[..]);
        let arrays = [
            ("centre_px", &self.centre_px[..]),
            ("bbox_px", &self.bbox_px[..]),
            ("position_m", position),
        ];
        checks.extend(arrays.iter().flat_map(|(name, values)| {
            let values = values.iter().enumerate();
            values.map(move |(i, v)| finite(format!("{prefix}.{name}[{i}]"), *v))
        }));
        let [u_min, v_min, u_max, v_max] = self.bbox_px;
        checks.push((u_min > u_max || v_min > v_max).then(|| EstimateViolation {
            field: format!("{prefix}.bbox_px"),
            value: format!("{:?}", self.bbox_px),
            allowed: "[u_min, v_min, u_max, v_max] with u_min <= u_max and v_min <= v_max",
        }));
        checks
    }
}

fn finite(field: String, value: f64) -> Option<EstimateViolation> {
    (!value.is_finite()).then(|| EstimateViolation {
        field,
        value: value.to_string(),
        allowed: "a finite number (report `lost` instead of NaN)",
    })
}

fn within_unit(confidence: f64) -> Option<EstimateViolation> {
    (!(0.0..=1.0).contains(&confidence)).then(|| EstimateViolation {
        field: "confidence".into(),
        value: confidence.to_string(),
        allowed: "[0, 1]",
    })
}

/// A field of an [`Estimate`] outside its documented range.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EstimateViolation {
    /// The field, as a path (`state[3]`, `confidence`, `targets[0].bbox_px`).
    pub field: String,
    /// The value found, as text.
    pub value: String,
    /// The documented range.
    pub allowed: &'static str,
}

impl std::fmt::Display for EstimateViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} = {}: allowed {}",
            self.field, self.value, self.allowed
        )
    }
}

/// Why a tracker could not produce an estimate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// The tracker cannot run on this input (wrong body, missing detector, no camera).
    #[error("unsupported input: {0}")]
    Unsupported(String),
    /// The observation lacks an input the tracker reads: its variant did not declare it, or
    /// the sequence has none (for example no detector).
    #[error("missing input: {} (declare it in the variant's inputs, or run on a sequence that provides it)", .0.label())]
    MissingInput(Inputs),
    /// The estimate became invalid (NaN, exploded) and the tracker cannot recover.
    #[error("diverged: {0}")]
    Diverged(String),
    /// Another failure.
    #[error("{0}")]
    Other(String),
}

/// An articulated tracker: one instance per run, made by its [`crate::Variant`].
pub trait Tracker: Send {
    /// Called once before the first frame. A body the tracker does not support is refused
    /// with [`TrackError::Unsupported`].
    fn init(&mut self, init: &TrackerInit) -> Result<(), TrackError>;

    /// Called once per frame, in order.
    fn track(&mut self, observation: &Observation) -> Result<Estimate, TrackError>;
}

use crate::observation::Observation;

#[cfg(test)]
mod tests {
    use super::*;

    fn hand() -> TargetEstimate {
        TargetEstimate {
            label: "left_hand".into(),
            centre_px: [320.0, 240.0],
            position_m: Some([0.1, 0.0, 1.0]),
            bbox_px: [300.0, 220.0, 340.0, 260.0],
        }
    }

    fn estimate() -> Estimate {
        Estimate {
            state: Some(vec![0.0, 1.0]),
            targets: vec![hand()],
            confidence: 0.5,
            ..Estimate::default()
        }
    }

    fn violation(e: &Estimate) -> String {
        e.first_violation()
            .map(|v| v.to_string())
            .unwrap_or_default()
    }

    #[test]
    fn a_valid_estimate_keeps_the_contract() {
        assert_eq!(estimate().first_violation(), None);
        let lost = Estimate {
            lost: true,
            ..Estimate::default()
        };
        assert_eq!(lost.first_violation(), None);
    }

    #[test]
    fn each_field_out_of_range_is_named_with_its_value_and_range() {
        let mut e = estimate();
        e.confidence = 7.0;
        assert_eq!(violation(&e), "confidence = 7: allowed [0, 1]");
        let mut e = estimate();
        e.state = Some(vec![0.0, f64::NAN]);
        assert!(violation(&e).starts_with("state[1] = NaN: allowed a finite number"));
        let mut e = estimate();
        e.targets[0].bbox_px = [340.0, 220.0, 300.0, 260.0];
        assert!(violation(&e).starts_with("targets[0].bbox_px = [340.0, 220.0, 300.0, 260.0]"));
        let mut e = estimate();
        e.targets[0].position_m = Some([0.0, f64::INFINITY, 1.0]);
        assert!(violation(&e).starts_with("targets[0].position_m[1] = inf"));
        let mut e = estimate();
        e.targets[0].label = "tail".into();
        assert!(violation(&e).starts_with("targets[0].label = `tail`: allowed one of face"));
    }

    #[test]
    fn the_first_violation_in_field_order_is_reported() {
        let mut e = estimate();
        e.confidence = -1.0;
        e.targets[0].centre_px = [f64::NAN, 0.0];
        e.state = Some(vec![f64::NAN, f64::NAN]);
        assert!(violation(&e).starts_with("state[0]"));
        e.state = None;
        assert!(violation(&e).starts_with("confidence"));
        e.confidence = 1.0;
        assert!(violation(&e).starts_with("targets[0].centre_px[0]"));
    }
}
