//! From the file's schema types to a [`Scenario`]: every field checked, units converted
//! (angles to radians), paths resolved, the motion compiled.
//!
//! Each check reports the field's path and line through [`SourceMap`] and says what a valid
//! value is. Nothing here panics on any input: numbers are checked for finiteness before use,
//! indices come from validated names.

use crate::error::{Location, ScenarioError};
use crate::ik::{self, ReachGoal};
use crate::motion::{Motion, Script};
use crate::scenario::*;
use crate::schema::*;
use crate::spans::{FieldPath, SourceMap};
use crate::trajectory::{Interpolation, Profile, RotationTrack, ScalarTrack, Window};
use crate::truth::SceneSequence;
use kinematics::mesh::{load_mesh, resolve_mesh_path};
use kinematics::{BaseKind, Camera, Intrinsics, Model, ParamKind, Pose, Projection, ShapeKind};
use nalgebra::{Point3, Quaternion, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use render::{ColourSensor, DepthSensor, KinectV1Params};
use std::collections::BTreeSet;
use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Most frames a scenario may have.
pub const MAX_FRAMES: usize = 100_000;
/// Highest frame rate accepted (Hz).
const MAX_FRAME_RATE_HZ: f64 = 1000.0;
/// A reach is accepted when IK gets this close (m)...
const REACH_POSITION_TOLERANCE_M: f64 = 1e-3;
/// ... and this close in orientation (rad).
const REACH_ROTATION_TOLERANCE_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// Validates scenario `text` read from `path`.
pub(crate) fn validate(path: &Path, text: &str) -> Result<Scenario, ScenarioError> {
    let map = SourceMap::parse(path, text)?;
    let file: ScenarioFile = toml::from_str(text).map_err(|e| {
        let offset = e.span().map_or(0, |s| s.start);
        ScenarioError::Syntax {
            at: map.locate_offset(offset),
            field: map.path_at(offset).to_string(),
            message: e.message().to_string(),
        }
    })?;
    let v = Validator {
        map: &map,
        unit: file.angle_unit.to_rad(),
        dir: match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        },
    };
    v.scenario(file)
}

struct Validator<'m, 'a> {
    map: &'m SourceMap<'a>,
    /// Radians per angle unit of the file.
    unit: f64,
    /// The scenario file's folder.
    dir: PathBuf,
}

fn root() -> FieldPath {
    FieldPath::root()
}

impl Validator<'_, '_> {
    fn at(&self, path: &FieldPath) -> Location {
        self.map.locate(path)
    }

    fn invalid(
        &self,
        path: &FieldPath,
        value: impl Display,
        fix: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            at: self.at(path),
            field: path.to_string(),
            value: value.to_string(),
            fix: fix.into(),
        }
    }

    /// Refuses a field the context does not use.
    fn unused<T>(
        &self,
        path: &FieldPath,
        value: &Option<T>,
        why: &str,
    ) -> Result<(), ScenarioError> {
        if value.is_some() {
            return Err(self.invalid(path, "(given)", format!("remove it: {why}")));
        }
        Ok(())
    }

    fn finite(&self, path: &FieldPath, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.invalid(path, v, "use a finite number"))
        }
    }

    fn positive(&self, path: &FieldPath, v: f64, unit: &str) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(path, v, format!("use a positive, finite number ({unit})")))
        }
    }

    fn in_range(
        &self,
        path: &FieldPath,
        v: f64,
        lo: f64,
        hi: f64,
        what: &str,
    ) -> Result<f64, ScenarioError> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self.invalid(path, v, format!("use {what} between {lo} and {hi}")))
        }
    }

    fn vector(&self, path: &FieldPath, v: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
        if v.iter().all(|c| c.is_finite()) {
            Ok(Vector3::from(v))
        } else {
            Err(self.invalid(path, format!("{v:?}"), "use three finite numbers"))
        }
    }

    fn direction(
        &self,
        path: &FieldPath,
        v: [f64; 3],
    ) -> Result<Unit<Vector3<f64>>, ScenarioError> {
        let d = self.vector(path, v)?;
        if d.norm() < 1e-9 {
            return Err(self.invalid(
                path,
                format!("{v:?}"),
                "give a non-zero direction such as [0, 0, -1]",
            ));
        }
        Ok(Unit::new_normalize(d))
    }

    fn colour(
        &self,
        path: &FieldPath,
        c: Option<[f64; 3]>,
        default: [f64; 3],
    ) -> Result<[f64; 3], ScenarioError> {
        let c = c.unwrap_or(default);
        if c.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)) {
            Ok(c)
        } else {
            Err(self.invalid(
                path,
                format!("{c:?}"),
                "give three sRGB components between 0 and 1",
            ))
        }
    }

    fn name(&self, path: &FieldPath, name: &str, what: &str) -> Result<String, ScenarioError> {
        let ok = !name.is_empty()
            && name.len() <= 64
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if ok {
            Ok(name.to_string())
        } else {
            Err(self.invalid(
                path,
                format!("\"{name}\""),
                format!("a {what} name is 1 to 64 characters from a-z, A-Z, 0-9, '_', '-', '.' (it names files and random streams)"),
            ))
        }
    }

    fn angle(&self, v: f64) -> f64 {
        v * self.unit
    }

    // ---- top level ----

    fn scenario(&self, f: ScenarioFile) -> Result<Scenario, ScenarioError> {
        let name = self.name(&root().key("name"), &f.name, "scenario")?;
        if f.description.trim().is_empty() {
            return Err(self.invalid(
                &root().key("description"),
                "\"\"",
                "say in one line what the scenario shows",
            ));
        }
        let frames = usize::try_from(f.frames)
            .ok()
            .filter(|n| (1..=MAX_FRAMES).contains(n))
            .ok_or_else(|| {
                self.invalid(
                    &root().key("frames"),
                    f.frames,
                    format!("give 1 to {MAX_FRAMES} frames"),
                )
            })?;
        let frame_rate_hz = self.in_range(
            &root().key("frame_rate_hz"),
            f.frame_rate_hz,
            0.1,
            MAX_FRAME_RATE_HZ,
            "a frame rate (Hz)",
        )?;
        let seed = u64::try_from(f.seed)
            .map_err(|_| self.invalid(&root().key("seed"), f.seed, "use a non-negative integer"))?;
        let sweep = f.sweep.map(|s| self.sweep(s)).transpose()?;
        let (model, model_path) = self.model(&f.body)?;
        let (model, base_pose) = self.place_model(&f.body, model)?;
        let model = Arc::new(model);
        let motion = self.motion(&f.motion, &model, &base_pose)?;
        let objects = f
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| self.object(&root().key("object").index(i), o))
            .collect::<Result<Vec<_>, _>>()?;
        self.unique_object_names(&objects, &model)?;
        let table = f.table.as_ref().map(|t| self.table(t)).transpose()?;
        let floor = f.floor.as_ref().map(|t| self.floor(t)).transpose()?;
        if let Some(i) = objects
            .iter()
            .position(|o| matches!(o.motion, ObjectMotion::Dropped { .. }))
            && table.is_none()
            && floor.is_none()
        {
            return Err(self.invalid(
                &root().key("object").index(i).key("motion"),
                "\"dropped\"",
                "a dropped object needs something to land on: add a [table] or a [floor]",
            ));
        }
        let background = self.background(f.background.as_ref())?;
        let lights = f
            .lights
            .iter()
            .enumerate()
            .map(|(i, l)| self.light(&root().key("light").index(i), l))
            .collect::<Result<Vec<_>, _>>()?;
        let ambient = AmbientSpec {
            intensity: match &f.ambient {
                Some(a) => self.in_range(
                    &root().key("ambient").key("intensity"),
                    a.intensity,
                    0.0,
                    1.0,
                    "an ambient intensity",
                )?,
                None => 0.2,
            },
        };
        if lights.iter().all(|l| l.intensity == 0.0) && ambient.intensity == 0.0 {
            return Err(self.invalid(
                &root().key("ambient").key("intensity"),
                0,
                "the scene is unlit: add a [[light]] or some ambient light",
            ));
        }
        if f.cameras.is_empty() {
            return Err(self.invalid(
                &root().key("camera"),
                "(none)",
                "add at least one [[camera]]",
            ));
        }
        let cameras = f
            .cameras
            .iter()
            .enumerate()
            .map(|(i, c)| self.camera(&root().key("camera").index(i), c))
            .collect::<Result<Vec<_>, _>>()?;
        for (i, c) in cameras.iter().enumerate() {
            if cameras[..i]
                .iter()
                .any(|o| o.camera.name() == c.camera.name())
            {
                return Err(self.invalid(
                    &root().key("camera").index(i).key("name"),
                    format!("\"{}\"", c.camera.name()),
                    "camera names must be unique",
                ));
            }
        }
        let physics = self.physics(&f.physics)?;
        let plausibility = self.plausibility(&f.plausibility, &model, &objects)?;
        Ok(Scenario {
            name,
            description: f.description.trim().to_string(),
            path: self.map.file().to_path_buf(),
            frames,
            frame_rate_hz,
            seed,
            sweep,
            model,
            model_path,
            motion,
            objects,
            table,
            floor,
            background,
            lights,
            ambient,
            cameras,
            physics,
            plausibility,
            sequence: Arc::new(SceneSequence::default()),
        })
    }

    fn sweep(&self, s: SweepFile) -> Result<Sweep, ScenarioError> {
        let p = root().key("sweep");
        Ok(Sweep {
            name: self.name(&p.key("name"), &s.name, "sweep")?,
            parameter: self.name(&p.key("parameter"), &s.parameter, "sweep parameter")?,
            value: self.finite(&p.key("value"), s.value)?,
        })
    }

    // ---- body ----

    /// Resolves `body.model` against the scenario's folder, then the repository's `robots/`.
    fn model(&self, body: &BodyFile) -> Result<(Model, PathBuf), ScenarioError> {
        let p = root().key("body").key("model");
        let mut tried = Vec::new();
        let mut path_error = None;
        for base in [Some(self.dir.clone()), robots_dir(&self.dir)]
            .into_iter()
            .flatten()
        {
            match resolve_mesh_path(&base, &body.model) {
                Ok(candidate) if candidate.is_file() => {
                    let model = kinematics::load_model(&candidate).map_err(|source| {
                        ScenarioError::Model {
                            at: self.at(&p),
                            source: Box::new(source),
                        }
                    })?;
                    return Ok((model, candidate));
                }
                Ok(candidate) => tried.push(candidate.display().to_string()),
                Err(e) => path_error = Some(e.to_string()),
            }
        }
        Err(match path_error {
            Some(msg) if tried.is_empty() => self.invalid(&p, format!("\"{}\"", body.model), format!("{msg}; name a file in robots/ (e.g. \"hand20.dh.toml\") or beside the scenario")),
            _ => self.invalid(&p, format!("\"{}\"", body.model), format!("no such model file (looked for {}); name a file in the repository's robots/ folder or beside the scenario", tried.join(" and "))),
        })
    }

    /// Applies `body.base`: world_from_root (fixed), world_from_plane (planar) or the initial
    /// palm pose (floating, returned for the motion).
    fn place_model(&self, body: &BodyFile, model: Model) -> Result<(Model, Pose), ScenarioError> {
        let pose = match &body.base {
            Some(b) => self.pose(&root().key("body").key("base"), b)?,
            None => Pose::identity(),
        };
        Ok(match model.base() {
            BaseKind::Floating => (model, pose),
            BaseKind::Fixed | BaseKind::Planar => {
                (model.with_world_from_base(pose), Pose::identity())
            }
        })
    }

    fn pose(&self, path: &FieldPath, p: &PoseFile) -> Result<Pose, ScenarioError> {
        let xyz = self.vector(&path.key("xyz"), p.xyz.unwrap_or([0.0; 3]))?;
        let rotation = self.rotation(path, &p.rotation())?;
        Ok(Pose::from_parts(Translation3::from(xyz), rotation))
    }

    fn rotation(
        &self,
        path: &FieldPath,
        r: &RotationFile,
    ) -> Result<Rotation3<f64>, ScenarioError> {
        let forms = [
            r.rpy.is_some(),
            r.quaternion_wxyz.is_some(),
            r.axis.is_some() || r.angle.is_some(),
        ];
        if forms.iter().filter(|&&f| f).count() > 1 {
            return Err(self.invalid(
                path,
                "(several rotations)",
                "give one of rpy, quaternion_wxyz, or axis with angle",
            ));
        }
        if let Some(rpy) = r.rpy {
            let v = self.vector(&path.key("rpy"), rpy)?;
            return Ok(Rotation3::from_euler_angles(
                self.angle(v.x),
                self.angle(v.y),
                self.angle(v.z),
            ));
        }
        if let Some(q) = r.quaternion_wxyz {
            let n = q.iter().map(|c| c * c).sum::<f64>().sqrt();
            if !(n.is_finite() && n > 1e-9) {
                return Err(self.invalid(
                    &path.key("quaternion_wxyz"),
                    format!("{q:?}"),
                    "give a non-zero finite quaternion, w first",
                ));
            }
            return Ok(
                UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
                    .to_rotation_matrix(),
            );
        }
        match (r.axis, r.angle) {
            (Some(axis), Some(angle)) => {
                let axis = self.direction(&path.key("axis"), axis)?;
                let angle = self.finite(&path.key("angle"), angle)?;
                Ok(Rotation3::from_axis_angle(&axis, self.angle(angle)))
            }
            (Some(_), None) => {
                Err(self.invalid(&path.key("angle"), "(missing)", "an axis needs an angle"))
            }
            (None, Some(_)) => {
                Err(self.invalid(&path.key("axis"), "(missing)", "an angle needs an axis"))
            }
            (None, None) => Ok(Rotation3::identity()),
        }
    }

    // ---- motion ----

    fn motion(
        &self,
        m: &MotionFile,
        model: &Arc<Model>,
        base_pose: &Pose,
    ) -> Result<Motion, ScenarioError> {
        let layout = model.layout();
        let mut current = layout.neutral();
        if layout.base() == BaseKind::Floating {
            current[..3].copy_from_slice(base_pose.translation.vector.as_slice());
        }
        let mut current_rotation = base_pose.rotation;
        let mut times = Vec::new();
        let mut rows: Vec<Vec<f64>> = Vec::new();
        let mut rotations = Vec::new();
        for (k, key) in m.keyframes.iter().enumerate() {
            let p = root().key("motion").key("keyframe").index(k);
            let t = key.t_s;
            if !(t.is_finite() && t >= 0.0) {
                return Err(self.invalid(&p.key("t_s"), t, "use a time >= 0 in seconds"));
            }
            if times.last().is_some_and(|&last| t <= last) {
                return Err(self.invalid(
                    &p.key("t_s"),
                    t,
                    "keyframe times must increase strictly from one keyframe to the next",
                ));
            }
            for (name, &value) in &key.state {
                current_value(
                    self,
                    &p.key("state").key(name),
                    model,
                    name,
                    value,
                    &mut current,
                )?;
            }
            if let Some(r) = &key.base_rotation {
                if layout.base() != BaseKind::Floating {
                    return Err(self.invalid(&p.key("base_rotation"), "(given)", "only a floating base has a rotation; a planar base turns with state.base_yaw"));
                }
                current_rotation = self.rotation(&p.key("base_rotation"), r)?;
            }
            times.push(t);
            rows.push(current.clone());
            rotations.push(current_rotation);
        }
        if times.is_empty() {
            times.push(0.0);
            rows.push(current.clone());
            rotations.push(current_rotation);
        }
        let tracks = (0..layout.len())
            .map(|i| {
                ScalarTrack::new(
                    times.clone(),
                    rows.iter().map(|r| r[i]).collect(),
                    m.interpolation,
                )
            })
            .collect();
        let base_rotation = match layout.base() {
            BaseKind::Floating => Some(RotationTrack::new(times.clone(), rotations, m.interpolation).map_err(|far| {
                self.invalid(
                    &root().key("motion").key("keyframe").index(far.keyframe).key("base_rotation"),
                    format!("{:.1} deg from the first keyframe", far.angle_deg),
                    "with interpolation = \"cubic_spline\" every base rotation must be within 175 degrees of the first keyframe's; use \"minimum_jerk\" or a palm_rotation script",
                )
            })?),
            _ => None,
        };
        let mut motion = Motion::new(layout.base(), tracks, base_rotation, Vec::new());
        for (i, s) in m.scripts.iter().enumerate() {
            let script = self.script(
                &root().key("motion").key("script").index(i),
                i,
                s,
                model,
                &motion,
            )?;
            motion.push_script(script);
        }
        Ok(motion)
    }

    fn window(
        &self,
        p: &FieldPath,
        s: &ScriptFile,
        default: ProfileKind,
    ) -> Result<Window, ScenarioError> {
        let start_s = self.in_range(&p.key("start_s"), s.start_s, 0.0, 1e6, "a start time (s)")?;
        let duration_s = self.positive(&p.key("duration_s"), s.duration_s, "s")?;
        let profile = match (s.profile.unwrap_or(default), s.cycles) {
            (ProfileKind::Ramp, None) => Profile::Ramp,
            (ProfileKind::Ramp, Some(_)) => {
                return Err(self.invalid(
                    &p.key("cycles"),
                    "(given)",
                    "cycles only applies to profile = \"there_and_back\"",
                ));
            }
            (ProfileKind::ThereAndBack, cycles) => {
                let c = cycles.unwrap_or(1);
                let cycles = u32::try_from(c)
                    .ok()
                    .filter(|c| (1..=1000).contains(c))
                    .ok_or_else(|| self.invalid(&p.key("cycles"), c, "give 1 to 1000 cycles"))?;
                Profile::ThereAndBack { cycles }
            }
        };
        Ok(Window {
            start_s,
            duration_s,
            profile,
        })
    }

    fn script(
        &self,
        p: &FieldPath,
        index: usize,
        s: &ScriptFile,
        model: &Arc<Model>,
        below: &Motion,
    ) -> Result<Script, ScenarioError> {
        let layout = model.layout();
        let kind = s.kind.name();
        let not_for = |field: &str, value_given: bool| -> Result<(), ScenarioError> {
            if value_given {
                Err(self.invalid(
                    &p.key(field),
                    "(given)",
                    format!("remove it: a {kind} script does not use {field}"),
                ))
            } else {
                Ok(())
            }
        };
        match s.kind {
            ScriptKind::FingerFlexion | ScriptKind::GraspClosure => {
                for (field, given) in [
                    ("axis", s.axis.is_some()),
                    ("angle", s.angle.is_some()),
                    ("pivot", s.pivot.is_some()),
                    ("link", s.link.is_some()),
                    ("point", s.point.is_some()),
                    ("target_xyz", s.target_xyz.is_some()),
                    ("target_rpy", s.target_rpy.is_some()),
                ] {
                    not_for(field, given)?;
                }
                let default = if s.kind == ScriptKind::FingerFlexion {
                    ProfileKind::ThereAndBack
                } else {
                    ProfileKind::Ramp
                };
                let window = self.window(p, s, default)?;
                let names = s.joints.as_deref().unwrap_or(&[]);
                if names.is_empty() {
                    return Err(self.invalid(
                        &p.key("joints"),
                        "(none)",
                        format!(
                            "list the joints to move, e.g. [\"{}\"]",
                            first_joint_name(model)
                        ),
                    ));
                }
                let params = self.joint_params(&p.key("joints"), names, model)?;
                let targets = match (&s.target, s.fraction) {
                    (Some(_), Some(_)) => return Err(self.invalid(&p.key("fraction"), "(given)", "give target or fraction, not both")),
                    (None, None) => return Err(self.invalid(&p.key("target"), "(missing)", "give target = [one value per joint] or fraction = 0..1 of each joint's range")),
                    (Some(values), None) => {
                        if values.len() != params.len() {
                            return Err(self.invalid(&p.key("target"), format!("{} value(s)", values.len()), format!("give one value per joint ({})", params.len())));
                        }
                        let mut out = Vec::with_capacity(values.len());
                        for (k, (&param, &v)) in params.iter().zip(values).enumerate() {
                            let field = p.key("target").index(k);
                            out.push(self.param_value(&field, model, param, v)?);
                        }
                        out
                    }
                    (None, Some(fr)) => {
                        let fr = self.in_range(&p.key("fraction"), fr, 0.0, 1.0, "a fraction of each joint's range")?;
                        let mut out = Vec::with_capacity(params.len());
                        for &param in &params {
                            let sp = &layout.params()[param];
                            if !(sp.lower.is_finite() && sp.upper.is_finite()) {
                                return Err(self.invalid(&p.key("fraction"), fr, format!("joint \"{}\" has no limits to take a fraction of; give target instead", sp.name)));
                            }
                            out.push(sp.lower + fr * (sp.upper - sp.lower));
                        }
                        out
                    }
                };
                Ok(Script::Blend {
                    kind: s.kind.name(),
                    params,
                    targets,
                    window,
                })
            }
            ScriptKind::PalmRotation => {
                for (field, given) in [
                    ("joints", s.joints.is_some()),
                    ("target", s.target.is_some()),
                    ("fraction", s.fraction.is_some()),
                    ("link", s.link.is_some()),
                    ("point", s.point.is_some()),
                    ("target_xyz", s.target_xyz.is_some()),
                    ("target_rpy", s.target_rpy.is_some()),
                ] {
                    not_for(field, given)?;
                }
                let window = self.window(p, s, ProfileKind::Ramp)?;
                let angle = s.angle.ok_or_else(|| {
                    self.invalid(&p.key("angle"), "(missing)", "give the rotation angle")
                })?;
                let angle_rad = self.angle(self.finite(&p.key("angle"), angle)?);
                match layout.base() {
                    BaseKind::Fixed => Err(self.invalid(&p.key("type"), "\"palm_rotation\"", format!("model \"{}\" has a fixed base: rotate it with joint keyframes or reach scripts", model.name()))),
                    BaseKind::Planar => {
                        self.unused(&p.key("pivot"), &s.pivot, "a planar base turns about its own origin")?;
                        let sign = match s.axis {
                            None => 1.0,
                            Some(a) => {
                                let a = self.direction(&p.key("axis"), a)?;
                                if a.x.abs() > 1e-9 || a.y.abs() > 1e-9 {
                                    return Err(self.invalid(&p.key("axis"), format!("{:?}", s.axis.unwrap_or_default()), "a planar base turns about the plane's normal: give [0, 0, 1] or [0, 0, -1], or leave axis out"));
                                }
                                a.z.signum()
                            }
                        };
                        Ok(Script::PalmRotation { axis: Vector3::z_axis(), angle_rad: sign * angle_rad, pivot: None, window })
                    }
                    BaseKind::Floating => {
                        let axis = s.axis.ok_or_else(|| self.invalid(&p.key("axis"), "(missing)", "give the world axis to turn about, e.g. [0, 0, 1]"))?;
                        let axis = self.direction(&p.key("axis"), axis)?;
                        let pivot = s.pivot.map(|v| self.vector(&p.key("pivot"), v).map(Point3::from)).transpose()?;
                        Ok(Script::PalmRotation { axis, angle_rad, pivot, window })
                    }
                }
            }
            ScriptKind::Reach => {
                for (field, given) in [
                    ("target", s.target.is_some()),
                    ("fraction", s.fraction.is_some()),
                    ("axis", s.axis.is_some()),
                    ("angle", s.angle.is_some()),
                    ("pivot", s.pivot.is_some()),
                ] {
                    not_for(field, given)?;
                }
                let window = self.window(p, s, ProfileKind::Ramp)?;
                let link_name = s.link.as_deref().ok_or_else(|| {
                    self.invalid(
                        &p.key("link"),
                        "(missing)",
                        "name the link that reaches, e.g. the palm",
                    )
                })?;
                let link = model.link_id(link_name).map_err(|e| {
                    self.invalid(&p.key("link"), format!("\"{link_name}\""), e.to_string())
                })?;
                let point_in_link =
                    Point3::from(self.vector(&p.key("point"), s.point.unwrap_or([0.0; 3]))?);
                let target = s.target_xyz.ok_or_else(|| {
                    self.invalid(
                        &p.key("target_xyz"),
                        "(missing)",
                        "give the world position to reach (m)",
                    )
                })?;
                let target_world = Point3::from(self.vector(&p.key("target_xyz"), target)?);
                let rotation_world = s
                    .target_rpy
                    .map(|rpy| {
                        self.rotation(
                            &p.key("target_rpy"),
                            &RotationFile {
                                rpy: Some(rpy),
                                ..RotationFile::default()
                            },
                        )
                    })
                    .transpose()?;
                let params = match &s.joints {
                    Some(names) if !names.is_empty() => {
                        self.joint_params(&p.key("joints"), names, model)?
                    }
                    Some(_) => {
                        return Err(self.invalid(
                            &p.key("joints"),
                            "[]",
                            "list at least one joint, or leave joints out to use all of them",
                        ));
                    }
                    None => (0..layout.len())
                        .filter(|&i| !layout.params()[i].kind.is_base())
                        .collect(),
                };
                let start = below.state_at(window.end_s());
                let goal = ReachGoal {
                    link,
                    point_in_link,
                    target_world,
                    rotation_world,
                };
                let solution = ik::solve(model, &start, &params, &goal);
                if solution.position_error_m > REACH_POSITION_TOLERANCE_M
                    || solution.rotation_error_rad > REACH_ROTATION_TOLERANCE_RAD
                {
                    return Err(ScenarioError::Unreachable {
                        at: self.at(p),
                        script: index,
                        link: link_name.to_string(),
                        miss_mm: solution.position_error_m * 1e3,
                        miss_deg: solution.rotation_error_rad.to_degrees(),
                    });
                }
                let targets = params.iter().map(|&i| solution.state[i]).collect();
                Ok(Script::Blend {
                    kind: s.kind.name(),
                    params,
                    targets,
                    window,
                })
            }
        }
    }

    /// Raw indices of joint (non-base) parameters named in `names`, without repeats.
    fn joint_params(
        &self,
        p: &FieldPath,
        names: &[String],
        model: &Model,
    ) -> Result<Vec<usize>, ScenarioError> {
        let layout = model.layout();
        let mut out = Vec::with_capacity(names.len());
        for (k, name) in names.iter().enumerate() {
            let field = p.index(k);
            let i = layout.index_of(name).ok_or_else(|| {
                self.invalid(
                    &field,
                    format!("\"{name}\""),
                    format!(
                        "not a joint of \"{}\"; its joints are {}",
                        model.name(),
                        joint_names(model)
                    ),
                )
            })?;
            if layout.params()[i].kind.is_base() {
                return Err(self.invalid(
                    &field,
                    format!("\"{name}\""),
                    "scripts move joints; move the base with keyframes or palm_rotation",
                ));
            }
            if out.contains(&i) {
                return Err(self.invalid(
                    &field,
                    format!("\"{name}\""),
                    "each joint may appear once",
                ));
            }
            out.push(i);
        }
        Ok(out)
    }

    /// A parameter value from the file (angle unit converted) checked against its limits.
    fn param_value(
        &self,
        p: &FieldPath,
        model: &Model,
        param: usize,
        v: f64,
    ) -> Result<f64, ScenarioError> {
        let sp = &model.layout().params()[param];
        let v = self.finite(p, v)?;
        let value = if sp.kind.is_angle() { self.angle(v) } else { v };
        let tol = 1e-9;
        if value < sp.lower - tol || value > sp.upper + tol {
            let (lo, hi, unit) = if sp.kind.is_angle() {
                (
                    sp.lower / self.unit,
                    sp.upper / self.unit,
                    if self.unit == 1.0 { "rad" } else { "deg" },
                )
            } else {
                (sp.lower, sp.upper, "m")
            };
            return Err(self.invalid(
                p,
                v,
                format!("\"{}\" must stay within [{lo:.3}, {hi:.3}] {unit}", sp.name),
            ));
        }
        Ok(value)
    }

    // ---- objects and environment ----

    fn object(&self, p: &FieldPath, o: &ObjectFile) -> Result<ObjectSpec, ScenarioError> {
        let name = self.name(&p.key("name"), &o.name, "object")?;
        let shape = self.shape(&p.key("shape"), &o.shape)?;
        let surface = self.surface(p, o.colour_srgb, o.texture.as_ref(), [0.5, 0.5, 0.5])?;
        let dropped = o.motion == ObjectMotionKind::Dropped;
        for (field, given) in [
            ("density_kg_m3", o.density_kg_m3.is_some()),
            ("friction", o.friction.is_some()),
            ("restitution", o.restitution.is_some()),
        ] {
            if given && !dropped {
                return Err(self.invalid(
                    &p.key(field),
                    "(given)",
                    "only dropped objects are simulated: set motion = \"dropped\" or remove it",
                ));
            }
        }
        if o.motion != ObjectMotionKind::Path && !o.waypoints.is_empty() {
            return Err(self.invalid(
                &p.key("waypoint"),
                "(given)",
                "waypoints need motion = \"path\"",
            ));
        }
        let motion = match o.motion {
            ObjectMotionKind::Static | ObjectMotionKind::Dropped => {
                let pose = o.pose.as_ref().ok_or_else(|| {
                    self.invalid(
                        &p.key("pose"),
                        "(missing)",
                        "give pose = { xyz = [x, y, z] } (m), with an optional rotation",
                    )
                })?;
                let pose = self.pose(&p.key("pose"), pose)?;
                if dropped {
                    ObjectMotion::Dropped {
                        initial: pose,
                        density_kg_m3: o
                            .density_kg_m3
                            .map(|d| self.positive(&p.key("density_kg_m3"), d, "kg/m^3"))
                            .transpose()?
                            .unwrap_or(500.0),
                        friction: o
                            .friction
                            .map(|f| {
                                self.in_range(
                                    &p.key("friction"),
                                    f,
                                    0.0,
                                    10.0,
                                    "a friction coefficient",
                                )
                            })
                            .transpose()?
                            .unwrap_or(0.6),
                        restitution: o
                            .restitution
                            .map(|r| {
                                self.in_range(&p.key("restitution"), r, 0.0, 1.0, "a restitution")
                            })
                            .transpose()?
                            .unwrap_or(0.1),
                    }
                } else {
                    ObjectMotion::Static(pose)
                }
            }
            ObjectMotionKind::Path => {
                self.unused(
                    &p.key("pose"),
                    &o.pose,
                    "a path object is placed by its waypoints",
                )?;
                ObjectMotion::Path(Box::new(self.waypoints(&p.key("waypoint"), &o.waypoints)?))
            }
        };
        Ok(ObjectSpec {
            name,
            role: o.role,
            shape,
            surface,
            casts_shadows: o.casts_shadows.unwrap_or(true),
            motion,
        })
    }

    fn waypoints(&self, p: &FieldPath, w: &[WaypointFile]) -> Result<PoseTrack, ScenarioError> {
        if w.len() < 2 {
            return Err(self.invalid(
                p,
                format!("{} waypoint(s)", w.len()),
                "a path needs at least two [[object.waypoint]] entries",
            ));
        }
        let mut times = Vec::with_capacity(w.len());
        let mut xyz: [Vec<f64>; 3] = Default::default();
        let mut rotations = Vec::with_capacity(w.len());
        for (k, wp) in w.iter().enumerate() {
            let wp_path = p.index(k);
            let t = self.in_range(&wp_path.key("t_s"), wp.t_s, 0.0, 1e6, "a time (s)")?;
            if times.last().is_some_and(|&last| t <= last) {
                return Err(self.invalid(
                    &wp_path.key("t_s"),
                    t,
                    "waypoint times must increase strictly",
                ));
            }
            times.push(t);
            let v = self.vector(&wp_path.key("xyz"), wp.xyz)?;
            for c in 0..3 {
                xyz[c].push(v[c]);
            }
            rotations.push(self.rotation(&wp_path, &wp.rotation())?);
        }
        let interpolation = Interpolation::MinimumJerk;
        let [x, y, z] = xyz;
        let rotation =
            RotationTrack::new(times.clone(), rotations, interpolation).map_err(|_| {
                self.invalid(
                    p,
                    "(rotations)",
                    "waypoint rotations must be less than 175 degrees apart",
                )
            })?;
        Ok(PoseTrack {
            position: [
                ScalarTrack::new(times.clone(), x, interpolation),
                ScalarTrack::new(times.clone(), y, interpolation),
                ScalarTrack::new(times, z, interpolation),
            ],
            rotation,
        })
    }

    fn shape(&self, p: &FieldPath, s: &ShapeFile) -> Result<ShapeKind, ScenarioError> {
        let what = match s.kind {
            ShapeType::Box => "box",
            ShapeType::Cylinder => "cylinder",
            ShapeType::Sphere => "sphere",
            ShapeType::Capsule => "capsule",
            ShapeType::Mesh => "mesh",
        };
        let uses = |field: &str| -> bool {
            matches!(
                (s.kind, field),
                (ShapeType::Box, "size")
                    | (
                        ShapeType::Cylinder | ShapeType::Capsule,
                        "radius" | "length"
                    )
                    | (ShapeType::Sphere, "radius")
                    | (ShapeType::Mesh, "path" | "scale")
            )
        };
        for (field, given) in [
            ("size", s.size.is_some()),
            ("radius", s.radius.is_some()),
            ("length", s.length.is_some()),
            ("path", s.path.is_some()),
            ("scale", s.scale.is_some()),
        ] {
            if given && !uses(field) {
                return Err(self.invalid(
                    &p.key(field),
                    "(given)",
                    format!("a {what} does not use {field}"),
                ));
            }
        }
        let need = |field: &str, v: Option<f64>| -> Result<f64, ScenarioError> {
            let v = v.ok_or_else(|| {
                self.invalid(
                    &p.key(field),
                    "(missing)",
                    format!("a {what} needs {field} (m)"),
                )
            })?;
            self.positive(&p.key(field), v, "m")
        };
        Ok(match s.kind {
            ShapeType::Box => {
                let size = s.size.ok_or_else(|| {
                    self.invalid(
                        &p.key("size"),
                        "(missing)",
                        "a box needs size = [x, y, z] (m)",
                    )
                })?;
                for (k, v) in size.iter().enumerate() {
                    self.positive(&p.key("size").index(k), *v, "m")?;
                }
                ShapeKind::Box {
                    half_extents: Vector3::from(size) / 2.0,
                }
            }
            ShapeType::Cylinder => ShapeKind::Cylinder {
                radius: need("radius", s.radius)?,
                length: need("length", s.length)?,
            },
            ShapeType::Capsule => ShapeKind::Capsule {
                radius: need("radius", s.radius)?,
                length: need("length", s.length)?,
            },
            ShapeType::Sphere => ShapeKind::Sphere {
                radius: need("radius", s.radius)?,
            },
            ShapeType::Mesh => {
                let reference = s.path.as_deref().ok_or_else(|| self.invalid(&p.key("path"), "(missing)", "a mesh needs path = \"file.stl\" (STL, OBJ, glTF), relative to the scenario"))?;
                let scale = s.scale.unwrap_or([1.0; 3]);
                for (k, v) in scale.iter().enumerate() {
                    self.positive(&p.key("scale").index(k), *v, "scale factor")?;
                }
                let file = resolve_mesh_path(&self.dir, reference).map_err(|e| {
                    self.invalid(&p.key("path"), format!("\"{reference}\""), e.to_string())
                })?;
                let mesh = load_mesh(&file, scale).map_err(|e| ScenarioError::Mesh {
                    at: self.at(&p.key("path")),
                    field: p.key("path").to_string(),
                    message: e.to_string(),
                })?;
                ShapeKind::Mesh(Arc::new(mesh))
            }
        })
    }

    fn surface(
        &self,
        p: &FieldPath,
        colour: Option<[f64; 3]>,
        texture: Option<&TextureFile>,
        default: [f64; 3],
    ) -> Result<SurfaceSpec, ScenarioError> {
        let colour_default = if texture.is_some() { [1.0; 3] } else { default };
        Ok(SurfaceSpec {
            colour_srgb: self.colour(&p.key("colour_srgb"), colour, colour_default)?,
            texture: texture
                .map(|t| self.texture(&p.key("texture"), t))
                .transpose()?,
        })
    }

    fn texture(&self, p: &FieldPath, t: &TextureFile) -> Result<TextureSpec, ScenarioError> {
        let kind = match t.kind {
            TextureType::Checker => TextureKind::Checker,
            TextureType::Noise => TextureKind::Noise,
            TextureType::Wood => TextureKind::Wood,
        };
        let colours =
            match (kind, t.colours_srgb) {
                (TextureKind::Wood, Some(_)) => {
                    return Err(self.invalid(
                        &p.key("colours_srgb"),
                        "(given)",
                        "wood has fixed colours; remove colours_srgb or use checker/noise",
                    ));
                }
                (TextureKind::Wood, None) => None,
                (_, None) => return Err(self.invalid(
                    &p.key("colours_srgb"),
                    "(missing)",
                    "give the pattern's two colours, colours_srgb = [[r, g, b], [r, g, b]] (0..1)",
                )),
                (_, Some([a, b])) => Some([
                    self.colour(&p.key("colours_srgb").index(0), Some(a), a)?,
                    self.colour(&p.key("colours_srgb").index(1), Some(b), b)?,
                ]),
            };
        Ok(TextureSpec {
            kind,
            colours_srgb: colours,
            cell_m: self.positive(&p.key("cell_m"), t.cell_m, "m")?,
        })
    }

    fn table(&self, t: &TableFile) -> Result<TableSpec, ScenarioError> {
        let p = root().key("table");
        let size = [
            self.positive(&p.key("size").index(0), t.size[0], "m")?,
            self.positive(&p.key("size").index(1), t.size[1], "m")?,
        ];
        let centre = t.centre.unwrap_or([0.0; 2]);
        for (k, c) in centre.iter().enumerate() {
            self.finite(&p.key("centre").index(k), *c)?;
        }
        Ok(TableSpec {
            top_z: self.finite(&p.key("top_z"), t.top_z)?,
            size,
            centre,
            thickness: self.positive(&p.key("thickness"), t.thickness.unwrap_or(0.04), "m")?,
            surface: self.surface(&p, t.colour_srgb, t.texture.as_ref(), [0.55, 0.42, 0.30])?,
        })
    }

    fn floor(&self, f: &FloorFile) -> Result<FloorSpec, ScenarioError> {
        let p = root().key("floor");
        Ok(FloorSpec {
            z: self.finite(&p.key("z"), f.z)?,
            size: self.positive(&p.key("size"), f.size.unwrap_or(6.0), "m")?,
            surface: self.surface(&p, f.colour_srgb, f.texture.as_ref(), [0.35, 0.35, 0.37])?,
        })
    }

    fn background(&self, b: Option<&BackgroundFile>) -> Result<BackgroundSpec, ScenarioError> {
        let p = root().key("background");
        let default = [0.08, 0.08, 0.09];
        match b {
            None => Ok(BackgroundSpec {
                surface: SurfaceSpec {
                    colour_srgb: default,
                    texture: None,
                },
            }),
            Some(b) => Ok(BackgroundSpec {
                surface: self.surface(&p, b.colour_srgb, b.texture.as_ref(), default)?,
            }),
        }
    }

    fn light(&self, p: &FieldPath, l: &LightFile) -> Result<LightSpec, ScenarioError> {
        let d = self.direction(&p.key("direction"), l.direction)?;
        Ok(LightSpec {
            direction_world: [d.x, d.y, d.z],
            intensity: l
                .intensity
                .map(|i| self.in_range(&p.key("intensity"), i, 0.0, 10.0, "a light intensity"))
                .transpose()?
                .unwrap_or(1.0),
            colour_srgb: self.colour(&p.key("colour_srgb"), l.colour_srgb, [1.0; 3])?,
            shadows: l.shadows.unwrap_or(true),
        })
    }

    fn camera(&self, p: &FieldPath, c: &CameraFile) -> Result<CameraSpec, ScenarioError> {
        let name = self.name(&p.key("name"), &c.name, "camera")?;
        let side = |k: usize| -> Result<u32, ScenarioError> {
            let v = c.resolution[k];
            u32::try_from(v)
                .ok()
                .filter(|v| (1..=kinematics::camera::MAX_IMAGE_SIDE).contains(v))
                .ok_or_else(|| {
                    self.invalid(
                        &p.key("resolution").index(k),
                        v,
                        format!(
                            "image sides are 1 to {} pixels",
                            kinematics::camera::MAX_IMAGE_SIDE
                        ),
                    )
                })
        };
        let (width, height) = (side(0)?, side(1)?);
        let centre = ((width as f64 - 1.0) / 2.0, (height as f64 - 1.0) / 2.0);
        let cx =
            c.cx.map(|v| self.finite(&p.key("cx"), v))
                .transpose()?
                .unwrap_or(centre.0);
        let cy =
            c.cy.map(|v| self.finite(&p.key("cy"), v))
                .transpose()?
                .unwrap_or(centre.1);
        let (projection, fx, fy) = match c.projection {
            ProjectionKind::Pinhole => {
                self.unused(
                    &p.key("pixels_per_m"),
                    &c.pixels_per_m,
                    "a pinhole camera takes horizontal_fov or fx",
                )?;
                match (c.horizontal_fov, c.fx) {
                    (Some(_), Some(_)) => {
                        return Err(self.invalid(
                            &p.key("fx"),
                            "(given)",
                            "give horizontal_fov or fx/fy, not both",
                        ));
                    }
                    (None, None) => {
                        return Err(self.invalid(
                            &p.key("horizontal_fov"),
                            "(missing)",
                            "give horizontal_fov (angle unit) or fx (pixels)",
                        ));
                    }
                    (Some(fov), None) => {
                        self.unused(&p.key("fy"), &c.fy, "fy goes with fx")?;
                        let fov = self.angle(fov);
                        if !(fov.is_finite() && fov > 0.0 && fov < std::f64::consts::PI * 0.99) {
                            return Err(self.invalid(
                                &p.key("horizontal_fov"),
                                c.horizontal_fov.unwrap_or_default(),
                                "use a field of view between 0 and 178 degrees",
                            ));
                        }
                        let f = width as f64 / 2.0 / (fov / 2.0).tan();
                        (Projection::Pinhole, f, f)
                    }
                    (None, Some(fx)) => {
                        let fx = self.positive(&p.key("fx"), fx, "pixels")?;
                        let fy =
                            c.fy.map(|v| self.positive(&p.key("fy"), v, "pixels"))
                                .transpose()?
                                .unwrap_or(fx);
                        (Projection::Pinhole, fx, fy)
                    }
                }
            }
            ProjectionKind::Orthographic => {
                for (field, given) in [
                    ("horizontal_fov", c.horizontal_fov.is_some()),
                    ("fx", c.fx.is_some()),
                    ("fy", c.fy.is_some()),
                ] {
                    if given {
                        return Err(self.invalid(
                            &p.key(field),
                            "(given)",
                            "an orthographic camera takes pixels_per_m",
                        ));
                    }
                }
                let s = c.pixels_per_m.ok_or_else(|| {
                    self.invalid(
                        &p.key("pixels_per_m"),
                        "(missing)",
                        "an orthographic camera needs pixels_per_m",
                    )
                })?;
                let s = self.positive(&p.key("pixels_per_m"), s, "pixels per metre")?;
                (Projection::Orthographic, s, s)
            }
        };
        let intrinsics = Intrinsics {
            fx,
            fy,
            cx,
            cy,
            width,
            height,
        };
        let camera_error = |source| ScenarioError::Camera {
            at: self.at(p),
            field: p.to_string(),
            source: Box::new(source),
        };
        let camera = match (&c.look_at, &c.pose) {
            (Some(_), Some(_)) => return Err(self.invalid(&p.key("pose"), "(given)", "give look_at or pose, not both")),
            (None, None) => return Err(self.invalid(&p.key("look_at"), "(missing)", "place the camera with look_at = { eye = [..], target = [..] } or pose = { xyz = [..], rpy = [..] } (OpenCV axes: z forward, y down)")),
            (Some(l), None) => {
                let lp = p.key("look_at");
                let eye = Point3::from(self.vector(&lp.key("eye"), l.eye)?);
                let target = Point3::from(self.vector(&lp.key("target"), l.target)?);
                let up = self.vector(&lp.key("up"), l.up.unwrap_or([0.0, 0.0, 1.0]))?;
                Camera::look_at(name, intrinsics, projection, eye, target, up).map_err(camera_error)?
            }
            (None, Some(pose)) => {
                let world_from_camera = self.pose(&p.key("pose"), pose)?;
                Camera::new(name, intrinsics, projection, world_from_camera).map_err(camera_error)?
            }
        };
        let depth = match &c.depth {
            None => DepthSensor::Perfect,
            Some(d) => self.depth_sensor(&p.key("depth"), d)?,
        };
        let colour = match &c.colour {
            None => ColourSensor::Perfect,
            Some(col) => {
                let cp = p.key("colour");
                let sigma = self.in_range(
                    &cp.key("noise_sigma"),
                    col.noise_sigma,
                    0.0,
                    64.0,
                    "a noise standard deviation (8-bit levels)",
                )?;
                let shot = col
                    .shot_noise
                    .map(|s| {
                        self.in_range(
                            &cp.key("shot_noise"),
                            s,
                            0.0,
                            16.0,
                            "a shot-noise variance per level",
                        )
                    })
                    .transpose()?
                    .unwrap_or(0.0);
                if sigma == 0.0 && shot == 0.0 {
                    ColourSensor::Perfect
                } else {
                    ColourSensor::Noisy {
                        sigma: sigma as f32,
                        shot: shot as f32,
                    }
                }
            }
        };
        Ok(CameraSpec {
            camera: Arc::new(camera),
            depth,
            colour,
        })
    }

    fn depth_sensor(
        &self,
        p: &FieldPath,
        d: &DepthSensorFile,
    ) -> Result<DepthSensor, ScenarioError> {
        let overrides = [
            ("min_range_m", d.min_range_m),
            ("max_range_m", d.max_range_m),
            ("baseline_m", d.baseline_m),
            ("focal_px", d.focal_px),
            ("disparity_step_px", d.disparity_step_px),
            ("axial_base_m", d.axial_base_m),
            ("axial_quadratic", d.axial_quadratic),
            ("axial_angle", d.axial_angle),
            ("lateral_base_px", d.lateral_base_px),
            ("lateral_angle_px", d.lateral_angle_px),
            ("max_incidence_deg", d.max_incidence_deg),
            ("discontinuity_fraction", d.discontinuity_fraction),
            ("discontinuity_dropout", d.discontinuity_dropout),
        ];
        match d.model {
            DepthModelKind::Perfect => {
                let given = overrides
                    .iter()
                    .find(|(_, v)| v.is_some())
                    .map(|(f, _)| *f)
                    .or(d.projector_shadow.map(|_| "projector_shadow"));
                if let Some(field) = given {
                    return Err(self.invalid(&p.key(field), "(given)", "a perfect sensor has no parameters; set model = \"kinect_v1\" or remove it"));
                }
                Ok(DepthSensor::Perfect)
            }
            DepthModelKind::KinectV1 => {
                let mut k = KinectV1Params::default();
                let get = |field: &str,
                           v: Option<f64>,
                           lo: f64,
                           hi: f64,
                           default: f64,
                           what: &str|
                 -> Result<f64, ScenarioError> {
                    v.map(|v| self.in_range(&p.key(field), v, lo, hi, what))
                        .transpose()
                        .map(|v| v.unwrap_or(default))
                };
                k.min_range_m = get(
                    "min_range_m",
                    d.min_range_m,
                    0.01,
                    100.0,
                    k.min_range_m,
                    "a range (m)",
                )?;
                k.max_range_m = get(
                    "max_range_m",
                    d.max_range_m,
                    0.01,
                    100.0,
                    k.max_range_m,
                    "a range (m)",
                )?;
                k.baseline_m = get(
                    "baseline_m",
                    d.baseline_m,
                    1e-3,
                    1.0,
                    k.baseline_m,
                    "a baseline (m)",
                )?;
                k.focal_px = get(
                    "focal_px",
                    d.focal_px,
                    1.0,
                    1e5,
                    k.focal_px,
                    "a focal length (px)",
                )?;
                k.disparity_step_px = get(
                    "disparity_step_px",
                    d.disparity_step_px,
                    0.0,
                    10.0,
                    k.disparity_step_px,
                    "a disparity step (px; 0 disables quantisation)",
                )?;
                k.axial_base_m = get(
                    "axial_base_m",
                    d.axial_base_m,
                    0.0,
                    1.0,
                    k.axial_base_m,
                    "a noise level (m)",
                )?;
                k.axial_quadratic = get(
                    "axial_quadratic",
                    d.axial_quadratic,
                    0.0,
                    1.0,
                    k.axial_quadratic,
                    "a coefficient (m per m^2)",
                )?;
                k.axial_angle = get(
                    "axial_angle",
                    d.axial_angle,
                    0.0,
                    1.0,
                    k.axial_angle,
                    "a coefficient",
                )?;
                k.lateral_base_px = get(
                    "lateral_base_px",
                    d.lateral_base_px,
                    0.0,
                    20.0,
                    k.lateral_base_px,
                    "a noise level (px)",
                )?;
                k.lateral_angle_px = get(
                    "lateral_angle_px",
                    d.lateral_angle_px,
                    0.0,
                    20.0,
                    k.lateral_angle_px,
                    "a coefficient (px)",
                )?;
                k.max_incidence_rad = get(
                    "max_incidence_deg",
                    d.max_incidence_deg,
                    1.0,
                    90.0,
                    k.max_incidence_rad.to_degrees(),
                    "an angle (degrees)",
                )?
                .to_radians();
                k.discontinuity_fraction = get(
                    "discontinuity_fraction",
                    d.discontinuity_fraction,
                    0.0,
                    10.0,
                    k.discontinuity_fraction,
                    "a relative depth jump",
                )?;
                k.discontinuity_dropout = get(
                    "discontinuity_dropout",
                    d.discontinuity_dropout,
                    0.0,
                    1.0,
                    k.discontinuity_dropout,
                    "a probability",
                )?;
                k.projector_shadow = d.projector_shadow.unwrap_or(k.projector_shadow);
                if k.min_range_m >= k.max_range_m {
                    return Err(self.invalid(
                        &p.key("max_range_m"),
                        k.max_range_m,
                        format!("must exceed min_range_m ({})", k.min_range_m),
                    ));
                }
                Ok(DepthSensor::KinectV1(k))
            }
        }
    }

    fn physics(&self, f: &PhysicsFile) -> Result<PhysicsSpec, ScenarioError> {
        let p = root().key("physics");
        let gravity = self.vector(&p.key("gravity"), f.gravity.unwrap_or([0.0, 0.0, -9.81]))?;
        if gravity.norm() > 100.0 {
            return Err(self.invalid(
                &p.key("gravity"),
                format!("{:?}", gravity.as_slice()),
                "use a gravity of at most 100 m/s^2",
            ));
        }
        Ok(PhysicsSpec {
            gravity: [gravity.x, gravity.y, gravity.z],
            steps_per_second: f
                .steps_per_second
                .map(|s| {
                    self.in_range(
                        &p.key("steps_per_second"),
                        s,
                        30.0,
                        10_000.0,
                        "a physics rate (steps/s)",
                    )
                })
                .transpose()?
                .unwrap_or(240.0),
            pre_roll_s: f
                .pre_roll_s
                .map(|s| self.in_range(&p.key("pre_roll_s"), s, 0.0, 60.0, "a duration (s)"))
                .transpose()?
                .unwrap_or(0.0),
        })
    }

    fn plausibility(
        &self,
        f: &PlausibilityFile,
        model: &Model,
        objects: &[ObjectSpec],
    ) -> Result<PlausibilitySpec, ScenarioError> {
        let p = root().key("plausibility");
        let tolerance_mm = f
            .tolerance_mm
            .map(|t| self.in_range(&p.key("tolerance_mm"), t, 0.0, 10.0, "a tolerance (mm)"))
            .transpose()?
            .unwrap_or(0.5);
        for (k, pair) in f.allowed_contacts.iter().enumerate() {
            for (j, name) in pair.iter().enumerate() {
                let known = model.link_id(name).is_ok()
                    || objects.iter().any(|o| &o.name == name)
                    || matches!(name.as_str(), "table" | "floor");
                if !known {
                    return Err(self.invalid(
                        &p.key("allowed_contacts").index(k).index(j),
                        format!("\"{name}\""),
                        "name a link of the model, an object, \"table\" or \"floor\"",
                    ));
                }
            }
        }
        Ok(PlausibilitySpec {
            tolerance_m: tolerance_mm * 1e-3,
            allowed_contacts: f.allowed_contacts.clone(),
        })
    }

    fn unique_object_names(
        &self,
        objects: &[ObjectSpec],
        model: &Model,
    ) -> Result<(), ScenarioError> {
        let mut seen = BTreeSet::new();
        for (i, o) in objects.iter().enumerate() {
            let p = root().key("object").index(i).key("name");
            if !seen.insert(o.name.as_str()) {
                return Err(self.invalid(
                    &p,
                    format!("\"{}\"", o.name),
                    "object names must be unique",
                ));
            }
            if model.link_id(&o.name).is_ok() || matches!(o.name.as_str(), "table" | "floor") {
                return Err(self.invalid(
                    &p,
                    format!("\"{}\"", o.name),
                    "the name is taken by a link (or is \"table\"/\"floor\"): choose another",
                ));
            }
        }
        Ok(())
    }
}

/// Sets `name = value` (file units) in the running keyframe state.
fn current_value(
    v: &Validator<'_, '_>,
    p: &FieldPath,
    model: &Model,
    name: &str,
    value: f64,
    current: &mut [f64],
) -> Result<(), ScenarioError> {
    let layout = model.layout();
    let i = layout.index_of(name).ok_or_else(|| {
        v.invalid(
            p,
            format!("\"{name}\""),
            format!(
                "not a state parameter of \"{}\"; it has {}",
                model.name(),
                layout
                    .params()
                    .iter()
                    .filter(|sp| !matches!(sp.kind, ParamKind::BaseQuaternion(_)))
                    .map(|sp| sp.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })?;
    if matches!(layout.params()[i].kind, ParamKind::BaseQuaternion(_)) {
        return Err(v.invalid(p, value, "set the base orientation with base_rotation = { rpy = [..] } (or quaternion_wxyz, or axis and angle)"));
    }
    current[i] = v.param_value(p, model, i, value)?;
    Ok(())
}

fn first_joint_name(model: &Model) -> String {
    model
        .layout()
        .params()
        .iter()
        .find(|p| !p.kind.is_base())
        .map_or_else(String::new, |p| p.name.clone())
}

fn joint_names(model: &Model) -> String {
    model
        .layout()
        .params()
        .iter()
        .filter(|p| !p.kind.is_base())
        .map(|p| p.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The repository's `robots/` folder: the first ancestor of `dir` (itself included) that has
/// one.
fn robots_dir(dir: &Path) -> Option<PathBuf> {
    let absolute = std::fs::canonicalize(dir).ok()?;
    absolute
        .ancestors()
        .map(|a| a.join("robots"))
        .find(|r| r.is_dir())
}
