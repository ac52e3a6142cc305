//! Basic motion ([G] Table IV, method 1, [50]): the notes' reading [C] — a speed-weighted
//! histogram of the right hand's motion directions, nearest class mean.
//!
//! Two 8-bin direction histograms (frontal x-y plane and horizontal x-z plane) are
//! concatenated and normalised to sum 1. The histogram forgets the order of the motion, so a
//! circle and its mirror image look alike: that is the weakness [G]'s 54.6 % shows.

use crate::error::{GestureError, Result};
use crate::features::{Frame, validate};
use crate::lexicon::Gesture;
use crate::models::Labelled;

const BINS: usize = 8;

/// Direction histogram of a sequence.
pub fn histogram(features: &[Frame]) -> [f64; 2 * BINS] {
    let mut h = [0.0; 2 * BINS];
    let bin = |a: f64, b: f64| {
        let angle = b.atan2(a).rem_euclid(std::f64::consts::TAU);
        ((angle / std::f64::consts::TAU * BINS as f64) as usize).min(BINS - 1)
    };
    for f in features {
        let frontal = f[0].hypot(f[1]);
        let horizontal = f[0].hypot(f[2]);
        h[bin(f[0], f[1])] += frontal;
        h[BINS + bin(f[0], f[2])] += horizontal;
    }
    let total: f64 = h.iter().sum();
    if total > 0.0 {
        h.iter_mut().for_each(|v| *v /= total);
    }
    h
}

/// Nearest class-mean histogram classifier.
#[derive(Clone, Debug)]
pub struct BasicMotion {
    classes: Vec<(Gesture, [f64; 2 * BINS])>,
}

impl BasicMotion {
    /// Class means of the training histograms.
    pub fn train(training: &[Labelled], lexicon: &[Gesture]) -> Result<Self> {
        let classes = lexicon
            .iter()
            .map(|&g| {
                let members: Vec<_> = training.iter().filter(|l| l.gesture == g).collect();
                if members.is_empty() {
                    return Err(GestureError::MissingGesture(g.id().to_owned()));
                }
                let mut mean = [0.0; 2 * BINS];
                for l in &members {
                    for (m, v) in mean.iter_mut().zip(histogram(&l.features)) {
                        *m += v / members.len() as f64;
                    }
                }
                Ok((g, mean))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { classes })
    }

    /// The class whose mean histogram is nearest (Euclidean).
    pub fn classify(&self, features: &[Frame]) -> Result<Gesture> {
        validate(features, "gesture features")?;
        let h = histogram(features);
        let distance =
            |m: &[f64; 2 * BINS]| -> f64 { m.iter().zip(&h).map(|(a, b)| (a - b) * (a - b)).sum() };
        let scores: Vec<f64> = self.classes.iter().map(|(_, m)| -distance(m)).collect();
        Ok(self.classes[crate::condensation::argmax(&scores)].0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::CHANNELS;

    #[test]
    fn histogram_of_an_upward_stroke_sits_in_one_bin() {
        let mut f = [0.0; CHANNELS];
        f[1] = 1.0;
        let h = histogram(&[f; 5]);
        assert!((h.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!((h[2] - 1.0).abs() < 1e-12, "{h:?}");
    }
}
