//! From the file's schema types to a [`Scenario`]: every field checked, units converted
//! (angles to radians), paths resolved, the motion compiled.
//!
//! Each check reports the field's path and line through [`SourceMap`] and says what a valid
//! value is. Nothing here panics on any input: numbers are checked for finiteness before use,
//! indices come from validated names.
//!
//! This module holds the validator's helpers, the top level, the body, poses, physics and
//! plausibility settings; [`motion`] the keyframes and scripts, [`objects`] objects, the
//! environment and lights, [`cameras`] cameras and their sensors.

mod cameras;
mod motion;
mod objects;

use crate::error::{Location, ScenarioError};
use crate::scenario::*;
use crate::schema::*;
use crate::spans::{FieldPath, SourceMap};
use crate::truth::SceneSequence;
use kinematics::mesh::resolve_mesh_path;
use kinematics::{BaseKind, Model, Pose};
use nalgebra::{Quaternion, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::BTreeSet;
use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Most frames a scenario may have.
pub const MAX_FRAMES: usize = 100_000;
/// Highest frame rate accepted (Hz).
const MAX_FRAME_RATE_HZ: f64 = 1000.0;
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
        let targets = f
            .targets
            .as_ref()
            .map(|t| self.target_table(t, &model))
            .transpose()?;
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
            targets,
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

    /// `[targets]`: known link and keypoint names, a positive threshold.
    fn target_table(
        &self,
        f: &crate::schema::TargetsFile,
        model: &Model,
    ) -> Result<crate::targets::TargetsSpec, ScenarioError> {
        let p = root().key("targets");
        let min_visible_px = match f.min_visible_px {
            Some(v) => u32::try_from(v)
                .ok()
                .filter(|v| (1..=1_000_000).contains(v))
                .ok_or_else(|| {
                    self.invalid(&p.key("min_visible_px"), v, "use 1 to 1000000 pixels")
                })?,
            None => 40,
        };
        let mut targets = Vec::new();
        for (label, t) in [
            ("face", &f.face),
            ("left_hand", &f.left_hand),
            ("right_hand", &f.right_hand),
        ] {
            let Some(t) = t else { continue };
            let tp = p.key(label);
            if t.links.is_empty() {
                return Err(self.invalid(&tp.key("links"), "[]", "name at least one link"));
            }
            let links = t
                .links
                .iter()
                .enumerate()
                .map(|(i, name)| {
                    model.link_id(name).map(|id| id.0).map_err(|_| {
                        self.invalid(
                            &tp.key("links").index(i),
                            format!("\"{name}\""),
                            "name a link of the model",
                        )
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            let keypoint = model
                .keypoints()
                .iter()
                .position(|k| k.name == t.keypoint)
                .ok_or_else(|| {
                    self.invalid(
                        &tp.key("keypoint"),
                        format!("\"{}\"", t.keypoint),
                        "name a keypoint of the model",
                    )
                })?;
            targets.push(crate::targets::TargetSpec {
                label: label.to_string(),
                links,
                keypoint,
            });
        }
        if targets.is_empty() {
            return Err(self.invalid(
                &p,
                "(no target)",
                "add [targets.face], [targets.left_hand] or [targets.right_hand]",
            ));
        }
        Ok(crate::targets::TargetsSpec {
            min_visible_px,
            targets,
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

/// The repository's `robots/` folder: the first ancestor of `dir` (itself included) that has
/// one.
fn robots_dir(dir: &Path) -> Option<PathBuf> {
    let absolute = std::fs::canonicalize(dir).ok()?;
    absolute
        .ancestors()
        .map(|a| a.join("robots"))
        .find(|r| r.is_dir())
}
