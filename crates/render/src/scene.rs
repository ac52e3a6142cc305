//! What the renderer draws: mesh instances with a label and a surface, directional lights,
//! and the background.
//!
//! Colours are linear RGB in [0, 1] everywhere in this module; the rasteriser converts to 8-bit
//! sRGB only when it writes the colour image. A surface's colour at a point is its albedo times
//! its texture (when it has one), so a textured surface usually has albedo [1, 1, 1].
//!
//! Label convention (segmentation ids, `u16`): [`BACKGROUND_LABEL`] = 0, body link i has
//! `LINK_LABEL_BASE + i`, scene object k (occluders, distractors, the table) has
//! `OBJECT_LABEL_BASE + k`.

use crate::mesh::RenderMesh;
use crate::noise::{self, NoiseTable};
use kinematics::Pose;
use nalgebra::Vector3;
use std::sync::Arc;
use vision::Rgb8;

/// Segmentation id of pixels where nothing was hit.
pub const BACKGROUND_LABEL: u16 = 0;
/// Body link i is labelled `LINK_LABEL_BASE + i` (link order of the model).
pub const LINK_LABEL_BASE: u16 = 1;
/// Scene object k (occluder, distractor, table) is labelled `OBJECT_LABEL_BASE + k`.
pub const OBJECT_LABEL_BASE: u16 = 1000;

/// The label of body link `link_index`.
pub fn link_label(link_index: usize) -> u16 {
    LINK_LABEL_BASE.saturating_add(u16::try_from(link_index).unwrap_or(u16::MAX))
}

/// The label of scene object `object_index`.
pub fn object_label(object_index: usize) -> u16 {
    OBJECT_LABEL_BASE.saturating_add(u16::try_from(object_index).unwrap_or(u16::MAX))
}

/// The link index of a body label, `None` for the background and for scene objects.
pub fn link_of_label(label: u16) -> Option<usize> {
    (LINK_LABEL_BASE..OBJECT_LABEL_BASE)
        .contains(&label)
        .then(|| usize::from(label - LINK_LABEL_BASE))
}

/// A colour pattern over a 2-D texture coordinate (metres in the mesh frame).
#[derive(Clone, Debug, PartialEq)]
pub enum Pattern {
    /// Squares of side `cell_m` alternating between two colours.
    Checker {
        /// Side of one square (m).
        cell_m: f32,
        /// The two colours (linear RGB).
        colours: [[f32; 3]; 2],
    },
    /// Smooth value noise (sum of `octaves` octaves, each half the size and half the weight
    /// of the previous one; periodic over 16 coarse cells, see `noise`) blending two colours.
    ValueNoise {
        /// Size of the coarsest noise cell (m).
        scale_m: f32,
        /// Number of octaves (1 to 8 are useful).
        octaves: u32,
        /// Colours at noise 0 and 1 (linear RGB).
        colours: [[f32; 3]; 2],
        /// Seed of the lattice values.
        seed: u64,
    },
    /// Wood-like bands: stripes across the first texture coordinate, warped by value noise.
    Wood {
        /// Distance between two dark bands (m).
        band_m: f32,
        /// Size of the warping noise cell (m).
        warp_scale_m: f32,
        /// Warp amplitude, in bands.
        warp: f32,
        /// Light and dark wood colours (linear RGB).
        colours: [[f32; 3]; 2],
        /// Seed of the warping noise.
        seed: u64,
    },
    /// A picture tiled over the surface.
    Image(ImagePattern),
}

/// A picture used as a texture: linear-RGB texels and their size on the surface.
#[derive(Clone, Debug, PartialEq)]
pub struct ImagePattern {
    width: usize,
    height: usize,
    texels: Arc<[[f32; 3]]>,
    metres_per_texel: f32,
}

impl ImagePattern {
    /// Decodes an 8-bit sRGB image; each texel covers `metres_per_texel` on the surface and
    /// the picture repeats. `None` for an empty image or a non-positive texel size.
    pub fn from_rgb8(image: &Rgb8, metres_per_texel: f32) -> Option<Self> {
        let ok = image.width() > 0
            && image.height() > 0
            && metres_per_texel.is_finite()
            && metres_per_texel > 0.0;
        ok.then(|| Self {
            width: image.width(),
            height: image.height(),
            texels: image
                .as_slice()
                .iter()
                .map(|p| p.map(crate::colour::srgb8_to_linear))
                .collect::<Vec<_>>()
                .into(),
            metres_per_texel,
        })
    }

    fn sample(&self, s: f32, t: f32) -> [f32; 3] {
        let x = i64::from(floor_i32(s / self.metres_per_texel));
        let y = i64::from(floor_i32(t / self.metres_per_texel));
        let x = x.rem_euclid(self.width as i64) as usize;
        let y = y.rem_euclid(self.height as i64) as usize;
        self.texels[y * self.width + x]
    }
}

/// How mesh-frame points get their 2-D texture coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mapping {
    /// Project along a mesh-frame axis (0 = x, 1 = y, 2 = z): the coordinate is the point's
    /// two other components, in cyclic order.
    Planar {
        /// The projection axis (0, 1 or 2; larger values are read as 2).
        axis: u8,
    },
    /// Project along the mesh-frame axis closest to the surface normal (box / triplanar
    /// projection without blending).
    Box,
}

/// A procedural or image texture and its projection onto the surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// The colour pattern.
    pub pattern: Pattern,
    /// How mesh-frame points map to pattern coordinates.
    pub mapping: Mapping,
}

impl Texture {
    /// A checkerboard with cells of `cell_m`, box-projected.
    pub fn checker(cell_m: f32, colours: [[f32; 3]; 2]) -> Self {
        Self {
            pattern: Pattern::Checker { cell_m, colours },
            mapping: Mapping::Box,
        }
    }

    /// Four-octave value noise of coarsest cell `scale_m`, box-projected.
    pub fn noise(scale_m: f32, colours: [[f32; 3]; 2], seed: u64) -> Self {
        Self {
            pattern: Pattern::ValueNoise {
                scale_m,
                octaves: 4,
                colours,
                seed,
            },
            mapping: Mapping::Box,
        }
    }

    /// A light wood-like grain with bands `band_m` apart, box-projected.
    pub fn wood(band_m: f32, seed: u64) -> Self {
        Self {
            pattern: Pattern::Wood {
                band_m,
                warp_scale_m: band_m * 4.0,
                warp: 0.6,
                colours: [[0.50, 0.30, 0.14], [0.28, 0.14, 0.05]],
                seed,
            },
            mapping: Mapping::Box,
        }
    }

    /// The texture's linear-RGB colour at mesh-frame point `p` with mesh-frame normal `n`.
    ///
    /// Prepares a [`TextureSampler`] on every call; to sample many points prepare one once.
    pub fn sample(&self, p: [f32; 3], n: [f32; 3]) -> [f32; 3] {
        TextureSampler::new(self).sample(p, n)
    }
}

/// A pattern with its reciprocal scales and noise table resolved, ready for the shading loop.
#[derive(Clone, Debug)]
enum Prepared {
    Checker {
        inv_cell: f32,
        colours: [[f32; 3]; 2],
    },
    Noise {
        inv_scale: f32,
        colours: [[f32; 3]; 2],
        table: Arc<NoiseTable>,
    },
    Wood {
        inv_band: f32,
        inv_warp_scale: f32,
        warp: f32,
        colours: [[f32; 3]; 2],
        table: Arc<NoiseTable>,
    },
    Image(ImagePattern),
}

/// Octaves of the noise that warps wood bands.
const WOOD_WARP_OCTAVES: u32 = 3;

/// A texture ready to be sampled many times (reciprocals and noise table resolved once).
#[derive(Clone, Debug)]
pub struct TextureSampler {
    mapping: Mapping,
    pattern: Prepared,
}

impl TextureSampler {
    /// Prepares `texture` for sampling.
    pub fn new(texture: &Texture) -> Self {
        let inv = |v: f32| if v != 0.0 { 1.0 / v } else { 0.0 };
        let pattern = match &texture.pattern {
            Pattern::Checker { cell_m, colours } => Prepared::Checker {
                inv_cell: inv(*cell_m),
                colours: *colours,
            },
            Pattern::ValueNoise {
                scale_m,
                octaves,
                colours,
                seed,
            } => Prepared::Noise {
                inv_scale: inv(*scale_m),
                colours: *colours,
                table: noise::table(*octaves, *seed),
            },
            Pattern::Wood {
                band_m,
                warp_scale_m,
                warp,
                colours,
                seed,
            } => Prepared::Wood {
                inv_band: inv(*band_m),
                inv_warp_scale: inv(*warp_scale_m),
                warp: *warp,
                colours: *colours,
                table: noise::table(WOOD_WARP_OCTAVES, *seed),
            },
            Pattern::Image(image) => Prepared::Image(image.clone()),
        };
        Self {
            mapping: texture.mapping,
            pattern,
        }
    }

    /// Same as [`Texture::sample`].
    #[inline]
    pub fn sample(&self, p: [f32; 3], n: [f32; 3]) -> [f32; 3] {
        let axis = match self.mapping {
            Mapping::Planar { axis } => usize::from(axis.min(2)),
            Mapping::Box => dominant_axis(n),
        };
        let (s, t) = match axis {
            0 => (p[1], p[2]),
            1 => (p[2], p[0]),
            _ => (p[0], p[1]),
        };
        match &self.pattern {
            Prepared::Checker { inv_cell, colours } => {
                let i = floor_i32(s * inv_cell).wrapping_add(floor_i32(t * inv_cell));
                colours[(i & 1) as usize]
            }
            Prepared::Noise {
                inv_scale,
                colours,
                table,
            } => mix(colours, table.sample(s * inv_scale, t * inv_scale)),
            Prepared::Wood {
                inv_band,
                inv_warp_scale,
                warp,
                colours,
                table,
            } => {
                let warped =
                    s * inv_band + warp * table.sample(s * inv_warp_scale, t * inv_warp_scale);
                let phase = warped - floor_i32(warped) as f32;
                // Narrow dark late-wood band (rising over 0.65..0.9, falling over 0.9..1),
                // wide light early wood.
                let rise = smooth01((phase - 0.65) * 4.0);
                let fall = smooth01((phase - 0.9) * 10.0);
                mix(colours, rise * (1.0 - fall))
            }
            Prepared::Image(image) => image.sample(s, t),
        }
    }
}

fn dominant_axis(n: [f32; 3]) -> usize {
    let a = n.map(f32::abs);
    if a[0] >= a[1] && a[0] >= a[2] {
        0
    } else if a[1] >= a[2] {
        1
    } else {
        2
    }
}

fn mix(colours: &[[f32; 3]; 2], t: f32) -> [f32; 3] {
    let t = t.clamp(0.0, 1.0);
    std::array::from_fn(|k| colours[0][k] + (colours[1][k] - colours[0][k]) * t)
}

/// The smoothstep polynomial of `t` clamped to [0, 1].
#[inline]
fn smooth01(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// `floor` as an integer, without a libm call (valid for |x| < 2^31).
#[inline]
pub(crate) fn floor_i32(x: f32) -> i32 {
    let i = x as i32;
    i - i32::from(x < i as f32)
}

/// How a surface reflects light: Lambertian albedo, optionally modulated by a texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Linear-RGB diffuse albedo in [0, 1].
    pub albedo: [f32; 3],
    /// Optional texture multiplied into the albedo, mapped in the mesh frame.
    pub texture: Option<Arc<Texture>>,
}

impl Surface {
    /// An untextured surface.
    pub fn plain(albedo: [f32; 3]) -> Self {
        Self {
            albedo,
            texture: None,
        }
    }

    /// A textured surface (albedo 1).
    pub fn textured(texture: Arc<Texture>) -> Self {
        Self {
            albedo: [1.0; 3],
            texture: Some(texture),
        }
    }
}

/// One mesh placed in the world with its segmentation label and surface.
#[derive(Clone, Debug)]
pub struct Instance {
    /// Segmentation id written where this instance is visible (see the label constants).
    pub label: u16,
    /// The mesh, in its own frame.
    pub mesh: Arc<RenderMesh>,
    /// Placement of the mesh frame in the world.
    pub world_from_mesh: Pose,
    /// Surface appearance.
    pub surface: Surface,
    /// Whether it casts shadows (a table usually receives only).
    pub casts_shadows: bool,
}

/// A light at infinity.
#[derive(Clone, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Direction the light travels (world frame; need not be unit length): a light shining
    /// straight down has (0, 0, -1) in a z-up world.
    pub direction_world: Vector3<f64>,
    /// Irradiance scale: a surface facing the light with albedo 1 gets `intensity * colour`.
    pub intensity: f32,
    /// Linear-RGB colour of the light.
    pub colour: [f32; 3],
    /// Whether this light casts shadows (shadow map) when the render options ask for them.
    pub shadows: bool,
}

/// The lights of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    /// Directional lights.
    pub lights: Vec<DirectionalLight>,
    /// Ambient term added to every lit surface (fraction of the albedo, white).
    pub ambient: f32,
}

impl Default for Lighting {
    /// One white shadow-casting light from above and slightly in front (z-up world), intensity
    /// 0.8, and ambient 0.2.
    fn default() -> Self {
        Self {
            lights: vec![DirectionalLight {
                direction_world: Vector3::new(0.3, 0.2, -1.0),
                intensity: 0.8,
                colour: [1.0; 3],
                shadows: true,
            }],
            ambient: 0.2,
        }
    }
}

/// What is seen where no instance is hit.
#[derive(Clone, Debug, PartialEq)]
pub enum Background {
    /// A flat linear-RGB colour.
    Colour([f32; 3]),
    /// A texture at infinity: sampled at the world direction of the pixel's ray (a unit
    /// vector, used as both the point and the normal of the texture's mapping; with
    /// [`Mapping::Box`] this is a sky box whose pattern coordinates are direction components).
    Texture(Arc<Texture>),
}

impl Default for Background {
    fn default() -> Self {
        Background::Colour([0.05, 0.05, 0.06])
    }
}

/// Everything the rasteriser draws in one frame.
#[derive(Clone, Debug, Default)]
pub struct SceneGeometry {
    /// Mesh instances.
    pub instances: Vec<Instance>,
    /// Background.
    pub background: Background,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_round_trip() {
        assert_eq!(link_label(0), 1);
        assert_eq!(link_of_label(link_label(17)), Some(17));
        assert_eq!(link_of_label(BACKGROUND_LABEL), None);
        assert_eq!(link_of_label(object_label(2)), None);
        assert_eq!(object_label(2), 1002);
    }

    #[test]
    fn checker_alternates_and_noise_stays_in_range() {
        let c = Texture::checker(0.1, [[0.0; 3], [1.0; 3]]);
        let up = [0.0, 0.0, 1.0];
        assert_eq!(c.sample([0.05, 0.05, 0.0], up), [0.0; 3]);
        assert_eq!(c.sample([0.15, 0.05, 0.0], up), [1.0; 3]);
        assert_eq!(c.sample([-0.05, 0.05, 0.0], up), [1.0; 3]);
        let n = Texture::noise(0.05, [[0.0; 3], [1.0; 3]], 3);
        let w = Texture::wood(0.01, 3);
        let mut distinct = std::collections::BTreeSet::new();
        for i in 0..200 {
            let p = [i as f32 * 0.0037, i as f32 * 0.0021, 0.0];
            let v = n.sample(p, up)[0];
            assert!((0.0..=1.0).contains(&v));
            distinct.insert((v * 1000.0) as i32);
            let wood = w.sample(p, up);
            assert!(wood.iter().all(|c| (0.0..=1.0).contains(c)));
        }
        assert!(distinct.len() > 50, "noise must vary: {}", distinct.len());
    }

    #[test]
    fn image_pattern_tiles() {
        let img = Rgb8::from_fn(2, 1, |x, _| if x == 0 { [0, 0, 0] } else { [255; 3] });
        let p = ImagePattern::from_rgb8(&img, 0.5).expect("valid image");
        assert_eq!(p.sample(0.1, 0.0), [0.0; 3]);
        assert_eq!(p.sample(0.6, 0.0), [1.0; 3]);
        assert_eq!(p.sample(1.1, 0.0), [0.0; 3]);
        assert!(ImagePattern::from_rgb8(&img, 0.0).is_none());
    }
}
