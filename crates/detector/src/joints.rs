//! Simulated joint-position distributions (Rauch et al. sec. III-B/C: 15 joints x 60 bins on
//! [-pi, pi), a Gaussian of sigma 0.1 rad on the true value as the training target).
//!
//! Which joints: one row per **state parameter that is a joint angle**, i.e. every actuated,
//! non-mimic revolute joint of the model, named as in the state layout. A mimic joint has no
//! state parameter: its value is a fixed function of its driver's, so its row would repeat the
//! driver's information; it is left out. For the KUKA LWR4 + SDH2 model that gives 14 rows
//! (7 arm joints, 7 hand joints); the paper's 15th row is the SDH2's coupled knuckle
//! (`sdh2_finger_21_joint`, mimicking `sdh2_finger_11_joint` here).
//!
//! Per row, from parameters [`crate::params::JointDistributionParams`] and one stream per
//! frame (`detector/<scenario>/<frame>/joints`, two draws per row in row order):
//!
//! 1. the main mode sits at the true value plus `N(0, centre_noise_rad)`;
//! 2. joints listed in `half_turn_joints` get a second mode half a turn away; its height is
//!    `half_turn_confusion` relative to the main mode, and with probability
//!    `half_turn_swap_rate` the two heights swap (the detector prefers the wrong half-turn);
//! 3. each mode is a wrapped Gaussian of `mode_sigma_rad`, evaluated at the bin centres
//!    `-pi + (b + 1/2) 2 pi / bins`;
//! 4. the row is blurred by a circular Gaussian of `blur_sigma_bins` bins;
//! 5. `floor` times the row's peak is added to every bin.
//!
//! Scores are not normalised (a network's scores are not); samplers normalise them.

use crate::params::JointDistributionParams;
use kinematics::{ParamKind, StateLayout};
use seeded::Stream;
use std::f64::consts::{PI, TAU};
use track_api::JointDistributions;

/// `x` wrapped into [-pi, pi).
pub fn wrap_angle(x: f64) -> f64 {
    (x + PI).rem_euclid(TAU) - PI
}

/// Where the modes of one row sit and how high they are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Modes {
    /// Centre of the main mode (rad).
    pub centre_rad: f64,
    /// Height of the main mode.
    pub main_height: f64,
    /// Height of the mode at `centre_rad + pi` (0: none).
    pub half_turn_height: f64,
}

/// The distributions of every joint-angle state parameter of `layout` at the true raw state
/// `state`.
pub fn distributions(
    params: &JointDistributionParams,
    layout: &StateLayout,
    state: &[f64],
    rng: &mut Stream,
) -> JointDistributions {
    let mut names = Vec::new();
    let mut scores = Vec::new();
    for (param, &value) in layout.params().iter().zip(state) {
        if !matches!(param.kind, ParamKind::JointAngle(_)) {
            continue;
        }
        let centre_noise = rng.normal();
        let swap = rng.uniform();
        let half_turn = params.half_turn_joints.contains(&param.name);
        let modes = modes_of(params, value, centre_noise, half_turn, swap);
        names.push(param.name.clone());
        scores.push(bin_scores(params, &modes));
    }
    JointDistributions {
        params: names,
        lower: -PI,
        upper: PI,
        scores,
    }
}

/// The modes of one row from the true value and the row's two standard draws.
pub fn modes_of(
    params: &JointDistributionParams,
    true_value_rad: f64,
    centre_noise: f64,
    half_turn: bool,
    swap_draw: f64,
) -> Modes {
    let centre_rad = wrap_angle(true_value_rad + params.centre_noise_rad * centre_noise);
    let (main_height, half_turn_height) = if !half_turn {
        (1.0, 0.0)
    } else if swap_draw < params.half_turn_swap_rate {
        (params.half_turn_confusion, 1.0)
    } else {
        (1.0, params.half_turn_confusion)
    };
    Modes {
        centre_rad,
        main_height,
        half_turn_height,
    }
}

/// The blurred, floored bin scores of one row.
pub fn bin_scores(params: &JointDistributionParams, modes: &Modes) -> Vec<f64> {
    let bins = params.bins;
    let width = TAU / bins as f64;
    let mode = |x: f64, at: f64| {
        let z = wrap_angle(x - at) / params.mode_sigma_rad;
        (-0.5 * z * z).exp()
    };
    let raw: Vec<f64> = (0..bins)
        .map(|b| {
            let x = -PI + (b as f64 + 0.5) * width;
            modes.main_height * mode(x, modes.centre_rad)
                + modes.half_turn_height * mode(x, modes.centre_rad + PI)
        })
        .collect();
    let mut row = circular_blur(&raw, params.blur_sigma_bins);
    let peak = row.iter().copied().fold(0.0, f64::max);
    for s in &mut row {
        *s += params.floor * peak;
    }
    row
}

/// Circular convolution with a normalised Gaussian of `sigma_bins` (truncated at 3 sigma).
fn circular_blur(row: &[f64], sigma_bins: f64) -> Vec<f64> {
    let n = row.len();
    if sigma_bins <= 0.0 || n == 0 {
        return row.to_vec();
    }
    let radius = ((3.0 * sigma_bins).ceil() as usize).min(n / 2);
    let kernel: Vec<f64> = (0..=2 * radius)
        .map(|i| {
            let d = i as f64 - radius as f64;
            (-0.5 * (d / sigma_bins).powi(2)).exp()
        })
        .collect();
    let total: f64 = kernel.iter().sum();
    (0..n)
        .map(|b| {
            kernel
                .iter()
                .enumerate()
                .map(|(i, k)| k * row[(b + n + i - radius) % n])
                .sum::<f64>()
                / total
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn argmax(row: &[f64]) -> usize {
        row.iter()
            .enumerate()
            .fold(
                (0, f64::MIN),
                |best, (i, &s)| if s > best.1 { (i, s) } else { best },
            )
            .0
    }

    fn bin_of(x: f64, bins: usize) -> usize {
        (((wrap_angle(x) + PI) / TAU * bins as f64) as usize).min(bins - 1)
    }

    #[test]
    fn half_turn_mode_has_the_configured_height() {
        let params = JointDistributionParams {
            blur_sigma_bins: 0.0,
            floor: 0.0,
            ..Default::default()
        };
        // the true value on a bin centre, so both modes peak at exactly their heights
        let x = -PI + 10.5 * TAU / 60.0;
        let modes = modes_of(&params, x, 0.0, true, 0.9);
        let row = bin_scores(&params, &modes);
        assert!((row[10] - 1.0).abs() < 1e-12);
        assert!((row[40] - 0.5).abs() < 1e-12);
        let swapped = bin_scores(&params, &modes_of(&params, x, 0.0, true, 0.05));
        assert!((swapped[10] - 0.5).abs() < 1e-12 && (swapped[40] - 1.0).abs() < 1e-12);
        let single = bin_scores(&params, &modes_of(&params, x, 0.0, false, 0.05));
        assert!(single[40] < 1e-12);
    }

    #[test]
    fn blur_keeps_the_mass_and_spreads_the_peak() {
        let mut row = vec![0.0; 60];
        row[0] = 1.0;
        let blurred = circular_blur(&row, 1.0);
        assert!((blurred.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(blurred[59] > 0.2 && (blurred[59] - blurred[1]).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn the_strongest_bin_holds_the_true_value(x in -3.1f64..3.1) {
            let params = JointDistributionParams { centre_noise_rad: 0.0, ..Default::default() };
            let row = bin_scores(&params, &modes_of(&params, x, 0.0, true, 0.9));
            let best = argmax(&row) as i64;
            let truth = bin_of(x, 60) as i64;
            let d = (best - truth).rem_euclid(60).min((truth - best).rem_euclid(60));
            prop_assert!(d <= 1, "best bin {best}, true bin {truth}");
            prop_assert!(row.iter().all(|s| *s > 0.0 && s.is_finite()));
        }
    }
}
