//! The z-buffer kernel: triangles binned into tiles of [`TILE_ROWS`] rows of the target (the
//! whole image or a window of it, always in image coordinates), tiles rasterised in parallel.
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
/// nothing is drawn), covering a window of the image: buffer pixel (x, y) is image pixel
/// (x + origin x, y + origin y).
#[derive(Default)]
pub struct Target {
    pub width: usize,
    pub height: usize,
    /// Image pixel of the buffers' (0, 0).
    pub origin: [usize; 2],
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
        self.draw_window([0, 0, width, height], tris, with_ids);
    }

    /// Rasterises `tris` into the `width x height` window of the image whose top-left pixel
    /// is (`x0`, `y0`) (`window` = [x0, y0, width, height]). Every pixel of the window gets
    /// the key and id a whole-image draw gives it: the triangles keep their image
    /// coordinates, and only the pixel loops are cut to the window.
    pub fn draw_window(&mut self, window: [usize; 4], tris: &[ScreenTri], with_ids: bool) {
        let [x0, y0, width, height] = window;
        self.width = width;
        self.height = height;
        self.origin = [x0, y0];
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
                    let corner = [x0, y0 + tile * TILE_ROWS];
                    draw_tile::<true>(tris, &bins[tile], corner, width, keys, ids)
                })
                .reduce(|| None, union)
        } else {
            self.keys
                .par_chunks_mut(band)
                .enumerate()
                .map(|(tile, keys)| {
                    keys.fill(EMPTY_KEY);
                    let corner = [x0, y0 + tile * TILE_ROWS];
                    draw_tile::<false>(tris, &bins[tile], corner, width, keys, &mut [])
                })
                .reduce(|| None, union)
        };
        self.covered = covered;
    }

    /// Lists, per tile, the triangles whose bounds reach it inside the window (in submission
    /// order).
    fn bin(&mut self, tris: &[ScreenTri]) {
        let tiles = self.height.div_ceil(TILE_ROWS);
        self.bins.resize_with(tiles, Vec::new);
        for bin in &mut self.bins[..tiles] {
            bin.clear();
        }
        let [x0, y0] = self.origin.map(|v| v as i32);
        let (x1, y1) = (x0 + self.width as i32 - 1, y0 + self.height as i32 - 1);
        for (index, t) in tris.iter().enumerate() {
            let (top, bottom) = (t.min_y.max(y0), t.max_y.min(y1));
            if top > bottom || t.max_x < x0 || t.min_x > x1 {
                continue;
            }
            let first = (top - y0) as usize / TILE_ROWS;
            let last = (bottom - y0) as usize / TILE_ROWS;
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

/// Draws the listed triangles into one tile: the `keys.len() / width` image rows from
/// `corner[1]`, columns `corner[0]..corner[0] + width`. Returns the image bounds of the
/// pixels they cover there.
fn draw_tile<const IDS: bool>(
    tris: &[ScreenTri],
    list: &[u32],
    corner: [usize; 2],
    width: usize,
    keys: &mut [f32],
    ids: &mut [u32],
) -> Option<[usize; 4]> {
    let [x0, y0] = corner.map(|v| v as i32);
    let rows = keys.len() / width;
    let (x_last, y_last) = (x0 + width as i32 - 1, y0 + rows as i32 - 1);
    let mut covered = None;
    for &index in list {
        let t = &tris[index as usize];
        for y in t.min_y.max(y0)..=t.max_y.min(y_last) {
            let Some((lo, hi)) = row_span(t, y) else {
                continue;
            };
            let (lo, hi) = (lo.max(x0), hi.min(x_last));
            if lo > hi {
                continue;
            }
            covered = union(
                covered,
                Some([lo as usize, y as usize, hi as usize, y as usize]),
            );
            let row_key = t.key0 + t.dkdy * (y - t.min_y) as f32;
            // the buffer index of image pixel (lo + k, y) is offset + first + k
            let offset = (y - y0) as usize * width;
            let (first, last) = ((lo - x0) as usize, (hi - x0) as usize);
            let row_keys = &mut keys[offset + first..=offset + last];
            for (k, stored) in row_keys.iter_mut().enumerate() {
                let x = lo + k as i32;
                let key = (row_key + t.dkdx * (x - t.min_x) as f32).clamp(t.key_lo, t.key_hi);
                if key > *stored {
                    *stored = key;
                    if IDS {
                        ids[offset + first + k] = index + 1;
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
