//! A paired comparison of two trackers on the same frames.
//!
//! Input: for each run pair (the same scenario and seed, so the same rendered frames), the
//! frames' values of one metric for tracker A and tracker B, frames where either is missing
//! already left out. Output ([`PairedComparison`]):
//! - the mean difference A - B with a moving-block bootstrap CI (blocks stay within a run);
//! - the Wilcoxon signed-rank test of the differences ([`super::wilcoxon`]);
//! - two effect sizes: the matched-pairs rank-biserial correlation
//!   `r = (W+ - W-) / (W+ + W-)` (Kerby 2014; in [-1, 1], positive when A's values are larger)
//!   and Cohen's `d_z = mean(d) / sd(d)` (sample sd, n - 1);
//! - win / tie / loss counts of A against B: a frame is a tie when `|A - B| <= tie_tolerance`,
//!   a win when A is better by the metric's direction.

use super::bootstrap::{BlockScheme, Bootstrap, Interval};
use super::wilcoxon::{Alternative, Method, Wilcoxon, wilcoxon};
use serde::{Deserialize, Serialize};

/// Frames A won, tied and lost against B.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct WinTieLoss {
    /// A better.
    pub wins: usize,
    /// Within the tie tolerance.
    pub ties: usize,
    /// B better.
    pub losses: usize,
}

/// The comparison's result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairedComparison {
    /// Paired frames.
    pub n: usize,
    /// Run pairs (seeds) they came from.
    pub runs: usize,
    /// Mean of A.
    pub mean_a: f64,
    /// Mean of B.
    pub mean_b: f64,
    /// Mean of A - B, with its 95 % moving-block bootstrap CI.
    pub mean_difference: Interval,
    /// Block length used (frames).
    pub block_length: usize,
    /// Wilcoxon signed-rank test of A - B, two-sided.
    pub wilcoxon: Wilcoxon,
    /// Matched-pairs rank-biserial correlation of A - B (positive: A larger).
    pub rank_biserial: f64,
    /// Cohen's d_z of A - B (`None` with fewer than 2 pairs or no spread).
    pub cohen_dz: Option<f64>,
    /// A's record against B.
    pub record: WinTieLoss,
}

/// Settings of a paired comparison.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairedSettings {
    /// Whether lower values are better (errors) or higher (PCK, overlap).
    pub lower_is_better: bool,
    /// Differences at most this large are ties (metric units).
    pub tie_tolerance: f64,
    /// Bootstrap settings of the mean difference's CI.
    pub bootstrap: Bootstrap,
}

/// Compares A and B over `runs` (one list of `(a, b)` frame pairs per run pair); `name`
/// names the bootstrap stream. `None` when there is no pair.
pub fn paired_comparison(
    runs: &[Vec<(f64, f64)>],
    settings: &PairedSettings,
    name: &str,
) -> Option<PairedComparison> {
    let differences: Vec<Vec<f64>> = runs
        .iter()
        .map(|run| run.iter().map(|(a, b)| a - b).collect())
        .collect();
    let all: Vec<f64> = differences.iter().flatten().copied().collect();
    let n = all.len();
    if n == 0 {
        return None;
    }
    let shortest = differences
        .iter()
        .map(Vec::len)
        .filter(|l| *l > 0)
        .min()
        .unwrap_or(1);
    let BlockScheme::Moving(block_length) = BlockScheme::default_for(shortest) else {
        return None;
    };
    let series: Vec<&[f64]> = differences.iter().map(Vec::as_slice).collect();
    let mean_difference =
        settings
            .bootstrap
            .block_mean(&series, BlockScheme::Moving(block_length), name)?;
    let test = wilcoxon(&all, Alternative::TwoSided, Method::Auto);
    let ranked = test.w_plus + test.w_minus;
    let mean = |f: fn(&(f64, f64)) -> f64| runs.iter().flatten().map(f).sum::<f64>() / n as f64;
    Some(PairedComparison {
        n,
        runs: runs.iter().filter(|r| !r.is_empty()).count(),
        mean_a: mean(|p| p.0),
        mean_b: mean(|p| p.1),
        mean_difference,
        block_length,
        wilcoxon: test,
        rank_biserial: if ranked > 0.0 {
            (test.w_plus - test.w_minus) / ranked
        } else {
            0.0
        },
        cohen_dz: cohen_dz(&all),
        record: record(&all, settings),
    })
}

/// Cohen's d_z: mean difference over the differences' sample standard deviation.
pub fn cohen_dz(differences: &[f64]) -> Option<f64> {
    let n = differences.len();
    if n < 2 {
        return None;
    }
    let mean = differences.iter().sum::<f64>() / n as f64;
    let var = differences.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (var > 0.0).then(|| mean / var.sqrt())
}

fn record(differences: &[f64], settings: &PairedSettings) -> WinTieLoss {
    let mut r = WinTieLoss::default();
    for &d in differences {
        if d.abs() <= settings.tie_tolerance {
            r.ties += 1;
        } else if (d < 0.0) == settings.lower_is_better {
            r.wins += 1;
        } else {
            r.losses += 1;
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> PairedSettings {
        PairedSettings {
            lower_is_better: true,
            tie_tolerance: 0.0,
            bootstrap: Bootstrap::default(),
        }
    }

    #[test]
    fn a_tracker_that_is_always_lower_wins_every_frame() {
        let run: Vec<(f64, f64)> = (0..30)
            .map(|i| (f64::from(i), f64::from(i) + 1.0 + f64::from(i % 3)))
            .collect();
        let c = paired_comparison(&[run], &settings(), "t");
        let Some(c) = c else { panic!("no comparison") };
        assert_eq!(
            c.record,
            WinTieLoss {
                wins: 30,
                ties: 0,
                losses: 0
            }
        );
        assert_eq!(c.rank_biserial, -1.0);
        assert!(c.mean_difference.hi < 0.0, "{:?}", c.mean_difference);
        assert!(c.wilcoxon.p_value < 1e-6, "{:?}", c.wilcoxon);
        assert!((c.mean_difference.estimate + 2.0).abs() < 1e-12);
    }

    #[test]
    fn ties_within_the_tolerance_and_higher_is_better() {
        let run = vec![(1.0, 1.05), (2.0, 1.0), (0.5, 1.0)];
        let s = PairedSettings {
            lower_is_better: false,
            tie_tolerance: 0.1,
            ..settings()
        };
        let Some(c) = paired_comparison(&[run], &s, "t") else {
            panic!("no comparison")
        };
        assert_eq!(
            c.record,
            WinTieLoss {
                wins: 1,
                ties: 1,
                losses: 1
            }
        );
        assert_eq!(paired_comparison(&[vec![]], &s, "t"), None);
    }

    #[test]
    fn cohen_dz_of_a_known_sample() {
        // d = 1, 2, 3: mean 2, sd 1.
        assert_eq!(cohen_dz(&[1.0, 2.0, 3.0]), Some(2.0));
        assert_eq!(cohen_dz(&[1.0]), None);
        assert_eq!(cohen_dz(&[1.0, 1.0]), None);
    }
}
