//! Periodic fractal value noise, baked once per (octaves, seed) into a table.
//!
//! Evaluating several octaves of lattice noise at every pixel costs more than the whole rest of
//! shading, so procedural textures read their noise from a baked table instead: the noise is
//! made periodic with a period of [`PERIOD_CELLS`] coarse cells (octave k repeats its lattice
//! every `PERIOD_CELLS * 2^k` cells, so the sum repeats too), sampled at
//! [`TEXELS_PER_CELL`] texels per coarse cell, and read back with bilinear interpolation.
//! Tables are shared process-wide (a 256 x 256 f32 table is 256 KiB).

use crate::scene::floor_i32;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

/// Period of the noise, in coarse cells.
pub const PERIOD_CELLS: usize = 16;
/// Table texels per coarse cell (two per cell of the fourth octave).
pub const TEXELS_PER_CELL: usize = 16;
const SIDE: usize = PERIOD_CELLS * TEXELS_PER_CELL;

/// Fractal noise in [0, 1) over a periodic domain, tabulated.
#[derive(Debug)]
pub struct NoiseTable {
    values: Vec<f32>,
}

static TABLES: Mutex<BTreeMap<(u32, u32), Arc<NoiseTable>>> = Mutex::new(BTreeMap::new());

/// The shared table of `octaves` (clamped to 1..=8) octaves with `seed`.
pub fn table(octaves: u32, seed: u64) -> Arc<NoiseTable> {
    let key = (octaves.clamp(1, 8), (seed ^ (seed >> 32)) as u32);
    // A poisoned lock only means another thread panicked while inserting; the map is intact.
    let mut tables = TABLES.lock().unwrap_or_else(|e| e.into_inner());
    Arc::clone(
        tables
            .entry(key)
            .or_insert_with(|| Arc::new(NoiseTable::build(key.0, key.1))),
    )
}

impl NoiseTable {
    fn build(octaves: u32, seed: u32) -> Self {
        let mut values = Vec::with_capacity(SIDE * SIDE);
        for y in 0..SIDE {
            for x in 0..SIDE {
                let (s, t) = (
                    x as f32 / TEXELS_PER_CELL as f32,
                    y as f32 / TEXELS_PER_CELL as f32,
                );
                values.push(periodic_fractal(s, t, octaves, seed));
            }
        }
        Self { values }
    }

    /// The noise at (s, t) in coarse-cell units (bilinear between table texels).
    #[inline]
    pub fn sample(&self, s: f32, t: f32) -> f32 {
        let (u, v) = (s * TEXELS_PER_CELL as f32, t * TEXELS_PER_CELL as f32);
        let (x0, y0) = (floor_i32(u), floor_i32(v));
        let (fx, fy) = (u - x0 as f32, v - y0 as f32);
        let wrap = |i: i32| (i as usize) & (SIDE - 1);
        let (xa, xb, ya, yb) = (
            wrap(x0),
            wrap(x0.wrapping_add(1)),
            wrap(y0),
            wrap(y0.wrapping_add(1)),
        );
        let at = |x: usize, y: usize| self.values[y * SIDE + x];
        let top = at(xa, ya) + (at(xb, ya) - at(xa, ya)) * fx;
        let bottom = at(xa, yb) + (at(xb, yb) - at(xa, yb)) * fx;
        top + (bottom - top) * fy
    }
}

/// A lattice value in [0, 1) (a 32-bit integer hash of the cell and the seed).
fn lattice(x: i32, y: i32, seed: u32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x27d4_eb2d) ^ (y as u32).wrapping_mul(0x1656_67b1) ^ seed;
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297a_2d39);
    h ^= h >> 15;
    (h >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// Smoothstep-weighted bilinear lattice noise with lattice period `period` cells.
fn value_noise(s: f32, t: f32, period: i32, seed: u32) -> f32 {
    let (ix, iy) = (floor_i32(s), floor_i32(t));
    let (fx, fy) = (s - ix as f32, t - iy as f32);
    let (wx, wy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let l = |x: i32, y: i32| lattice(x.rem_euclid(period), y.rem_euclid(period), seed);
    let top = l(ix, iy) * (1.0 - wx) + l(ix + 1, iy) * wx;
    let bottom = l(ix, iy + 1) * (1.0 - wx) + l(ix + 1, iy + 1) * wx;
    top * (1.0 - wy) + bottom * wy
}

/// Octave sum (each octave twice the frequency and half the weight), normalised to [0, 1).
fn periodic_fractal(s: f32, t: f32, octaves: u32, seed: u32) -> f32 {
    let (mut sum, mut weight, mut total) = (0.0, 1.0, 0.0);
    for octave in 0..octaves {
        let freq = (1u32 << octave) as f32;
        let period = (PERIOD_CELLS << octave) as i32;
        let octave_seed = seed.wrapping_add(octave.wrapping_mul(0x9e37_79b9));
        sum += weight * value_noise(s * freq, t * freq, period, octave_seed);
        total += weight;
        weight *= 0.5;
    }
    sum / total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_periodic_and_in_range() {
        let t = table(4, 9);
        let p = PERIOD_CELLS as f32;
        for i in 0..500 {
            let (s, u) = (i as f32 * 0.173 - 20.0, i as f32 * 0.091 - 7.0);
            let v = t.sample(s, u);
            assert!((0.0..1.0).contains(&v));
            assert!((v - t.sample(s + p, u - 2.0 * p)).abs() < 1e-4);
        }
        // Continuity across the wrap of the table.
        let edge = t.sample(p - 1e-4, 0.5);
        let start = t.sample(0.0, 0.5);
        assert!((edge - start).abs() < 1e-2);
    }
}
