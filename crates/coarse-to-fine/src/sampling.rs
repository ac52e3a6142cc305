//! Sampling states from joint-position distributions (Rauch et al. sec. III-C).
//!
//! Each row of bin scores over `[lower, upper)` defines a CDF by linearly interpolating the
//! cumulative sum of the scores between bin edges: `C(lower) = 0`, `C(lower + (b + 1) w) =
//! (s_0 + ... + s_b) / S`. That is the CDF of a density that is uniform inside each bin, with
//! bin b holding probability `s_b / S`. A uniform draw `u` in [0, 1) maps through the
//! inverse CDF: the bin with `C_b <= u < C_{b+1}`, then linearly inside it. Joints are sampled
//! independently, one draw per joint per sample, in the distribution's row order.

use kinematics::StateLayout;
use seeded::Stream;
use track_api::JointDistributions;

/// Why a distribution cannot be sampled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SamplingError {
    /// A score is negative, NaN or infinite, or all scores are zero.
    #[error(
        "joint distribution of `{param}`: scores must be finite, >= 0 and not all zero (got {detail})"
    )]
    BadScores {
        /// The row's state parameter.
        param: String,
        /// What was wrong.
        detail: String,
    },
    /// The bin range is empty or not finite.
    #[error("joint distributions: bin range [{lower}, {upper}) must be finite and non-empty")]
    BadRange {
        /// Lower edge.
        lower: f64,
        /// Upper edge.
        upper: f64,
    },
}

/// The inverse of a piecewise-linear CDF over equal bins.
#[derive(Clone, Debug, PartialEq)]
pub struct InverseCdf {
    lower: f64,
    bin_width: f64,
    /// `cdf[b]` at the lower edge of bin b; `cdf[0] = 0`, `cdf[bins] = 1`.
    cdf: Vec<f64>,
}

impl InverseCdf {
    /// The sampler of one row of scores over `[lower, upper)`.
    pub fn new(param: &str, lower: f64, upper: f64, scores: &[f64]) -> Result<Self, SamplingError> {
        if !(lower.is_finite() && upper.is_finite() && upper > lower) {
            return Err(SamplingError::BadRange { lower, upper });
        }
        let bad = |detail: String| SamplingError::BadScores {
            param: param.to_string(),
            detail,
        };
        if let Some((b, s)) = scores
            .iter()
            .enumerate()
            .find(|(_, s)| !(s.is_finite() && **s >= 0.0))
        {
            return Err(bad(format!("bin {b} = {s}")));
        }
        let total: f64 = scores.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return Err(bad(format!("{} bins summing to {total}", scores.len())));
        }
        let mut cdf = Vec::with_capacity(scores.len() + 1);
        let mut running = 0.0;
        cdf.push(0.0);
        for s in scores {
            running += s;
            cdf.push(running / total);
        }
        // exactly 1 at the end, whatever the rounding
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        Ok(Self {
            lower,
            bin_width: (upper - lower) / scores.len() as f64,
            cdf,
        })
    }

    /// Number of bins.
    pub fn bins(&self) -> usize {
        self.cdf.len() - 1
    }

    /// Probability of bin `b`.
    pub fn bin_probability(&self, b: usize) -> f64 {
        self.cdf[b + 1] - self.cdf[b]
    }

    /// The value whose CDF is `u` (`u` in [0, 1); values outside are clamped).
    pub fn sample(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        // first edge with cdf > u; cdf[0] = 0 <= u, so it is at least 1
        let above = self.cdf.partition_point(|&c| c <= u).clamp(1, self.bins());
        let b = above - 1;
        let (c0, c1) = (self.cdf[b], self.cdf[b + 1]);
        let within = if c1 > c0 {
            ((u - c0) / (c1 - c0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.lower + self.bin_width * (b as f64 + within)
    }
}

/// `count` raw states sampled from `distributions`: every parameter with a row gets an
/// independent inverse-CDF draw, the others keep their value in `base`; each state is then
/// projected into the joint limits. Rows naming no parameter of `layout` are ignored.
pub fn sample_states(
    distributions: &JointDistributions,
    layout: &StateLayout,
    base: &[f64],
    count: usize,
    rng: &mut Stream,
) -> Result<Vec<Vec<f64>>, SamplingError> {
    let samplers = distributions
        .params
        .iter()
        .zip(&distributions.scores)
        .map(|(name, scores)| {
            InverseCdf::new(name, distributions.lower, distributions.upper, scores)
                .map(|s| (layout.index_of(name), s))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((0..count)
        .map(|_| {
            let mut q = base.to_vec();
            for (index, sampler) in &samplers {
                let value = sampler.sample(rng.uniform());
                if let Some(slot) = index.and_then(|i| q.get_mut(i)) {
                    *slot = value;
                }
            }
            layout.project(&mut q);
            q
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn inverse_cdf_is_linear_inside_bins() {
        let s =
            InverseCdf::new("j", 0.0, 4.0, &[1.0, 0.0, 3.0, 0.0]).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.sample(0.0), 0.0);
        assert!((s.sample(0.125) - 0.5).abs() < 1e-12);
        // the empty bin 1 is skipped: u = 0.25 starts bin 2
        assert!((s.sample(0.25) - 2.0).abs() < 1e-12);
        assert!((s.sample(0.625) - 2.5).abs() < 1e-12);
        assert!(s.sample(0.999_999) < 3.0);
    }

    #[test]
    fn bad_rows_are_refused_with_their_name() {
        let err = InverseCdf::new("lwr_a2_joint", -1.0, 1.0, &[0.0, 0.0]);
        assert!(
            matches!(err, Err(SamplingError::BadScores { ref param, .. }) if param == "lwr_a2_joint")
        );
        assert!(InverseCdf::new("j", 0.0, 1.0, &[1.0, f64::NAN]).is_err());
        assert!(InverseCdf::new("j", 1.0, 1.0, &[1.0]).is_err());
    }

    proptest! {
        #[test]
        fn samples_are_monotone_in_u_and_stay_in_range(
            scores in proptest::collection::vec(0.0f64..1.0, 2..80),
            u in 0.0f64..1.0,
            du in 0.0f64..0.5,
        ) {
            prop_assume!(scores.iter().sum::<f64>() > 1e-6);
            let s = InverseCdf::new("j", -3.0, 3.0, &scores).unwrap_or_else(|e| panic!("{e}"));
            let a = s.sample(u);
            let b = s.sample((u + du).min(0.999_999));
            prop_assert!((-3.0..3.0).contains(&a));
            prop_assert!(a <= b + 1e-12);
        }
    }
}
