//! A rendered sequence: everything the runs on one (scenario, seed) share.
//!
//! It is built once per (scenario, seed) and shared by every tracker run on it through an
//! `Arc`. It keeps the two worlds apart: [`RenderedSequence::observations`] is all a tracker
//! may see (images, cameras, detector output; no ground truth by construction of
//! `track_api::Observation`), while the truth stays inside the [`eval::Scorer`] and is read only
//! by the scorer, the oracle baseline and the divergence check.

use eval::{Scorer, SequenceTruth};
use kinematics::{Camera, Model};
use std::sync::Arc;
use track_api::{InitProtocol, Observation, TrackerInit, VariantCard};
use vision::Rgb8;

/// The colour image overlays are drawn on.
#[derive(Clone, Debug)]
pub struct OverlayFrame {
    /// Frame index.
    pub frame: usize,
    /// The observed colour image of the first camera.
    pub colour: Arc<Rgb8>,
}

/// One (scenario, seed) rendered, with its truth.
#[derive(Debug)]
pub struct RenderedSequence {
    /// Scenario name.
    pub scenario: String,
    /// Seed of the sensor and detector noise.
    pub seed: u64,
    /// The body model.
    pub model: Arc<Model>,
    /// Cameras, in view order.
    pub cameras: Vec<Arc<Camera>>,
    /// Frame rate (Hz).
    pub frame_rate_hz: f64,
    /// What trackers see, frame by frame.
    pub observations: Vec<Observation>,
    /// The scorer, holding the truth.
    pub scorer: Arc<Scorer>,
    /// The detector's name when observations carry detections.
    pub detector_label: Option<String>,
    /// The frame overlays are drawn on.
    pub overlay: Option<OverlayFrame>,
}

impl RenderedSequence {
    /// The ground truth (for the scorer, the oracle and the divergence check only).
    pub fn truth(&self) -> &SequenceTruth {
        self.scorer.truth()
    }

    /// Frames in the sequence.
    pub fn frames(&self) -> usize {
        self.observations.len()
    }

    /// What a tracker receives before frame 0: the frame-0 state only for trackers whose
    /// protocol starts from ground truth.
    pub fn tracker_init(&self, card: &VariantCard, seed: u64) -> TrackerInit {
        TrackerInit {
            model: self.model.clone(),
            cameras: self.cameras.clone(),
            initial_state: (card.init == InitProtocol::GroundTruthStart)
                .then(|| self.truth().frames.first().map(|f| f.state.clone()))
                .flatten(),
            frame_rate_hz: self.frame_rate_hz,
            seed,
        }
    }
}
