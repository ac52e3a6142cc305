//! HMM baseline ([G] Table IV, method 4, [28]): one left-right HMM per gesture with diagonal
//! Gaussian emissions over the six feature channels, trained by Baum–Welch; a sequence goes
//! to the model of highest likelihood. The notes' reading [C]: 6–8 states; 8 here.
//!
//! Written here rather than taken from crates.io: `hmmlearn-rs` (1.0.0) pulls ndarray 0.15
//! and a second nalgebra (0.32) and draws its initialisation from its own u32-seeded RNG;
//! `rhmm` (0.0.2) is a pre-release on ndarray-linalg (LAPACK). A left-right model is a
//! transition mask those crates would have to be coaxed into keeping; here the topology is
//! the data structure (each state either stays or moves to the next), and initialisation is
//! deterministic (uniform segmentation), so no random numbers are involved at all.
//!
//! Everything runs in log space (log-sum-exp), so long or badly fitting sequences cannot
//! underflow.

use crate::error::{GestureError, Result, check_count, check_range};
use crate::features::{CHANNELS, Frame, validate};
use crate::lexicon::Gesture;
use crate::models::Labelled;

/// Training parameters.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HmmConfig {
    /// States per model.
    pub states: usize,
    /// Baum–Welch iterations.
    pub iterations: usize,
    /// Smallest emission variance (feature units squared).
    pub variance_floor: f64,
}

impl Default for HmmConfig {
    fn default() -> Self {
        Self {
            states: 8,
            iterations: 12,
            variance_floor: 0.01,
        }
    }
}

/// `ln(e^a + e^b)` without overflow.
fn log_add(a: f64, b: f64) -> f64 {
    if a == f64::NEG_INFINITY {
        return b;
    }
    if b == f64::NEG_INFINITY {
        return a;
    }
    let m = a.max(b);
    m + ((a - m).exp() + (b - m).exp()).ln()
}

/// A left-right HMM: state i stays with probability `stay[i]` or moves to i + 1; it starts in
/// state 0.
#[derive(Clone, Debug, PartialEq)]
pub struct LeftRightHmm {
    /// Emission means per state.
    pub means: Vec<Frame>,
    /// Emission variances per state.
    pub variances: Vec<Frame>,
    /// Self-transition probability per state (the last is 1).
    pub stay: Vec<f64>,
}

/// Forward and backward log-variables of one sequence.
struct Lattice {
    log_alpha: Vec<Vec<f64>>,
    log_beta: Vec<Vec<f64>>,
    log_emission: Vec<Vec<f64>>,
    log_likelihood: f64,
}

impl LeftRightHmm {
    /// Number of states.
    pub fn states(&self) -> usize {
        self.means.len()
    }

    /// Log density of frame `x` in state `s`.
    pub fn log_emission(&self, s: usize, x: &Frame) -> f64 {
        x.iter()
            .zip(&self.means[s])
            .zip(&self.variances[s])
            .map(|((x, m), v)| -0.5 * ((x - m) * (x - m) / v + v.ln() + std::f64::consts::TAU.ln()))
            .sum()
    }

    fn log_stay(&self, s: usize) -> f64 {
        self.stay[s].ln()
    }

    fn log_move(&self, s: usize) -> f64 {
        (1.0 - self.stay[s]).ln()
    }

    /// `ln p(x_t | state s)` for every frame `t` and state `s`.
    fn log_emissions(&self, x: &[Frame]) -> Vec<Vec<f64>> {
        x.iter()
            .map(|f| {
                (0..self.states())
                    .map(|s| self.log_emission(s, f))
                    .collect()
            })
            .collect()
    }

    /// Log forward variables, `log_alpha[t][s] = ln p(x_0..x_t, state_t = s)`.
    pub fn log_forward(&self, x: &[Frame]) -> Vec<Vec<f64>> {
        self.forward_from(&self.log_emissions(x))
    }

    fn forward_from(&self, emission: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let n = self.states();
        let mut alpha: Vec<Vec<f64>> = Vec::with_capacity(emission.len());
        for (t, e) in emission.iter().enumerate() {
            let row = (0..n)
                .map(|s| {
                    let prior = if t == 0 {
                        if s == 0 { 0.0 } else { f64::NEG_INFINITY }
                    } else {
                        let prev = &alpha[t - 1];
                        let stay = prev[s] + self.log_stay(s);
                        let arrive = if s > 0 {
                            prev[s - 1] + self.log_move(s - 1)
                        } else {
                            f64::NEG_INFINITY
                        };
                        log_add(stay, arrive)
                    };
                    prior + e[s]
                })
                .collect();
            alpha.push(row);
        }
        alpha
    }

    fn backward_from(&self, emission: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let n = self.states();
        let t_len = emission.len();
        let mut beta = vec![vec![0.0; n]; t_len];
        for t in (0..t_len.saturating_sub(1)).rev() {
            for s in 0..n {
                let stay = self.log_stay(s) + emission[t + 1][s] + beta[t + 1][s];
                let next = if s + 1 < n {
                    self.log_move(s) + emission[t + 1][s + 1] + beta[t + 1][s + 1]
                } else {
                    f64::NEG_INFINITY
                };
                beta[t][s] = log_add(stay, next);
            }
        }
        beta
    }

    /// `ln p(x)` under the model (any end state).
    pub fn log_likelihood(&self, x: &[Frame]) -> f64 {
        match self.log_forward(x).last() {
            Some(last) => last.iter().fold(f64::NEG_INFINITY, |a, &b| log_add(a, b)),
            None => 0.0,
        }
    }

    fn lattice(&self, x: &[Frame]) -> Lattice {
        let log_emission = self.log_emissions(x);
        let log_alpha = self.forward_from(&log_emission);
        let log_beta = self.backward_from(&log_emission);
        let log_likelihood = log_alpha
            .last()
            .map(|l| l.iter().fold(f64::NEG_INFINITY, |a, &b| log_add(a, b)))
            .unwrap_or(0.0);
        Lattice {
            log_alpha,
            log_beta,
            log_emission,
            log_likelihood,
        }
    }

    /// State posteriors `gamma[t][s]` of a sequence (each row sums to 1).
    pub fn posteriors(&self, x: &[Frame]) -> Vec<Vec<f64>> {
        let l = self.lattice(x);
        l.log_alpha
            .iter()
            .zip(&l.log_beta)
            .map(|(a, b)| {
                a.iter()
                    .zip(b)
                    .map(|(a, b)| (a + b - l.log_likelihood).exp())
                    .collect()
            })
            .collect()
    }

    /// Initial model by uniform segmentation of every sequence into `states` parts.
    pub fn initialise(sequences: &[&[Frame]], config: &HmmConfig) -> Self {
        let n = config.states;
        let mut sums = vec![[0.0; CHANNELS]; n];
        let mut squares = vec![[0.0; CHANNELS]; n];
        let mut counts = vec![0.0; n];
        let mut frames = 0usize;
        for seq in sequences {
            frames += seq.len();
            for (t, f) in seq.iter().enumerate() {
                let s = (t * n / seq.len()).min(n - 1);
                counts[s] += 1.0;
                for c in 0..CHANNELS {
                    sums[s][c] += f[c];
                    squares[s][c] += f[c] * f[c];
                }
            }
        }
        let mut means = vec![[0.0; CHANNELS]; n];
        let mut variances = vec![[1.0; CHANNELS]; n];
        for s in 0..n {
            let k: f64 = counts[s];
            if k > 0.0 {
                for c in 0..CHANNELS {
                    means[s][c] = sums[s][c] / k;
                    variances[s][c] =
                        (squares[s][c] / k - means[s][c] * means[s][c]).max(config.variance_floor);
                }
            }
        }
        let mean_len = frames as f64 / sequences.len().max(1) as f64;
        let dwell = (mean_len / n as f64).max(1.0);
        let mut stay = vec![(1.0 - 1.0 / dwell).clamp(0.05, 0.95); n];
        stay[n - 1] = 1.0;
        Self {
            means,
            variances,
            stay,
        }
    }

    /// One Baum–Welch re-estimation over `sequences`; returns the new model and the total
    /// log-likelihood of the sequences under the old one.
    pub fn baum_welch_step(&self, sequences: &[&[Frame]], config: &HmmConfig) -> (Self, f64) {
        let n = self.states();
        let mut gamma_sum = vec![0.0; n];
        let mut gamma_out = vec![0.0; n];
        let mut xi_stay = vec![0.0; n];
        let mut weighted = vec![[0.0; CHANNELS]; n];
        let mut weighted_sq = vec![[0.0; CHANNELS]; n];
        let mut total = 0.0;
        for seq in sequences {
            let l = self.lattice(seq);
            if !l.log_likelihood.is_finite() {
                continue;
            }
            total += l.log_likelihood;
            for t in 0..seq.len() {
                for s in 0..n {
                    let g = (l.log_alpha[t][s] + l.log_beta[t][s] - l.log_likelihood).exp();
                    gamma_sum[s] += g;
                    for c in 0..CHANNELS {
                        weighted[s][c] += g * seq[t][c];
                        weighted_sq[s][c] += g * seq[t][c] * seq[t][c];
                    }
                    if t + 1 < seq.len() {
                        gamma_out[s] += g;
                        xi_stay[s] += (l.log_alpha[t][s]
                            + self.log_stay(s)
                            + l.log_emission[t + 1][s]
                            + l.log_beta[t + 1][s]
                            - l.log_likelihood)
                            .exp();
                    }
                }
            }
        }
        let mut next = self.clone();
        for s in 0..n {
            if gamma_sum[s] > 1e-9 {
                for c in 0..CHANNELS {
                    let m = weighted[s][c] / gamma_sum[s];
                    next.means[s][c] = m;
                    next.variances[s][c] =
                        (weighted_sq[s][c] / gamma_sum[s] - m * m).max(config.variance_floor);
                }
            }
            if s + 1 < n && gamma_out[s] > 1e-9 {
                next.stay[s] = (xi_stay[s] / gamma_out[s]).clamp(1e-3, 1.0 - 1e-3);
            }
        }
        (next, total)
    }

    /// Uniform-segmentation start, then `config.iterations` Baum–Welch steps.
    pub fn train(sequences: &[&[Frame]], config: &HmmConfig) -> Result<Self> {
        check_count("HMM states", config.states, 1, 100, "1 to 100")?;
        check_count("HMM iterations", config.iterations, 0, 1000, "0 to 1000")?;
        check_range(
            "HMM variance floor",
            config.variance_floor,
            1e-9,
            1e6,
            "positive",
        )?;
        if sequences.is_empty() {
            return Err(GestureError::Empty {
                what: "HMM training sequences",
                needed: "give at least one sequence",
            });
        }
        for seq in sequences {
            validate(seq, "HMM training sequence")?;
        }
        let mut model = Self::initialise(sequences, config);
        for _ in 0..config.iterations {
            model = model.baum_welch_step(sequences, config).0;
        }
        Ok(model)
    }
}

/// One HMM per gesture, maximum likelihood decision.
#[derive(Clone, Debug)]
pub struct HmmClassifier {
    models: Vec<(Gesture, LeftRightHmm)>,
}

impl HmmClassifier {
    /// Trains one model per gesture of `lexicon`.
    pub fn train(training: &[Labelled], lexicon: &[Gesture], config: &HmmConfig) -> Result<Self> {
        let models = lexicon
            .iter()
            .map(|&g| {
                let seqs: Vec<&[Frame]> = training
                    .iter()
                    .filter(|l| l.gesture == g)
                    .map(|l| l.features.as_slice())
                    .collect();
                if seqs.is_empty() {
                    return Err(GestureError::MissingGesture(g.id().to_owned()));
                }
                Ok((g, LeftRightHmm::train(&seqs, config)?))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { models })
    }

    /// The gesture whose model explains `features` best.
    pub fn classify(&self, features: &[Frame]) -> Result<Gesture> {
        validate(features, "gesture features")?;
        let scores: Vec<f64> = self
            .models
            .iter()
            .map(|(_, m)| {
                let l = m.log_likelihood(features);
                if l.is_nan() { f64::NEG_INFINITY } else { l }
            })
            .collect();
        Ok(self.models[crate::condensation::argmax(&scores)].0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_add_is_exact_and_handles_minus_infinity() {
        assert!((log_add(0.0, 0.0) - 2f64.ln()).abs() < 1e-12);
        assert_eq!(log_add(f64::NEG_INFINITY, 1.5), 1.5);
        assert_eq!(log_add(-1000.0, f64::NEG_INFINITY), -1000.0);
    }

    #[test]
    fn empty_training_is_an_error() {
        assert!(LeftRightHmm::train(&[], &HmmConfig::default()).is_err());
    }
}
