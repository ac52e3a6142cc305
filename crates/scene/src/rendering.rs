//! Rendering a scenario: the renderer's scene geometry at any frame, and the whole sequence
//! as observed images plus per-camera ground truth, in memory.
//!
//! For every frame and camera, [`render_sequence`]:
//! 1. renders the full scene (body, objects, table, floor) with colour, shadows, labels and
//!    normals;
//! 2. renders the body alone (depth and labels) for the *unoccluded* pixel counts, so that a
//!    link's occlusion ratio counts only what scene objects hide (self-occlusion stays);
//! 3. projects the keypoints and tests them against the full scene's perfect depth;
//! 4. applies the camera's sensor models with noise streams named
//!    `scene/<scenario>/<camera>/<frame>/depth` and `.../colour` under the scenario's seed.
//!
//! Work items (frame, camera) run in parallel on rayon; each result depends only on its own
//! inputs and named streams, and the renderer is bit-identical at any thread count, so the
//! output is the same bytes whatever [`RenderSettings::threads`] says.
//!
//! The rendered depth and colour are what a tracker may see; the labels and everything in
//! [`RenderedSequence::truth`] are ground truth, for the scorer and the dataset writer only.

use crate::error::DatasetError;
use crate::scenario::{Scenario, SurfaceSpec, TextureKind};
use crate::truth::{CameraTruth, FrameTruth, KeypointTruth, PixelCounts, SceneSequence};
use kinematics::{Material, Model, Pose, ShapeKind};
use nalgebra::{Translation3, Vector3};
use rayon::prelude::*;
use render::mesh::{RenderMesh, Tessellation, tessellate};
use render::scene::{link_of_label, object_label};
use render::{
    Background, BodyMeshes, DepthSensor, DirectionalLight, Instance, Lighting, RenderOptions,
    Renderer, SceneGeometry, Surface, Texture,
};
use seeded::Stream;
use std::sync::Arc;
use vision::{DepthImage, LabelImage, NormalImage, Rgb8};

/// How to render a sequence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Worker threads (None: rayon's global pool). The output does not depend on it.
    pub threads: Option<usize>,
    /// Tessellation of curved shapes.
    pub tessellation: Tessellation,
    /// A keypoint is visible when the scene's depth at its pixel is not nearer than its own
    /// depth minus this (m).
    pub keypoint_tolerance_m: f64,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            threads: None,
            tessellation: Tessellation::default(),
            keypoint_tolerance_m: 0.01,
        }
    }
}

/// What one camera delivered in one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderedView {
    /// Observed z-depth (m, 0 = no return), after the depth sensor model.
    pub depth: Arc<DepthImage>,
    /// Observed 8-bit sRGB colour, after the colour sensor model.
    pub colour: Arc<Rgb8>,
    /// Ground-truth segmentation (link i: 1 + i, object k: 1000 + k; table and floor follow
    /// the objects). Not an observation: never hand it to a tracker.
    pub labels: Arc<LabelImage>,
}

/// The views of one frame, in camera order.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderedFrame {
    /// One view per camera.
    pub views: Vec<RenderedView>,
}

/// A rendered sequence: observations and complete ground truth.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderedSequence {
    /// Ground truth with one [`CameraTruth`] per camera in every frame.
    pub truth: SceneSequence,
    /// Images, frame by frame.
    pub frames: Vec<RenderedFrame>,
}

/// Label of the table: right after the scenario's objects.
pub fn table_label(scenario: &Scenario) -> u16 {
    object_label(scenario.objects().len())
}

/// Label of the floor: after the table.
pub fn floor_label(scenario: &Scenario) -> u16 {
    object_label(scenario.objects().len() + 1)
}

/// Meshes and surfaces of a scenario, tessellated once and shared by every frame.
#[derive(Clone, Debug)]
pub struct SceneAssets {
    model: Arc<Model>,
    body: BodyMeshes,
    objects: Vec<(Arc<RenderMesh>, Surface, bool)>,
    /// Static instances: table and floor.
    environment: Vec<Instance>,
    background: Background,
    lighting: Lighting,
}

impl SceneAssets {
    /// Tessellates the body, the objects, the table and the floor of `scenario`.
    pub fn new(scenario: &Scenario, tessellation: &Tessellation) -> Self {
        let model = Arc::clone(scenario.model());
        let body = BodyMeshes::new(&model, tessellation);
        let objects = scenario
            .objects()
            .iter()
            .map(|o| {
                (
                    Arc::new(tessellate(&o.shape, tessellation)),
                    surface(&o.surface, &format!("object/{}", o.name)),
                    o.casts_shadows,
                )
            })
            .collect();
        let mut environment = Vec::new();
        if let Some(table) = scenario.table() {
            let (world_from_box, half) = table.world_from_box();
            environment.push(box_instance(
                table_label(scenario),
                world_from_box,
                half,
                surface(&table.surface, "table"),
                tessellation,
            ));
        }
        if let Some(floor) = scenario.floor() {
            let thickness = 0.01;
            let world_from_box = Pose::from_parts(
                Translation3::new(0.0, 0.0, floor.z - thickness / 2.0),
                nalgebra::Rotation3::identity(),
            );
            let half = Vector3::new(floor.size / 2.0, floor.size / 2.0, thickness / 2.0);
            environment.push(box_instance(
                floor_label(scenario),
                world_from_box,
                half,
                surface(&floor.surface, "floor"),
                tessellation,
            ));
        }
        let bg = &scenario.background().surface;
        let background = match bg.texture {
            Some(_) => match surface(bg, "background").texture {
                Some(t) => Background::Texture(t),
                None => Background::Colour(linear(bg.colour_srgb)),
            },
            None => Background::Colour(linear(bg.colour_srgb)),
        };
        let lighting = Lighting {
            lights: scenario
                .lights()
                .iter()
                .map(|l| DirectionalLight {
                    direction_world: Vector3::from(l.direction_world),
                    intensity: l.intensity as f32,
                    colour: linear(l.colour_srgb),
                    shadows: l.shadows,
                })
                .collect(),
            ambient: scenario.ambient().intensity as f32,
        };
        Self {
            model,
            body,
            objects,
            environment,
            background,
            lighting,
        }
    }

    /// The lights.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// The body's instances at one frame.
    pub fn body_instances(&self, truth: &FrameTruth, out: &mut Vec<Instance>) {
        for s in self.body.shapes() {
            if let Some(world_from_link) = truth.world_from_link.get(s.link) {
                out.push(Instance {
                    label: render::scene::link_label(s.link),
                    mesh: Arc::clone(&s.mesh),
                    world_from_mesh: world_from_link * s.link_from_mesh,
                    surface: Surface::plain(s.albedo),
                    casts_shadows: true,
                });
            }
        }
    }

    /// The full scene at one frame: body, objects, table and floor.
    pub fn geometry(&self, truth: &FrameTruth) -> SceneGeometry {
        let mut instances = Vec::with_capacity(
            self.body.shapes().len() + self.objects.len() + self.environment.len(),
        );
        self.body_instances(truth, &mut instances);
        for (k, ((mesh, surface, shadows), world_from_object)) in self
            .objects
            .iter()
            .zip(&truth.world_from_object)
            .enumerate()
        {
            instances.push(Instance {
                label: object_label(k),
                mesh: Arc::clone(mesh),
                world_from_mesh: *world_from_object,
                surface: surface.clone(),
                casts_shadows: *shadows,
            });
        }
        instances.extend(self.environment.iter().cloned());
        SceneGeometry {
            instances,
            background: self.background.clone(),
        }
    }

    /// The model the body meshes belong to.
    pub fn model(&self) -> &Model {
        &self.model
    }
}

fn box_instance(
    label: u16,
    world_from_box: Pose,
    half: Vector3<f64>,
    surface: Surface,
    tessellation: &Tessellation,
) -> Instance {
    Instance {
        label,
        mesh: Arc::new(tessellate(
            &ShapeKind::Box { half_extents: half },
            tessellation,
        )),
        world_from_mesh: world_from_box,
        surface,
        casts_shadows: false,
    }
}

/// sRGB (0..1) to the renderer's linear RGB.
fn linear(srgb: [f64; 3]) -> [f32; 3] {
    Material::from_srgb("", srgb).albedo
}

/// The renderer's surface for a scenario surface; pattern seeds are named after the surface
/// so that appearance does not change with the noise seed.
fn surface(spec: &SurfaceSpec, name: &str) -> Surface {
    let albedo = linear(spec.colour_srgb);
    let Some(t) = spec.texture else {
        return Surface::plain(albedo);
    };
    let seed = Stream::new(0, &format!("texture/{name}")).next_u64();
    let cell = t.cell_m as f32;
    let colours = t
        .colours_srgb
        .map(|[a, b]| [linear(a), linear(b)])
        .unwrap_or([[1.0; 3]; 2]);
    let texture = match t.kind {
        TextureKind::Checker => Texture::checker(cell, colours),
        TextureKind::Noise => Texture::noise(cell, colours, seed),
        TextureKind::Wood => Texture::wood(cell, seed),
    };
    Surface {
        albedo,
        texture: Some(Arc::new(texture)),
    }
}

/// The name of the noise stream of one image.
pub fn noise_stream_name(scenario: &str, camera: &str, frame: usize, image: &str) -> String {
    format!("scene/{scenario}/{camera}/{frame}/{image}")
}

/// Renders every frame of `scenario` from every camera (see the module docs).
pub fn render_sequence(
    scenario: &Scenario,
    settings: &RenderSettings,
) -> Result<RenderedSequence, DatasetError> {
    render_sequence_with_progress(scenario, settings, &|_| {})
}

/// [`render_sequence`], calling `progress(done)` after each rendered frame-camera pair (from
/// worker threads, in no particular order).
pub fn render_sequence_with_progress(
    scenario: &Scenario,
    settings: &RenderSettings,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<RenderedSequence, DatasetError> {
    let renderer = SequenceRenderer::new(scenario.clone(), settings)?;
    let rendered = renderer.render(0..renderer.frames(), progress);
    let mut truth = (**scenario.sequence()).clone();
    let mut frames = Vec::with_capacity(rendered.len());
    truth.frames = rendered
        .into_iter()
        .map(|(images, frame_truth)| {
            frames.push(images);
            frame_truth
        })
        .collect();
    Ok(RenderedSequence { truth, frames })
}

/// Renders a scenario's frames on demand, a window at a time: the streaming form of
/// [`render_sequence`], for consumers that must not hold a whole sequence in memory (the
/// suite runner). The assets are tessellated once; each frame's images and truth are the
/// same bytes as [`render_sequence`] gives for that frame, whatever the windows (every noise
/// stream is named after its frame).
#[derive(Debug)]
pub struct SequenceRenderer {
    scenario: Scenario,
    settings: RenderSettings,
    assets: SceneAssets,
    pool: Option<rayon::ThreadPool>,
}

impl SequenceRenderer {
    /// A renderer of `scenario` (its pool of [`RenderSettings::threads`] built here).
    pub fn new(scenario: Scenario, settings: &RenderSettings) -> Result<Self, DatasetError> {
        let pool = settings
            .threads
            .map(|threads| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads.max(1))
                    .build()
                    .map_err(|e| DatasetError::Threads {
                        threads,
                        message: e.to_string(),
                    })
            })
            .transpose()?;
        Ok(Self {
            assets: SceneAssets::new(&scenario, &settings.tessellation),
            scenario,
            settings: *settings,
            pool,
        })
    }

    /// The scenario rendered.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Frames in the sequence.
    pub fn frames(&self) -> usize {
        self.scenario.sequence().frames.len()
    }

    /// The frames of `frames` (cut to the sequence), in order: each frame's images and its
    /// truth with one [`CameraTruth`] per camera, with the noise of the scenario's seed.
    /// `progress(done)` is called after each frame-camera pair.
    pub fn render(
        &self,
        frames: std::ops::Range<usize>,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Vec<(RenderedFrame, FrameTruth)> {
        let clean = self.render_clean(frames, progress);
        self.observe(&clean, self.scenario.seed())
    }

    /// The frames of `frames` (cut to the sequence) before the sensor models: what every seed
    /// of the scenario shares (the truth does not depend on the seed). Frame-camera pairs
    /// render in parallel; `progress(done)` is called after each.
    pub fn render_clean(
        &self,
        frames: std::ops::Range<usize>,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Vec<CleanFrame> {
        let frames = frames.start.min(self.frames())..frames.end.min(self.frames());
        let cameras = self.scenario.cameras().len();
        let items: Vec<(usize, usize)> = frames
            .clone()
            .flat_map(|f| (0..cameras).map(move |c| (f, c)))
            .collect();
        let done = std::sync::atomic::AtomicUsize::new(0);
        let sequence = self.scenario.sequence();
        let render = || {
            items
                .par_iter()
                .map_init(
                    || Renderer::new(1, 1),
                    |renderer, &(f, c)| {
                        let view = clean_view(
                            &self.scenario,
                            &self.assets,
                            &sequence.frames[f],
                            c,
                            renderer,
                            &self.settings,
                        );
                        progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                        view
                    },
                )
                .collect::<Vec<_>>()
        };
        let views = self.in_pool(render);
        let mut views = views.into_iter();
        frames
            .map(|frame| CleanFrame {
                frame,
                views: views.by_ref().take(cameras).collect(),
            })
            .collect()
    }

    /// Clean frames through the cameras' sensor models with the noise streams of `seed`:
    /// each frame's images and its truth with one [`CameraTruth`] per camera. The same bytes
    /// as [`SequenceRenderer::render`] of the scenario at `seed`.
    pub fn observe(&self, clean: &[CleanFrame], seed: u64) -> Vec<(RenderedFrame, FrameTruth)> {
        let sequence = self.scenario.sequence();
        let observe_frame = |c: &CleanFrame| {
            let views = c
                .views
                .par_iter()
                .enumerate()
                .map(|(k, v)| observe_view(&self.scenario, v, c.frame, k, seed))
                .collect();
            let mut truth = sequence.frames[c.frame].clone();
            truth.cameras = c.views.iter().map(|v| v.truth.clone()).collect();
            (RenderedFrame { views }, truth)
        };
        self.in_pool(|| clean.par_iter().map(observe_frame).collect())
    }

    /// Runs `work` on the renderer's pool, if it has one.
    fn in_pool<T: Send>(&self, work: impl FnOnce() -> T + Send) -> T {
        match &self.pool {
            None => work(),
            Some(pool) => pool.install(work),
        }
    }
}

/// One camera's view of one frame before the sensor models: the same for every seed.
#[derive(Clone, Debug)]
pub struct CleanView {
    /// Perfect z-depth (m, 0 = nothing).
    depth: DepthImage,
    /// Noise-free colour.
    colour: Rgb8,
    /// Surface normals, for a depth sensor that reads them (a perfect one does not).
    normals: Option<NormalImage>,
    /// Ground-truth segmentation.
    labels: Arc<LabelImage>,
    /// The camera's truth (keypoints, pixel counts).
    truth: CameraTruth,
}

/// One frame from every camera before the sensor models: what the seeds of a scenario share.
#[derive(Clone, Debug)]
pub struct CleanFrame {
    frame: usize,
    views: Vec<CleanView>,
}

/// Renders one view without sensor noise (seed-independent).
fn clean_view(
    scenario: &Scenario,
    assets: &SceneAssets,
    truth: &FrameTruth,
    camera_index: usize,
    renderer: &mut Renderer,
    settings: &RenderSettings,
) -> CleanView {
    let spec = &scenario.cameras()[camera_index];
    let camera = &spec.camera;
    let geometry = assets.geometry(truth);
    let options = RenderOptions {
        colour: true,
        shadows: true,
        normals: true,
        labels: true,
    };
    let frame = renderer.render(camera, &geometry, assets.lighting(), &options);
    let depth = frame.depth.clone();
    let colour = frame.colour.clone();
    let normals = (!matches!(spec.depth, DepthSensor::Perfect)).then(|| frame.normals.clone());
    let labels = frame.labels.clone();
    let keypoints = keypoint_truth(
        scenario.model(),
        truth,
        camera,
        &depth,
        settings.keypoint_tolerance_m,
    );
    let mut body_instances = Vec::new();
    assets.body_instances(truth, &mut body_instances);
    let (_, body_labels) = renderer.render_depth_labels(camera, &body_instances);
    let camera_truth = pixel_truth(scenario, &labels, body_labels, keypoints);
    CleanView {
        depth,
        colour,
        normals,
        labels: Arc::new(labels),
        truth: camera_truth,
    }
}

/// A clean view through camera `camera_index`'s sensor models, with the noise streams of
/// `seed` for `frame`.
fn observe_view(
    scenario: &Scenario,
    clean: &CleanView,
    frame: usize,
    camera_index: usize,
    seed: u64,
) -> RenderedView {
    let spec = &scenario.cameras()[camera_index];
    let camera = &spec.camera;
    let stream = |image: &str| {
        Stream::new(
            seed,
            &noise_stream_name(scenario.name(), camera.name(), frame, image),
        )
    };
    let mut depth = clean.depth.clone();
    let mut colour = clean.colour.clone();
    // without normals the sensor is perfect and adds nothing
    if let Some(normals) = &clean.normals {
        render::apply_depth(
            &spec.depth,
            &mut depth,
            normals,
            camera,
            &mut stream("depth"),
        );
    }
    render::apply_colour(&spec.colour, &mut colour, &mut stream("colour"));
    RenderedView {
        depth: Arc::new(depth),
        colour: Arc::new(colour),
        labels: Arc::clone(&clean.labels),
    }
}

/// Projections and visibility of the keypoints against the full scene's perfect depth.
///
/// Many keypoints lie inside or on their link (joint centres on a finger's axis, tips on the
/// end face of a cylinder), so a plain depth test would hide them behind their own surface.
/// For each keypoint the ray towards the camera is marched (0.5 mm steps) through the shapes
/// of its link and of the links next to it until it leaves them, at z-depth `exit_m` nearer
/// than the keypoint. The keypoint is visible when it projects into the image and the scene's
/// depth at its pixel is not nearer than its own depth minus `exit_m` minus `tolerance_m`:
/// nothing but the material of its own joint hides it.
fn keypoint_truth(
    model: &Model,
    truth: &FrameTruth,
    camera: &kinematics::Camera,
    depth: &DepthImage,
    tolerance_m: f64,
) -> Vec<KeypointTruth> {
    let views = render::keypoint_views(camera, &truth.keypoints_world, depth, tolerance_m);
    views
        .into_iter()
        .zip(&truth.keypoints_world)
        .zip(model.keypoints())
        .map(|((k, p), keypoint)| {
            // `in_image` is `render::in_view`: in front of the camera for both projections.
            let visible = k.in_image && {
                let towards_camera = match camera.projection() {
                    kinematics::Projection::Pinhole => {
                        (camera.world_from_camera().translation.vector - p.coords).normalize()
                    }
                    kinematics::Projection::Orthographic => {
                        -(camera.world_from_camera().rotation * Vector3::z())
                    }
                };
                let exit_m =
                    own_material_depth(model, truth, keypoint.link.0, p, &towards_camera, camera);
                let (x, y) = (k.pixel[0].round() as i64, k.pixel[1].round() as i64);
                depth
                    .get(x, y)
                    .is_some_and(|&d| d <= 0.0 || f64::from(d) >= k.depth_m - exit_m - tolerance_m)
            };
            KeypointTruth {
                pixel: k.pixel,
                depth_m: k.depth_m,
                in_image: k.in_image,
                visible,
            }
        })
        .collect()
}

/// Step of the march through a keypoint's own material (m).
const MARCH_STEP_M: f64 = 5e-4;
/// Longest march (m).
const MARCH_MAX_M: f64 = 0.3;

/// The z-depth (camera frame) by which the ray from `p` towards the camera stays inside the
/// shapes of link `link` and its neighbours (parent and children, looking through links
/// without shapes).
fn own_material_depth(
    model: &Model,
    truth: &FrameTruth,
    link: usize,
    p: &nalgebra::Point3<f64>,
    towards_camera: &Vector3<f64>,
    camera: &kinematics::Camera,
) -> f64 {
    let shapes: Vec<(Pose, &ShapeKind)> = neighbourhood(model, link)
        .into_iter()
        .filter_map(|l| truth.world_from_link.get(l).map(|w| (l, w)))
        .flat_map(|(l, w)| {
            model.links()[l]
                .visuals
                .iter()
                .map(move |s| ((w * s.link_from_shape).inverse(), &s.kind))
        })
        .collect();
    let inside = |q: &nalgebra::Point3<f64>| {
        shapes
            .iter()
            .any(|(shape_from_world, kind)| kind.signed_distance(&(shape_from_world * q)) <= 0.0)
    };
    let mut t = 0.0;
    while t < MARCH_MAX_M && inside(&(p + towards_camera * (t + MARCH_STEP_M))) {
        t += MARCH_STEP_M;
    }
    let axis = camera.world_from_camera().rotation * Vector3::z();
    t * towards_camera.dot(&axis).abs()
}

/// `link`, the nearest ancestor with shapes, and the children (through shape-less links).
fn neighbourhood(model: &Model, link: usize) -> Vec<usize> {
    let links = model.links();
    let mut out = vec![link];
    let mut cur = link;
    while let Some(j) = links[cur].parent_joint {
        cur = model.joint(j).parent.0;
        out.push(cur);
        if !links[cur].visuals.is_empty() {
            break;
        }
    }
    let mut frontier = vec![link];
    while let Some(l) = frontier.pop() {
        for j in model.joints().iter().filter(|j| j.parent.0 == l) {
            let child = j.child.0;
            out.push(child);
            if links[child].visuals.is_empty() {
                frontier.push(child);
            }
        }
    }
    out
}

/// Per-link and per-object pixel counts from the full-scene and body-only label images.
fn pixel_truth(
    scenario: &Scenario,
    labels: &LabelImage,
    body_labels: &LabelImage,
    keypoints: Vec<KeypointTruth>,
) -> CameraTruth {
    let link_count = scenario.model().links().len();
    let objects = scenario.objects().len();
    let mut links = vec![PixelCounts::default(); link_count];
    let mut object_visible_px = vec![0u32; objects];
    for (label, v) in render::stats::visibility(labels, body_labels) {
        if let Some(l) = link_of_label(label).filter(|&l| l < link_count) {
            links[l] = PixelCounts {
                visible_px: v.visible,
                unoccluded_px: v.unoccluded,
            };
        } else if let Some(k) = (0..objects).find(|&k| object_label(k) == label) {
            object_visible_px[k] = v.visible;
        }
    }
    let body = links
        .iter()
        .fold(PixelCounts::default(), |acc, l| PixelCounts {
            visible_px: acc.visible_px + l.visible_px,
            unoccluded_px: acc.unoccluded_px + l.unoccluded_px,
        });
    CameraTruth {
        keypoints,
        links,
        body,
        object_visible_px,
    }
}
