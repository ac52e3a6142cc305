//! The particle filter of one target ([G] eqs. 1-6, [S] eqs. 1-5) and the CPMC interaction
//! terms ([G] eqs. 8-9, [S] eqs. 6-9).
//!
//! State `[x, y, z, s, x', y', z']`: image position (px), depth (m), box scale, and the
//! previous position (for the second-order prediction). Prediction is [S] eq. 3 with
//! A = B = 1, `X_t = X_{t-1} + (X_{t-1} - X_{t-2}) + v` (constant velocity, [G] eq. 3 with
//! A1 = 2I, A2 = -I), the scale a clamped random walk ([C] sigmas: 6 px, 25 mm, 0.03 in
//! [0.6, 1.6]). Weights are kept as logarithms ([C], the 1/d^2 terms overflow otherwise) and
//! normalised by log-sum-exp; resampling is systematic ([C]) every frame; the estimate is the
//! weighted mean before resampling.

use seeded::Stream;

/// One particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    /// Image position (px).
    pub x: f64,
    /// Image position (px).
    pub y: f64,
    /// Depth (m).
    pub z: f64,
    /// Box scale.
    pub s: f64,
    /// Previous position (px, px, m).
    pub prev: [f64; 3],
}

/// Process noise of the prediction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// Image position (px).
    pub xy_px: f64,
    /// Depth (m).
    pub z_m: f64,
    /// Scale random walk.
    pub scale: f64,
    /// B of [S] eq. 3, the share of the last displacement carried on ([S]: 1; [C] below 1
    /// damps the constant-velocity overshoot that carries a hand through its partner when
    /// two hands meet and bounce apart, as in a clap).
    pub velocity_gain: f64,
}

/// Scale range of a box.
pub const SCALE_RANGE: (f64, f64) = (0.6, 1.6);

impl Particle {
    /// A particle at rest at `(x, y, z)` with scale 1.
    pub fn at(x: f64, y: f64, z: f64) -> Self {
        Self {
            x,
            y,
            z,
            s: 1.0,
            prev: [x, y, z],
        }
    }

    /// The AR(2) prediction without noise: `2 X_{t-1} - X_{t-2}` (A = B = 1).
    pub fn predicted_mean(&self) -> [f64; 3] {
        self.predicted_mean_with(1.0)
    }

    /// The AR(2) prediction without noise, `X_{t-1} + B (X_{t-1} - X_{t-2})` ([S] eq. 3, A = 1).
    pub fn predicted_mean_with(&self, b: f64) -> [f64; 3] {
        [
            self.x + b * (self.x - self.prev[0]),
            self.y + b * (self.y - self.prev[1]),
            self.z + b * (self.z - self.prev[2]),
        ]
    }

    /// The AR(2) prediction with noise drawn from `rng`.
    pub fn predict(&self, noise: &Noise, rng: &mut Stream) -> Particle {
        let [x, y, z] = self.predicted_mean_with(noise.velocity_gain);
        Particle {
            x: x + rng.gaussian(0.0, noise.xy_px),
            y: y + rng.gaussian(0.0, noise.xy_px),
            z: z + rng.gaussian(0.0, noise.z_m),
            s: (self.s + rng.gaussian(0.0, noise.scale)).clamp(SCALE_RANGE.0, SCALE_RANGE.1),
            prev: [self.x, self.y, self.z],
        }
    }
}

/// Normalised weights from log-weights (log-sum-exp); uniform when all are -inf or NaN.
pub fn normalise(log_w: &[f64]) -> Vec<f64> {
    let max = log_w
        .iter()
        .copied()
        .filter(|w| w.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        return vec![1.0 / log_w.len().max(1) as f64; log_w.len()];
    }
    let w: Vec<f64> = log_w
        .iter()
        .map(|&l| if l.is_finite() { (l - max).exp() } else { 0.0 })
        .collect();
    let total: f64 = w.iter().sum();
    w.into_iter().map(|x| x / total).collect()
}

/// Systematic resampling: indices of `weights` (normalised) at the points `(k + u0) / n`.
pub fn systematic_indices(weights: &[f64], u0: f64, n: usize) -> Vec<usize> {
    let mut out = Vec::with_capacity(n);
    let mut cumulative = weights.first().copied().unwrap_or(0.0);
    let mut i = 0;
    for k in 0..n {
        let point = (k as f64 + u0) / n as f64;
        while point > cumulative && i + 1 < weights.len() {
            i += 1;
            cumulative += weights[i];
        }
        out.push(i);
    }
    out
}

/// The weighted mean particle (position, depth, scale); `prev` is the weighted mean of the
/// previous positions.
pub fn weighted_mean(particles: &[Particle], weights: &[f64]) -> Particle {
    let mut m = Particle {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        s: 0.0,
        prev: [0.0; 3],
    };
    for (p, &w) in particles.iter().zip(weights) {
        m.x += w * p.x;
        m.y += w * p.y;
        m.z += w * p.z;
        m.s += w * p.s;
        for k in 0..3 {
            m.prev[k] += w * p.prev[k];
        }
    }
    m
}

/// The six lambdas of the CPMC weight ([S] eq. 9), in the notes' units.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Lambdas {
    /// λ1: colour sharpness (on D^2).
    pub colour: f64,
    /// λ2: image repulsion (px^2, on 1 / d^2).
    pub image_repulsion: f64,
    /// λ3: inertia (px^-2, on d_prev^2).
    pub inertia: f64,
    /// λ4: depth repulsion (mm^2, on 1 / d_z^2).
    pub depth_repulsion: f64,
    /// λ5: direction consistency (rad^-2, on θ^2).
    pub direction: f64,
    /// λ6: speed consistency ((mm/frame)^-2, on (A - A_ref)^2).
    pub speed: f64,
}

impl Default for Lambdas {
    /// The values `artrack tune cpmc` found ([S] 4.5's neighbourhood search from 5 random
    /// starts on the training subjects t1, t2, 300 frames per video, seed 1: training tracking
    /// accuracy 0.9587 against 0.9035 for the hand-chosen values it replaced, 100 / 4000 /
    /// 0.005 / 2500 / 1 / 0.01); the log and the search's table are in results/cpmc-tune/.
    /// The papers publish no values.
    fn default() -> Self {
        Self::from_array([
            129.98050222654794,
            2144.3114101212896,
            0.0013282377293983095,
            1989.0163943969653,
            0.24132984313098724,
            0.08308324923827512,
        ])
    }
}

impl Lambdas {
    /// The six values in order λ1..λ6.
    pub fn as_array(&self) -> [f64; 6] {
        [
            self.colour,
            self.image_repulsion,
            self.inertia,
            self.depth_repulsion,
            self.direction,
            self.speed,
        ]
    }

    /// From λ1..λ6.
    pub fn from_array(v: [f64; 6]) -> Self {
        Self {
            colour: v[0],
            image_repulsion: v[1],
            inertia: v[2],
            depth_repulsion: v[3],
            direction: v[4],
            speed: v[5],
        }
    }
}

/// Guards the 1/d^2 terms ([C], the notes' pitfall).
pub const EPSILON: f64 = 1.0;

/// Competition potential of a particle against a partner's estimate, as a log-factor
/// ([G] eq. 8 / [S] eq. 6 without the inertia term): `-(λ2 / (d^2 + ε) + λ4 / (d_z^2 + ε))`
/// with `d` in px and `d_z` in mm. [R/C]: the papers pair particle r of i with particle r of
/// j; we score against j's frozen estimate (order-independent).
pub fn competition_log(lambdas: &Lambdas, d_px: f64, d_z_mm: f64) -> f64 {
    -(lambdas.image_repulsion / (d_px * d_px + EPSILON)
        + lambdas.depth_repulsion / (d_z_mm * d_z_mm + EPSILON))
}

/// Inertia and motion consistency as a log-factor ([G] eq. 8's d_prev term and eq. 9):
/// `-(λ3 d_prev^2 + λ5 θ^2 + λ6 (A - A_ref)^2)`, `d_prev` in px, velocities in mm/frame
/// (3-D, camera frame). θ = 0 when either velocity is under 2 mm/frame ([C]).
pub fn motion_log(lambdas: &Lambdas, d_prev_px: f64, v_mm: [f64; 3], v_ref_mm: [f64; 3]) -> f64 {
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let (a, a_ref) = (norm(v_mm), norm(v_ref_mm));
    let theta = if a < 2.0 || a_ref < 2.0 {
        0.0
    } else {
        let dot = v_mm[0] * v_ref_mm[0] + v_mm[1] * v_ref_mm[1] + v_mm[2] * v_ref_mm[2];
        (dot / (a * a_ref)).clamp(-1.0, 1.0).acos()
    };
    -(lambdas.inertia * d_prev_px * d_prev_px
        + lambdas.direction * theta * theta
        + lambdas.speed * (a - a_ref) * (a - a_ref))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ar2_prediction_against_hand_values() {
        let p = Particle {
            x: 110.0,
            y: 50.0,
            z: 1.0,
            s: 1.0,
            prev: [100.0, 55.0, 1.02],
        };
        let [x, y, z] = p.predicted_mean();
        assert_eq!((x, y), (120.0, 45.0));
        assert!((z - 0.98).abs() < 1e-12);
        let quiet = Noise {
            xy_px: 0.0,
            z_m: 0.0,
            scale: 0.0,
            velocity_gain: 1.0,
        };
        let q = p.predict(&quiet, &mut Stream::new(1, "t"));
        assert_eq!((q.x, q.y, q.prev), (120.0, 45.0, [110.0, 50.0, 1.0]));
        assert!((q.z - 0.98).abs() < 1e-12);
        // B = 0.5: half the last displacement (10, -5, -0.02) is carried on
        let half = p.predict(
            &Noise {
                velocity_gain: 0.5,
                ..quiet
            },
            &mut Stream::new(1, "t"),
        );
        assert_eq!((half.x, half.y), (115.0, 47.5));
        assert!((half.z - 0.99).abs() < 1e-12);
    }

    #[test]
    fn systematic_resampling_against_hand_values() {
        // cumulative 0.1, 0.4, 1.0; points (k + 0.5) / 4 = 0.125, 0.375, 0.625, 0.875
        assert_eq!(
            systematic_indices(&[0.1, 0.3, 0.6], 0.5, 4),
            vec![1, 1, 2, 2]
        );
        // points 0.05, 0.3, 0.55, 0.8
        assert_eq!(
            systematic_indices(&[0.1, 0.3, 0.6], 0.2, 4),
            vec![0, 1, 2, 2]
        );
        assert_eq!(systematic_indices(&[1.0], 0.9, 3), vec![0, 0, 0]);
    }

    #[test]
    fn log_sum_exp_normalisation() {
        let w = normalise(&[-1000.0, -1000.0 + 2f64.ln()]);
        assert!((w[0] - 1.0 / 3.0).abs() < 1e-12 && (w[1] - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(normalise(&[f64::NEG_INFINITY; 2]), vec![0.5, 0.5]);
    }

    #[test]
    fn interaction_terms_against_hand_values() {
        let l = Lambdas::from_array([100.0, 4000.0, 0.005, 2500.0, 1.0, 0.01]);
        // d = 19 px -> 4000 / 362; d_z = 49 mm -> 2500 / 2402
        let c = competition_log(&l, 19.0, 49.0);
        assert!((c + (4000.0 / 362.0 + 2500.0 / 2402.0)).abs() < 1e-12);
        // opposite directions, speeds 10 and 4: θ = π, (A - A_ref)^2 = 36; d_prev = 10
        let m = motion_log(&l, 10.0, [10.0, 0.0, 0.0], [-4.0, 0.0, 0.0]);
        let want = 0.005 * 100.0 + std::f64::consts::PI.powi(2) + 0.01 * 36.0;
        assert!((m + want).abs() < 1e-9, "{m}");
        // slow reference: no direction term
        let slow = motion_log(&l, 0.0, [10.0, 0.0, 0.0], [-1.0, 0.0, 0.0]);
        assert!((slow + 0.01 * 81.0).abs() < 1e-12);
    }
}
