//! The z-buffer kernel: triangles binned into tiles of [`TILE_ROWS`] full-width rows, tiles
//! rasterised in parallel.
//!
//! Every tile owns a disjoint slice of the buffers and draws its triangles in submission order
//! with a strict `key > stored` test, so the result does not depend on which thread runs which
//! tile: it is bit-identical for any thread count. Coverage uses exact integer edge functions
//! on 1/256-pixel snapped vertices, so shared edges are covered exactly once (top-left rule),
//! and each row's covered span is computed by division instead of testing every pixel of the
//! bounding box.

use super::setup::{SUBPIXEL, ScreenTri};
use super::view::EMPTY_KEY;
use rayon::prelude::*;

/// Rows per tile.
pub const TILE_ROWS: usize = 16;

/// A depth-key buffer with an optional triangle-id buffer (id = triangle index + 1, 0 where
/// nothing is drawn).
#[derive(Default)]
pub struct Target {
    pub width: usize,
    pub height: usize,
    pub keys: Vec<f32>,
    pub ids: Vec<u32>,
    /// Bounds (x0, y0, x1, y1, inclusive) of the pixels the last draw covered.
    pub covered: Option<[usize; 4]>,
    bins: Vec<Vec<u32>>,
}

impl Target {
    /// Rasterises `tris` into a cleared `width x height` target; `with_ids` also records which
    /// triangle won each pixel.
    pub fn draw(&mut self, width: usize, height: usize, tris: &[ScreenTri], with_ids: bool) {
        self.width = width;
        self.height = height;
        let pixels = width * height;
        self.keys.resize(pixels, EMPTY_KEY);
        if with_ids {
            self.ids.resize(pixels, 0);
        }
        self.bin(tris);
        let band = TILE_ROWS * width;
        let bins = &self.bins;
        // min / max are associative and commutative: the union is the same for any split
        let covered = if with_ids {
            self.keys
                .par_chunks_mut(band)
                .zip(self.ids[..pixels].par_chunks_mut(band))
                .enumerate()
                .map(|(tile, (keys, ids))| {
                    keys.fill(EMPTY_KEY);
                    ids.fill(0);
                    draw_tile::<true>(tris, &bins[tile], tile * TILE_ROWS, width, keys, ids)
                })
                .reduce(|| None, union)
        } else {
            self.keys
                .par_chunks_mut(band)
                .enumerate()
                .map(|(tile, keys)| {
                    keys.fill(EMPTY_KEY);
                    draw_tile::<false>(tris, &bins[tile], tile * TILE_ROWS, width, keys, &mut [])
                })
                .reduce(|| None, union)
        };
        self.covered = covered;
    }

    /// Lists, per tile, the triangles whose bounds reach it (in submission order).
    fn bin(&mut self, tris: &[ScreenTri]) {
        let tiles = self.height.div_ceil(TILE_ROWS);
        self.bins.resize_with(tiles, Vec::new);
        for bin in &mut self.bins[..tiles] {
            bin.clear();
        }
        for (index, t) in tris.iter().enumerate() {
            let first = t.min_y as usize / TILE_ROWS;
            let last = t.max_y as usize / TILE_ROWS;
            for bin in &mut self.bins[first..=last] {
                bin.push(index as u32);
            }
        }
    }
}

/// The smallest rectangle holding both (`None`: empty).
fn union(a: Option<[usize; 4]>, b: Option<[usize; 4]>) -> Option<[usize; 4]> {
    match (a, b) {
        (Some(a), Some(b)) => Some([
            a[0].min(b[0]),
            a[1].min(b[1]),
            a[2].max(b[2]),
            a[3].max(b[3]),
        ]),
        (a, None) => a,
        (None, b) => b,
    }
}

/// Draws the listed triangles into one tile (rows `y0..y0 + keys.len() / width`); returns
/// the bounds of the pixels they cover.
fn draw_tile<const IDS: bool>(
    tris: &[ScreenTri],
    list: &[u32],
    y0: usize,
    width: usize,
    keys: &mut [f32],
    ids: &mut [u32],
) -> Option<[usize; 4]> {
    let rows = keys.len() / width;
    let y_last = (y0 + rows) as i32 - 1;
    let mut covered = None;
    for &index in list {
        let t = &tris[index as usize];
        for y in t.min_y.max(y0 as i32)..=t.max_y.min(y_last) {
            let Some((lo, hi)) = row_span(t, y) else {
                continue;
            };
            covered = union(
                covered,
                Some([lo as usize, y as usize, hi as usize, y as usize]),
            );
            let row_key = t.key0 + t.dkdy * (y - t.min_y) as f32;
            let offset = (y as usize - y0) * width;
            let row_keys = &mut keys[offset + lo as usize..=offset + hi as usize];
            for (k, stored) in row_keys.iter_mut().enumerate() {
                let x = lo + k as i32;
                let key = (row_key + t.dkdx * (x - t.min_x) as f32).clamp(t.key_lo, t.key_hi);
                if key > *stored {
                    *stored = key;
                    if IDS {
                        ids[offset + x as usize] = index + 1;
                    }
                }
            }
        }
    }
    covered
}

/// The inclusive range of pixel columns of row `y` whose centres the triangle covers.
#[inline]
fn row_span(t: &ScreenTri, y: i32) -> Option<(i32, i32)> {
    let big_y = i64::from(y) * SUBPIXEL;
    let x0 = i64::from(t.min_x);
    let (mut lo, mut hi) = (x0, i64::from(t.max_x));
    for k in 0..3 {
        // Edge value at (min_x, y) and its change per pixel step in x.
        let e = t.a[k] * x0 * SUBPIXEL + t.b[k] * big_y + t.c[k];
        let step = t.a[k] * SUBPIXEL;
        match step.signum() {
            1 => {
                if e < 0 {
                    lo = lo.max(x0 + (-e + step - 1) / step);
                }
            }
            -1 => {
                if e < 0 {
                    return None;
                }
                hi = hi.min(x0 + e / -step);
            }
            _ => {
                if e < 0 {
                    return None;
                }
            }
        }
    }
    (lo <= hi).then_some((lo as i32, hi as i32))
}
