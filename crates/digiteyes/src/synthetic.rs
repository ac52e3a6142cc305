//! Synthetic observations for DigitEyes' tests, benchmark and examples, rendered with the
//! render crate (never with the scene crate: trackers must not depend on it).
//!
//! [`SyntheticRig`] renders a body model at a given state for a set of cameras into a
//! `track_api::Observation` exactly as a tracker receives it (grey image = Rec. 601 luma of
//! the sRGB colour image), optionally with additive colour noise and extra objects (a table,
//! an occluder). [`hand27_rig`] and [`mouse_rig`] are the two standard set-ups of section 6:
//! the whole hand seen by two cameras about 45 cm apart verging on it from 45 degrees above,
//! and the reduced hand on a table seen by one camera at about 45 degrees.
//!
//! The harness has its own scenario-driven rendering; this module exists so that the tracker
//! can be tested and timed on its own.

use kinematics::{Camera, CameraError, Intrinsics, Model, Projection, StateError};
use nalgebra::{Point3, Vector3};
use render::{
    Background, BodyMeshes, ColourSensor, Instance, Lighting, RenderOptions, Renderer,
    SceneGeometry, Surface, Tessellation, apply_colour, tessellate,
};
use std::sync::Arc;
use track_api::{Observation, TrackerInit, View};

/// A body, cameras, lights and background, ready to render observations.
pub struct SyntheticRig {
    /// The body model.
    pub model: Arc<Model>,
    /// The cameras.
    pub cameras: Vec<Arc<Camera>>,
    /// The lights.
    pub lighting: Lighting,
    /// What is seen behind the body.
    pub background: Background,
    /// Additional scene objects (table, occluders), placed in the world.
    pub objects: Vec<Instance>,
    /// Colour noise: (standard deviation in 8-bit levels, seed); `None` for perfect images.
    pub colour_noise: Option<(f32, u64)>,
    body: BodyMeshes,
    renderer: Renderer,
    instances: Vec<Instance>,
}

impl SyntheticRig {
    /// A rig with the render crate's default lighting and a dark grey background.
    pub fn new(model: Arc<Model>, cameras: Vec<Arc<Camera>>) -> Self {
        let body = BodyMeshes::new(&model, &Tessellation::default());
        let (w, h) = cameras.first().map_or((1, 1), |c| c.size());
        Self {
            model,
            cameras,
            lighting: Lighting::default(),
            background: Background::Colour([0.04, 0.045, 0.05]),
            objects: Vec::new(),
            colour_noise: None,
            body,
            renderer: Renderer::new(w as usize, h as usize),
            instances: Vec::new(),
        }
    }

    /// Renders frame `frame` of the body at raw state `q` in every camera.
    pub fn observe(
        &mut self,
        frame: usize,
        time_s: f64,
        q: &[f64],
    ) -> Result<Observation, StateError> {
        let poses = self.model.forward(q)?;
        self.instances.clear();
        self.body
            .instances(&self.model, &poses, &mut self.instances);
        self.instances.extend(self.objects.iter().cloned());
        let scene = SceneGeometry {
            instances: std::mem::take(&mut self.instances),
            background: self.background.clone(),
        };
        let options = RenderOptions {
            colour: true,
            shadows: true,
            normals: false,
            labels: false,
        };
        let mut views = Vec::with_capacity(self.cameras.len());
        for (k, camera) in self.cameras.iter().enumerate() {
            let rendered = self
                .renderer
                .render(camera, &scene, &self.lighting, &options);
            let mut colour = rendered.colour.clone();
            let depth = rendered.depth.clone();
            if let Some((sigma, seed)) = self.colour_noise {
                let mut rng =
                    seeded::Stream::new(seed, &format!("digiteyes/synthetic/{frame}/{k}"));
                apply_colour(
                    &ColourSensor::Noisy { sigma, shot: 0.0 },
                    &mut colour,
                    &mut rng,
                );
            }
            views.push(View::new(
                Arc::clone(camera),
                Arc::new(depth),
                Arc::new(colour),
            ));
        }
        self.instances = scene.instances;
        Ok(Observation {
            frame,
            time_s,
            views,
            detections: None,
        })
    }

    /// The same rig with every camera's image resized to `width x height` (same field of
    /// view: focal lengths and principal point scaled with the width and height).
    pub fn with_resolution(mut self, width: u32, height: u32) -> Result<Self, CameraError> {
        self.cameras = self
            .cameras
            .iter()
            .map(|c| {
                let k = c.intrinsics();
                let (sx, sy) = (
                    width as f64 / k.width as f64,
                    height as f64 / k.height as f64,
                );
                let scaled = Intrinsics {
                    fx: k.fx * sx,
                    fy: k.fy * sy,
                    cx: (k.cx + 0.5) * sx - 0.5,
                    cy: (k.cy + 0.5) * sy - 0.5,
                    width,
                    height,
                };
                Camera::new(c.name(), scaled, c.projection(), *c.world_from_camera()).map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(self)
    }

    /// What the harness would hand the tracker: this rig's model and cameras and the start
    /// state `initial_state`.
    pub fn tracker_init(&self, initial_state: &[f64], frame_rate_hz: f64) -> TrackerInit {
        TrackerInit {
            model: Arc::clone(&self.model),
            cameras: self.cameras.clone(),
            initial_state: Some(initial_state.to_vec()),
            frame_rate_hz,
            seed: 0,
        }
    }
}

/// Intrinsics of a 640 x 480 camera: a 40 degree pinhole, or an orthographic camera with the
/// same scale at `distance_m` (DigitEyes' model).
pub fn intrinsics_640x480(projection: Projection, distance_m: f64) -> Intrinsics {
    let pinhole = Intrinsics::from_fov(640, 480, 40.0);
    match projection {
        Projection::Pinhole => pinhole,
        Projection::Orthographic => Intrinsics {
            fx: pinhole.fx / distance_m,
            fy: pinhole.fy / distance_m,
            ..pinhole
        },
    }
}

/// The whole-hand set-up (section 6.2): `hand27` with its palm at the world origin, back of the
/// hand up (+z), fingers along +x; two 640 x 480 cameras 45 cm apart in front of the finger
/// tips, verging on the fingers from about 43 degrees above the palm plane (so that flexion
/// moves the fingers across the image and they do not hide behind the palm).
pub fn hand27_rig(model: Arc<Model>, projection: Projection) -> Result<SyntheticRig, CameraError> {
    let target = Point3::new(0.07, 0.0, 0.0);
    let cameras = [-0.225, 0.225]
        .iter()
        .enumerate()
        .map(|(k, &y)| {
            let eye = Point3::new(0.40, y, 0.36);
            let distance = (target - eye).norm();
            Camera::look_at(
                format!("cam{k}"),
                intrinsics_640x480(projection, distance),
                projection,
                eye,
                target,
                Vector3::z(),
            )
            .map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SyntheticRig::new(model, cameras))
}

/// A relaxed `hand27` pose for [`hand27_rig`]: palm at the origin, unrotated, fingers spread
/// (positive abduction turns a finger towards the thumb) and slightly flexed, thumb out to
/// the side.
pub fn hand27_start(model: &Model) -> Vec<f64> {
    let layout = model.layout();
    let mut q = layout.neutral();
    let deg = f64::to_radians;
    for (name, value) in [
        ("index_abd", deg(10.0)),
        ("middle_abd", deg(3.0)),
        ("ring_abd", deg(-6.0)),
        ("little_abd", deg(-15.0)),
        ("index_mcp", deg(12.0)),
        ("middle_mcp", deg(10.0)),
        ("ring_mcp", deg(12.0)),
        ("little_mcp", deg(15.0)),
        ("index_pip", deg(15.0)),
        ("middle_pip", deg(12.0)),
        ("ring_pip", deg(15.0)),
        ("little_pip", deg(18.0)),
        ("index_dip", deg(8.0)),
        ("middle_dip", deg(8.0)),
        ("ring_dip", deg(10.0)),
        ("little_dip", deg(10.0)),
        ("thumb_cmc_abd", deg(15.0)),
        ("thumb_cmc_flex", deg(10.0)),
        ("thumb_mcp_flex", deg(10.0)),
        ("thumb_ip", deg(10.0)),
    ] {
        if let Some(i) = layout.index_of(name) {
            q[i] = value;
        }
    }
    layout.project(&mut q);
    q
}

/// The 3D-mouse set-up (section 6.1): `mouse_hand` on a table (world z = 0, a light wooden
/// box under the hand) seen by one 640 x 480 camera in front of and to the side of the hand at
/// about 45 degrees.
pub fn mouse_rig(model: Arc<Model>, projection: Projection) -> Result<SyntheticRig, CameraError> {
    let target = Point3::new(0.06, 0.0, 0.02);
    let eye = Point3::new(0.38, -0.22, 0.36);
    let distance = (target - eye).norm();
    let camera = Camera::look_at(
        "table",
        intrinsics_640x480(projection, distance),
        projection,
        eye,
        target,
        Vector3::z(),
    )?;
    let mut rig = SyntheticRig::new(model, vec![Arc::new(camera)]);
    let table = kinematics::ShapeKind::Box {
        half_extents: Vector3::new(0.6, 0.6, 0.01),
    };
    rig.objects.push(Instance {
        label: render::scene::object_label(0),
        mesh: Arc::new(tessellate(&table, &Tessellation::default())),
        world_from_mesh: kinematics::pose::translation(Vector3::new(0.0, 0.0, -0.01)),
        surface: Surface::plain([0.08, 0.07, 0.06]),
        casts_shadows: false,
    });
    Ok(rig)
}
