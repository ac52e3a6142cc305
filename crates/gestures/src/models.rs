//! Motion models by DTW alignment of velocity features ([S] Algorithm 5.1).
//!
//! For every gesture: each subject's repetitions are aligned cyclically (repetition i onto
//! i + 1, the last onto the first) and averaged into a subject template; the subject templates
//! are aligned cyclically the same way and averaged into the gesture's motion model.
//!
//! [R] The algorithm does not say how sequences of different lengths are averaged: each
//! sequence is warped onto its partner's time axis (frames matched to one partner frame are
//! averaged), then all warped sequences are resampled linearly to their median length and
//! averaged frame by frame.

use crate::dtw::{DEFAULT_BAND, warp_onto};
use crate::error::{GestureError, Result};
use crate::features::{CHANNELS, Features, Frame, resample, validate};
use crate::lexicon::Gesture;
use std::collections::BTreeMap;

/// One labelled training or test sequence (already scaled features).
#[derive(Clone, Debug, PartialEq)]
pub struct Labelled {
    /// The gesture performed.
    pub gesture: Gesture,
    /// Who performed it.
    pub subject: usize,
    /// Its features.
    pub features: Features,
}

/// One gesture's template: mean velocity features over model time.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionModel {
    /// The gesture.
    pub gesture: Gesture,
    /// The template frames.
    pub frames: Features,
}

/// The motion models of a lexicon, in lexicon order.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionModels {
    /// One per gesture.
    pub models: Vec<MotionModel>,
}

/// Cyclic DTW average of sequences ([S] Algorithm 5.1's inner loops).
pub fn cyclic_average(sequences: &[&[Frame]], band_fraction: f64) -> Result<Features> {
    let n = sequences.len();
    if n == 0 {
        return Err(GestureError::Empty {
            what: "sequences to average",
            needed: "give at least one sequence",
        });
    }
    for seq in sequences {
        validate(seq, "training sequence")?;
    }
    if n == 1 {
        return Ok(sequences[0].to_vec());
    }
    let warped = (0..n)
        .map(|i| warp_onto(sequences[i], sequences[(i + 1) % n], band_fraction))
        .collect::<Result<Vec<_>>>()?;
    let mut lengths: Vec<usize> = warped.iter().map(Vec::len).collect();
    lengths.sort_unstable();
    let median = lengths[n / 2];
    let mut mean = vec![[0.0; CHANNELS]; median];
    for seq in &warped {
        for (m, f) in mean.iter_mut().zip(resample(seq, median)) {
            for c in 0..CHANNELS {
                m[c] += f[c] / n as f64;
            }
        }
    }
    Ok(mean)
}

impl MotionModels {
    /// Builds one model per gesture of `lexicon` from `training` (Algorithm 5.1).
    pub fn build(training: &[Labelled], lexicon: &[Gesture]) -> Result<Self> {
        Self::build_with_band(training, lexicon, DEFAULT_BAND)
    }

    /// [`Self::build`] with an explicit Sakoe–Chiba band fraction.
    pub fn build_with_band(
        training: &[Labelled],
        lexicon: &[Gesture],
        band_fraction: f64,
    ) -> Result<Self> {
        let models = lexicon
            .iter()
            .map(|&gesture| {
                let mut by_subject: BTreeMap<usize, Vec<&[Frame]>> = BTreeMap::new();
                for l in training.iter().filter(|l| l.gesture == gesture) {
                    by_subject.entry(l.subject).or_default().push(&l.features);
                }
                if by_subject.is_empty() {
                    return Err(GestureError::MissingGesture(gesture.id().to_owned()));
                }
                let subject_templates = by_subject
                    .values()
                    .map(|reps| cyclic_average(reps, band_fraction))
                    .collect::<Result<Vec<_>>>()?;
                let refs: Vec<&[Frame]> = subject_templates.iter().map(Vec::as_slice).collect();
                Ok(MotionModel {
                    gesture,
                    frames: cyclic_average(&refs, band_fraction)?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { models })
    }

    /// The gestures modelled, in order.
    pub fn gestures(&self) -> Vec<Gesture> {
        self.models.iter().map(|m| m.gesture).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bump(n: usize, height: f64) -> Features {
        (0..n)
            .map(|i| {
                let x = std::f64::consts::PI * i as f64 / (n - 1) as f64;
                let mut f = [0.0; CHANNELS];
                f[1] = height * x.sin();
                f
            })
            .collect()
    }

    #[test]
    fn average_of_time_warped_copies_keeps_the_shape() {
        let seqs = [bump(30, 1.0), bump(40, 1.0), bump(36, 1.0)];
        let refs: Vec<&[Frame]> = seqs.iter().map(Vec::as_slice).collect();
        let mean = cyclic_average(&refs, 0.2).expect("mean");
        assert_eq!(mean.len(), 36);
        let peak = mean.iter().map(|f| f[1]).fold(f64::MIN, f64::max);
        assert!((peak - 1.0).abs() < 0.05, "{peak}");
    }

    #[test]
    fn a_gesture_without_examples_is_an_error() {
        let training = vec![Labelled {
            gesture: Gesture::Up,
            subject: 0,
            features: bump(20, 1.0),
        }];
        assert!(matches!(
            MotionModels::build(&training, &[Gesture::Up, Gesture::Down]),
            Err(GestureError::MissingGesture(g)) if g == "down"
        ));
    }
}
