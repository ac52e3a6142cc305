//! Inverse-CDF sampling reproduces the bin distribution: a chi-square test with a fixed seed,
//! at bin resolution and at half-bin resolution (linear interpolation inside each bin), with
//! a negative control showing the test rejects a wrong distribution.

use coarse_to_fine::sampling::{InverseCdf, sample_states};
use seeded::Stream;
use std::f64::consts::PI;
use track_api::JointDistributions;

/// A detector-like row: a main mode, a half-turn mode, a floor.
fn bimodal_row(bins: usize) -> Vec<f64> {
    (0..bins)
        .map(|b| {
            let x = -PI + (b as f64 + 0.5) * 2.0 * PI / bins as f64;
            let mode =
                |at: f64| (-0.5 * (((x - at + PI).rem_euclid(2.0 * PI) - PI) / 0.15).powi(2)).exp();
            mode(1.2) + 0.6 * mode(1.2 - PI) + 0.01
        })
        .collect()
}

/// Pearson's chi-square of `counts` against `probabilities` (summing to 1).
fn chi_square(counts: &[usize], probabilities: &[f64]) -> f64 {
    let n: usize = counts.iter().sum();
    counts
        .iter()
        .zip(probabilities)
        .map(|(&c, &p)| {
            let e = p * n as f64;
            (c as f64 - e).powi(2) / e
        })
        .sum()
}

/// Upper 0.1 % quantile of chi-square with `df` degrees of freedom (Wilson-Hilferty; within
/// 0.5 % of the exact value for df >= 30).
fn chi_square_999(df: f64) -> f64 {
    let z = 3.090_232;
    let a = 2.0 / (9.0 * df);
    df * (1.0 - a + z * a.sqrt()).powi(3)
}

fn histogram(samples: &[f64], lower: f64, upper: f64, bins: usize) -> Vec<usize> {
    let mut counts = vec![0; bins];
    for &x in samples {
        let b = (((x - lower) / (upper - lower)) * bins as f64) as usize;
        counts[b.min(bins - 1)] += 1;
    }
    counts
}

fn draws(sampler: &InverseCdf, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Stream::new(seed, "sampling-statistics");
    (0..n).map(|_| sampler.sample(rng.uniform())).collect()
}

#[test]
fn samples_follow_the_bin_probabilities() {
    let row = bimodal_row(60);
    let sampler = InverseCdf::new("lwr_a3_joint", -PI, PI, &row).unwrap_or_else(|e| panic!("{e}"));
    let samples = draws(&sampler, 60_000, 11);
    let total: f64 = row.iter().sum();
    let expected: Vec<f64> = row.iter().map(|s| s / total).collect();
    let chi2 = chi_square(&histogram(&samples, -PI, PI, 60), &expected);
    let threshold = chi_square_999(59.0);
    assert!(
        chi2 < threshold,
        "chi-square {chi2:.1} >= {threshold:.1} (59 df, p = 0.001)"
    );

    // negative control: the same samples against the row shifted by two bins must fail
    let shifted: Vec<f64> = (0..60).map(|b| expected[(b + 2) % 60]).collect();
    let wrong = chi_square(&histogram(&samples, -PI, PI, 60), &shifted);
    assert!(
        wrong > 10.0 * threshold,
        "a shifted distribution gave only chi-square {wrong:.1}"
    );
}

#[test]
fn samples_are_uniform_inside_each_bin() {
    // linear interpolation of the CDF: each half of a bin holds half of its probability
    let row = bimodal_row(60);
    let sampler = InverseCdf::new("j", -PI, PI, &row).unwrap_or_else(|e| panic!("{e}"));
    let samples = draws(&sampler, 120_000, 12);
    let total: f64 = row.iter().sum();
    let expected: Vec<f64> = row.iter().flat_map(|s| [0.5 * s / total; 2]).collect();
    let chi2 = chi_square(&histogram(&samples, -PI, PI, 120), &expected);
    let threshold = chi_square_999(119.0);
    assert!(
        chi2 < threshold,
        "chi-square {chi2:.1} >= {threshold:.1} (119 df, p = 0.001)"
    );
}

#[test]
fn sampled_states_draw_each_joint_from_its_row_and_respect_limits() {
    let model = kinematics::testing::shipped_model("kuka_lwr4_sdh2.urdf");
    let layout = model.layout();
    // lwr_a2_joint (limit +-2.094) gets all its mass in the last bin, beyond its limit;
    // lwr_a4_joint keeps the bimodal row; a row for an unknown name is ignored
    let mut last_bin = vec![0.0; 60];
    last_bin[59] = 1.0;
    let distributions = JointDistributions {
        params: vec![
            "lwr_a2_joint".into(),
            "lwr_a4_joint".into(),
            "no_such_joint".into(),
        ],
        lower: -PI,
        upper: PI,
        scores: vec![last_bin, bimodal_row(60), bimodal_row(60)],
    };
    let base = layout.neutral();
    let mut rng = Stream::new(3, "states");
    let states = sample_states(&distributions, layout, &base, 4000, &mut rng)
        .unwrap_or_else(|e| panic!("{e}"));
    let a2 = layout
        .index_of("lwr_a2_joint")
        .unwrap_or_else(|| panic!("lwr_a2_joint"));
    let a4 = layout
        .index_of("lwr_a4_joint")
        .unwrap_or_else(|| panic!("lwr_a4_joint"));
    let upper_a2 = layout.params()[a2].upper;
    let mut near_main_mode = 0;
    for q in &states {
        assert!(layout.within_limits(q));
        assert_eq!(
            q[a2], upper_a2,
            "the last bin lies beyond the limit: clamped"
        );
        for (i, (v, b)) in q.iter().zip(&base).enumerate() {
            if i != a2 && i != a4 {
                assert_eq!(v, b, "parameters without a row keep their base value");
            }
        }
        if (0.9..1.5).contains(&q[a4]) {
            near_main_mode += 1;
        }
    }
    // expected share in [0.9, 1.5] from the piecewise-uniform density of the row
    let row = bimodal_row(60);
    let total: f64 = row.iter().sum();
    let width = 2.0 * PI / 60.0;
    let expected: f64 = row
        .iter()
        .enumerate()
        .map(|(b, s)| {
            let lo = -PI + b as f64 * width;
            let overlap = ((lo + width).min(1.5) - lo.max(0.9)).max(0.0);
            s / total * overlap / width
        })
        .sum();
    let share = near_main_mode as f64 / states.len() as f64;
    // 4000 samples: standard error below 0.008
    assert!(
        (share - expected).abs() < 0.04,
        "share near the main mode {share}, expected {expected}"
    );
}
