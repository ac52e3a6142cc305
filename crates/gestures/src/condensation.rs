//! CONDENSATION trajectory classification (Black & Jepson 1998), extended to two hands as in
//! [G] eq. (10): each sample is `(mu, phi_r, phi_l, alpha_r, alpha_l, rho_r, rho_l)`, a motion
//! model, then per hand the phase in the model (model frames), an amplitude scale and a rate.
//!
//! What follows Black & Jepson rather than these papers (the notes' [R] items) and where this
//! code chooses otherwise ([differs]); the choices were made on development seeds (7 at first;
//! 7-9 for the fitted amplitude, the sample count, the window and frame strides), not on the seeds
//! results/gestures.md reports (1-5), although seeds 1-3 were also run while the amplitude
//! change was explored, so they are not strictly held out:
//! * Initialisation: `mu` uniform over the models, `phi` uniform over the first 10 % of the
//!   model. [differs] The rate `rho` is drawn within +-15 % of the rate that stretches the
//!   model over the spotted segment: the classifier sees a segment cut by the rest-position
//!   spotter, so its length is known, and a rate drawn blind from [0.7, 1.3] lost fast and
//!   slow performers.
//! * Amplitude ([differs], `Amplitude::Fitted`, the default): the window log-likelihood is
//!   quadratic in each hand's `alpha`, so instead of sampling it (uniform start, random walk:
//!   `Amplitude::Sampled`, Black & Jepson's way, kept for comparison) every weighting sets it to
//!   the window's least-squares value clamped to `alpha_range` [0.3, 1.6] (the notes' [0.7,
//!   1.3] cannot reach users with reduced range, whose amplitude is ~0.45 of the others'). The
//!   state still carries `alpha`; the filter no longer spends samples searching it. On the
//!   development seeds 7-9 this took cross-validation from 98.6-99.8 % (sampled, 100 samples)
//!   to the same or better with half the samples; on seed 1 from 95.0 to 98.4 %.
//! * Prediction: `phi += rho + noise`, `rho` (and a sampled `alpha`) random walks clamped to
//!   their ranges; the increments are uniform with the stated standard deviation (one draw instead of a
//!   Box–Muller pair).
//! * Weight: `exp(-sum_hand sum_channel sum_{k<w} (z_{t-k} - alpha m_mu(phi - rho k))^2 /
//!   (2 sigma^2 (w - 1)))` in log space; the model is zero (at rest) outside its span.
//!   [differs] The sum over the window takes every sixth frame and multiplies by six
//!   (`window_stride`: frames 0, 6, 12 and 18 of w = 19), a quadrature of the full sum that
//!   cuts the cost about fivefold; the features are velocities smoothed over several frames,
//!   so neighbouring terms carry little new information (stride 3 and 6 scored within each
//!   other's intervals on the development seeds).
//! * [differs] The filter steps every fourth frame of the segment and at its last
//!   (`frame_stride`; Black & Jepson step every frame): a step of `dt` frames moves the phase
//!   by `rho dt` and the random walks by `sqrt(dt)` times their per-frame deviation, and
//!   reinitialises the share `1 - (1 - 0.1)^dt` of the samples. The likelihood window still
//!   reaches back over the frames skipped. On the development seeds 7-9 cross-validation went
//!   from 99.2 / 98.4 / 99.4 % (stride 1) to 99.5 / 99.9 / 99.8 % (stride 4) and one-shot from
//!   90.0 / 91.5 / 90.7 % to 91.2 / 92.9 / 91.4 % at a quarter of the steps (fewer resamplings
//!   also mean less sample impoverishment); stride 6 scored 99.1-99.8 % (cross-validation).
//! * Every frame 10 % of the samples are reinitialised, and so is any sample whose phase runs
//!   past 1.15 times its model's length. [differs] A reinitialised sample starts at the phase
//!   its rate reaches at the current frame, not at the model's start.
//! * Decision ([differs], the papers do not state one; the notes' [R] rule is "P > 0.5 with
//!   phi in the last 10 %"): the model probability summed over every step of the segment
//!   (`Decision::Integrated`); `Decision::Completed` is the completed-weight rule at the last
//!   frame, kept for comparison (it scored 93 % against 99 % on the development seed: the last
//!   window holds the return to rest, which all gestures share).
//!
//! Cost per gesture: samples x steps x (2 hands x w / window_stride) x 6 multiply-adds, plus
//! five uniform draws per sample and step (steps = frames / frame_stride); 50 samples is the default (100 scored within the
//! interval of 50 on the development seeds at twice the cost; the notes' [C] 2000 was never
//! needed). The window's sum of squared observations is the same for every sample and is
//! summed once per frame.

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
    /// New samples draw their rate within +- this fraction of the one that stretches the
    /// model over the spotted segment.
    pub rho_spread: f64,
    /// Every how many frames of the window enter the likelihood (1: all).
    pub window_stride: usize,
    /// The filter steps every `frame_stride` frames of the segment (and at its last frame);
    /// 1 steps at every frame.
    #[serde(default = "one")]
    pub frame_stride: usize,
    /// Reinitialised samples start at the phase their rate reaches at the current frame
    /// instead of at the model's start (Black & Jepson).
    pub reinit_in_phase: bool,
    /// How the end-of-segment decision is read from the filter.
    pub decision: Decision,
    /// Initial phases are drawn from the first `start_fraction` of a model.
    pub start_fraction: f64,
    /// Share of samples reinitialised every frame.
    pub reinit_fraction: f64,
    /// How each hand's amplitude `alpha` is found.
    #[serde(default)]
    pub amplitude: Amplitude,
    /// A sample counts as having completed its model past this fraction of it.
    pub end_fraction: f64,
    /// Samples whose phase passes this multiple of the model length are reinitialised.
    pub overrun: f64,
}

impl Default for CondensationConfig {
    fn default() -> Self {
        Self {
            samples: 50,
            window: 19,
            sigma_obs: 0.4,
            sigma_phase: 0.3,
            sigma_alpha: 0.03,
            sigma_rho: 0.03,
            alpha_range: (0.3, 1.6),
            rho_range: (0.3, 3.0),
            rho_spread: 0.15,
            window_stride: 6,
            frame_stride: 4,
            reinit_in_phase: true,
            decision: Decision::Integrated,
            start_fraction: 0.1,
            reinit_fraction: 0.1,
            amplitude: Amplitude::Fitted,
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
        check_range("rho_spread", self.rho_spread, 0.0, 0.9, "0 to 0.9")?;
        check_count(
            "window_stride",
            self.window_stride,
            1,
            self.window,
            "1 to the window",
        )?;
        check_count("frame_stride", self.frame_stride, 1, 100, "1 to 100 frames")?;
        check_range("start_fraction", self.start_fraction, 0.0, 1.0, "0 to 1")?;
        check_range("reinit_fraction", self.reinit_fraction, 0.0, 1.0, "0 to 1")?;
        check_range("end_fraction", self.end_fraction, 0.0, 1.0, "0 to 1")?;
        check_range("overrun", self.overrun, 1.0, 10.0, "1 to 10")
    }
}

fn one() -> usize {
    1
}

/// How a sample's amplitudes are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Amplitude {
    /// Black & Jepson: `alpha` is part of the sampled state (uniform start, random walk).
    #[default]
    Sampled,
    /// Each hand's `alpha` is set, at every weighting, to the value that best fits the
    /// window (least squares, clamped to `alpha_range`): the likelihood is quadratic in
    /// `alpha`, so the filter need not search that dimension by sampling.
    Fitted,
}

/// How the gesture is read from the filter at the end of a spotted segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Decision {
    /// Most weight among the samples that completed their model at the last frame.
    Completed,
    /// Most model probability summed over every frame of the segment.
    Integrated,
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
    /// Model probability summed over the segment's frames.
    pub integrated: Vec<f64>,
    /// Which of them decides.
    pub rule: Decision,
}

impl Posterior {
    /// The winning gesture: most completed weight, or most weight if none completed.
    pub fn decision(&self) -> Gesture {
        let scores = match self.rule {
            Decision::Integrated => &self.integrated,
            Decision::Completed if self.completed.iter().sum::<f64>() > 1e-12 => &self.completed,
            Decision::Completed => &self.model,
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

/// One feature channel triple per hand and frame.
fn split_hands(z: &[Frame]) -> [Vec<[f64; 3]>; 2] {
    [0, 3].map(|off| z.iter().map(|f| [f[off], f[off + 1], f[off + 2]]).collect())
}

/// A motion model in the layout the likelihood's inner loop reads: per hand and model
/// segment `i..i + 1`, the start value and the step to the next frame, so that linear
/// interpolation is one multiply-add per channel.
#[derive(Clone, Debug)]
struct ModelSeries {
    segments: [Vec<[[f64; 3]; 2]>; 2],
}

impl ModelSeries {
    fn new(frames: &[Frame]) -> Self {
        let segments = split_hands(frames).map(|hand| {
            hand.windows(2)
                .map(|w| [w[0], [0, 1, 2].map(|a| w[1][a] - w[0][a])])
                .collect()
        });
        Self { segments }
    }
}

/// The observed segment split by hand, with the strided window's sum of squares per hand
/// and frame (the same for every sample, so it is summed once per frame, not per sample).
#[derive(Clone, Debug)]
struct ObservedSeries {
    hands: [Vec<[f64; 3]>; 2],
    window_squares: [Vec<f64>; 2],
}

impl ObservedSeries {
    fn new(z: &[Frame], window: usize, stride: usize) -> Self {
        let hands = split_hands(z);
        let window_squares = [0, 1].map(|h| {
            let squares: Vec<f64> = hands[h]
                .iter()
                .map(|v| v.iter().map(|x| x * x).sum())
                .collect();
            (0..squares.len())
                .map(|t| {
                    (0..window.min(t + 1))
                        .step_by(stride)
                        .map(|k| squares[t - k])
                        .sum()
                })
                .collect()
        });
        Self {
            hands,
            window_squares,
        }
    }
}

/// The two-hand CONDENSATION recogniser over a set of motion models.
#[derive(Clone, Debug)]
pub struct Condensation {
    models: MotionModels,
    series: Vec<ModelSeries>,
    config: CondensationConfig,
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
        let series = models
            .models
            .iter()
            .map(|m| ModelSeries::new(&m.frames))
            .collect();
        Ok(Self {
            models,
            series,
            config,
        })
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

    /// A fresh sample at frame `t` of a segment of `frames` frames: a uniform model, a rate
    /// near the one that fits the model's length to the segment's, and the phase that rate
    /// reaches at `t` (at the start: within the model's first `start_fraction`).
    fn initial_state(&self, t: usize, frames: usize, rng: &mut Stream) -> State {
        let c = &self.config;
        let model = rng.index(self.models.models.len());
        let len = self.model_len(model);
        let fitted = len / frames.max(1) as f64;
        let rho = (fitted * rng.uniform_in(1.0 - c.rho_spread, 1.0 + c.rho_spread))
            .clamp(c.rho_range.0, c.rho_range.1);
        let phase = if t == 0 || !c.reinit_in_phase {
            rng.uniform_in(0.0, (c.start_fraction * len).max(1e-9))
        } else {
            rho * t as f64 + c.start_fraction * len * (rng.uniform() - 0.5)
        };
        let alpha = match c.amplitude {
            Amplitude::Sampled => [
                rng.uniform_in(c.alpha_range.0, c.alpha_range.1),
                rng.uniform_in(c.alpha_range.0, c.alpha_range.1),
            ],
            Amplitude::Fitted => [1.0f64.clamp(c.alpha_range.0, c.alpha_range.1); 2],
        };
        State {
            model,
            phase: [phase, phase],
            alpha,
            rho: [rho, rho],
        }
    }

    /// Moves `s` on by `dt` frames: the phase by `rho dt`, the random walks by `sqrt(dt)`
    /// times their per-frame deviation.
    fn predict(&self, s: &mut State, dt: usize, rng: &mut Stream) {
        let c = &self.config;
        let (steps, root) = (dt as f64, (dt as f64).sqrt());
        for h in 0..2 {
            s.phase[h] += s.rho[h] * steps + c.sigma_phase * root * uniform_increment(rng);
            if c.amplitude == Amplitude::Sampled {
                s.alpha[h] = (s.alpha[h] + c.sigma_alpha * root * uniform_increment(rng))
                    .clamp(c.alpha_range.0, c.alpha_range.1);
            }
            s.rho[h] = (s.rho[h] + c.sigma_rho * root * uniform_increment(rng))
                .clamp(c.rho_range.0, c.rho_range.1);
        }
    }

    /// The frames the filter steps at: every `frame_stride`-th and the last.
    fn steps(&self, frames: usize) -> Vec<usize> {
        let mut steps: Vec<usize> = (0..frames).step_by(self.config.frame_stride).collect();
        if frames > 0 && steps.last() != Some(&(frames - 1)) {
            steps.push(frames - 1);
        }
        steps
    }

    /// Log-likelihood of the window of observations ending at `t` under state `s`: the sum
    /// over every `window_stride`-th frame of the window, times the stride (a quadrature of
    /// the full window sum; stride 1 is Black & Jepson's sum). With
    /// [`Amplitude::Fitted`] the amplitudes are those that best fit the window.
    pub fn log_likelihood(&self, s: &State, z: &[Frame], t: usize) -> f64 {
        let observed = self.observe(z);
        let mut s = *s;
        self.weigh(&mut s, &observed, t)
    }

    fn observe(&self, z: &[Frame]) -> ObservedSeries {
        ObservedSeries::new(z, self.config.window, self.config.window_stride)
    }

    /// The window sums of one hand: `sum z . m` and `sum |m|^2` over the window's strided
    /// frames (the model is at rest, zero, outside its span).
    fn window_sums(&self, s: &State, hand: usize, z: &ObservedSeries, t: usize) -> [f64; 2] {
        let c = &self.config;
        let segments = &self.series[s.model].segments[hand];
        let obs = &z.hands[hand];
        let last = segments.len() as f64;
        let (rho, phase) = (s.rho[hand], s.phase[hand]);
        let span = c.window.min(t + 1);
        let [mut zm, mut mm] = [0.0; 2];
        let mut k = 0;
        while k < span {
            let p = phase - rho * k as f64;
            if p >= 0.0 && p < last {
                // p is in [0, last) and no model has 2^31 frames (it would not fit in memory):
                // through i32 the conversion is one instruction and a short saturation check
                // instead of usize's longer one.
                let i = p as i32 as usize;
                let u = p - i as f64;
                let ([m0, dm], o) = (segments[i], obs[t - k]);
                for axis in 0..3 {
                    let m = m0[axis] + u * dm[axis];
                    zm += o[axis] * m;
                    mm += m * m;
                }
            }
            k += c.window_stride;
        }
        [zm, mm]
    }

    /// Log-weight of `s` at frame `t`; with [`Amplitude::Fitted`] it first sets each hand's
    /// amplitude to the window's least-squares value (clamped to `alpha_range`).
    fn weigh(&self, s: &mut State, z: &ObservedSeries, t: usize) -> f64 {
        let c = &self.config;
        let mut sum = 0.0;
        for h in 0..2 {
            let [zm, mm] = self.window_sums(s, h, z, t);
            if c.amplitude == Amplitude::Fitted && mm > 1e-12 {
                s.alpha[h] = (zm / mm).clamp(c.alpha_range.0, c.alpha_range.1);
            }
            let a = s.alpha[h];
            // |z - a m|^2 expanded; rounding can take it a hair below zero.
            sum += (z.window_squares[h][t] - 2.0 * a * zm + a * a * mm).max(0.0);
        }
        let norm = 2.0 * c.sigma_obs * c.sigma_obs * (c.window - 1) as f64;
        -sum * c.window_stride as f64 / norm
    }

    /// Runs the filter over a spotted segment and returns the final belief.
    pub fn run(&self, z: &[Frame], rng: &mut Stream) -> Result<Posterior> {
        validate(z, "gesture features")?;
        let n = self.config.samples;
        let mut states: Vec<State> = (0..n)
            .map(|_| self.initial_state(0, z.len(), rng))
            .collect();
        let mut weights = vec![1.0 / n as f64; n];
        let mut log_w = vec![0.0; n];
        let mut scratch = Vec::with_capacity(n);
        let hands = self.observe(z);
        let mut integrated = vec![0.0; self.models.models.len()];
        let mut previous = 0;
        for t in self.steps(z.len()) {
            if t > 0 {
                let dt = t - previous;
                // The per-frame reinitialisation share, compounded over the step.
                let reinit = 1.0 - (1.0 - self.config.reinit_fraction).powi(dt as i32);
                resample_systematic(&states, &weights, rng, &mut scratch);
                std::mem::swap(&mut states, &mut scratch);
                for s in &mut states {
                    self.predict(s, dt, rng);
                    let overrun = self.config.overrun * self.model_len(s.model);
                    if rng.bernoulli(reinit) || s.phase.iter().any(|&p| p > overrun) {
                        *s = self.initial_state(t, z.len(), rng);
                    }
                }
            }
            for (lw, s) in log_w.iter_mut().zip(&mut states) {
                *lw = self.weigh(s, &hands, t);
            }
            normalise_log_weights(&log_w, &mut weights);
            for (s, w) in states.iter().zip(&weights) {
                integrated[s.model] += w;
            }
            previous = t;
        }
        Ok(self.posterior(&states, &weights, integrated))
    }

    fn posterior(&self, states: &[State], weights: &[f64], integrated: Vec<f64>) -> Posterior {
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
            integrated,
            rule: self.config.decision,
        }
    }

    /// The decided gesture for a segment.
    pub fn classify(&self, z: &[Frame], rng: &mut Stream) -> Result<Gesture> {
        self.run(z, rng).map(|p| p.decision())
    }
}

/// A zero-mean, unit-variance increment from one uniform draw (uniform on +-sqrt 3): the
/// random walks need the variance, not the shape, and this costs one draw instead of a
/// Box–Muller pair.
#[inline]
fn uniform_increment(rng: &mut Stream) -> f64 {
    const HALF_WIDTH: f64 = 1.732_050_807_568_877_2;
    HALF_WIDTH * (2.0 * rng.uniform() - 1.0)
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
    fn the_filter_steps_every_stride_frames_and_at_the_last() {
        let with = |frame_stride| {
            let config = CondensationConfig {
                frame_stride,
                ..CondensationConfig::default()
            };
            Condensation::new(two_models(), config).expect("c")
        };
        assert_eq!(with(4).steps(10), vec![0, 4, 8, 9]);
        assert_eq!(with(4).steps(9), vec![0, 4, 8]);
        assert_eq!(with(1).steps(3), vec![0, 1, 2]);
        assert_eq!(with(4).steps(1), vec![0]);
        assert!(with(4).steps(0).is_empty());
    }

    #[test]
    fn a_step_of_dt_frames_moves_the_phase_by_rate_times_dt() {
        let c = Condensation::new(two_models(), CondensationConfig::default()).expect("c");
        let mut rng = Stream::new(5, "predict");
        let n = 4000;
        let mut advance = 0.0;
        for _ in 0..n {
            let mut s = c.initial_state(0, 30, &mut rng);
            let (phase, rho) = (s.phase[0], s.rho[0]);
            c.predict(&mut s, 4, &mut rng);
            advance += s.phase[0] - phase - 4.0 * rho;
        }
        // The noise is zero-mean with deviation 2 sigma_phase per step; the mean of 4000
        // draws lies within 4 standard errors of zero.
        let tolerance = 4.0 * 2.0 * c.config.sigma_phase / (n as f64).sqrt();
        assert!((advance / n as f64).abs() < tolerance, "{advance}");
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
