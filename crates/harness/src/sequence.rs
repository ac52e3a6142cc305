//! A rendered sequence: everything the runs on one (scenario, seed) share, whole or as a
//! stream.
//!
//! It keeps the two worlds apart: the observations are all a tracker may see (images,
//! cameras, detector output; no ground truth by construction of `track_api::Observation`),
//! while the truth stays inside the [`eval::Scorer`] (or, while a stream is being read, the
//! [`FrameStream::truth`]) and is read only by the scorer, the oracle baseline and the
//! divergence check.
//!
//! Two forms:
//! - [`FrameStream`]: the frames a window at a time, what the suite runner reads, so that
//!   memory stays flat in the sequence length (a window's images are dropped once every run
//!   on the sequence has tracked them);
//! - [`RenderedSequence`]: the whole sequence in memory, for callers that need every frame at
//!   once (`artrack mouse`, tests). [`RenderedSequence::from_stream`] and
//!   [`RenderedSequence::into_stream`] turn one into the other, frame for frame.

use crate::error::HarnessError;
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
        self.header().tracker_init(self.truth(), card, seed)
    }

    /// What the runs know before the first frame.
    pub fn header(&self) -> SequenceHeader {
        SequenceHeader {
            scenario: self.scenario.clone(),
            seed: self.seed,
            model: self.model.clone(),
            cameras: self.cameras.clone(),
            frame_rate_hz: self.frame_rate_hz,
            frames: self.frames(),
            detector_label: self.detector_label.clone(),
            overlay_frame: self.overlay.as_ref().map(|o| o.frame),
        }
    }

    /// The sequence as a stream of its frames (for sources that produce whole sequences).
    pub fn into_stream(self) -> Box<dyn FrameStream> {
        Box::new(MemoryStream {
            header: self.header(),
            sequence: self,
            next: 0,
        })
    }

    /// Reads every frame of `stream` into memory.
    pub fn from_stream(mut stream: Box<dyn FrameStream + '_>) -> Result<Self, HarnessError> {
        let header = stream.header().clone();
        let mut observations = Vec::with_capacity(header.frames);
        loop {
            let window = stream.next_frames(header.frames.max(1))?;
            if window.is_empty() {
                break;
            }
            observations.extend(window);
        }
        let overlay = header
            .overlay_frame
            .and_then(|f| OverlayFrame::of(f, observations.get(f)?));
        let scorer = stream.finish()?;
        Ok(Self {
            scenario: header.scenario,
            seed: header.seed,
            model: header.model,
            cameras: header.cameras,
            frame_rate_hz: header.frame_rate_hz,
            observations,
            scorer,
            detector_label: header.detector_label,
            overlay,
        })
    }
}

impl OverlayFrame {
    /// Frame `frame` of a sequence as an overlay base (its first view's colour), if it has one.
    pub fn of(frame: usize, observation: &Observation) -> Option<Self> {
        let colour = observation.views.first()?.colour.clone()?;
        Some(Self { frame, colour })
    }
}

/// What the runs on one (scenario, seed) know before its first frame.
#[derive(Clone, Debug)]
pub struct SequenceHeader {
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
    /// Frames the stream will deliver.
    pub frames: usize,
    /// The detector's name when observations carry detections.
    pub detector_label: Option<String>,
    /// The frame overlays are drawn on (the runner keeps its colour as it goes by).
    pub overlay_frame: Option<usize>,
}

impl SequenceHeader {
    /// What a tracker receives before frame 0 (`truth` must hold frame 0): the frame-0 state
    /// only for trackers whose protocol starts from ground truth.
    pub fn tracker_init(
        &self,
        truth: &SequenceTruth,
        card: &VariantCard,
        seed: u64,
    ) -> TrackerInit {
        TrackerInit {
            model: self.model.clone(),
            cameras: self.cameras.clone(),
            initial_state: (card.init == InitProtocol::GroundTruthStart)
                .then(|| truth.frames.first().map(|f| f.state.clone()))
                .flatten(),
            frame_rate_hz: self.frame_rate_hz,
            seed,
        }
    }
}

/// One (scenario, seed), delivered a window of frames at a time.
///
/// Contract: [`FrameStream::next_frames`] returns the next frames in order (none at the end);
/// after it returns, [`FrameStream::truth`] holds the truth of at least every frame delivered
/// so far; [`FrameStream::finish`], called after the last frame, gives the scorer over the
/// whole truth. A frame's observation and truth are the same whatever the window sizes.
pub trait FrameStream: Send {
    /// What is known before the first frame.
    fn header(&self) -> &SequenceHeader;

    /// The truth of the frames delivered so far (for the oracle and the divergence check).
    fn truth(&self) -> &SequenceTruth;

    /// The observations of the next at most `max` frames (empty after the last).
    fn next_frames(&mut self, max: usize) -> Result<Vec<Observation>, HarnessError>;

    /// The scorer over the whole sequence (after the last frame).
    fn finish(self: Box<Self>) -> Result<Arc<Scorer>, HarnessError>;
}

/// A whole sequence read as a stream.
struct MemoryStream {
    header: SequenceHeader,
    sequence: RenderedSequence,
    next: usize,
}

impl FrameStream for MemoryStream {
    fn header(&self) -> &SequenceHeader {
        &self.header
    }

    fn truth(&self) -> &SequenceTruth {
        self.sequence.truth()
    }

    fn next_frames(&mut self, max: usize) -> Result<Vec<Observation>, HarnessError> {
        let end = (self.next + max).min(self.sequence.observations.len());
        let window = self.sequence.observations[self.next..end].to_vec();
        self.next = end;
        Ok(window)
    }

    fn finish(self: Box<Self>) -> Result<Arc<Scorer>, HarnessError> {
        Ok(self.sequence.scorer)
    }
}
