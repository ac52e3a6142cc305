//! Additive Gaussian colour noise: each channel of each pixel gets `N(0, sigma^2 + shot *
//! level)` in 8-bit levels, then is clamped to 0..=255 and rounded. Rows draw their normals a
//! block at a time ([`NormalSampler::fill_standard`]) and the arithmetic runs in `f32` over
//! the block, which the compiler vectorises.

use super::{NormalSampler, for_each_row_with_noise};
use seeded::Stream;
use vision::Rgb8;

/// Applies [`super::ColourSensor::Noisy`] with read noise `sigma` and shot-noise coefficient
/// `shot` (negative values count as 0).
pub(super) fn apply(sigma: f32, shot: f32, colour: &mut Rgb8, rng: &mut Stream) {
    let noise = LevelNoise::new(sigma, shot);
    let width = colour.width();
    for_each_row_with_noise(
        colour.as_mut_slice(),
        width,
        rng,
        "colour",
        |_, row, sampler| {
            noisy_row(&noise, row, sampler);
        },
    );
}

/// Channels noised per block of normal draws.
const BLOCK: usize = 256;

/// The noise model in `f32`: variance `read_variance + shot * level` (levels^2).
#[derive(Clone, Copy, Debug)]
struct LevelNoise {
    read_variance: f32,
    shot: f32,
}

impl LevelNoise {
    fn new(sigma: f32, shot: f32) -> Self {
        let sigma = sigma.max(0.0);
        Self {
            read_variance: sigma * sigma,
            shot: shot.max(0.0),
        }
    }

    /// `level` plus `z` standard deviations, clamped to 0..=255 and rounded to the nearest
    /// level (halves to even). Branch-free, so that the compiler vectorises the loop over a
    /// block: the clamps are written as selects (vector min and max) and the rounding adds
    /// 2^23, after which the sum's unit in the last place is 1 and its low mantissa bits hold
    /// the rounded level.
    #[inline(always)]
    fn noisy(&self, level: u8, z: f32) -> u8 {
        const ROUNDING_BIAS: f32 = (1u32 << 23) as f32;
        let level = f32::from(level);
        let sigma = (self.read_variance + self.shot * level).sqrt();
        let v = level + sigma * z;
        let v = if v > 0.0 { v } else { 0.0 };
        let v = if v < 255.0 { v } else { 255.0 };
        (v + ROUNDING_BIAS).to_bits() as u8
    }
}

/// Adds noise to one row, channel by channel in memory order.
fn noisy_row(noise: &LevelNoise, row: &mut [[u8; 3]], sampler: &mut NormalSampler) {
    let mut normals = [0.0f32; BLOCK];
    for channels in row.as_flattened_mut().chunks_mut(BLOCK) {
        let normals = &mut normals[..channels.len()];
        sampler.fill_standard(normals);
        for (c, &z) in channels.iter_mut().zip(normals.iter()) {
            *c = noise.noisy(*c, z);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noisy_levels_round_to_nearest_and_clamp() {
        let noise = LevelNoise::new(1.0, 0.0);
        assert_eq!(noise.noisy(0, -3.0), 0);
        assert_eq!(noise.noisy(0, -0.4), 0);
        assert_eq!(noise.noisy(0, 0.49), 0);
        assert_eq!(noise.noisy(0, 0.51), 1);
        assert_eq!(noise.noisy(127, 0.6), 128);
        assert_eq!(noise.noisy(127, -0.6), 126);
        assert_eq!(noise.noisy(127, 0.0), 127);
        assert_eq!(noise.noisy(254, 0.4), 254);
        assert_eq!(noise.noisy(254, 0.51), 255);
        assert_eq!(noise.noisy(250, 50.0), 255);
        assert_eq!(noise.noisy(3, f32::NAN), 0);
    }

    #[test]
    fn sigma_grows_with_the_level_under_shot_noise() {
        // One standard deviation up from 200 with sigma^2 = 4 and shot 0.5: sqrt(104) = 10.2.
        let noise = LevelNoise::new(2.0, 0.5);
        assert_eq!(noise.noisy(200, 1.0), 210);
        assert_eq!(noise.noisy(0, 1.0), 2);
        let silent = LevelNoise::new(-1.0, -1.0);
        assert!((0..=255u8).all(|level| silent.noisy(level, 3.0) == level));
    }
}
