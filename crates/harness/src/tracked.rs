//! One tracker run over one sequence, frame by frame: [`TrackerRun`] builds the tracker on the
//! first frame, times every `track` call (wall clock and the calling thread's CPU time), checks
//! every estimate (finite, well-sized, not diverged from the truth) and stops at the first
//! failure. The suite runner advances all runs of a sequence one window of frames at a time;
//! [`track_sequence`] runs one over a sequence held in memory.
//!
//! Failures are values, never panics: a tracker that panics (caught with `catch_unwind`),
//! returns an error, a non-finite or wrongly sized estimate, or diverges ends its run with a
//! [`Failure`] naming the frame and the reason.

use crate::machine::thread_cpu_ms;
use crate::runner::ProgressCounter;
use crate::sequence::{RenderedSequence, SequenceHeader};
use eval::SequenceTruth;
use kinematics::{Model, Poses};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::time::Instant;
use track_api::{Estimate, Observation, Tracker, Variant};

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Failure {
    pub(crate) frames_done: usize,
    pub(crate) reason: String,
}

/// Per-frame times of a run's `track` calls (ms).
#[derive(Clone, Debug, Default)]
pub(crate) struct Timings {
    pub(crate) wall_ms: Vec<f64>,
    /// CPU time of the calling thread (absent for the oracle, which is no tracker).
    pub(crate) cpu_ms: Option<Vec<f64>>,
}

impl Timings {
    pub(crate) fn wall_only(wall_ms: Vec<f64>) -> Self {
        Self {
            wall_ms,
            cpu_ms: None,
        }
    }

    pub(crate) fn frame_times(&self) -> eval::FrameTimes<'_> {
        eval::FrameTimes {
            wall_ms: &self.wall_ms,
            cpu_ms: self.cpu_ms.as_deref(),
        }
    }
}

/// The text of a caught panic.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".to_string())
}

/// A fresh tracker of one variant advancing over a sequence's frames as they come. Each frame
/// is restricted to the inputs the variant declares.
pub(crate) struct TrackerRun<'v> {
    variant: &'v Variant,
    seed: u64,
    /// Built and initialised on the first frame (its init may need the frame-0 truth).
    tracker: Option<Box<dyn Tracker>>,
    check: EstimateCheck,
    estimates: Vec<Estimate>,
    times: Timings,
    failure: Option<Failure>,
}

impl<'v> TrackerRun<'v> {
    /// A run of `variant` (seeded with `seed`) over the sequence of `header`.
    pub(crate) fn new(
        variant: &'v Variant,
        seed: u64,
        header: &SequenceHeader,
        divergence_m: f64,
    ) -> Self {
        Self {
            variant,
            seed,
            tracker: None,
            check: EstimateCheck::new(header.model.clone(), divergence_m),
            estimates: Vec::with_capacity(header.frames),
            times: Timings {
                wall_ms: Vec::with_capacity(header.frames),
                cpu_ms: Some(Vec::with_capacity(header.frames)),
            },
            failure: None,
        }
    }

    /// Tracks the next `observations` (`truth` holds at least every frame up to the last of
    /// them); does nothing once the run has failed.
    pub(crate) fn advance(
        &mut self,
        header: &SequenceHeader,
        truth: &SequenceTruth,
        observations: &[Observation],
        progress: &ProgressCounter,
    ) {
        for observation in observations {
            if self.failure.is_some() {
                return;
            }
            if let Err(failure) = self.step(header, truth, observation) {
                self.failure = Some(failure);
                return;
            }
            progress.frames(1);
        }
    }

    /// The estimates and timings of every frame, or why the run stopped.
    pub(crate) fn finish(self) -> Result<(Vec<Estimate>, Timings), Failure> {
        match self.failure {
            Some(failure) => Err(failure),
            None => Ok((self.estimates, self.times)),
        }
    }

    fn fail(&self, reason: String) -> Failure {
        Failure {
            frames_done: self.estimates.len(),
            reason,
        }
    }

    /// Builds and initialises the tracker.
    fn start(
        &self,
        header: &SequenceHeader,
        truth: &SequenceTruth,
    ) -> Result<Box<dyn Tracker>, Failure> {
        let mut tracker = catch_unwind(AssertUnwindSafe(|| self.variant.build())).map_err(|p| {
            self.fail(format!(
                "panicked while being created: {}",
                panic_message(&*p)
            ))
        })?;
        let init = header.tracker_init(truth, self.variant.card(), self.seed);
        match catch_unwind(AssertUnwindSafe(|| tracker.init(&init))) {
            Err(p) => Err(self.fail(format!("panicked in init: {}", panic_message(&*p)))),
            Ok(Err(e)) => Err(self.fail(format!("init failed: {e}"))),
            Ok(Ok(())) => Ok(tracker),
        }
    }

    /// One frame: track it, time it, check the estimate.
    fn step(
        &mut self,
        header: &SequenceHeader,
        truth: &SequenceTruth,
        observation: &Observation,
    ) -> Result<(), Failure> {
        let mut tracker = match self.tracker.take() {
            Some(t) => t,
            None => self.start(header, truth)?,
        };
        let f = self.estimates.len();
        let observation = observation.restricted_to(self.variant.card().inputs);
        let start = Instant::now();
        let cpu_start = thread_cpu_ms();
        let result = catch_unwind(AssertUnwindSafe(|| tracker.track(&observation)));
        let cpu = thread_cpu_ms() - cpu_start;
        self.times
            .wall_ms
            .push(start.elapsed().as_secs_f64() * 1000.0);
        self.times.cpu_ms.get_or_insert_with(Vec::new).push(cpu);
        let estimate = match result {
            Err(p) => {
                return Err(self.fail(format!("panicked at frame {f}: {}", panic_message(&*p))));
            }
            Ok(Err(e)) => return Err(self.fail(format!("returned an error at frame {f}: {e}"))),
            Ok(Ok(e)) => e,
        };
        self.check
            .check(truth, f, &estimate)
            .map_err(|reason| self.fail(reason))?;
        self.estimates.push(estimate);
        self.tracker = Some(tracker);
        Ok(())
    }
}

/// Runs a fresh tracker of `variant` over every frame of a sequence held in memory.
pub(crate) fn track_sequence(
    sequence: &RenderedSequence,
    variant: &Variant,
    seed: u64,
    divergence_m: f64,
    progress: &ProgressCounter,
) -> Result<(Vec<Estimate>, Timings), Failure> {
    let header = sequence.header();
    let mut run = TrackerRun::new(variant, seed, &header, divergence_m);
    run.advance(&header, sequence.truth(), &sequence.observations, progress);
    run.finish()
}

/// Validity and divergence checks of estimates (reads the truth; never seen by trackers).
struct EstimateCheck {
    model: Arc<Model>,
    poses: Poses,
    divergence_m: f64,
}

impl EstimateCheck {
    fn new(model: Arc<Model>, divergence_m: f64) -> Self {
        Self {
            poses: Poses::for_model(&model),
            model,
            divergence_m,
        }
    }

    /// How far the estimate (its poses in `self.poses`) is from the truth at `frame`: the palm
    /// position where the body has one, else the mean keypoint position, else the mean link
    /// origin; with what was measured, for the failure reason.
    fn distance_from_truth(&self, truth: &SequenceTruth, frame: usize) -> (String, f64) {
        let model = &self.model;
        let true_poses = &truth.frames[frame].world_from_link;
        if let Some(palm) = truth.palm_link {
            let estimated = self.poses.world_from_link(palm).translation.vector;
            let off = (estimated - true_poses[palm.0].translation.vector).norm();
            return (format!("link {}", model.link(palm).name), off);
        }
        let mean = |offsets: &mut dyn Iterator<Item = f64>| {
            let (sum, n) = offsets.fold((0.0, 0usize), |(s, n), d| (s + d, n + 1));
            sum / n.max(1) as f64
        };
        if !model.keypoints().is_empty() {
            let off = mean(&mut model.keypoints().iter().map(|k| {
                let estimated = self.poses.point_in_world(k.link, &k.point_in_link);
                (estimated - true_poses[k.link.0] * k.point_in_link).norm()
            }));
            return ("the mean keypoint".to_string(), off);
        }
        let off = mean(&mut true_poses.iter().enumerate().map(|(l, t)| {
            let estimated = self.poses.all()[l].translation.vector;
            (estimated - t.translation.vector).norm()
        }));
        ("the mean link origin".to_string(), off)
    }

    /// `Err(reason)` for a non-finite, malformed or diverged estimate.
    fn check(
        &mut self,
        truth: &SequenceTruth,
        frame: usize,
        estimate: &Estimate,
    ) -> Result<(), String> {
        let layout = self.model.layout();
        if let Some(state) = &estimate.state {
            if state.len() != layout.len() {
                return Err(format!(
                    "returned a state of {} values at frame {frame}; the model has {}",
                    state.len(),
                    layout.len()
                ));
            }
            if let Some(i) = state.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "returned NaN or infinity at frame {frame} (state parameter {})",
                    layout.params()[i].name
                ));
            }
            self.model
                .forward_into(state, &mut self.poses)
                .map_err(|e| format!("returned an invalid state at frame {frame}: {e}"))?;
            if truth.frames.len() <= frame {
                return Err(format!(
                    "has no truth to check frame {frame} against (the sequence delivered {} frames of truth)",
                    truth.frames.len()
                ));
            }
            let (what, off) = self.distance_from_truth(truth, frame);
            if off > self.divergence_m {
                return Err(format!(
                    "diverged at frame {frame}: {what} is {off:.1} m from the truth (limit {} m)",
                    self.divergence_m
                ));
            }
        }
        if let Some(violation) = estimate.first_violation() {
            return Err(format!(
                "returned an invalid estimate at frame {frame}: {violation}"
            ));
        }
        Ok(())
    }
}
