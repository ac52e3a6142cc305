//! DTW nearest neighbour ([G] Table IV, method 3, [52]): the notes' reading [C] — the class
//! whose Algorithm 5.1 motion model is nearest in DTW distance (cost per path step) (the same templates
//! CONDENSATION uses; only the matching differs). Amplitude is not modelled, so users with
//! reduced range sit far from every template.

use crate::dtw::{DEFAULT_BAND, normalised_distance};
use crate::error::Result;
use crate::features::{Frame, validate};
use crate::lexicon::Gesture;
use crate::models::MotionModels;

/// Nearest-template DTW classifier.
#[derive(Clone, Debug)]
pub struct DtwNearest {
    models: MotionModels,
    band_fraction: f64,
}

impl DtwNearest {
    /// Over the given motion models.
    pub fn new(models: MotionModels) -> Self {
        Self {
            models,
            band_fraction: DEFAULT_BAND,
        }
    }

    /// The nearest template's gesture.
    pub fn classify(&self, features: &[Frame]) -> Result<Gesture> {
        validate(features, "gesture features")?;
        let scores = self
            .models
            .models
            .iter()
            .map(|m| normalised_distance(features, &m.frames, self.band_fraction).map(|d| -d))
            .collect::<Result<Vec<f64>>>()?;
        Ok(self.models.models[crate::condensation::argmax(&scores)].gesture)
    }
}
