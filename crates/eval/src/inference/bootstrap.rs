//! Seeded bootstrap confidence intervals of a mean.
//!
//! Three resampling schemes, all percentile intervals (the `(1 - level) / 2` and
//! `(1 + level) / 2` quantiles of the resampled means, linear interpolation as
//! [`crate::stats::percentile`]):
//! - [`Bootstrap::iid_mean`]: independent replicates (one value per seed);
//! - [`Bootstrap::block_mean`]: one or more series (runs) of autocorrelated values, each
//!   resampled by blocks that never cross from one series into another: the moving-block
//!   bootstrap (Künsch 1989; blocks of fixed length starting anywhere, wrapping) or the
//!   stationary bootstrap (Politis & Romano 1994; geometric block lengths with the given
//!   mean, wrapping);
//! - [`Bootstrap::two_level_mean`]: seeds drawn with replacement, then each drawn seed's
//!   frames by moving blocks; the mean of all drawn frames (runs weighted by frame count).
//!
//! With 3 seeds a percentile interval over seeds alone can take only 10 distinct values and is
//! known to be too narrow; the two-level scheme also carries the frame-to-frame spread, which
//! is why the report uses it. Reports state the scheme next to every interval.

use crate::stats::percentile;
use seeded::Stream;

/// A point estimate with a confidence interval.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    /// The estimate on the original sample.
    pub estimate: f64,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Interval {
    /// Whether `value` lies in [lo, hi].
    pub fn contains(&self, value: f64) -> bool {
        self.lo <= value && value <= self.hi
    }

    /// `1.23 [1.01, 1.45]` with `decimals` decimals.
    pub fn label(&self, decimals: usize) -> String {
        format!(
            "{:.d$} [{:.d$}, {:.d$}]",
            self.estimate,
            self.lo,
            self.hi,
            d = decimals
        )
    }
}

/// How frames are resampled within a series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BlockScheme {
    /// Moving blocks of this length (at least 1; 1 is the ordinary bootstrap).
    Moving(usize),
    /// Stationary bootstrap with this mean block length (at least 1).
    Stationary(f64),
}

impl BlockScheme {
    /// The default for series of `n` frames: moving blocks of `round(n^(1/3))`, the rate
    /// Hall, Horowitz & Jing (1995) give for the variance of a mean.
    pub fn default_for(n: usize) -> Self {
        BlockScheme::Moving(((n as f64).cbrt().round() as usize).max(1))
    }
}

/// Bootstrap settings: resample count, confidence level and the seed of the streams.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bootstrap {
    /// Number of resamples.
    pub resamples: usize,
    /// Confidence level in (0, 1).
    pub level: f64,
    /// Seed of every stream drawn.
    pub seed: u64,
}

impl Default for Bootstrap {
    /// 2000 resamples, 95 %, seed 0.
    fn default() -> Self {
        Self {
            resamples: 2000,
            level: 0.95,
            seed: 0,
        }
    }
}

fn mean_of(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

impl Bootstrap {
    /// The percentile interval of `means` around `estimate`.
    fn interval(&self, estimate: f64, means: &[f64]) -> Interval {
        let tail = (1.0 - self.level) / 2.0 * 100.0;
        Interval {
            estimate,
            lo: percentile(means, tail).unwrap_or(estimate),
            hi: percentile(means, 100.0 - tail).unwrap_or(estimate),
        }
    }

    /// CI of the mean of independent `values` (one per replicate); `None` when empty.
    /// `name` names the random stream (use what the interval is of).
    pub fn iid_mean(&self, values: &[f64], name: &str) -> Option<Interval> {
        if values.is_empty() {
            return None;
        }
        let mut stream = Stream::new(self.seed, name);
        let means: Vec<f64> = (0..self.resamples)
            .map(|_| {
                (0..values.len())
                    .map(|_| values[stream.index(values.len())])
                    .sum::<f64>()
                    / values.len() as f64
            })
            .collect();
        Some(self.interval(mean_of(values), &means))
    }

    /// CI of the mean of all values of `series` (each a run's frames), resampling every series
    /// by blocks within itself; `None` when every series is empty.
    pub fn block_mean(
        &self,
        series: &[&[f64]],
        scheme: BlockScheme,
        name: &str,
    ) -> Option<Interval> {
        let all: Vec<f64> = series.iter().flat_map(|s| s.iter().copied()).collect();
        if all.is_empty() {
            return None;
        }
        let mut stream = Stream::new(self.seed, name);
        let mut buffer = Vec::with_capacity(all.len());
        let means: Vec<f64> = (0..self.resamples)
            .map(|_| {
                buffer.clear();
                for s in series.iter().filter(|s| !s.is_empty()) {
                    resample_series(s, scheme, &mut stream, &mut buffer);
                }
                mean_of(&buffer)
            })
            .collect();
        Some(self.interval(mean_of(&all), &means))
    }

    /// CI of the mean over replicates (`runs`, one series of frames each): runs are drawn with
    /// replacement, then each drawn run's frames by `scheme`. `None` when there are no frames.
    pub fn two_level_mean(
        &self,
        runs: &[&[f64]],
        scheme: BlockScheme,
        name: &str,
    ) -> Option<Interval> {
        let runs: Vec<&[f64]> = runs.iter().copied().filter(|r| !r.is_empty()).collect();
        if runs.is_empty() {
            return None;
        }
        let all: Vec<f64> = runs.iter().flat_map(|s| s.iter().copied()).collect();
        let mut stream = Stream::new(self.seed, name);
        let mut buffer = Vec::with_capacity(all.len());
        let means: Vec<f64> = (0..self.resamples)
            .map(|_| {
                buffer.clear();
                for _ in 0..runs.len() {
                    let run = runs[stream.index(runs.len())];
                    resample_series(run, scheme, &mut stream, &mut buffer);
                }
                mean_of(&buffer)
            })
            .collect();
        Some(self.interval(mean_of(&all), &means))
    }
}

/// Appends one block resample of `series` (same length) to `out`.
fn resample_series(series: &[f64], scheme: BlockScheme, stream: &mut Stream, out: &mut Vec<f64>) {
    let n = series.len();
    let target = out.len() + n;
    match scheme {
        BlockScheme::Moving(length) => {
            let length = length.clamp(1, n);
            while out.len() < target {
                let start = stream.index(n);
                let take = length.min(target - out.len());
                out.extend((0..take).map(|k| series[(start + k) % n]));
            }
        }
        BlockScheme::Stationary(mean_length) => {
            let p_new = 1.0 / mean_length.max(1.0);
            let mut at = stream.index(n);
            while out.len() < target {
                out.push(series[at]);
                at = if stream.bernoulli(p_new) {
                    stream.index(n)
                } else {
                    (at + 1) % n
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_resamples_keep_the_length_and_draw_from_the_series() {
        let series: Vec<f64> = (0..17).map(f64::from).collect();
        for scheme in [
            BlockScheme::Moving(4),
            BlockScheme::Stationary(3.0),
            BlockScheme::Moving(40),
        ] {
            let mut stream = Stream::new(1, "t");
            let mut out = vec![-1.0];
            resample_series(&series, scheme, &mut stream, &mut out);
            assert_eq!(out.len(), 18, "{scheme:?}");
            assert!(out[1..].iter().all(|v| series.contains(v)), "{scheme:?}");
        }
    }

    #[test]
    fn moving_blocks_are_consecutive_modulo_the_length() {
        let series: Vec<f64> = (0..10).map(f64::from).collect();
        let mut stream = Stream::new(2, "t");
        let mut out = Vec::new();
        resample_series(&series, BlockScheme::Moving(5), &mut stream, &mut out);
        for block in out.chunks(5) {
            for w in block.windows(2) {
                assert_eq!((w[0] + 1.0) % 10.0, w[1], "{out:?}");
            }
        }
    }

    #[test]
    fn a_constant_sample_has_a_zero_width_interval() {
        let b = Bootstrap::default();
        let i = b.iid_mean(&[2.0; 5], "c");
        assert_eq!(
            i,
            Some(Interval {
                estimate: 2.0,
                lo: 2.0,
                hi: 2.0
            })
        );
        assert_eq!(b.iid_mean(&[], "c"), None);
        assert_eq!(b.block_mean(&[&[]], BlockScheme::Moving(2), "c"), None);
    }

    #[test]
    fn default_block_length_grows_as_the_cube_root() {
        assert_eq!(BlockScheme::default_for(1), BlockScheme::Moving(1));
        assert_eq!(BlockScheme::default_for(60), BlockScheme::Moving(4));
        assert_eq!(BlockScheme::default_for(1000), BlockScheme::Moving(10));
    }
}
