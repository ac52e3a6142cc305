//! The resolve pass: from the z-buffer and triangle ids to depth, labels, normals and colour.
//!
//! Shading is deferred: only the triangle that won a pixel is shaded, once. At each covered
//! pixel the surface point is the back-projection of the pixel at its z-depth; the normal is
//! the perspective-correct interpolation of the winning triangle's vertex normals. Colour is
//! `albedo * texture * (ambient + sum_l intensity_l colour_l max(0, n . l) shadow_l)` in linear
//! light, then encoded as 8-bit sRGB. Rows are processed in parallel tiles, each pixel
//! independently, so the output does not depend on the thread count.

use super::kernel::TILE_ROWS;
use super::setup::TriShading;
use super::view::{Affine, EMPTY_KEY, View};
use crate::colour::encode_rgb;
use crate::scene::{BACKGROUND_LABEL, Background, TextureSampler, floor_i32};
use rayon::prelude::*;

/// Per-instance data of the shading pass.
pub struct InstanceShade {
    pub label: u16,
    pub albedo: [f32; 3],
    pub texture: Option<TextureSampler>,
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

/// An orthographic depth map seen from a light, holding the far side of the shadow casters.
pub struct ShadowMap {
    pub view: View,
    pub keys: Vec<f32>,
    /// Main camera frame to light camera frame.
    pub light_from_camera: Affine,
    /// Depth tolerance (m) before a point counts as behind a caster.
    pub bias_m: f32,
}

impl ShadowMap {
    /// Fraction of the light reaching camera point `p` (bilinear percentage-closer filtering
    /// over the four nearest texels; 1 outside the map).
    pub fn visibility(&self, p: [f32; 3]) -> f32 {
        let q = self.light_from_camera.point(p);
        let [u, v] = self.view.project(q);
        let (x0, y0) = (floor_i32(u), floor_i32(v));
        let (fx, fy) = (u - x0 as f32, v - y0 as f32);
        let (x0, y0) = (i64::from(x0), i64::from(y0));
        let lit = |x: i64, y: i64| -> f32 {
            if x < 0 || y < 0 || x >= self.view.width as i64 || y >= self.view.height as i64 {
                return 1.0;
            }
            let key = self.keys[y as usize * self.view.width + x as usize];
            // Orthographic key is -z: the caster's far side is at depth -key.
            let shadowed = key != EMPTY_KEY && q[2] > -key + self.bias_m;
            if shadowed { 0.0 } else { 1.0 }
        };
        let top = lit(x0, y0) * (1.0 - fx) + lit(x0 + 1, y0) * fx;
        let bottom = lit(x0, y0 + 1) * (1.0 - fx) + lit(x0 + 1, y0 + 1) * fx;
        top * (1.0 - fy) + bottom * fy
    }
}

/// Everything the resolve pass reads.
pub struct ShadeInputs<'a> {
    pub view: &'a View,
    pub keys: &'a [f32],
    pub ids: &'a [u32],
    pub tri_shading: &'a [TriShading],
    pub tri_instance: &'a [u32],
    pub instances: &'a [InstanceShade],
    pub lights: &'a [CameraLight],
    pub shadow_maps: &'a [ShadowMap],
    pub ambient: f32,
    pub background: &'a Background,
    /// Sampler of a textured background.
    pub background_texture: Option<TextureSampler>,
    /// camera_from_world rotation transposed (camera directions to world directions).
    pub world_from_camera: Affine,
}

/// The output rows of one tile; `None` for outputs not requested.
pub struct TileOut<'a> {
    pub depth: Option<&'a mut [f32]>,
    pub labels: Option<&'a mut [u16]>,
    pub normals: Option<&'a mut [[f32; 3]]>,
    pub colour: Option<&'a mut [[u8; 3]]>,
}

/// Splits each requested full-image buffer into tile slices.
pub fn tiles_of<'a>(
    width: usize,
    depth: Option<&'a mut [f32]>,
    labels: Option<&'a mut [u16]>,
    normals: Option<&'a mut [[f32; 3]]>,
    colour: Option<&'a mut [[u8; 3]]>,
    tiles: usize,
) -> Vec<TileOut<'a>> {
    fn split<T>(buf: Option<&mut [T]>, band: usize, tiles: usize) -> Vec<Option<&mut [T]>> {
        match buf {
            Some(b) => b.chunks_mut(band).map(Some).collect(),
            None => (0..tiles).map(|_| None).collect(),
        }
    }
    let band = TILE_ROWS * width;
    let mut d = split(depth, band, tiles).into_iter();
    let mut l = split(labels, band, tiles).into_iter();
    let mut n = split(normals, band, tiles).into_iter();
    let mut c = split(colour, band, tiles).into_iter();
    (0..tiles)
        .map(|_| TileOut {
            depth: d.next().flatten(),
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
    let w = inp.view.width;
    let rows = (inp.view.height - y0).min(TILE_ROWS);
    let base = y0 * w;
    let keys = &inp.keys[base..base + rows * w];
    let ids = if inp.ids.is_empty() {
        &[][..]
    } else {
        &inp.ids[base..base + rows * w]
    };
    if let Some(depth) = out.depth.as_deref_mut() {
        for (d, &key) in depth.iter_mut().zip(keys) {
            *d = inp.view.depth_of_key(key);
        }
    }
    if let Some(labels) = out.labels.as_deref_mut() {
        for (l, &id) in labels.iter_mut().zip(ids) {
            *l = if id == 0 {
                BACKGROUND_LABEL
            } else {
                inp.instances[inp.tri_instance[id as usize - 1] as usize].label
            };
        }
    }
    if out.normals.is_none() && out.colour.is_none() {
        return;
    }
    let flat_background = match inp.background {
        Background::Colour(c) => Some(encode_rgb(*c)),
        Background::Texture(_) => None,
    };
    for r in 0..rows {
        let y = (y0 + r) as f32;
        for x in 0..w {
            let i = r * w + x;
            let id = ids[i];
            let xf = x as f32;
            if id == 0 {
                if let Some(normals) = out.normals.as_deref_mut() {
                    normals[i] = [0.0; 3];
                }
                if let Some(colour) = out.colour.as_deref_mut() {
                    colour[i] = flat_background
                        .unwrap_or_else(|| encode_rgb(background_colour(inp, xf, y)));
                }
                continue;
            }
            let tri = id as usize - 1;
            let normal = interpolated_normal(&inp.tri_shading[tri], xf, y);
            if let Some(normals) = out.normals.as_deref_mut() {
                normals[i] = normal;
            }
            if let Some(colour) = out.colour.as_deref_mut() {
                let point = inp.view.backproject(xf, y, inp.view.depth_of_key(keys[i]));
                let instance = &inp.instances[inp.tri_instance[tri] as usize];
                colour[i] = encode_rgb(shade_point(inp, instance, point, normal));
            }
        }
    }
}

/// Perspective-correct interpolation of the vertex normals at pixel (x, y), normalised.
#[inline]
fn interpolated_normal(t: &TriShading, x: f32, y: f32) -> [f32; 3] {
    let (dx, dy) = (x - t.origin[0], y - t.origin[1]);
    let l1 = t.grad[0][0] * dx + t.grad[0][1] * dy;
    let l2 = t.grad[1][0] * dx + t.grad[1][1] * dy;
    let w = [(1.0 - l1 - l2) * t.persp[0], l1 * t.persp[1], l2 * t.persp[2]];
    let n: [f32; 3] =
        std::array::from_fn(|k| w[0] * t.normals[0][k] + w[1] * t.normals[1][k] + w[2] * t.normals[2][k]);
    normalised(n)
}

#[inline]
fn normalised(v: [f32; 3]) -> [f32; 3] {
    let len2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if len2 > 0.0 {
        let inv = 1.0 / len2.sqrt();
        [v[0] * inv, v[1] * inv, v[2] * inv]
    } else {
        [0.0, 0.0, -1.0]
    }
}

/// Linear colour of a lit surface point (camera frame).
#[inline]
fn shade_point(inp: &ShadeInputs, inst: &InstanceShade, point: [f32; 3], n: [f32; 3]) -> [f32; 3] {
    let mut albedo = inst.albedo;
    if let Some(texture) = &inst.texture {
        let p_mesh = inst.mesh_from_camera.point(point);
        let n_mesh = inst.mesh_from_camera.vector(n);
        let t = texture.sample(p_mesh, n_mesh);
        albedo = std::array::from_fn(|k| albedo[k] * t[k]);
    }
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
        for k in 0..3 {
            irradiance[k] += light.radiance[k] * scale;
        }
    }
    std::array::from_fn(|k| albedo[k] * irradiance[k])
}

/// Background colour at pixel (x, y).
fn background_colour(inp: &ShadeInputs, x: f32, y: f32) -> [f32; 3] {
    match inp.background {
        Background::Colour(c) => *c,
        Background::Texture(texture) => {
            let d = normalised(inp.world_from_camera.vector(inp.view.ray(x, y)));
            match &inp.background_texture {
                Some(sampler) => sampler.sample(d, d),
                None => texture.sample(d, d),
            }
        }
    }
}
