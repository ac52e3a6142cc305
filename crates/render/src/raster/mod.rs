//! The tiled z-buffer rasteriser: z-depth, colour with cast shadows, segmentation labels and
//! camera-frame normals of a [`SceneGeometry`] seen by a `kinematics::Camera`.
//!
//! Pipeline per frame: triangle setup (bounding-sphere frustum culling per instance, near and
//! guard-band clipping, back-face culling, 1/256-pixel snapping), binning into tiles of 16
//! rows of the target (the whole image, or for `render_depth_labels_cropped` the window that
//! holds the triangles), a parallel z-buffer pass that stores a perspective-correct depth key and the
//! winning triangle per pixel, then a parallel deferred resolve pass. Shadows come from one
//! orthographic shadow map per shadow-casting light, rendered with the same kernel.
//!
//! A [`Renderer`] keeps two caches for still cameras, neither of which changes a single output
//! bit: the background at infinity (recomputed when the camera turns or its intrinsics change)
//! and the textured albedo of instances that keep still relative to the camera (see
//! `albedo_cache`). Speed on the reference KUKA scene is measured by `benches/render.rs`.
//!
//! Conventions: pixel centres sit at integer coordinates (as in `kinematics::camera`), depth is
//! the camera-frame z of the surface in metres (not the ray length) and 0 where nothing is hit,
//! normals are unit camera-frame vectors (zero on the background), colour is 8-bit sRGB.
//! Output is bit-identical whatever the number of rayon threads.

mod albedo_cache;
mod kernel;
mod setup;
mod shade;
mod shadow;
mod view;

pub use setup::Cull;
pub use shadow::ShadowCaster;
pub use view::NEAR_M;

use crate::scene::{Instance, Lighting, SceneGeometry};
use kernel::Target;
use kinematics::Camera;
use setup::TriangleSet;
use shade::{BackgroundCache, BackgroundPixels, CameraLight, InstanceShade, ShadeInputs};
use shadow::ShadowMap;
use view::{Affine, View};
use vision::{DepthImage, LabelImage, NormalImage, Rgb8};

/// Which outputs [`Renderer::render`] produces (depth is always produced).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Shaded 8-bit sRGB colour.
    pub colour: bool,
    /// Cast shadows in the colour image (from lights with `shadows: true`).
    pub shadows: bool,
    /// Camera-frame unit normals.
    pub normals: bool,
    /// Segmentation labels.
    pub labels: bool,
}

impl RenderOptions {
    /// Every output, with shadows.
    pub const ALL: Self = Self {
        colour: true,
        shadows: true,
        normals: true,
        labels: true,
    };
    /// Depth only.
    pub const DEPTH: Self = Self {
        colour: false,
        shadows: false,
        normals: false,
        labels: false,
    };
}

impl Default for RenderOptions {
    /// Every output, with shadows.
    fn default() -> Self {
        Self::ALL
    }
}

/// The images of one rendered frame. Outputs that were not requested keep whatever they held
/// (empty images until first requested).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// z-depth (m), 0 where nothing is hit.
    pub depth: DepthImage,
    /// 8-bit sRGB colour.
    pub colour: Rgb8,
    /// Segmentation labels (see `scene` for the convention).
    pub labels: LabelImage,
    /// Unit camera-frame normals, zero on the background.
    pub normals: NormalImage,
}

impl Frame {
    fn empty() -> Self {
        Self {
            depth: DepthImage::new(0, 0, 0.0),
            colour: Rgb8::new(0, 0, [0; 3]),
            labels: LabelImage::new(0, 0, 0),
            normals: NormalImage::new(0, 0, [0.0; 3]),
        }
    }
}

/// Default side of a shadow map (texels).
pub const DEFAULT_SHADOW_MAP_SIZE: usize = 512;

/// A rasteriser with reusable buffers. Create one per thread (or per camera) and keep it: a
/// frame then allocates nothing once the buffers have grown.
pub struct Renderer {
    frame: Frame,
    target: Target,
    triangles: TriangleSet,
    shadow_target: Target,
    shadow_triangles: TriangleSet,
    shadow_maps: Vec<ShadowMap>,
    instance_shades: Vec<InstanceShade>,
    /// Label of every triangle id of the last frame (entry 0: the background).
    label_of_id: Vec<u16>,
    background: BackgroundCache,
    albedo_cache: albedo_cache::AlbedoCache,
    shadow_map_size: usize,
}

impl Renderer {
    /// A renderer whose buffers start at `width x height` (they follow the camera's size).
    pub fn new(width: usize, height: usize) -> Self {
        let mut frame = Frame::empty();
        frame.depth.reset(width, height, 0.0);
        Self {
            frame,
            target: Target::default(),
            triangles: TriangleSet::default(),
            shadow_target: Target::default(),
            shadow_triangles: TriangleSet::default(),
            shadow_maps: Vec::new(),
            instance_shades: Vec::new(),
            label_of_id: Vec::new(),
            background: BackgroundCache::default(),
            albedo_cache: albedo_cache::AlbedoCache::default(),
            shadow_map_size: DEFAULT_SHADOW_MAP_SIZE,
        }
    }

    /// Sets the side (texels, at least 16) of the square shadow maps.
    pub fn set_shadow_map_size(&mut self, texels: usize) {
        self.shadow_map_size = texels.max(16);
    }

    /// The last frame.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// Renders the requested outputs of `scene` under `lighting`.
    pub fn render(
        &mut self,
        camera: &Camera,
        scene: &SceneGeometry,
        lighting: &Lighting,
        options: &RenderOptions,
    ) -> &Frame {
        let view = View::of_camera(camera);
        let shading = options.colour || options.normals;
        self.triangles
            .build(&view, &scene.instances, |_| true, Cull::Back, shading);
        self.target
            .draw(view.width, view.height, &self.triangles.tris, true);
        let lights = if options.colour {
            self.prepare_lights(&view, &scene.instances, lighting, options.shadows)
        } else {
            Vec::new()
        };
        let mesh_from_camera: Vec<Affine> = scene
            .instances
            .iter()
            .map(|inst| {
                Affine::of_pose(
                    &(inst.world_from_mesh.inverse() * view.camera_from_world.inverse()),
                )
            })
            .collect();
        let cache_slots = if options.colour {
            self.albedo_cache
                .assign(&view, &scene.instances, &mesh_from_camera)
        } else {
            vec![None; scene.instances.len()]
        };
        self.instance_shades.clear();
        self.instance_shades.extend(
            scene
                .instances
                .iter()
                .zip(mesh_from_camera)
                .zip(cache_slots)
                .map(|((inst, mesh_from_camera), cache)| InstanceShade {
                    albedo: inst.surface.albedo,
                    texture: inst
                        .surface
                        .texture
                        .as_deref()
                        .map(crate::scene::TextureSampler::new),
                    cache,
                    mesh_from_camera,
                }),
        );
        if options.labels {
            labels_of_ids(
                &mut self.label_of_id,
                &self.triangles.instance,
                &scene.instances,
            );
        }
        let (w, h) = (view.width, view.height);
        let frame = &mut self.frame;
        // The resolve pass writes every pixel of the requested outputs: no clearing needed.
        frame.depth.resize(w, h, 0.0);
        if options.labels {
            frame.labels.resize(w, h, 0);
        }
        if options.normals {
            frame.normals.resize(w, h, [0.0; 3]);
        }
        if options.colour {
            frame.colour.resize(w, h, [0; 3]);
        }
        let inputs = ShadeInputs {
            view: &view,
            size: (w, h),
            keys: &self.target.keys,
            ids: &self.target.ids,
            tri_shading: &self.triangles.shading,
            tri_instance: &self.triangles.instance,
            label_of_id: &self.label_of_id,
            instances: &self.instance_shades,
            lights: &lights,
            shadow_maps: &self.shadow_maps,
            ambient: lighting.ambient,
            background: if options.colour {
                shade::background_pixels(&mut self.background, &view, &scene.background)
            } else {
                BackgroundPixels::Flat([0; 3])
            },
        };
        let tiles = shade::tiles_of(
            w,
            frame.depth.as_mut_slice(),
            options.labels.then(|| frame.labels.as_mut_slice()),
            options.normals.then(|| frame.normals.as_mut_slice()),
            options.colour.then(|| frame.colour.as_mut_slice()),
            self.albedo_cache
                .tiles(w * kernel::TILE_ROWS, h.div_ceil(kernel::TILE_ROWS)),
            h.div_ceil(kernel::TILE_ROWS),
        );
        shade::resolve(&inputs, tiles);
        &self.frame
    }

    /// Bounds `[x0, y0, x1, y1]` (inclusive pixels) of everything the last render drew:
    /// the non-background pixels of its depth and labels, found while rasterising (no scan of
    /// the image). `None` when nothing was drawn.
    pub fn drawn_bounds(&self) -> Option<[usize; 4]> {
        self.target.covered
    }

    /// The fast hypothesis path: z-depth of `instances` only (no ids, no shading).
    pub fn render_depth(&mut self, camera: &Camera, instances: &[Instance]) -> &DepthImage {
        self.depth_and_maybe_labels(camera, instances, false, false);
        &self.frame.depth
    }

    /// z-depth and segmentation labels of `instances`.
    pub fn render_depth_labels(
        &mut self,
        camera: &Camera,
        instances: &[Instance],
    ) -> (&DepthImage, &LabelImage) {
        self.depth_and_maybe_labels(camera, instances, true, false);
        (&self.frame.depth, &self.frame.labels)
    }

    /// z-depth and labels of `instances` in the smallest window of the image that holds the
    /// pixel bounds of every triangle (after clipping): the image pixel of the buffers'
    /// (0, 0) comes first. Inside the window every pixel is what [`Self::render_depth_labels`]
    /// gives it (the triangles keep their image coordinates; tested); outside it nothing is
    /// drawn. For a tracker that renders its own model, much smaller than the image, many
    /// times per frame. Nothing drawn: a 1 x 1 background window at (0, 0).
    pub fn render_depth_labels_cropped(
        &mut self,
        camera: &Camera,
        instances: &[Instance],
    ) -> ([usize; 2], &DepthImage, &LabelImage) {
        self.depth_and_maybe_labels(camera, instances, true, true);
        (self.target.origin, &self.frame.depth, &self.frame.labels)
    }

    fn depth_and_maybe_labels(
        &mut self,
        camera: &Camera,
        instances: &[Instance],
        labels: bool,
        cropped: bool,
    ) {
        let view = View::of_camera(camera);
        self.triangles
            .build(&view, instances, |_| true, Cull::Back, false);
        let window = if cropped {
            triangle_bounds(&self.triangles.tris).unwrap_or([0, 0, 1, 1])
        } else {
            [0, 0, view.width, view.height]
        };
        self.target
            .draw_window(window, &self.triangles.tris, labels);
        // No shading: labels come from the per-id table, nothing reads instance shades.
        self.instance_shades.clear();
        if labels {
            labels_of_ids(&mut self.label_of_id, &self.triangles.instance, instances);
        }
        let (w, h) = (window[2], window[3]);
        let frame = &mut self.frame;
        frame.depth.resize(w, h, 0.0);
        if labels {
            frame.labels.resize(w, h, 0);
        }
        let inputs = ShadeInputs {
            view: &view,
            size: (w, h),
            keys: &self.target.keys,
            ids: &self.target.ids,
            tri_shading: &[],
            tri_instance: &self.triangles.instance,
            label_of_id: &self.label_of_id,
            instances: &self.instance_shades,
            lights: &[],
            shadow_maps: &[],
            ambient: 0.0,
            background: BackgroundPixels::Flat([0; 3]),
        };
        let tiles = shade::tiles_of(
            w,
            frame.depth.as_mut_slice(),
            labels.then(|| frame.labels.as_mut_slice()),
            None,
            None,
            Vec::new(),
            h.div_ceil(kernel::TILE_ROWS),
        );
        shade::resolve(&inputs, tiles);
    }

    /// Camera-frame lights, rendering a shadow map for each shadow-casting light.
    fn prepare_lights(
        &mut self,
        view: &View,
        instances: &[Instance],
        lighting: &Lighting,
        shadows: bool,
    ) -> Vec<CameraLight> {
        self.shadow_maps.clear();
        let mut lights = Vec::with_capacity(lighting.lights.len());
        for light in &lighting.lights {
            let norm = light.direction_world.norm();
            if !(norm.is_finite() && norm > 0.0) {
                continue;
            }
            let travel = light.direction_world / norm;
            let towards = view.camera_from_world.rotation * -travel;
            let frame = (shadows && light.shadows)
                .then(|| shadow::fit_light_view(&travel, instances, self.shadow_map_size))
                .flatten();
            let shadow = frame.map(|frame| {
                self.shadow_maps.push(shadow::render_map(
                    &mut self.shadow_target,
                    &mut self.shadow_triangles,
                    &frame,
                    instances,
                    &view.camera_from_world,
                ));
                self.shadow_maps.len() - 1
            });
            lights.push(CameraLight {
                towards_light: [towards.x as f32, towards.y as f32, towards.z as f32],
                radiance: light.colour.map(|c| c * light.intensity),
                shadow,
            });
        }
        lights
    }
}

/// The window `[x0, y0, width, height]` holding every triangle's pixel bounds, if any.
fn triangle_bounds(tris: &[setup::ScreenTri]) -> Option<[usize; 4]> {
    let first = tris.first()?;
    let b = tris.iter().fold(
        [first.min_x, first.min_y, first.max_x, first.max_y],
        |b, t| {
            [
                b[0].min(t.min_x),
                b[1].min(t.min_y),
                b[2].max(t.max_x),
                b[3].max(t.max_y),
            ]
        },
    );
    let [x0, y0, x1, y1] = b.map(|v| v.max(0) as usize);
    Some([x0, y0, x1 - x0 + 1, y1 - y0 + 1])
}

/// Fills `label_of_id` with the label of every triangle id: entry 0 (no triangle) is the
/// background, entry k the label of triangle k - 1's instance.
fn labels_of_ids(label_of_id: &mut Vec<u16>, tri_instance: &[u32], instances: &[Instance]) {
    label_of_id.clear();
    label_of_id.push(crate::scene::BACKGROUND_LABEL);
    label_of_id.extend(tri_instance.iter().map(|&k| {
        instances
            .get(k as usize)
            .map_or(crate::scene::BACKGROUND_LABEL, |inst| inst.label)
    }));
}

#[cfg(test)]
mod tests {
    use super::kernel::Target;
    use super::setup::{Cull, TriangleSet};
    use super::view::View;
    use crate::mesh::RenderMesh;
    use crate::scene::{Instance, Surface};
    use kinematics::Pose;
    use proptest::prelude::*;
    use std::sync::Arc;

    /// An orthographic view in which camera point (x, y, z) lands on pixel (x, y).
    fn pixel_view(size: usize) -> View {
        View::new([1.0, 1.0, 0.0, 0.0], (size, size), true, Pose::identity())
    }

    fn flat_mesh(points: &[[f32; 2]], triangles: Vec<[u32; 3]>) -> Instance {
        let mesh = RenderMesh {
            positions: points.iter().map(|p| [p[0], p[1], 1.0]).collect(),
            normals: vec![[0.0, 0.0, -1.0]; points.len()],
            triangles,
        };
        Instance {
            label: 1,
            mesh: Arc::new(mesh),
            world_from_mesh: Pose::identity(),
            surface: Surface::plain([1.0; 3]),
            casts_shadows: false,
        }
    }

    /// How many of the given triangles cover each pixel (each drawn on its own).
    fn coverage(view: &View, points: &[[f32; 2]], triangles: &[[u32; 3]]) -> Vec<u32> {
        let mut count = vec![0u32; view.width * view.height];
        for t in triangles {
            let inst = flat_mesh(points, vec![*t]);
            let mut set = TriangleSet::default();
            set.build(
                view,
                std::slice::from_ref(&inst),
                |_| true,
                Cull::None,
                false,
            );
            let mut target = Target::default();
            target.draw(view.width, view.height, &set.tris, false);
            for (c, k) in count.iter_mut().zip(&target.keys) {
                *c += u32::from(k.is_finite());
            }
        }
        count
    }

    #[test]
    fn a_square_on_pixel_centres_covers_its_top_left_pixels_once() {
        let view = pixel_view(16);
        let square = [[2.0, 2.0], [10.0, 2.0], [10.0, 10.0], [2.0, 10.0]];
        for split in [[[0, 1, 2], [0, 2, 3]], [[0, 1, 3], [1, 2, 3]]] {
            let count = coverage(&view, &square, &split);
            for y in 0..16 {
                for x in 0..16 {
                    let inside = (2..10).contains(&x) && (2..10).contains(&y);
                    assert_eq!(count[y * 16 + x], u32::from(inside), "pixel ({x}, {y})");
                }
            }
        }
    }

    #[test]
    fn back_faces_are_culled() {
        let view = pixel_view(8);
        // Counter-clockwise seen from the camera (outward normal towards -z): front.
        let front = flat_mesh(&[[1.0, 1.0], [1.0, 6.0], [6.0, 1.0]], vec![[0, 1, 2]]);
        let back = flat_mesh(&[[1.0, 1.0], [1.0, 6.0], [6.0, 1.0]], vec![[0, 2, 1]]);
        let mut set = TriangleSet::default();
        set.build(&view, &[front], |_| true, Cull::Back, false);
        assert_eq!(set.tris.len(), 1);
        set.build(&view, &[back], |_| true, Cull::Back, false);
        assert_eq!(set.tris.len(), 0);
    }

    proptest! {
        /// Both diagonal splits of a convex quad cover the same pixels, each exactly once:
        /// shared edges are neither doubled nor cracked (top-left rule on snapped vertices).
        #[test]
        fn shared_edges_are_watertight(
            cx in 8.0f32..24.0, cy in 8.0f32..24.0,
            radii in proptest::array::uniform4(3.0f32..8.0),
            turn in 0.0f32..1.57,
            snap in proptest::bool::ANY,
        ) {
            let view = pixel_view(32);
            let mut quad: Vec<[f32; 2]> = (0..4)
                .map(|k| {
                    let a = turn + k as f32 * std::f32::consts::FRAC_PI_2;
                    [cx + radii[k] * a.cos(), cy + radii[k] * a.sin()]
                })
                .collect();
            if snap {
                // Vertices on pixel centres make ties on edges common.
                for p in &mut quad {
                    *p = p.map(f32::round);
                }
            }
            let a = coverage(&view, &quad, &[[0, 1, 2], [0, 2, 3]]);
            let b = coverage(&view, &quad, &[[0, 1, 3], [1, 2, 3]]);
            prop_assert!(a.iter().all(|&c| c <= 1) && b.iter().all(|&c| c <= 1));
            prop_assert_eq!(a, b);
        }

        /// The bounds the kernel reports are those of the pixels it covered, over tiles.
        #[test]
        fn drawn_bounds_are_the_bounds_of_the_covered_pixels(
            points in proptest::collection::vec(proptest::array::uniform2(-10.0f32..50.0), 3..9),
            size in 1usize..40,
        ) {
            let view = pixel_view(size);
            let triangles: Vec<[u32; 3]> =
                (2..points.len() as u32).map(|k| [0, k - 1, k]).collect();
            let inst = flat_mesh(&points, triangles);
            let mut set = TriangleSet::default();
            set.build(&view, std::slice::from_ref(&inst), |_| true, Cull::None, false);
            let mut target = Target::default();
            target.draw(view.width, view.height, &set.tris, true);
            let mut expected: Option<[usize; 4]> = None;
            for (i, k) in target.keys.iter().enumerate() {
                if k.is_finite() {
                    let (x, y) = (i % size, i / size);
                    let b = expected.get_or_insert([x, y, x, y]);
                    *b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
                }
            }
            prop_assert_eq!(target.covered, expected);
        }
    }
}
