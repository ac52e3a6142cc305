//! The resolve pass: from the z-buffer and triangle ids to depth, labels, normals and colour.
//!
//! Shading is deferred: only the triangle that won a pixel is shaded, once. At each covered
//! pixel the surface point is the back-projection of the pixel at its z-depth; the normal is
//! the perspective-correct interpolation of the winning triangle's vertex normals. Colour is
//! `albedo * texture * (ambient + sum_l intensity_l colour_l max(0, n . l) shadow_l)` in linear
//! light, then encoded as 8-bit sRGB. Rows are processed in parallel tiles, each pixel
//! independently, so the output does not depend on the thread count.

use super::albedo_cache::CacheRows;
use super::kernel::TILE_ROWS;
use super::setup::TriShading;
use super::shadow::ShadowMap;
use super::view::{Affine, EMPTY_KEY, View};
use crate::colour::encode_rgb;
use crate::scene::{BACKGROUND_LABEL, Background, Texture, TextureSampler};
use rayon::prelude::*;
use std::sync::{Arc, Weak};

/// Per-instance data of the shading pass.
pub struct InstanceShade {
    pub albedo: [f32; 3],
    pub texture: Option<TextureSampler>,
    /// Entry of the albedo cache, for textured instances.
    pub cache: Option<usize>,
    /// Camera frame to mesh frame (texture coordinates are taken in the mesh frame).
    pub mesh_from_camera: Affine,
}

/// A directional light in the camera frame.
pub struct CameraLight {
    /// Unit vector from the surface towards the light.
    pub towards_light: [f32; 3],
    /// intensity * colour.
    pub radiance: [f32; 3],
    /// Index into the shadow maps, if this light casts shadows.
    pub shadow: Option<usize>,
}

/// Everything the resolve pass reads.
pub struct ShadeInputs<'a> {
    pub view: &'a View,
    /// Width and height of the buffers (the image, or the window of a cropped render).
    pub size: (usize, usize),
    pub keys: &'a [f32],
    pub ids: &'a [u32],
    pub tri_shading: &'a [TriShading],
    pub tri_instance: &'a [u32],
    /// The label of every triangle id (id 0, no triangle, is the background).
    pub label_of_id: &'a [u16],
    pub instances: &'a [InstanceShade],
    pub lights: &'a [CameraLight],
    pub shadow_maps: &'a [ShadowMap],
    pub ambient: f32,
    /// sRGB background: one colour, or one value per pixel.
    pub background: BackgroundPixels<'a>,
}

/// The output rows of one tile; `None` for outputs not requested (depth always is).
pub struct TileOut<'a> {
    pub depth: &'a mut [f32],
    /// Rows of the albedo cache entries.
    pub cache: Vec<CacheRows<'a>>,
    pub labels: Option<&'a mut [u16]>,
    pub normals: Option<&'a mut [[f32; 3]]>,
    pub colour: Option<&'a mut [[u8; 3]]>,
}

/// Splits each requested full-image buffer into tile slices.
pub fn tiles_of<'a>(
    width: usize,
    depth: &'a mut [f32],
    labels: Option<&'a mut [u16]>,
    normals: Option<&'a mut [[f32; 3]]>,
    colour: Option<&'a mut [[u8; 3]]>,
    cache: Vec<Vec<CacheRows<'a>>>,
    tiles: usize,
) -> Vec<TileOut<'a>> {
    fn split<T>(buf: Option<&mut [T]>, band: usize, tiles: usize) -> Vec<Option<&mut [T]>> {
        match buf {
            Some(b) => b.chunks_mut(band).map(Some).collect(),
            None => (0..tiles).map(|_| None).collect(),
        }
    }
    let band = TILE_ROWS * width;
    let mut d = depth.chunks_mut(band);
    let mut l = split(labels, band, tiles).into_iter();
    let mut n = split(normals, band, tiles).into_iter();
    let mut c = split(colour, band, tiles).into_iter();
    let mut cache = cache.into_iter();
    (0..tiles)
        .map(|_| TileOut {
            depth: d.next().unwrap_or_default(),
            cache: cache.next().unwrap_or_default(),
            labels: l.next().flatten(),
            normals: n.next().flatten(),
            colour: c.next().flatten(),
        })
        .collect()
}

/// Resolves every tile in parallel.
pub fn resolve(inputs: &ShadeInputs, tiles: Vec<TileOut>) {
    tiles
        .into_par_iter()
        .enumerate()
        .for_each(|(tile, mut out)| resolve_tile(inputs, tile * TILE_ROWS, &mut out));
}

fn resolve_tile(inp: &ShadeInputs, y0: usize, out: &mut TileOut) {
    let (w, h) = inp.size;
    let rows = (h - y0).min(TILE_ROWS);
    let base = y0 * w;
    let keys = &inp.keys[base..base + rows * w];
    let ids = if inp.ids.is_empty() {
        &[][..]
    } else {
        &inp.ids[base..base + rows * w]
    };
    let depth = &mut *out.depth;
    // Two branch-free loops (the compiler vectorises them): z = 1 / key or -key, 0 if empty.
    if inp.view.orthographic {
        for (d, &key) in depth.iter_mut().zip(keys) {
            *d = if key == EMPTY_KEY { 0.0 } else { -key };
        }
    } else {
        for (d, &key) in depth.iter_mut().zip(keys) {
            let z = 1.0 / key;
            *d = if key == EMPTY_KEY { 0.0 } else { z };
        }
    }
    if let Some(labels) = out.labels.as_deref_mut() {
        for (l, &id) in labels.iter_mut().zip(ids) {
            *l = inp
                .label_of_id
                .get(id as usize)
                .copied()
                .unwrap_or(BACKGROUND_LABEL);
        }
    }
    let rows = RowRange { y0, rows, width: w };
    match (out.normals.as_deref_mut(), out.colour.as_deref_mut()) {
        (Some(n), Some(c)) => shade_rows::<true, true>(inp, rows, depth, ids, n, c, &mut out.cache),
        (Some(n), None) => {
            shade_rows::<true, false>(inp, rows, depth, ids, n, &mut [], &mut out.cache)
        }
        (None, Some(c)) => {
            shade_rows::<false, true>(inp, rows, depth, ids, &mut [], c, &mut out.cache)
        }
        (None, None) => {}
    }
}

#[derive(Clone, Copy)]
struct RowRange {
    y0: usize,
    rows: usize,
    width: usize,
}

/// Normals (`NORMALS`) and colour (`COLOUR`) of the tile's pixels.
fn shade_rows<const NORMALS: bool, const COLOUR: bool>(
    inp: &ShadeInputs,
    range: RowRange,
    depth: &[f32],
    ids: &[u32],
    normals: &mut [[f32; 3]],
    colour: &mut [[u8; 3]],
    cache: &mut [CacheRows],
) {
    for r in 0..range.rows {
        let y = (range.y0 + r) as f32;
        let row = r * range.width;
        // Background first, a whole row at a time; covered pixels overwrite it below.
        if NORMALS {
            normals[row..row + range.width].fill([0.0; 3]);
        }
        if COLOUR {
            let colour_row = &mut colour[row..row + range.width];
            match inp.background {
                BackgroundPixels::Flat(c) => colour_row.fill(c),
                BackgroundPixels::Image(pixels) => {
                    let start = (range.y0 + r) * range.width;
                    colour_row.copy_from_slice(&pixels[start..start + range.width]);
                }
            }
        }
        for x in 0..range.width {
            let i = row + x;
            let id = ids[i];
            let xf = x as f32;
            if id == 0 {
                continue;
            }
            let tri = id as usize - 1;
            let normal = interpolated_normal(&inp.tri_shading[tri], xf, y);
            if NORMALS {
                normals[i] = normal;
            }
            if COLOUR {
                let point = inp.view.backproject(xf, y, depth[i]);
                let instance = &inp.instances[inp.tri_instance[tri] as usize];
                let albedo = match (&instance.texture, instance.cache) {
                    (None, _) => instance.albedo,
                    (Some(texture), None) => textured_albedo(instance, texture, point, normal),
                    (Some(texture), Some(c)) => {
                        let rows = &mut cache[c];
                        if !rows.filled[i] {
                            rows.values[i] = textured_albedo(instance, texture, point, normal);
                            rows.filled[i] = true;
                        }
                        rows.values[i]
                    }
                };
                let e = irradiance(inp, point, normal);
                colour[i] = encode_rgb([albedo[0] * e[0], albedo[1] * e[1], albedo[2] * e[2]]);
            }
        }
    }
}

/// Perspective-correct interpolation of the vertex normals at pixel (x, y), normalised.
#[inline(always)]
fn interpolated_normal(t: &TriShading, x: f32, y: f32) -> [f32; 3] {
    if t.flat {
        return t.normal0;
    }
    let (dx, dy) = (x - t.origin[0], y - t.origin[1]);
    normalised([
        t.normal0[0] + t.ddx[0] * dx + t.ddy[0] * dy,
        t.normal0[1] + t.ddx[1] * dx + t.ddy[1] * dy,
        t.normal0[2] + t.ddx[2] * dx + t.ddy[2] * dy,
    ])
}

#[inline(always)]
fn normalised(v: [f32; 3]) -> [f32; 3] {
    let len2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if len2 > 0.0 {
        let inv = 1.0 / len2.sqrt();
        [v[0] * inv, v[1] * inv, v[2] * inv]
    } else {
        [0.0, 0.0, -1.0]
    }
}

/// Albedo times texture at a surface point (camera frame).
#[inline(always)]
fn textured_albedo(
    inst: &InstanceShade,
    texture: &TextureSampler,
    point: [f32; 3],
    n: [f32; 3],
) -> [f32; 3] {
    let t = texture.sample(
        inst.mesh_from_camera.point(point),
        inst.mesh_from_camera.vector(n),
    );
    [
        inst.albedo[0] * t[0],
        inst.albedo[1] * t[1],
        inst.albedo[2] * t[2],
    ]
}

/// Irradiance (ambient plus every light's cosine term times its shadow visibility) at a
/// surface point with unit normal `n` (camera frame).
#[inline(always)]
fn irradiance(inp: &ShadeInputs, point: [f32; 3], n: [f32; 3]) -> [f32; 3] {
    let mut irradiance = [inp.ambient; 3];
    for light in inp.lights {
        let l = light.towards_light;
        let cos = n[0] * l[0] + n[1] * l[1] + n[2] * l[2];
        if cos <= 0.0 {
            continue;
        }
        let visible = light
            .shadow
            .map_or(1.0, |s| inp.shadow_maps[s].visibility(point));
        let scale = cos * visible;
        for (e, r) in irradiance.iter_mut().zip(light.radiance) {
            *e += r * scale;
        }
    }
    irradiance
}

/// What the background contributes to the colour image.
#[derive(Clone, Copy)]
pub enum BackgroundPixels<'a> {
    /// One sRGB colour everywhere.
    Flat([u8; 3]),
    /// A full image of sRGB values, row-major.
    Image(&'a [[u8; 3]]),
}

/// A texture at infinity as seen by one camera. It depends only on the camera's orientation,
/// intrinsics and image size, so it is kept while they (and the texture) stay the same.
#[derive(Default)]
pub struct BackgroundCache {
    texture: Weak<Texture>,
    /// world_from_camera rotation (row-major), fx, fy, cx, cy, width, height, projection.
    key: Vec<f64>,
    pixels: Vec<[u8; 3]>,
}

impl BackgroundCache {
    /// The background of `view` (whose world_from_camera rotation is `world_from_camera`),
    /// recomputed only when something it depends on changed.
    pub fn pixels(&mut self, view: &View, texture: &Arc<Texture>) -> &[[u8; 3]] {
        let world_from_camera = view.camera_from_world.inverse();
        let r = world_from_camera.rotation.matrix();
        let key: Vec<f64> = r
            .iter()
            .copied()
            .chain([view.fx, view.fy, view.cx, view.cy].map(f64::from))
            .chain([
                view.width as f64,
                view.height as f64,
                f64::from(u8::from(view.orthographic)),
            ])
            .collect();
        let same_texture = self
            .texture
            .upgrade()
            .is_some_and(|t| Arc::ptr_eq(&t, texture));
        if !(same_texture && self.key == key) {
            let sampler = TextureSampler::new(texture);
            let rotate = Affine::of_pose(&world_from_camera);
            self.pixels.resize(view.width * view.height, [0; 3]);
            self.pixels
                .par_chunks_mut(view.width)
                .enumerate()
                .for_each(|(y, row)| {
                    for (x, px) in row.iter_mut().enumerate() {
                        let d = normalised(rotate.vector(view.ray(x as f32, y as f32)));
                        *px = encode_rgb(sampler.sample(d, d));
                    }
                });
            self.key = key;
            self.texture = Arc::downgrade(texture);
        }
        &self.pixels
    }
}

/// The sRGB background of a scene for `view`.
pub fn background_pixels<'a>(
    cache: &'a mut BackgroundCache,
    view: &View,
    background: &Background,
) -> BackgroundPixels<'a> {
    match background {
        Background::Colour(c) => BackgroundPixels::Flat(encode_rgb(*c)),
        Background::Texture(texture) => BackgroundPixels::Image(cache.pixels(view, texture)),
    }
}
