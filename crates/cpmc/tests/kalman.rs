//! The particle filter's posterior mean converges to the Kalman filter's on a linear-Gaussian
//! toy problem: the CPMC prediction (AR(2), A = B = 1, noise sigma on the position) is the
//! linear model `[x_t, x_{t-1}] = [[2, -1], [1, 0]] [x_{t-1}, x_{t-2}] + [w, 0]`, observed as
//! `y_t = x_t + v`, so the filter's primitives (`Particle::predict`, log-weights,
//! `normalise`, `weighted_mean`, `systematic_indices`) must track the exact posterior.
//!
//! Statistical test, fixed seed: 4000 particles, 40 steps, sigma_w = 0.5, sigma_v = 1; the
//! tolerance is stated in posterior standard deviations: the largest gap under 0.15 sd and
//! the mean gap under 0.05 sd (Monte-Carlo error of a mean of N_eff ~ 2000 samples is about
//! 0.02 sd per step).

use cpmc::pf::{Noise, Particle, normalise, systematic_indices, weighted_mean};
use nalgebra::{Matrix2, Vector2};
use seeded::Stream;

const SIGMA_W: f64 = 0.5;
const SIGMA_V: f64 = 1.0;
const N: usize = 4000;
const STEPS: usize = 40;

struct Kalman {
    mean: Vector2<f64>,
    cov: Matrix2<f64>,
}

impl Kalman {
    fn step(&mut self, y: f64) {
        let f = Matrix2::new(2.0, -1.0, 1.0, 0.0);
        let q = Matrix2::new(SIGMA_W * SIGMA_W, 0.0, 0.0, 0.0);
        self.mean = f * self.mean;
        self.cov = f * self.cov * f.transpose() + q;
        let s = self.cov[(0, 0)] + SIGMA_V * SIGMA_V;
        let gain = self.cov.column(0) / s;
        let innovation = y - self.mean[0];
        self.mean += gain * innovation;
        self.cov -= gain * self.cov.row(0);
    }
}

#[test]
fn particle_mean_converges_to_kalman_mean() {
    let mut world = Stream::new(2024, "toy/world");
    let mut rng = Stream::new(2024, "toy/filter");
    // truth and observations
    let (mut x, mut x_prev) = (0.0f64, 0.0f64);
    let observations: Vec<f64> = (0..STEPS)
        .map(|_| {
            let next = 2.0 * x - x_prev + world.gaussian(0.0, SIGMA_W);
            x_prev = x;
            x = next;
            x + world.gaussian(0.0, SIGMA_V)
        })
        .collect();
    // prior x_0 ~ N(0, 1) at rest: covariance [[1, 1], [1, 1]]
    let mut kf = Kalman {
        mean: Vector2::zeros(),
        cov: Matrix2::new(1.0, 1.0, 1.0, 1.0),
    };
    let mut particles: Vec<Particle> = (0..N)
        .map(|_| Particle::at(rng.gaussian(0.0, 1.0), 0.0, 1.0))
        .collect();
    let noise = Noise {
        xy_px: SIGMA_W,
        z_m: 0.0,
        scale: 0.0,
        // the Kalman filter's model is [S]'s constant velocity, B = 1
        velocity_gain: 1.0,
    };
    let mut gaps = Vec::new();
    for &y in &observations {
        kf.step(y);
        let predicted: Vec<Particle> = particles
            .iter()
            .map(|p| {
                let mut q = p.predict(&noise, &mut rng);
                q.y = 0.0; // only x is the toy's state
                q
            })
            .collect();
        let log_w: Vec<f64> = predicted
            .iter()
            .map(|p| -(y - p.x).powi(2) / (2.0 * SIGMA_V * SIGMA_V))
            .collect();
        let w = normalise(&log_w);
        let mean = weighted_mean(&predicted, &w);
        gaps.push((mean.x - kf.mean[0]).abs() / kf.cov[(0, 0)].sqrt());
        particles = systematic_indices(&w, rng.uniform(), N)
            .into_iter()
            .map(|i| predicted[i])
            .collect();
    }
    let worst = gaps.iter().copied().fold(0.0, f64::max);
    let mean_gap = gaps.iter().sum::<f64>() / gaps.len() as f64;
    assert!(worst < 0.15, "largest gap {worst:.3} sd (gaps {gaps:.3?})");
    assert!(mean_gap < 0.05, "mean gap {mean_gap:.3} sd");
}
