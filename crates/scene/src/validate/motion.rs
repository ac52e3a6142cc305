//! Validation of `[motion]`: keyframes become per-parameter tracks, scripts become blends
//! (reach targets solved by inverse kinematics here, at load time) and palm rotations.

use super::{Validator, root};
use crate::error::ScenarioError;
use crate::ik::{self, ReachGoal};
use crate::motion::{Motion, Script};
use crate::schema::*;
use crate::spans::FieldPath;
use crate::trajectory::{Profile, RotationTrack, ScalarTrack, Window};
use kinematics::{BaseKind, Model, ParamKind, Pose};
use nalgebra::{Point3, Vector3};
use std::sync::Arc;

/// A reach is accepted when IK gets this close (m)...
const REACH_POSITION_TOLERANCE_M: f64 = 1e-3;
/// ... and this close in orientation (rad).
const REACH_ROTATION_TOLERANCE_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// Fields each script kind uses (besides `type`, `start_s`, `duration_s`, `profile`,
/// `cycles`); any other given field is refused.
const SCRIPT_FIELDS: [(ScriptKind, &[&str]); 4] = [
    (ScriptKind::FingerFlexion, &["joints", "target", "fraction"]),
    (ScriptKind::GraspClosure, &["joints", "target", "fraction"]),
    (ScriptKind::PalmRotation, &["axis", "angle", "pivot"]),
    (
        ScriptKind::Reach,
        &["link", "point", "target_xyz", "target_rpy", "joints"],
    ),
];

impl Validator<'_, '_> {
    pub(super) fn motion(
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
        self.refuse_unused_script_fields(p, s)?;
        match s.kind {
            ScriptKind::FingerFlexion => self.blend_script(p, s, model, ProfileKind::ThereAndBack),
            ScriptKind::GraspClosure => self.blend_script(p, s, model, ProfileKind::Ramp),
            ScriptKind::PalmRotation => self.palm_rotation_script(p, s, model),
            ScriptKind::Reach => self.reach_script(p, index, s, model, below),
        }
    }

    /// Refuses the fields a script's kind does not use.
    fn refuse_unused_script_fields(
        &self,
        p: &FieldPath,
        s: &ScriptFile,
    ) -> Result<(), ScenarioError> {
        let given = [
            ("joints", s.joints.is_some()),
            ("target", s.target.is_some()),
            ("fraction", s.fraction.is_some()),
            ("axis", s.axis.is_some()),
            ("angle", s.angle.is_some()),
            ("pivot", s.pivot.is_some()),
            ("link", s.link.is_some()),
            ("point", s.point.is_some()),
            ("target_xyz", s.target_xyz.is_some()),
            ("target_rpy", s.target_rpy.is_some()),
        ];
        let uses = SCRIPT_FIELDS
            .iter()
            .find(|(k, _)| *k == s.kind)
            .map_or(&[][..], |(_, f)| f);
        match given
            .iter()
            .find(|(field, is)| *is && !uses.contains(field))
        {
            Some((field, _)) => Err(self.invalid(
                &p.key(field),
                "(given)",
                format!("remove it: a {} script does not use {field}", s.kind.name()),
            )),
            None => Ok(()),
        }
    }

    /// finger_flexion and grasp_closure: joints towards targets or a fraction of their range.
    fn blend_script(
        &self,
        p: &FieldPath,
        s: &ScriptFile,
        model: &Model,
        default_profile: ProfileKind,
    ) -> Result<Script, ScenarioError> {
        let window = self.window(p, s, default_profile)?;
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
            (Some(_), Some(_)) => {
                return Err(self.invalid(
                    &p.key("fraction"),
                    "(given)",
                    "give target or fraction, not both",
                ));
            }
            (None, None) => {
                return Err(self.invalid(
                    &p.key("target"),
                    "(missing)",
                    "give target = [one value per joint] or fraction = 0..1 of each joint's range",
                ));
            }
            (Some(values), None) => self.targets(&p.key("target"), model, &params, values)?,
            (None, Some(fraction)) => {
                self.fraction_targets(&p.key("fraction"), model, &params, fraction)?
            }
        };
        Ok(Script::Blend {
            kind: s.kind.name(),
            params,
            targets,
            window,
        })
    }

    /// One target per joint, in file units, within the joints' limits.
    fn targets(
        &self,
        p: &FieldPath,
        model: &Model,
        params: &[usize],
        values: &[f64],
    ) -> Result<Vec<f64>, ScenarioError> {
        if values.len() != params.len() {
            return Err(self.invalid(
                p,
                format!("{} value(s)", values.len()),
                format!("give one value per joint ({})", params.len()),
            ));
        }
        params
            .iter()
            .zip(values)
            .enumerate()
            .map(|(k, (&param, &v))| self.param_value(&p.index(k), model, param, v))
            .collect()
    }

    /// `lower + fraction (upper - lower)` for every joint.
    fn fraction_targets(
        &self,
        p: &FieldPath,
        model: &Model,
        params: &[usize],
        fraction: f64,
    ) -> Result<Vec<f64>, ScenarioError> {
        let fraction = self.in_range(p, fraction, 0.0, 1.0, "a fraction of each joint's range")?;
        params
            .iter()
            .map(|&param| {
                let sp = &model.layout().params()[param];
                if sp.lower.is_finite() && sp.upper.is_finite() {
                    Ok(sp.lower + fraction * (sp.upper - sp.lower))
                } else {
                    Err(self.invalid(
                        p,
                        fraction,
                        format!(
                            "joint \"{}\" has no limits to take a fraction of; give target instead",
                            sp.name
                        ),
                    ))
                }
            })
            .collect()
    }

    /// palm_rotation: about a world axis for a floating base, about the plane's normal for a
    /// planar base.
    fn palm_rotation_script(
        &self,
        p: &FieldPath,
        s: &ScriptFile,
        model: &Model,
    ) -> Result<Script, ScenarioError> {
        let window = self.window(p, s, ProfileKind::Ramp)?;
        let angle = s
            .angle
            .ok_or_else(|| self.invalid(&p.key("angle"), "(missing)", "give the rotation angle"))?;
        let angle_rad = self.angle(self.finite(&p.key("angle"), angle)?);
        match model.layout().base() {
            BaseKind::Fixed => Err(self.invalid(
                &p.key("type"),
                "\"palm_rotation\"",
                format!("model \"{}\" has a fixed base: rotate it with joint keyframes or reach scripts", model.name()),
            )),
            BaseKind::Planar => {
                self.unused(&p.key("pivot"), &s.pivot, "a planar base turns about its own origin")?;
                let sign = match s.axis {
                    None => 1.0,
                    Some(given) => {
                        let a = self.direction(&p.key("axis"), given)?;
                        if a.x.abs() > 1e-9 || a.y.abs() > 1e-9 {
                            return Err(self.invalid(
                                &p.key("axis"),
                                format!("{given:?}"),
                                "a planar base turns about the plane's normal: give [0, 0, 1] or [0, 0, -1], or leave axis out",
                            ));
                        }
                        a.z.signum()
                    }
                };
                Ok(Script::PalmRotation { axis: Vector3::z_axis(), angle_rad: sign * angle_rad, pivot: None, window })
            }
            BaseKind::Floating => {
                let axis = s.axis.ok_or_else(|| {
                    self.invalid(&p.key("axis"), "(missing)", "give the world axis to turn about, e.g. [0, 0, 1]")
                })?;
                let axis = self.direction(&p.key("axis"), axis)?;
                let pivot = s.pivot.map(|v| self.vector(&p.key("pivot"), v).map(Point3::from)).transpose()?;
                Ok(Script::PalmRotation { axis, angle_rad, pivot, window })
            }
        }
    }

    /// reach: inverse kinematics at the window's end, from the state the scripts before this
    /// one give then; the joints then blend towards the solution.
    fn reach_script(
        &self,
        p: &FieldPath,
        index: usize,
        s: &ScriptFile,
        model: &Model,
        below: &Motion,
    ) -> Result<Script, ScenarioError> {
        let window = self.window(p, s, ProfileKind::Ramp)?;
        let link_name = s.link.as_deref().ok_or_else(|| {
            self.invalid(
                &p.key("link"),
                "(missing)",
                "name the link that reaches, e.g. the palm",
            )
        })?;
        let link = model
            .link_id(link_name)
            .map_err(|e| self.invalid(&p.key("link"), format!("\"{link_name}\""), e.to_string()))?;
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
        let layout = model.layout();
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
