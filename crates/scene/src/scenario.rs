//! A validated scenario: the body, its motion, objects, environment, lights and cameras.
//!
//! [`Scenario::load`] reads a file, validates every field (see the SCHEMA section of the crate
//! docs), simulates the ground truth ([`crate::simulate()`]) and checks that it is physically
//! plausible ([`crate::plausibility`]); only a scenario that passes all three is returned,
//! with its simulated [`SceneSequence`] kept for rendering.

use crate::error::ScenarioError;
use crate::motion::Motion;
use crate::schema::ObjectRole;
use crate::trajectory::{RotationTrack, ScalarTrack};
use crate::truth::SceneSequence;
use kinematics::{Camera, Model, Pose, ShapeKind};
use nalgebra::{Translation3, Vector3};
use render::{ColourSensor, DepthSensor};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Membership of a family of scenarios that vary one parameter.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Sweep {
    /// The family's name (shared by its members).
    pub name: String,
    /// The parameter that varies, with its unit (`occluder_radius_m`).
    pub parameter: String,
    /// This member's value.
    pub value: f64,
}

/// A procedural texture pattern (the renderer's `Pattern`s).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum TextureKind {
    /// Squares of side `cell_m` in two colours.
    Checker,
    /// Smooth value noise between two colours, coarsest cell `cell_m`.
    Noise,
    /// Wood-like grain with bands `cell_m` apart (fixed colours).
    Wood,
}

/// A texture on a surface, multiplied into its colour.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TextureSpec {
    /// Pattern.
    pub kind: TextureKind,
    /// The pattern's two colours (sRGB, 0..1); `None` for wood.
    pub colours_srgb: Option<[[f64; 3]; 2]>,
    /// Pattern scale (m).
    pub cell_m: f64,
}

/// How a surface looks: an sRGB albedo (white by default when textured) and a texture.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SurfaceSpec {
    /// Base colour (sRGB, 0..1).
    pub colour_srgb: [f64; 3],
    /// Pattern over the base colour.
    pub texture: Option<TextureSpec>,
}

/// A pose that follows waypoints in time.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseTrack {
    /// x, y, z of the object origin (world, m).
    pub position: [ScalarTrack; 3],
    /// The object's rotation (world).
    pub rotation: RotationTrack,
}

impl PoseTrack {
    /// world_from_object at time `t`.
    pub fn pose_at(&self, t: f64) -> Pose {
        let p = Vector3::new(
            self.position[0].value(t),
            self.position[1].value(t),
            self.position[2].value(t),
        );
        Pose::from_parts(
            Translation3::from(p),
            self.rotation.rotation(t).to_rotation_matrix(),
        )
    }
}

/// How an object moves.
#[derive(Clone, Debug, PartialEq)]
pub enum ObjectMotion {
    /// Never moves.
    Static(Pose),
    /// Follows waypoints (kinematic: it pushes dropped objects but nothing pushes it).
    Path(Box<PoseTrack>),
    /// Released at `initial` and simulated by rapier3d until it settles.
    Dropped {
        /// world_from_object at release.
        initial: Pose,
        /// Density (kg/m^3).
        density_kg_m3: f64,
        /// Coulomb friction coefficient.
        friction: f64,
        /// Restitution (bounciness, 0..1).
        restitution: f64,
    },
}

/// An occluder or distractor.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectSpec {
    /// Unique name.
    pub name: String,
    /// What it is for.
    pub role: ObjectRole,
    /// Geometry in the object frame (conventions of [`kinematics::shape`]).
    pub shape: ShapeKind,
    /// Appearance.
    pub surface: SurfaceSpec,
    /// Whether it casts shadows.
    pub casts_shadows: bool,
    /// Motion.
    pub motion: ObjectMotion,
}

/// The table: a box whose top face is at `top_z`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableSpec {
    /// Height of the top surface (world z, m).
    pub top_z: f64,
    /// Extent along world x and y (m).
    pub size: [f64; 2],
    /// Centre of the top face in x, y (m).
    pub centre: [f64; 2],
    /// Thickness (m).
    pub thickness: f64,
    /// Appearance.
    pub surface: SurfaceSpec,
}

impl TableSpec {
    /// The table's box: world_from_box (box centre) and half extents.
    pub fn world_from_box(&self) -> (Pose, Vector3<f64>) {
        let centre = Vector3::new(
            self.centre[0],
            self.centre[1],
            self.top_z - self.thickness / 2.0,
        );
        (
            Pose::from_parts(Translation3::from(centre), nalgebra::Rotation3::identity()),
            Vector3::new(self.size[0] / 2.0, self.size[1] / 2.0, self.thickness / 2.0),
        )
    }
}

/// The floor: an infinite plane for physics, drawn as a square of side `size` m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloorSpec {
    /// Height (world z, m).
    pub z: f64,
    /// Side of the drawn square (m).
    pub size: f64,
    /// Appearance.
    pub surface: SurfaceSpec,
}

/// What cameras see where nothing is hit (no depth return there): a colour, or a texture at
/// infinity sampled by the pixel's world direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BackgroundSpec {
    /// Colour and optional texture.
    pub surface: SurfaceSpec,
}

/// A directional light.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LightSpec {
    /// Direction the light travels (world, unit).
    pub direction_world: [f64; 3],
    /// Irradiance scale (1 = full white on a surface facing the light).
    pub intensity: f64,
    /// Colour (sRGB, 0..1).
    pub colour_srgb: [f64; 3],
    /// Whether it casts shadows.
    pub shadows: bool,
}

/// Ambient light (white).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct AmbientSpec {
    /// Fraction of the albedo every lit surface receives, 0..1.
    pub intensity: f64,
}

/// A camera with its sensor models.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraSpec {
    /// The calibrated camera.
    pub camera: Arc<Camera>,
    /// Depth sensor model.
    pub depth: DepthSensor,
    /// Colour sensor model.
    pub colour: ColourSensor,
}

/// Physics settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhysicsSpec {
    /// Gravity (world, m/s^2).
    pub gravity: [f64; 3],
    /// Physics steps per simulated second.
    pub steps_per_second: f64,
    /// Time simulated before frame 0 (s), so drops can have settled when recording starts.
    pub pre_roll_s: f64,
}

/// Plausibility-check settings.
#[derive(Clone, Debug, PartialEq)]
pub struct PlausibilitySpec {
    /// Penetration allowed between any two shapes (m).
    pub tolerance_m: f64,
    /// Pairs of names (links or objects) whose contact is intended and not checked.
    pub allowed_contacts: Vec<[String; 2]>,
}

/// A validated, simulated and plausibility-checked scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub(crate) name: String,
    pub(crate) description: String,
    pub(crate) path: PathBuf,
    pub(crate) frames: usize,
    pub(crate) frame_rate_hz: f64,
    pub(crate) seed: u64,
    pub(crate) sweep: Option<Sweep>,
    pub(crate) model: Arc<Model>,
    pub(crate) model_path: PathBuf,
    pub(crate) motion: Motion,
    pub(crate) objects: Vec<ObjectSpec>,
    pub(crate) table: Option<TableSpec>,
    pub(crate) floor: Option<FloorSpec>,
    pub(crate) background: BackgroundSpec,
    pub(crate) lights: Vec<LightSpec>,
    pub(crate) ambient: AmbientSpec,
    pub(crate) cameras: Vec<CameraSpec>,
    pub(crate) physics: PhysicsSpec,
    pub(crate) plausibility: PlausibilitySpec,
    pub(crate) targets: Option<crate::targets::TargetsSpec>,
    pub(crate) sequence: Arc<SceneSequence>,
}

impl Scenario {
    /// Reads, validates, simulates and checks a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(path, &text)
    }

    /// Validates, simulates and checks scenario text as if read from `path` (relative model
    /// and mesh paths resolve against `path`'s folder and the repository's `robots/`).
    pub fn from_toml(path: &Path, text: &str) -> Result<Scenario, ScenarioError> {
        let mut scenario = crate::validate::validate(path, text)?;
        scenario.resimulate()?;
        Ok(scenario)
    }

    /// The schema and range checks of scenario text (as if read from `path`) without
    /// simulating its motion: what an editor or a fuzzer needs, in milliseconds.
    pub fn check_toml(path: &Path, text: &str) -> Result<(), ScenarioError> {
        crate::validate::validate(path, text).map(drop)
    }

    /// Validates and simulates a scenario file *without* the plausibility check, returning the
    /// simulated sequence too: for authoring tools that show why a motion is refused. Use
    /// [`Scenario::load`] for anything that renders or scores.
    pub fn parse_unchecked(path: &Path) -> Result<(Scenario, SceneSequence), ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let scenario = crate::validate::validate(path, &text)?;
        let sequence = crate::simulate::simulate(&scenario)?;
        Ok((scenario, sequence))
    }

    /// The same scenario with another frame count (the motion is defined in time: fewer
    /// frames cut it short, more frames hold its end), simulated and checked again.
    pub fn with_frames(&self, frames: usize) -> Result<Scenario, ScenarioError> {
        if frames == 0 || frames > crate::validate::MAX_FRAMES {
            return Err(ScenarioError::Invalid {
                at: crate::error::Location::file(&self.path),
                field: "frames".into(),
                value: frames.to_string(),
                fix: format!("give 1 to {} frames", crate::validate::MAX_FRAMES),
            });
        }
        let mut s = self.clone();
        s.frames = frames;
        s.resimulate()?;
        Ok(s)
    }

    /// The same scenario under another name (a suite that runs one file twice, say at two
    /// image sizes, names each copy; noise streams and results follow the name).
    pub fn with_name(&self, name: &str) -> Scenario {
        let mut s = self.clone();
        s.name = name.to_string();
        let mut seq = (*s.sequence).clone();
        seq.scenario = name.to_string();
        s.sequence = Arc::new(seq);
        s
    }

    /// The same scenario seen by cameras of `width` x `height` pixels: every camera keeps its
    /// pose and field of view, its focal lengths and principal point scale with the image
    /// (a resolution sweep). Motion, physics and the plausibility check do not depend on the
    /// cameras (per-frame truth in pixels, such as target boxes, is made when a frame is
    /// rendered), so the simulated sequence is kept.
    pub fn with_resolution(&self, width: u32, height: u32) -> Result<Scenario, ScenarioError> {
        let mut s = self.clone();
        for spec in &mut s.cameras {
            let old = spec.camera.intrinsics();
            let (sx, sy) = (
                f64::from(width) / f64::from(old.width),
                f64::from(height) / f64::from(old.height),
            );
            let intrinsics = kinematics::Intrinsics {
                fx: old.fx * sx,
                fy: old.fy * sy,
                cx: old.cx * sx,
                cy: old.cy * sy,
                width,
                height,
            };
            let camera = kinematics::Camera::new(
                spec.camera.name(),
                intrinsics,
                spec.camera.projection(),
                *spec.camera.world_from_camera(),
            )
            .map_err(|e| ScenarioError::Invalid {
                at: crate::error::Location::file(&self.path),
                field: format!("camera `{}`.resolution", spec.camera.name()),
                value: format!("[{width}, {height}]"),
                fix: format!("give image sides of 1 to 16384 pixels ({e})"),
            })?;
            spec.camera = Arc::new(camera);
        }
        Ok(s)
    }

    /// The same scenario with another seed (sensor noise changes; motion and physics do not).
    pub fn with_seed(&self, seed: u64) -> Scenario {
        let mut s = self.clone();
        s.seed = seed;
        let mut seq = (*s.sequence).clone();
        seq.seed = seed;
        s.sequence = Arc::new(seq);
        s
    }

    fn resimulate(&mut self) -> Result<(), ScenarioError> {
        let sequence = crate::simulate::simulate(self)?;
        crate::plausibility::check(self, &sequence)?;
        self.sequence = Arc::new(sequence);
        Ok(())
    }

    /// The multi-target ground-truth definition (`[targets]`), where the scenario has one.
    pub fn targets(&self) -> Option<&crate::targets::TargetsSpec> {
        self.targets.as_ref()
    }

    /// Name (unique within the suite).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// One-line description.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// The file it was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Frame rate (Hz).
    pub fn frame_rate_hz(&self) -> f64 {
        self.frame_rate_hz
    }

    /// Time of frame `k` (s).
    pub fn time_of(&self, frame: usize) -> f64 {
        frame as f64 / self.frame_rate_hz
    }

    /// Seed of every random stream (sensor noise).
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Sweep membership, if any.
    pub fn sweep(&self) -> Option<&Sweep> {
        self.sweep.as_ref()
    }

    /// The body model, placed in the world (fixed and planar bases carry `body.base`).
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The model file.
    pub fn model_path(&self) -> &Path {
        &self.model_path
    }

    /// The ground-truth motion.
    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// Occluders and distractors (object k has segmentation label 1000 + k).
    pub fn objects(&self) -> &[ObjectSpec] {
        &self.objects
    }

    /// The table, if any.
    pub fn table(&self) -> Option<&TableSpec> {
        self.table.as_ref()
    }

    /// The floor, if any.
    pub fn floor(&self) -> Option<&FloorSpec> {
        self.floor.as_ref()
    }

    /// The background.
    pub fn background(&self) -> &BackgroundSpec {
        &self.background
    }

    /// Directional lights.
    pub fn lights(&self) -> &[LightSpec] {
        &self.lights
    }

    /// Ambient light.
    pub fn ambient(&self) -> &AmbientSpec {
        &self.ambient
    }

    /// Cameras with their sensor models.
    pub fn cameras(&self) -> &[CameraSpec] {
        &self.cameras
    }

    /// Physics settings.
    pub fn physics(&self) -> &PhysicsSpec {
        &self.physics
    }

    /// Plausibility settings.
    pub fn plausibility(&self) -> &PlausibilitySpec {
        &self.plausibility
    }

    /// The simulated ground truth (motion and object poses; no per-camera data yet).
    pub fn sequence(&self) -> &Arc<SceneSequence> {
        &self.sequence
    }
}
