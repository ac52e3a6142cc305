//! The Wilcoxon signed-rank test of paired differences.
//!
//! Zeros are dropped (Wilcoxon's own treatment, scipy's `zero_method="wilcox"`); the absolute
//! non-zero differences get mid-ranks (ties share the mean of their ranks); `W+` is the sum of
//! the ranks of positive differences.
//!
//! - Exact ([`Method::Exact`], the default up to [`EXACT_MAX_N`] non-zero differences): the
//!   null distribution of `W+` over all `2^n` sign assignments of the observed mid-ranks,
//!   counted by dynamic programming over doubled ranks (integers). Without ties this is the
//!   classical exact distribution (scipy `method="exact"`); with ties it is the exact
//!   permutation distribution (scipy's `method="auto"` for n <= 13 with ties, which enumerates
//!   every sign flip).
//! - Normal ([`Method::Normal`], the default beyond): `z = (W+ - n(n+1)/4 - c) / s` with
//!   `s^2 = n(n+1)(2n+1)/24 - sum(t^3 - t)/48` over tie groups of size `t`, and continuity
//!   correction `c = ±0.5` toward the mean when asked (scipy `method="asymptotic"`,
//!   `correction=True`); the normal cdf comes from `statrs`.
//!
//! Frames of one run are not independent (errors drift slowly), so a p-value over frames
//! overstates certainty; comparisons print it next to the block-bootstrap CI of the mean
//! difference, which accounts for the correlation.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};

/// Up to this many non-zero differences [`Method::Auto`] uses the exact distribution (as
/// scipy's `auto` does).
pub const EXACT_MAX_N: usize = 50;

/// The alternative hypothesis about the differences' location.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Alternative {
    /// Location differs from 0.
    TwoSided,
    /// Location above 0.
    Greater,
    /// Location below 0.
    Less,
}

/// How the p-value is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Exact up to [`EXACT_MAX_N`] non-zero differences, else normal with continuity correction.
    Auto,
    /// The exact (permutation) distribution, whatever `n` (cost grows as n^3).
    Exact,
    /// The normal approximation with tie correction, and continuity correction if `continuity`.
    Normal {
        /// Apply the ±0.5 continuity correction.
        continuity: bool,
    },
}

/// Which computation gave the p-value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodUsed {
    /// Exact distribution of the observed mid-ranks.
    Exact,
    /// Normal approximation (tie-corrected), with or without continuity correction.
    Normal,
}

/// The test's result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wilcoxon {
    /// Non-zero differences ranked.
    pub n: usize,
    /// Zero differences dropped.
    pub zeros: usize,
    /// Sum of the ranks of positive differences.
    pub w_plus: f64,
    /// Sum of the ranks of negative differences.
    pub w_minus: f64,
    /// The p-value.
    pub p_value: f64,
    /// Which computation gave it.
    pub method: MethodUsed,
    /// The standardised statistic (normal approximation only).
    pub z: Option<f64>,
    /// Whether any absolute differences were tied.
    pub ties: bool,
}

impl Wilcoxon {
    /// scipy's two-sided `statistic`: `min(W+, W-)`.
    pub fn statistic(&self) -> f64 {
        self.w_plus.min(self.w_minus)
    }
}

/// Mid-ranks (1-based) of `values`, doubled so that they are integers, and the sizes of the
/// tie groups.
fn doubled_midranks(values: &[f64]) -> (Vec<u64>, Vec<u64>) {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0u64; values.len()];
    let mut groups = Vec::new();
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        // positions start+1 ..= end share rank (start+1+end)/2; doubled: start+1+end.
        for &i in &order[start..end] {
            ranks[i] = (start + 1 + end) as u64;
        }
        groups.push((end - start) as u64);
        start = end;
    }
    (ranks, groups)
}

/// Number of sign assignments giving each doubled `W+` (index = 2 W+).
fn exact_counts(doubled_ranks: &[u64]) -> Vec<f64> {
    let total: u64 = doubled_ranks.iter().sum();
    let mut counts = vec![0.0f64; total as usize + 1];
    counts[0] = 1.0;
    let mut reach = 0usize;
    for &r in doubled_ranks {
        let r = r as usize;
        for s in (0..=reach).rev() {
            if counts[s] != 0.0 {
                counts[s + r] += counts[s];
            }
        }
        reach += r;
    }
    counts
}

/// The test on `differences` (finite values; a - b per pair).
pub fn wilcoxon(differences: &[f64], alternative: Alternative, method: Method) -> Wilcoxon {
    let nonzero: Vec<f64> = differences.iter().copied().filter(|d| *d != 0.0).collect();
    let n = nonzero.len();
    let zeros = differences.len() - n;
    let magnitudes: Vec<f64> = nonzero.iter().map(|d| d.abs()).collect();
    let (ranks, groups) = doubled_midranks(&magnitudes);
    let plus2: u64 = ranks
        .iter()
        .zip(&nonzero)
        .filter(|(_, d)| **d > 0.0)
        .map(|(r, _)| *r)
        .sum();
    let total2: u64 = ranks.iter().sum();
    let ties = groups.iter().any(|&t| t > 1);
    let mut result = Wilcoxon {
        n,
        zeros,
        w_plus: plus2 as f64 / 2.0,
        w_minus: (total2 - plus2) as f64 / 2.0,
        p_value: 1.0,
        method: MethodUsed::Exact,
        z: None,
        ties,
    };
    if n == 0 {
        return result;
    }
    let normal = match method {
        Method::Auto => (n > EXACT_MAX_N).then_some(true),
        Method::Exact => None,
        Method::Normal { continuity } => Some(continuity),
    };
    match normal {
        None => result.p_value = exact_p(&ranks, plus2, alternative),
        Some(continuity) => {
            let (z, p) = normal_p(n, result.w_plus, &groups, alternative, continuity);
            result.method = MethodUsed::Normal;
            result.z = Some(z);
            result.p_value = p;
        }
    }
    result
}

fn exact_p(doubled_ranks: &[u64], plus2: u64, alternative: Alternative) -> f64 {
    let counts = exact_counts(doubled_ranks);
    let all: f64 = counts.iter().sum();
    let at = plus2 as usize;
    let less = counts[..=at].iter().sum::<f64>() / all;
    let greater = counts[at..].iter().sum::<f64>() / all;
    match alternative {
        Alternative::TwoSided => (2.0 * less.min(greater)).min(1.0),
        Alternative::Greater => greater,
        Alternative::Less => less,
    }
}

fn normal_p(
    n: usize,
    w_plus: f64,
    groups: &[u64],
    alternative: Alternative,
    continuity: bool,
) -> (f64, f64) {
    let n = n as f64;
    let mean = n * (n + 1.0) / 4.0;
    let tie_term: f64 = groups.iter().map(|&t| (t * t * t - t) as f64).sum::<f64>() / 48.0;
    let sd = (n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - tie_term).sqrt();
    let shift = if !continuity {
        0.0
    } else {
        match alternative {
            Alternative::Greater => 0.5,
            Alternative::Less => -0.5,
            Alternative::TwoSided => 0.5 * (w_plus - mean).signum() * f64::from(w_plus != mean),
        }
    };
    let z = if sd > 0.0 {
        (w_plus - mean - shift) / sd
    } else {
        0.0
    };
    let Ok(std_normal) = Normal::new(0.0, 1.0) else {
        return (z, f64::NAN);
    };
    let p = match alternative {
        Alternative::TwoSided => (2.0 * std_normal.sf(z.abs())).min(1.0),
        Alternative::Greater => std_normal.sf(z),
        Alternative::Less => std_normal.cdf(z),
    };
    (z, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn midranks_share_the_mean_rank() {
        let (ranks, groups) = doubled_midranks(&[3.0, 1.0, 3.0, 2.0]);
        assert_eq!(ranks, vec![7, 2, 7, 4]); // 3.5, 1, 3.5, 2
        assert_eq!(groups, vec![1, 1, 2]);
    }

    #[test]
    fn exact_counts_of_three_ranks() {
        // ranks 1,2,3: W+ in {0,1,2,3,3,4,5,6}
        let counts = exact_counts(&[2, 4, 6]);
        let nonzero: Vec<(usize, f64)> = counts
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, c)| *c > 0.0)
            .collect();
        assert_eq!(
            nonzero,
            vec![
                (0, 1.0),
                (2, 1.0),
                (4, 1.0),
                (6, 2.0),
                (8, 1.0),
                (10, 1.0),
                (12, 1.0)
            ]
        );
    }

    #[test]
    fn all_zero_differences_give_p_one() {
        let r = wilcoxon(&[0.0, 0.0], Alternative::TwoSided, Method::Auto);
        assert_eq!((r.n, r.zeros, r.p_value), (0, 2, 1.0));
    }
}
