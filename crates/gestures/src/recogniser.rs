//! One interface over the five recognisers, so that protocols treat them alike.

use crate::baselines::{BasicMotion, DtwNearest, HmmClassifier, HmmConfig, MotionPca};
use crate::condensation::{Condensation, CondensationConfig};
use crate::error::{GestureError, Result};
use crate::features::Frame;
use crate::lexicon::Gesture;
use crate::models::{Labelled, MotionModels};
use seeded::Stream;
use serde::{Deserialize, Serialize};

/// A recognition method (ids as in results.json).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// CONDENSATION over DTW motion models (the papers' method).
    Condensation,
    /// Direction histograms, nearest class mean.
    BasicMotion,
    /// PCA of resampled sequences, nearest class mean.
    MotionPca,
    /// Nearest motion model by DTW.
    DtwNn,
    /// Left-right Gaussian HMMs, Baum–Welch.
    Hmm,
}

/// Every method, in the order of the papers' Table IV with CONDENSATION first.
pub const METHODS: [Method; 5] = [
    Method::Condensation,
    Method::BasicMotion,
    Method::MotionPca,
    Method::DtwNn,
    Method::Hmm,
];

impl Method {
    /// Stable id.
    pub fn id(self) -> &'static str {
        match self {
            Method::Condensation => "condensation",
            Method::BasicMotion => "basic_motion",
            Method::MotionPca => "motion_pca",
            Method::DtwNn => "dtw_nn",
            Method::Hmm => "hmm",
        }
    }

    /// The method with id `id`.
    pub fn from_id(id: &str) -> Result<Self> {
        METHODS
            .iter()
            .copied()
            .find(|m| m.id() == id)
            .ok_or_else(|| GestureError::Unknown {
                kind: "method",
                name: id.to_owned(),
                known: METHODS.map(Method::id).join(", "),
            })
    }
}

/// Parameters of every recogniser.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RecogniserConfig {
    /// CONDENSATION.
    pub condensation: CondensationConfig,
    /// HMM baseline.
    pub hmm: HmmConfig,
}

/// A trained recogniser.
pub enum Recogniser {
    /// CONDENSATION.
    Condensation(Condensation),
    /// Basic motion.
    BasicMotion(BasicMotion),
    /// Motion PCA.
    MotionPca(MotionPca),
    /// DTW nearest model.
    DtwNn(DtwNearest),
    /// HMM.
    Hmm(HmmClassifier),
}

impl Recogniser {
    /// Trains `method` on `training` for the gestures of `lexicon`; `models` are the DTW
    /// motion models of the same training set (built once and shared by CONDENSATION and
    /// DTW-NN).
    pub fn train(
        method: Method,
        training: &[Labelled],
        models: &MotionModels,
        lexicon: &[Gesture],
        config: &RecogniserConfig,
    ) -> Result<Self> {
        Ok(match method {
            Method::Condensation => Recogniser::Condensation(Condensation::new(
                models.clone(),
                config.condensation.clone(),
            )?),
            Method::BasicMotion => Recogniser::BasicMotion(BasicMotion::train(training, lexicon)?),
            Method::MotionPca => Recogniser::MotionPca(MotionPca::train(
                training,
                lexicon,
                crate::baselines::motion_pca::COMPONENTS,
            )?),
            Method::DtwNn => Recogniser::DtwNn(DtwNearest::new(models.clone())),
            Method::Hmm => Recogniser::Hmm(HmmClassifier::train(training, lexicon, &config.hmm)?),
        })
    }

    /// Which method this is.
    pub fn method(&self) -> Method {
        match self {
            Recogniser::Condensation(_) => Method::Condensation,
            Recogniser::BasicMotion(_) => Method::BasicMotion,
            Recogniser::MotionPca(_) => Method::MotionPca,
            Recogniser::DtwNn(_) => Method::DtwNn,
            Recogniser::Hmm(_) => Method::Hmm,
        }
    }

    /// Classifies one spotted segment's (scaled) features; `rng` feeds CONDENSATION only.
    pub fn classify(&self, features: &[Frame], rng: &mut Stream) -> Result<Gesture> {
        match self {
            Recogniser::Condensation(c) => c.classify(features, rng),
            Recogniser::BasicMotion(b) => b.classify(features),
            Recogniser::MotionPca(p) => p.classify(features),
            Recogniser::DtwNn(d) => d.classify(features),
            Recogniser::Hmm(h) => h.classify(features),
        }
    }
}
