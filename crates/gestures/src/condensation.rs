//! CONDENSATION trajectory classification (Black & Jepson 1998), extended to two hands as in
//! [G] eq. (10): each sample is `(mu, phi_r, phi_l, alpha_r, alpha_l, rho_r, rho_l)`, a motion
//! model, then per hand the phase in the model (model frames), an amplitude scale and a rate.
//!
//! What follows Black & Jepson rather than these papers (the notes' [R] items) and where this
//! code chooses otherwise:
//! * Initialisation: `mu` uniform over the models, `phi` uniform over the first 10 % of the
//!   model, `alpha` and `rho` uniform. [differs] The ranges are wider than the notes' [0.7,
//!   1.3]: amplitude [0.3, 1.6] so that users with reduced range (amplitude ~0.45 of the
//!   others') are reachable, rate [0.55, 1.8].
//! * Prediction: `phi += rho + N(0, sigma_phase)`, `alpha` and `rho` random walks, clamped to
//!   their ranges.
//! * Weight: `exp(-sum_hand sum_channel sum_{k<w} (z_{t-k} - alpha m_mu(phi - rho k))^2 /
//!   (2 sigma^2 (w - 1)))`, evaluated in log space; the model is zero (at rest) before its
//!   first and after its last frame, so early frames and overruns compare with rest.
//! * Every frame 10 % of the samples are reinitialised, and so is any sample whose phase runs
//!   past `overrun` (1.15) times its model's length.
//! * Decision at the end of a spotted segment: the total weight per model over the samples
//!   whose mean phase lies in the model's last 20 % (completed); the argmax wins. [differs]
//!   The notes' rule also asks P > 0.5; a forced choice is what the protocols score, and
//!   [`Posterior::confident`] keeps the P > 0.5 test for a caller that wants to reject.
//!
//! Cost per gesture: samples x frames x min(w, t) x 6 multiply-adds; with 300 samples, w = 19
//! and 60-frame gestures about 2 M, well under a millisecond.

use crate::error::{GestureError, Result, check_count, check_range};
use crate::features::{Frame, validate};
use crate::lexicon::Gesture;
use crate::models::MotionModels;
use seeded::Stream;

/// Parameters of the classifier.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CondensationConfig {
    /// Number of samples.
    pub samples: usize,
    /// Temporal window w (frames) of the likelihood ([G] 19, [S] 20).
    pub window: usize,
    /// Observation noise per channel (feature units).
    pub sigma_obs: f64,
    /// Phase diffusion (model frames per frame).
    pub sigma_phase: f64,
    /// Amplitude diffusion per frame.
    pub sigma_alpha: f64,
    /// Rate diffusion per frame.
    pub sigma_rho: f64,
    /// Amplitude range.
    pub alpha_range: (f64, f64),
    /// Rate range.
    pub rho_range: (f64, f64),
    /// Initial phases are drawn from the first `start_fraction` of a model.
    pub start_fraction: f64,
    /// Share of samples reinitialised every frame.
    pub reinit_fraction: f64,
    /// A sample counts as having completed its model past this fraction of it.
    pub end_fraction: f64,
    /// Samples whose phase passes this multiple of the model length are reinitialised.
    pub overrun: f64,
}

impl Default for CondensationConfig {
    fn default() -> Self {
        Self {
            samples: 300,
            window: 19,
            sigma_obs: 0.4,
            sigma_phase: 0.3,
            sigma_alpha: 0.03,
            sigma_rho: 0.03,
            alpha_range: (0.3, 1.6),
            rho_range: (0.55, 1.8),
            start_fraction: 0.1,
            reinit_fraction: 0.1,
            end_fraction: 0.8,
            overrun: 1.15,
        }
    }
}

impl CondensationConfig {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<()> {
        check_count("samples", self.samples, 8, 1_000_000, "8 to 1000000")?;
        check_count("window", self.window, 2, 200, "2 to 200 frames")?;
        check_range("sigma_obs", self.sigma_obs, 1e-6, 1e6, "positive")?;
        for (what, v) in [
            ("sigma_phase", self.sigma_phase),
            ("sigma_alpha", self.sigma_alpha),
            ("sigma_rho", self.sigma_rho),
        ] {
            check_range(what, v, 0.0, 100.0, "0 to 100")?;
        }
        for (what, (lo, hi)) in [
            ("alpha_range", self.alpha_range),
            ("rho_range", self.rho_range),
        ] {
            check_range(what, lo, 1e-3, 100.0, "positive bounds")?;
            check_range(what, hi, lo, 100.0, "lower bound <= upper bound")?;
        }
        check_range("start_fraction", self.start_fraction, 0.0, 1.0, "0 to 1")?;
        check_range("reinit_fraction", self.reinit_fraction, 0.0, 1.0, "0 to 1")?;
        check_range("end_fraction", self.end_fraction, 0.0, 1.0, "0 to 1")?;
        check_range("overrun", self.overrun, 1.0, 10.0, "1 to 10")
    }
}

/// One sample of the two-hand state (eq. 10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Motion model index.
    pub model: usize,
    /// Phase per hand (right, left), model frames.
    pub phase: [f64; 2],
    /// Amplitude per hand.
    pub alpha: [f64; 2],
    /// Rate per hand.
    pub rho: [f64; 2],
}

/// The classifier's belief at the end of a segment.
#[derive(Clone, Debug, PartialEq)]
pub struct Posterior {
    /// Gestures in model order.
    pub gestures: Vec<Gesture>,
    /// Probability of each model (all samples).
    pub model: Vec<f64>,
    /// Weight of each model's samples that completed it.
    pub completed: Vec<f64>,
}

impl Posterior {
    /// The winning gesture: most completed weight, or most weight if none completed.
    pub fn decision(&self) -> Gesture {
        let scores = if self.completed.iter().sum::<f64>() > 1e-12 {
            &self.completed
        } else {
            &self.model
        };
        self.gestures[argmax(scores)]
    }

    /// True when the winner's completed share of the total weight exceeds 0.5 (the notes'
    /// acceptance rule).
    pub fn confident(&self) -> bool {
        self.completed.iter().copied().fold(0.0, f64::max) > 0.5
    }
}

/// Index of the largest value (the first on ties).
pub(crate) fn argmax(values: &[f64]) -> usize {
    let mut best = 0;
    for (i, v) in values.iter().enumerate() {
        if *v > values[best] {
            best = i;
        }
    }
    best
}

/// The two-hand CONDENSATION recogniser over a set of motion models.
#[derive(Clone, Debug)]
pub struct Condensation {
    models: MotionModels,
    config: CondensationConfig,
}

/// Model value of hand channels at fractional phase; zero outside the model (at rest).
#[inline]
fn model_at(frames: &[Frame], phase: f64, channel: usize) -> f64 {
    if phase < 0.0 {
        return 0.0;
    }
    let i = phase.floor() as usize;
    if i + 1 >= frames.len() {
        return if i + 1 == frames.len() {
            frames[i][channel]
        } else {
            0.0
        };
    }
    let u = phase - i as f64;
    frames[i][channel] + u * (frames[i + 1][channel] - frames[i][channel])
}

impl Condensation {
    /// A recogniser over `models` (each at least two frames long).
    pub fn new(models: MotionModels, config: CondensationConfig) -> Result<Self> {
        config.validate()?;
        if models.models.is_empty() {
            return Err(GestureError::Empty {
                what: "motion models",
                needed: "build at least one model",
            });
        }
        for m in &models.models {
            validate(&m.frames, "motion model")?;
            if m.frames.len() < 2 {
                return Err(GestureError::TooShort {
                    what: "motion model",
                    frames: m.frames.len(),
                    needed: 2,
                });
            }
        }
        Ok(Self { models, config })
    }

    /// The configuration.
    pub fn config(&self) -> &CondensationConfig {
        &self.config
    }

    /// The motion models.
    pub fn models(&self) -> &MotionModels {
        &self.models
    }

    fn model_len(&self, model: usize) -> f64 {
        self.models.models[model].frames.len() as f64
    }

    fn initial_state(&self, rng: &mut Stream) -> State {
        let c = &self.config;
        let model = rng.index(self.models.models.len());
        let start = c.start_fraction * self.model_len(model);
        let phase = rng.uniform_in(0.0, start.max(1e-9));
        let alpha = rng.uniform_in(c.alpha_range.0, c.alpha_range.1);
        let rho = rng.uniform_in(c.rho_range.0, c.rho_range.1);
        // Both hands start together, with a little independent jitter.
        State {
            model,
            phase: [phase, phase],
            alpha: [alpha, rng.uniform_in(c.alpha_range.0, c.alpha_range.1)],
            rho: [rho, rho],
        }
    }

    fn predict(&self, s: &mut State, rng: &mut Stream) {
        let c = &self.config;
        for h in 0..2 {
            s.phase[h] += s.rho[h] + c.sigma_phase * rng.normal();
            s.alpha[h] =
                (s.alpha[h] + c.sigma_alpha * rng.normal()).clamp(c.alpha_range.0, c.alpha_range.1);
            s.rho[h] = (s.rho[h] + c.sigma_rho * rng.normal()).clamp(c.rho_range.0, c.rho_range.1);
        }
    }

    /// Log-likelihood of the window of observations ending at `t` under state `s`.
    pub fn log_likelihood(&self, s: &State, z: &[Frame], t: usize) -> f64 {
        let w = self.config.window;
        let frames = &self.models.models[s.model].frames;
        let span = w.min(t + 1);
        let norm = 2.0 * self.config.sigma_obs * self.config.sigma_obs * (w - 1) as f64;
        let mut sum = 0.0;
        for k in 0..span {
            let obs = &z[t - k];
            for h in 0..2 {
                let phase = s.phase[h] - s.rho[h] * k as f64;
                for axis in 0..3 {
                    let c = 3 * h + axis;
                    let r = obs[c] - s.alpha[h] * model_at(frames, phase, c);
                    sum += r * r;
                }
            }
        }
        -sum / norm
    }

    /// Runs the filter over a spotted segment and returns the final belief.
    pub fn run(&self, z: &[Frame], rng: &mut Stream) -> Result<Posterior> {
        validate(z, "gesture features")?;
        let n = self.config.samples;
        let mut states: Vec<State> = (0..n).map(|_| self.initial_state(rng)).collect();
        let mut weights = vec![1.0 / n as f64; n];
        let mut log_w = vec![0.0; n];
        let mut scratch = Vec::with_capacity(n);
        for t in 0..z.len() {
            if t > 0 {
                resample_systematic(&states, &weights, rng, &mut scratch);
                std::mem::swap(&mut states, &mut scratch);
                for s in &mut states {
                    self.predict(s, rng);
                    let overrun = self.config.overrun * self.model_len(s.model);
                    if rng.bernoulli(self.config.reinit_fraction)
                        || s.phase.iter().any(|&p| p > overrun)
                    {
                        *s = self.initial_state(rng);
                    }
                }
            }
            for (lw, s) in log_w.iter_mut().zip(&states) {
                *lw = self.log_likelihood(s, z, t);
            }
            normalise_log_weights(&log_w, &mut weights);
        }
        Ok(self.posterior(&states, &weights))
    }

    fn posterior(&self, states: &[State], weights: &[f64]) -> Posterior {
        let m = self.models.models.len();
        let mut model = vec![0.0; m];
        let mut completed = vec![0.0; m];
        for (s, w) in states.iter().zip(weights) {
            model[s.model] += w;
            let fraction = 0.5 * (s.phase[0] + s.phase[1]) / self.model_len(s.model);
            if fraction >= self.config.end_fraction {
                completed[s.model] += w;
            }
        }
        Posterior {
            gestures: self.models.gestures(),
            model,
            completed,
        }
    }

    /// The decided gesture for a segment.
    pub fn classify(&self, z: &[Frame], rng: &mut Stream) -> Result<Gesture> {
        self.run(z, rng).map(|p| p.decision())
    }
}

/// Weights proportional to `exp(log_w)`, normalised with log-sum-exp (uniform if every
/// log-weight is -infinity or NaN).
pub fn normalise_log_weights(log_w: &[f64], weights: &mut [f64]) {
    let max = log_w
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        let u = 1.0 / weights.len().max(1) as f64;
        weights.iter_mut().for_each(|w| *w = u);
        return;
    }
    let mut total = 0.0;
    for (w, lw) in weights.iter_mut().zip(log_w) {
        *w = if lw.is_finite() {
            (lw - max).exp()
        } else {
            0.0
        };
        total += *w;
    }
    weights.iter_mut().for_each(|w| *w /= total);
}

/// Systematic resampling: one uniform offset, `n` evenly spaced pointers into the CDF.
pub fn resample_systematic<T: Copy>(
    items: &[T],
    weights: &[f64],
    rng: &mut Stream,
    out: &mut Vec<T>,
) {
    out.clear();
    let n = items.len();
    if n == 0 {
        return;
    }
    let step = 1.0 / n as f64;
    let mut pointer = rng.uniform() * step;
    let mut cumulative = weights[0];
    let mut i = 0;
    for _ in 0..n {
        while pointer > cumulative && i + 1 < n {
            i += 1;
            cumulative += weights[i];
        }
        out.push(items[i]);
        pointer += step;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::CHANNELS;
    use crate::models::MotionModel;

    fn stroke(n: usize, channel: usize, sign: f64) -> Vec<Frame> {
        (0..n)
            .map(|i| {
                let mut f = [0.0; CHANNELS];
                f[channel] = sign * (std::f64::consts::PI * i as f64 / (n - 1) as f64).sin();
                f
            })
            .collect()
    }

    fn two_models() -> MotionModels {
        MotionModels {
            models: vec![
                MotionModel {
                    gesture: Gesture::Up,
                    frames: stroke(30, 1, 1.0),
                },
                MotionModel {
                    gesture: Gesture::Down,
                    frames: stroke(30, 1, -1.0),
                },
            ],
        }
    }

    #[test]
    fn a_clean_stroke_is_recognised_at_other_speeds_and_sizes() {
        let c = Condensation::new(two_models(), CondensationConfig::default()).expect("c");
        let mut rng = Stream::new(1, "test");
        let slow_small_down: Vec<Frame> = stroke(40, 1, -0.6).into_iter().collect();
        let p = c.run(&slow_small_down, &mut rng).expect("run");
        assert_eq!(p.decision(), Gesture::Down, "{p:?}");
        assert!((p.model.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        assert_eq!(
            c.classify(&stroke(24, 1, 1.2), &mut rng).expect("up"),
            Gesture::Up
        );
    }

    #[test]
    fn systematic_resampling_follows_the_weights() {
        let mut rng = Stream::new(3, "resample");
        let mut out = Vec::new();
        resample_systematic(&[0, 1, 2, 3], &[0.0, 0.5, 0.0, 0.5], &mut rng, &mut out);
        assert_eq!(out, vec![1, 1, 3, 3]);
    }

    #[test]
    fn bad_input_and_config_are_errors() {
        let c = Condensation::new(two_models(), CondensationConfig::default()).expect("c");
        let mut rng = Stream::new(1, "test");
        assert!(c.run(&[], &mut rng).is_err());
        let mut z = stroke(10, 1, 1.0);
        z[4][0] = f64::NAN;
        assert!(matches!(
            c.run(&z, &mut rng),
            Err(GestureError::NonFinite { frame: 4, .. })
        ));
        let bad = CondensationConfig {
            samples: 0,
            ..CondensationConfig::default()
        };
        assert!(Condensation::new(two_models(), bad).is_err());
        assert!(
            Condensation::new(
                MotionModels { models: vec![] },
                CondensationConfig::default()
            )
            .is_err()
        );
    }
}
