//! Motion-based PCA ([G] Table IV, method 2, with 12 principal components, Fig. 12): the
//! notes' reading [C] — every sequence resampled linearly to 32 frames and flattened
//! (32 x 6 values), projected on the training set's first 12 principal components, nearest
//! class mean in that space.
//!
//! Linear resampling aligns only the start and end of a gesture: sub-trajectories performed
//! with other relative timings land in other dimensions, which is what PCA cannot absorb.

use crate::error::{GestureError, Result};
use crate::features::{CHANNELS, Frame, resample, validate};
use crate::lexicon::Gesture;
use crate::models::Labelled;
use nalgebra::{DMatrix, DVector};

/// Frames every sequence is resampled to.
pub const RESAMPLED_FRAMES: usize = 32;
/// Principal components kept ([G] Fig. 12).
pub const COMPONENTS: usize = 12;

fn flatten(features: &[Frame]) -> DVector<f64> {
    let r = resample(features, RESAMPLED_FRAMES);
    DVector::from_iterator(
        RESAMPLED_FRAMES * CHANNELS,
        r.iter().flat_map(|f| f.iter().copied()),
    )
}

/// PCA projection and class means.
#[derive(Clone, Debug)]
pub struct MotionPca {
    mean: DVector<f64>,
    /// Components as rows (k x d).
    basis: DMatrix<f64>,
    classes: Vec<(Gesture, DVector<f64>)>,
}

impl MotionPca {
    /// Fits the components on all training sequences, then the class means.
    pub fn train(training: &[Labelled], lexicon: &[Gesture], components: usize) -> Result<Self> {
        if training.is_empty() {
            return Err(GestureError::Empty {
                what: "training set",
                needed: "give at least one example per gesture",
            });
        }
        let vectors: Vec<DVector<f64>> = training.iter().map(|l| flatten(&l.features)).collect();
        let d = RESAMPLED_FRAMES * CHANNELS;
        let n = vectors.len();
        let mean = vectors.iter().fold(DVector::zeros(d), |acc, v| acc + v) / n as f64;
        let centred = DMatrix::from_fn(n, d, |i, j| vectors[i][j] - mean[j]);
        let k = components.min(n).min(d).max(1);
        let svd = centred.svd(false, true);
        let v_t = svd.v_t.ok_or(GestureError::Empty {
            what: "PCA decomposition",
            needed: "training sequences that vary",
        })?;
        // nalgebra does not sort singular values: order the rows by them.
        let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
        order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
        let k = k.min(order.len());
        let basis = DMatrix::from_fn(k, d, |r, c| v_t[(order[r], c)]);
        let project = |v: &DVector<f64>| &basis * (v - &mean);
        let classes = lexicon
            .iter()
            .map(|&g| {
                let members: Vec<DVector<f64>> = training
                    .iter()
                    .zip(&vectors)
                    .filter(|(l, _)| l.gesture == g)
                    .map(|(_, v)| project(v))
                    .collect();
                if members.is_empty() {
                    return Err(GestureError::MissingGesture(g.id().to_owned()));
                }
                let count = members.len() as f64;
                let sum = members
                    .into_iter()
                    .fold(DVector::zeros(k), |acc, v| acc + v);
                Ok((g, sum / count))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            mean,
            basis,
            classes,
        })
    }

    /// Nearest class mean in component space.
    pub fn classify(&self, features: &[Frame]) -> Result<Gesture> {
        validate(features, "gesture features")?;
        let p = &self.basis * (flatten(features) - &self.mean);
        let scores: Vec<f64> = self
            .classes
            .iter()
            .map(|(_, m)| -(m - &p).norm_squared())
            .collect();
        Ok(self.classes[crate::condensation::argmax(&scores)].0)
    }
}
