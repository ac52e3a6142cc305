//! Inference for comparison studies: confidence intervals and paired tests.
//!
//! - [`bootstrap`]: seeded percentile bootstrap of a mean over independent replicates (seeds),
//!   moving-block and stationary bootstrap over the frames of a run (errors of consecutive
//!   frames are correlated, so frames are resampled in blocks), and the two-level bootstrap the
//!   report uses (seeds, then blocks of frames within each drawn seed).
//! - [`wilcoxon`]: the Wilcoxon signed-rank test, exact for up to [`wilcoxon::EXACT_MAX_N`]
//!   non-zero differences (the permutation distribution of the observed mid-ranks, so also
//!   exact with ties), normal approximation with tie and continuity correction beyond.
//! - [`paired`]: one paired comparison of two trackers on the same frames: mean difference
//!   with a block-bootstrap CI, Wilcoxon p, effect sizes (matched-pairs rank-biserial
//!   correlation and Cohen's d_z) and win/tie/loss counts.
//!
//! Distributions come from `statrs` (the normal cdf). The bootstrap, the exact signed-rank
//! distribution and the rank-biserial correlation are written here: `statrs` has no
//! signed-rank distribution and no resampling, and the bootstrap must draw from
//! `seeded::Stream` so that a report has the same bytes each time.
//!
//! Every random draw is named (`seeded::Stream::new(seed, name)`), so an interval does not
//! depend on which other intervals were computed before it.

pub mod bootstrap;
pub mod paired;
pub mod wilcoxon;

pub use bootstrap::{BlockScheme, Bootstrap, Interval};
pub use paired::{PairedComparison, PairedSettings, WinTieLoss, paired_comparison};
pub use wilcoxon::{Alternative, Method, Wilcoxon, wilcoxon};
