//! The end-to-end source: every recording rendered as a seated-user sequence ([`super::seated`])
//! and tracked by a registered tracker exactly as `artrack run` does
//! (`harness::track_scenario`: the scene crate renders it with the scenario's sensor models,
//! the harness hands the tracker only the observations its card declares, checks every
//! estimate, and keeps the truth to itself). The tracker's per-frame hand targets
//! (`right_hand` / `left_hand`, 3-D positions in the world: the back-projected image centre at
//! the tracker's depth) are mapped into the user frame and their gaps filled
//! (`gestures::observed`): these are the recogniser's input, in place of the truth.
//!
//! Each scenario is written to a scratch file under the output directory (the harness loads
//! scenarios from files), beside a copy of its body's model, read back, and deleted with the
//! copies at the end; nothing generated is kept. Recordings are
//! independent, so they run on worker threads and are put back in order: the same seed gives
//! the same bytes at any thread count.

use super::seated::{Hand, SeatedScenes};
use crate::progress;
use anyhow::{Context, Result};
use gestures::observed::{Gaps, observed_trajectory};
use gestures::{LexiconConfig, Sample};
use seeded::Stream;
use std::path::{Path, PathBuf};
use std::time::Instant;
use track_api::Estimate;

/// What tracking the recordings cost and missed.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct TrackingSummary {
    /// Tracker id.
    pub tracker: String,
    /// Recordings rendered and tracked.
    pub recordings: usize,
    /// Frames without a right / left hand estimate, over all recordings.
    pub gaps: Gaps,
    /// Recordings in which the tracker never reported the right hand.
    pub right_never_found: usize,
    /// Hand targets (frames x hands) pulled into the arm's reach when rendered.
    pub targets_pulled_into_reach: usize,
    /// Camera resolution (px).
    pub resolution: [u32; 2],
    /// The parameters that differ from the tracker's defaults (`--params`), if any.
    pub params: Option<serde_json::Value>,
    /// Savitzky-Golay window of the depth axis (z) of the tracked positions (0: none).
    pub tracked_depth_smoothing: usize,
    /// Savitzky-Golay window applied to the tracked positions before recognition (0: none).
    pub tracked_smoothing: usize,
    /// Wall time of rendering and tracking (s).
    pub wall_s: f64,
    /// Median wall time of one tracker call (ms), over every frame.
    pub tracker_ms_per_frame_median: f64,
}

/// Renders and tracks the lexicon's recordings.
pub struct TrackedSource<'a> {
    /// Tracker id (a tracker of `registry`).
    pub tracker: &'a str,
    /// The trackers (the standard registry, or one with the source's parameters changed).
    pub registry: &'a harness::Registry,
    /// The bodies.
    pub scenes: &'a SeatedScenes,
    /// Camera resolution (px), for the summary.
    pub resolution: [u32; 2],
    /// Where scenario files are written for the harness (and deleted).
    pub scratch: PathBuf,
    /// Worker threads.
    pub threads: usize,
}

/// One recording after tracking.
struct Tracked {
    sample: Sample,
    gaps: Gaps,
    pulled: usize,
    ms_per_frame: Vec<f64>,
}

/// The name of a recording's scenario (also its sensor-noise stream names).
fn scenario_name(s: &Sample) -> String {
    format!("gesture_{}_{}_{}", s.subject, s.gesture.id(), s.repetition)
}

/// The sensor and tracker seed of a recording, from the protocol seed (63 bits: TOML integers
/// are signed).
fn recording_seed(seed: u64, name: &str) -> u64 {
    Stream::new(seed, &format!("gestures/render/{name}")).next_u64() >> 1
}

/// The tracker's position of target `label` in frame `e` (world, m), if reported.
fn target_position(e: &Estimate, label: &str) -> Option<[f64; 3]> {
    e.targets
        .iter()
        .find(|t| t.label == label)
        .and_then(|t| t.position_m)
}

impl TrackedSource<'_> {
    /// Every sample of `samples` (generated from `lexicon`) with its trajectory replaced by
    /// the tracked one, in the same order, and what tracking missed.
    pub fn observe(
        &self,
        lexicon: &LexiconConfig,
        samples: &[Sample],
    ) -> Result<(Vec<Sample>, TrackingSummary)> {
        std::fs::create_dir_all(&self.scratch)
            .with_context(|| format!("creating {}", self.scratch.display()))?;
        let models = self
            .scenes
            .bodies()
            .map(|b| b.install_model(&self.scratch))
            .collect::<Result<Vec<_>>>()?;
        let outcome = self.observe_in_scratch(lexicon, samples);
        for model in &models {
            remove_scratch(model)?;
        }
        let _ = std::fs::remove_dir(&self.scratch);
        outcome
    }

    fn observe_in_scratch(
        &self,
        lexicon: &LexiconConfig,
        samples: &[Sample],
    ) -> Result<(Vec<Sample>, TrackingSummary)> {
        let start = Instant::now();
        let bar = progress::bar(samples.len() as u64, "render + track");
        let tracked = crate::workers::map_ordered(samples, self.threads, |sample| {
            let outcome = self.track_one(lexicon, sample);
            bar.inc(1);
            outcome
        });
        bar.finish_and_clear();
        let mut observed = Vec::with_capacity(samples.len());
        let mut summary = TrackingSummary {
            tracker: self.tracker.to_owned(),
            resolution: self.resolution,
            ..TrackingSummary::default()
        };
        let mut times = Vec::new();
        for tracked in tracked? {
            summary.gaps = summary.gaps + tracked.gaps;
            summary.right_never_found +=
                usize::from(tracked.gaps.right_missing == tracked.gaps.frames);
            summary.targets_pulled_into_reach += tracked.pulled;
            times.extend(tracked.ms_per_frame);
            observed.push(tracked.sample);
        }
        summary.recordings = observed.len();
        summary.wall_s = start.elapsed().as_secs_f64();
        summary.tracker_ms_per_frame_median = median(&mut times);
        Ok((observed, summary))
    }

    /// Renders and tracks one recording.
    fn track_one(&self, lexicon: &LexiconConfig, sample: &Sample) -> Result<Tracked> {
        let name = scenario_name(sample);
        let impaired = lexicon.profile(sample.subject).impaired;
        let body = self.scenes.body(sample.subject, impaired);
        let seed = recording_seed(lexicon.seed, &name);
        let (text, pulled) = body.scenario_text(sample, &name, seed)?;
        let path = self.scratch.join(format!("{name}.toml"));
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
        let run = harness::track_scenario_in(self.registry, &path, self.tracker, None, Some(seed));
        remove_scratch(&path)?;
        let run = run.with_context(|| format!("rendering and tracking recording {name}"))?;
        let positions = |hand: Hand| -> Vec<Option<[f64; 3]>> {
            let label = format!("{}_hand", hand.side());
            run.estimates
                .iter()
                .map(|e| target_position(e, &label).map(|w| body.frame.user_from_world(w)))
                .collect()
        };
        let (trajectory, gaps) = observed_trajectory(
            sample.trajectory.rate_hz,
            &positions(Hand::Right),
            &positions(Hand::Left),
        )
        .with_context(|| format!("the tracked trajectory of {name}"))?;
        Ok(Tracked {
            sample: Sample {
                trajectory,
                ..sample.clone()
            },
            gaps,
            pulled,
            ms_per_frame: run.ms_per_frame,
        })
    }
}

fn remove_scratch(path: &Path) -> Result<()> {
    std::fs::remove_file(path).with_context(|| format!("removing {}", path.display()))
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => values[n / 2],
        n => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gestures::seated::tests::seated_dir;
    use gestures::Gesture;

    /// Two short recordings rendered at 320 x 240 and tracked by `cpmc`: one trajectory per
    /// recording, as long as the recording, in order, and the same bytes on one thread and
    /// on two.
    #[test]
    fn tracked_recordings_are_complete_ordered_and_deterministic() {
        let lexicon = LexiconConfig::default();
        let samples: Vec<Sample> = [Gesture::Up, Gesture::Right]
            .iter()
            .map(|&g| {
                let s = gestures::lexicon::generate_sample(&lexicon, g, 0, 0).expect("sample");
                let end = s.motion_frames.0 + 8;
                Sample {
                    trajectory: s.trajectory.slice(0, end),
                    motion_frames: (s.motion_frames.0, end),
                    ..s
                }
            })
            .collect();
        let scenes = SeatedScenes::load(&seated_dir(), [320, 240]).expect("scenes");
        let dir = tempfile::tempdir().expect("temporary directory");
        let registry = harness::Registry::standard_default().expect("registry");
        let run = |threads: usize| {
            TrackedSource {
                tracker: "cpmc",
                registry: &registry,
                scenes: &scenes,
                resolution: [320, 240],
                scratch: dir.path().join(format!("scratch{threads}")),
                threads,
            }
            .observe(&lexicon, &samples)
            .expect("tracked")
        };
        let (one, summary) = run(1);
        let (two, _) = run(2);
        assert_eq!(one, two);
        assert_eq!(summary.recordings, 2);
        for (tracked, truth) in one.iter().zip(&samples) {
            assert_eq!(tracked.gesture, truth.gesture);
            assert_eq!(tracked.trajectory.len(), truth.trajectory.len());
        }
        assert_eq!(
            summary.gaps.frames,
            samples.iter().map(|s| s.trajectory.len()).sum::<usize>()
        );
        // Nothing generated is left behind.
        assert!(!dir.path().join("scratch1").exists());
    }
}
