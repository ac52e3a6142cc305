//! The scenario file as serde reads it: one struct per TOML table, unknown fields refused.
//!
//! These types mirror the file one to one and hold unchecked values; `validate` turns them
//! into a [`crate::Scenario`]. The schema itself is documented in the crate docs (SCHEMA) and
//! in `scenarios/README.md`; keep the three in step.

use crate::trajectory::Interpolation;
use serde::Deserialize;
use std::collections::BTreeMap;

/// The unit of every angle in the file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum AngleUnit {
    /// Degrees (the default).
    #[default]
    Deg,
    /// Radians.
    Rad,
}

impl AngleUnit {
    /// Radians per unit.
    pub fn to_rad(self) -> f64 {
        match self {
            AngleUnit::Deg => std::f64::consts::PI / 180.0,
            AngleUnit::Rad => 1.0,
        }
    }
}

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioFile {
    pub name: String,
    pub description: String,
    pub frames: i64,
    pub frame_rate_hz: f64,
    #[serde(default)]
    pub seed: i64,
    #[serde(default)]
    pub angle_unit: AngleUnit,
    pub sweep: Option<SweepFile>,
    pub body: BodyFile,
    #[serde(default)]
    pub motion: MotionFile,
    #[serde(default, rename = "object")]
    pub objects: Vec<ObjectFile>,
    pub table: Option<TableFile>,
    pub floor: Option<FloorFile>,
    pub background: Option<BackgroundFile>,
    #[serde(default, rename = "light")]
    pub lights: Vec<LightFile>,
    pub ambient: Option<AmbientFile>,
    #[serde(default, rename = "camera")]
    pub cameras: Vec<CameraFile>,
    #[serde(default)]
    pub physics: PhysicsFile,
    #[serde(default)]
    pub plausibility: PlausibilityFile,
    pub targets: Option<TargetsFile>,
}

/// `[targets]`: the multi-target ground truth (face and hands of a seated user).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TargetsFile {
    pub min_visible_px: Option<i64>,
    pub face: Option<TargetFile>,
    pub left_hand: Option<TargetFile>,
    pub right_hand: Option<TargetFile>,
}

/// `[targets.<label>]`: the links whose visible pixels make the target, and the keypoint
/// that is its 3-D centre.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TargetFile {
    pub links: Vec<String>,
    pub keypoint: String,
}

/// Membership of a family of scenarios that vary one parameter (an occlusion sweep).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SweepFile {
    pub name: String,
    pub parameter: String,
    pub value: f64,
}

/// `[body]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BodyFile {
    pub model: String,
    pub base: Option<PoseFile>,
}

/// A pose: position plus at most one rotation form (see [`RotationFile`]).
///
/// serde cannot combine `flatten` with `deny_unknown_fields`, so the rotation fields are
/// repeated here and in [`WaypointFile`]; [`PoseFile::rotation`] gathers them.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PoseFile {
    pub xyz: Option<[f64; 3]>,
    pub rpy: Option<[f64; 3]>,
    pub quaternion_wxyz: Option<[f64; 4]>,
    pub axis: Option<[f64; 3]>,
    pub angle: Option<f64>,
}

impl PoseFile {
    /// The rotation fields.
    pub fn rotation(&self) -> RotationFile {
        RotationFile {
            rpy: self.rpy,
            quaternion_wxyz: self.quaternion_wxyz,
            axis: self.axis,
            angle: self.angle,
        }
    }
}

/// A rotation: `rpy` (fixed-axis roll, pitch, yaw as in URDF), `quaternion_wxyz`, or `axis`
/// with `angle`; none means the identity.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RotationFile {
    pub rpy: Option<[f64; 3]>,
    pub quaternion_wxyz: Option<[f64; 4]>,
    pub axis: Option<[f64; 3]>,
    pub angle: Option<f64>,
}

/// `[motion]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MotionFile {
    #[serde(default)]
    pub interpolation: Interpolation,
    #[serde(default, rename = "keyframe")]
    pub keyframes: Vec<KeyframeFile>,
    #[serde(default, rename = "script")]
    pub scripts: Vec<ScriptFile>,
}

/// `[[motion.keyframe]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct KeyframeFile {
    pub t_s: f64,
    #[serde(default)]
    pub state: BTreeMap<String, f64>,
    pub base_rotation: Option<RotationFile>,
}

/// The kinds of scripted motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum ScriptKind {
    FingerFlexion,
    GraspClosure,
    PalmRotation,
    Reach,
}

impl ScriptKind {
    pub fn name(self) -> &'static str {
        match self {
            ScriptKind::FingerFlexion => "finger_flexion",
            ScriptKind::GraspClosure => "grasp_closure",
            ScriptKind::PalmRotation => "palm_rotation",
            ScriptKind::Reach => "reach",
        }
    }
}

/// How a script's weight evolves over its window.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum ProfileKind {
    Ramp,
    ThereAndBack,
}

/// `[[motion.script]]`: one struct for every kind; `validate` checks which fields a kind
/// needs and refuses the ones it does not use.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScriptFile {
    #[serde(rename = "type")]
    pub kind: ScriptKind,
    pub start_s: f64,
    pub duration_s: f64,
    pub profile: Option<ProfileKind>,
    pub cycles: Option<i64>,
    pub joints: Option<Vec<String>>,
    pub target: Option<Vec<f64>>,
    pub fraction: Option<f64>,
    pub axis: Option<[f64; 3]>,
    pub angle: Option<f64>,
    pub pivot: Option<[f64; 3]>,
    pub link: Option<String>,
    pub point: Option<[f64; 3]>,
    pub target_xyz: Option<[f64; 3]>,
    pub target_rpy: Option<[f64; 3]>,
}

/// What an object is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectRole {
    /// Placed to hide parts of the body.
    Occluder,
    /// Scene clutter or a manipulandum (a grasped box or bottle).
    Distractor,
}

/// How an object moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum ObjectMotionKind {
    #[default]
    Static,
    Path,
    Dropped,
}

/// `[[object]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObjectFile {
    pub name: String,
    pub role: ObjectRole,
    pub shape: ShapeFile,
    pub pose: Option<PoseFile>,
    #[serde(default)]
    pub motion: ObjectMotionKind,
    #[serde(default, rename = "waypoint")]
    pub waypoints: Vec<WaypointFile>,
    pub colour_srgb: Option<[f64; 3]>,
    pub texture: Option<TextureFile>,
    pub casts_shadows: Option<bool>,
    pub density_kg_m3: Option<f64>,
    pub friction: Option<f64>,
    pub restitution: Option<f64>,
}

/// `[[object.waypoint]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WaypointFile {
    pub t_s: f64,
    pub xyz: [f64; 3],
    pub rpy: Option<[f64; 3]>,
    pub quaternion_wxyz: Option<[f64; 4]>,
    pub axis: Option<[f64; 3]>,
    pub angle: Option<f64>,
}

impl WaypointFile {
    /// The rotation fields.
    pub fn rotation(&self) -> RotationFile {
        RotationFile {
            rpy: self.rpy,
            quaternion_wxyz: self.quaternion_wxyz,
            axis: self.axis,
            angle: self.angle,
        }
    }
}

/// Object shape types.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum ShapeType {
    Box,
    Cylinder,
    Sphere,
    Capsule,
    Mesh,
}

/// An object's `shape = { type = ..., ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ShapeFile {
    #[serde(rename = "type")]
    pub kind: ShapeType,
    pub size: Option<[f64; 3]>,
    pub radius: Option<f64>,
    pub length: Option<f64>,
    pub path: Option<String>,
    pub scale: Option<[f64; 3]>,
}

/// Procedural textures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum TextureType {
    Checker,
    Noise,
    Wood,
}

/// `texture = { type = "checker", colours_srgb = [[..], [..]], cell_m = 0.05 }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TextureFile {
    #[serde(rename = "type")]
    pub kind: TextureType,
    pub colours_srgb: Option<[[f64; 3]; 2]>,
    pub cell_m: f64,
}

/// `[table]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TableFile {
    #[serde(default)]
    pub top_z: f64,
    pub size: [f64; 2],
    pub centre: Option<[f64; 2]>,
    pub thickness: Option<f64>,
    pub colour_srgb: Option<[f64; 3]>,
    pub texture: Option<TextureFile>,
}

/// `[floor]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FloorFile {
    pub z: f64,
    pub size: Option<f64>,
    pub colour_srgb: Option<[f64; 3]>,
    pub texture: Option<TextureFile>,
}

/// `[background]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BackgroundFile {
    pub colour_srgb: Option<[f64; 3]>,
    pub texture: Option<TextureFile>,
}

/// `[[light]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LightFile {
    pub direction: [f64; 3],
    pub intensity: Option<f64>,
    pub colour_srgb: Option<[f64; 3]>,
    pub shadows: Option<bool>,
}

/// `[ambient]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AmbientFile {
    pub intensity: f64,
}

/// Camera projection models.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum ProjectionKind {
    #[default]
    Pinhole,
    Orthographic,
}

/// `[[camera]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraFile {
    pub name: String,
    #[serde(default)]
    pub projection: ProjectionKind,
    pub resolution: [i64; 2],
    pub horizontal_fov: Option<f64>,
    pub fx: Option<f64>,
    pub fy: Option<f64>,
    pub cx: Option<f64>,
    pub cy: Option<f64>,
    pub pixels_per_m: Option<f64>,
    pub look_at: Option<LookAtFile>,
    pub pose: Option<PoseFile>,
    pub depth: Option<DepthSensorFile>,
    pub colour: Option<ColourSensorFile>,
}

/// `look_at = { eye = [...], target = [...], up = [0, 0, 1] }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LookAtFile {
    pub eye: [f64; 3],
    pub target: [f64; 3],
    pub up: Option<[f64; 3]>,
}

/// Depth sensor models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum DepthModelKind {
    Perfect,
    KinectV1,
}

/// `[camera.depth]`: the model and, for `kinect_v1`, optional overrides of the renderer's
/// `KinectV1Params` (same names; the incidence limit in degrees).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DepthSensorFile {
    pub model: DepthModelKind,
    pub min_range_m: Option<f64>,
    pub max_range_m: Option<f64>,
    pub baseline_m: Option<f64>,
    pub focal_px: Option<f64>,
    pub disparity_step_px: Option<f64>,
    pub axial_base_m: Option<f64>,
    pub axial_quadratic: Option<f64>,
    pub axial_angle: Option<f64>,
    pub lateral_base_px: Option<f64>,
    pub lateral_angle_px: Option<f64>,
    pub max_incidence_deg: Option<f64>,
    pub projector_shadow: Option<bool>,
    pub discontinuity_fraction: Option<f64>,
    pub discontinuity_dropout: Option<f64>,
}

/// `[camera.colour]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ColourSensorFile {
    pub noise_sigma: f64,
    pub shot_noise: Option<f64>,
}

/// `[physics]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PhysicsFile {
    pub gravity: Option<[f64; 3]>,
    pub steps_per_second: Option<f64>,
    pub pre_roll_s: Option<f64>,
}

/// `[plausibility]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlausibilityFile {
    pub tolerance_mm: Option<f64>,
    #[serde(default)]
    pub allowed_contacts: Vec<[String; 2]>,
}
