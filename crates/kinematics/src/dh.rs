//! DH tables in TOML (`*.dh.toml`): standard (distal) or modified (proximal, Craig)
//! Denavit-Hartenberg rows, per-joint limits, mimic joints, link shapes with DigitEyes' extra
//! link-to-shape transform, keypoints and materials.
//!
//! ```toml
//! name = "hand27"
//! convention = "standard"      # or "modified"
//! length_unit = "mm"           # "m" (default), "cm", "mm"
//! angle_unit = "deg"           # "rad" (default), "deg"
//! notes = "where the numbers come from"
//!
//! [base]
//! type = "floating"            # "fixed" (default), "planar", "floating"
//! link = "palm"
//! xyz = [0, 0, 0]              # fixed: world_from_root; planar: world_from_plane
//! rpy = [0, 0, 0]
//!
//! [[material]]
//! name = "skin"
//! srgb = [0.80, 0.60, 0.48]
//!
//! [[link]]                     # the root and any link that needs shapes without a joint
//! name = "palm"
//! shape = [{ type = "box", size = [80, 90, 20], material = "skin" }]
//!
//! [[joint]]
//! name = "index_mcp_abd"
//! parent = "palm"
//! child = "index_abd"          # created if not declared under [[link]]
//! type = "revolute"            # revolute (default), continuous, prismatic, fixed
//! origin = { xyz = [38, 25, 0], rpy = [0, 0, 0] }  # fixed placement before the DH row
//! theta = 0                    # DH offsets; the joint value adds to theta (revolute) or d
//! d = 0                        # (prismatic)
//! a = 0
//! alpha = 90
//! limits = [-15, 15]
//! mimic = { joint = "...", multiplier = 1.0, offset = 0.0 }
//! shape = [{ type = "cylinder", radius = 10, length = 45, frame = "joint", xyz = [22.5, 0, 0], rpy = [0, 90, 0] }]
//! keypoint = [{ name = "index_pip", xyz = [0, 0, 0] }]
//! ```
//!
//! A standard row maps the parent link frame to the child's as
//! `origin Rz(theta + q) Tz(d) Tx(a) Rx(alpha)`; a modified row as
//! `origin Rx(alpha) Tx(a) Rz(theta + q) Tz(d)`. Shapes are placed in the child link frame
//! (`frame = "link"`, default) or in the *joint frame* right after the joint's motion
//! (`frame = "joint"`): for a standard row that is DigitEyes' shape frame, "after the first
//! transform" `Rz(theta + q)`, where a finger link's cylinder runs along +x from the joint.

use crate::error::ModelError;
use crate::model::{
    JointLimits, JointSpec, JointType, KeypointSpec, LinkSpec, MimicSpec, Model, ModelBuilder,
};
use crate::pose::{
    Pose, dh_modified, dh_standard, pose_from_parts, pose_from_xyz_rpy, rotation_about,
};
use crate::shape::{Shape, ShapeKind};
use crate::state::BaseKind;
use nalgebra::{Point3, Vector3};
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DhFile {
    name: String,
    #[serde(default)]
    convention: Convention,
    #[serde(default)]
    length_unit: LengthUnit,
    #[serde(default)]
    angle_unit: AngleUnit,
    #[serde(default)]
    #[allow(dead_code)]
    notes: Option<String>,
    #[serde(default)]
    base: BaseToml,
    #[serde(default)]
    material: Vec<MaterialToml>,
    #[serde(default)]
    link: Vec<Spanned<LinkToml>>,
    #[serde(default)]
    joint: Vec<Spanned<JointToml>>,
}

#[derive(Deserialize, Default, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum Convention {
    #[default]
    Standard,
    Modified,
}

#[derive(Deserialize, Default, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum LengthUnit {
    #[default]
    M,
    Cm,
    Mm,
}

#[derive(Deserialize, Default, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum AngleUnit {
    #[default]
    Rad,
    Deg,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct BaseToml {
    #[serde(default, rename = "type")]
    kind: BaseType,
    link: Option<String>,
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy: [f64; 3],
    /// Limits of the base's position parameters (planar x, y, yaw or floating tx, ty, tz).
    #[serde(default)]
    limits: Vec<[f64; 2]>,
}

#[derive(Deserialize, Default, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum BaseType {
    #[default]
    Fixed,
    Planar,
    Floating,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialToml {
    name: String,
    srgb: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LinkToml {
    name: String,
    #[serde(default)]
    shape: Vec<ShapeToml>,
    #[serde(default)]
    keypoint: Vec<KeypointToml>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OriginToml {
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MimicToml {
    joint: String,
    #[serde(default = "one")]
    multiplier: f64,
    #[serde(default)]
    offset: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Deserialize, Default, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum JointTypeToml {
    #[default]
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointToml {
    name: String,
    parent: String,
    child: String,
    #[serde(default, rename = "type")]
    kind: JointTypeToml,
    origin: Option<OriginToml>,
    #[serde(default)]
    theta: f64,
    #[serde(default)]
    d: f64,
    #[serde(default)]
    a: f64,
    #[serde(default)]
    alpha: f64,
    limits: Option<[f64; 2]>,
    mimic: Option<MimicToml>,
    #[serde(default)]
    shape: Vec<ShapeToml>,
    #[serde(default)]
    keypoint: Vec<KeypointToml>,
}

#[derive(Deserialize, Default, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum ShapeFrame {
    #[default]
    Link,
    Joint,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShapeToml {
    #[serde(rename = "type")]
    kind: ShapeTypeToml,
    radius: Option<f64>,
    length: Option<f64>,
    size: Option<[f64; 3]>,
    file: Option<String>,
    scale: Option<[f64; 3]>,
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy: [f64; 3],
    #[serde(default)]
    frame: ShapeFrame,
    material: Option<String>,
    /// Visual only (`"visual"`), collision only (`"collision"`) or both (default).
    #[serde(default)]
    role: ShapeRole,
}

#[derive(Deserialize, Default, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum ShapeRole {
    #[default]
    Both,
    Visual,
    Collision,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "snake_case")]
enum ShapeTypeToml {
    Sphere,
    Cylinder,
    Capsule,
    Hemisphere,
    CappedCylinder,
    Box,
    Mesh,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KeypointToml {
    name: String,
    #[serde(default)]
    xyz: [f64; 3],
    /// `"link"` (default) or `"joint"`, as for shapes.
    #[serde(default)]
    frame: ShapeFrame,
}

/// 1-based (line, column) of a byte offset.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Reads a DH table file.
pub fn load_dh(path: &Path) -> Result<Model, ModelError> {
    let text = crate::limits::read_model_text(path, crate::limits::MAX_MODEL_BYTES)?;
    parse_dh(&text, path)
}

struct Units {
    length: f64,
    angle: f64,
}

impl Units {
    fn xyz(&self, v: [f64; 3]) -> Vector3<f64> {
        Vector3::from(v) * self.length
    }
    fn pose(&self, xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
        pose_from_xyz_rpy((self.xyz(xyz)).into(), rpy.map(|a| a * self.angle))
    }
}

/// Parses DH TOML text; `path` is used in messages and to resolve mesh files.
pub fn parse_dh(text: &str, path: &Path) -> Result<Model, ModelError> {
    let toml_err = |offset: usize, message: String| {
        let (line, column) = line_col(text, offset);
        ModelError::Toml {
            path: path.to_path_buf(),
            line,
            column,
            message,
        }
    };
    let file: DhFile = toml::from_str(text).map_err(|e| {
        let offset = e.span().map_or(0, |s| s.start);
        toml_err(offset, e.message().trim().to_string())
    })?;
    let units = Units {
        length: match file.length_unit {
            LengthUnit::M => 1.0,
            LengthUnit::Cm => 0.01,
            LengthUnit::Mm => 0.001,
        },
        angle: match file.angle_unit {
            AngleUnit::Rad => 1.0,
            AngleUnit::Deg => std::f64::consts::PI / 180.0,
        },
    };
    // a tree of J joints has J + 1 links; [[link]] entries may also name links no joint has
    let links = file.link.len().max(file.joint.len() + 1);
    crate::limits::check_link_count(path, links, crate::limits::MAX_LINKS)?;
    let mut b = ModelBuilder::new(file.name.clone(), path);
    for m in &file.material {
        b.material(&m.name, Some(m.srgb));
    }
    b.base = match file.base.kind {
        BaseType::Fixed => BaseKind::Fixed,
        BaseType::Planar => BaseKind::Planar,
        BaseType::Floating => BaseKind::Floating,
    };
    b.world_from_base = units.pose(file.base.xyz, file.base.rpy);
    b.base_limits = file
        .base
        .limits
        .iter()
        .enumerate()
        .map(|(k, [lo, hi])| {
            let scale = if b.base == BaseKind::Planar && k == 2 {
                units.angle
            } else {
                units.length
            };
            (lo * scale, hi * scale)
        })
        .collect();
    let ctx = Ctx {
        path,
        units: &units,
        text,
    };

    let mut links: Vec<LinkSpec> = Vec::new();
    let mut link_lines = std::collections::HashMap::new();
    if let Some(root) = &file.base.link
        && !file.link.iter().any(|l| &l.get_ref().name == root)
    {
        links.push(LinkSpec {
            name: root.clone(),
            ..Default::default()
        });
    }
    for l in &file.link {
        let line = line_col(text, l.span().start).0;
        let spec = l.get_ref();
        link_lines.insert(spec.name.clone(), line);
        let mut link = LinkSpec {
            name: spec.name.clone(),
            line: Some(line),
            ..Default::default()
        };
        add_shapes(
            &mut link,
            &spec.shape,
            &Pose::identity(),
            &ctx,
            &mut b,
            line,
        )?;
        for k in &spec.keypoint {
            b.keypoints
                .push(keypoint(k, &spec.name, &Pose::identity(), &units, line));
        }
        links.push(link);
    }
    for j in &file.joint {
        let line = line_col(text, j.span().start).0;
        let spec = j.get_ref();
        check_row(spec).map_err(|message| ModelError::Toml {
            path: path.to_path_buf(),
            line,
            column: 1,
            message: format!("joint \"{}\": {message}", spec.name),
        })?;
        let joint = joint_spec(spec, file.convention, &units, line);
        let joint_from_link = joint.joint_from_child.inverse();
        let child = match links.iter_mut().position(|l| l.name == spec.child) {
            Some(i) => i,
            None => {
                links.push(LinkSpec {
                    name: spec.child.clone(),
                    line: Some(line),
                    ..Default::default()
                });
                links.len() - 1
            }
        };
        add_shapes(
            &mut links[child],
            &spec.shape,
            &joint_from_link,
            &ctx,
            &mut b,
            line,
        )?;
        for k in &spec.keypoint {
            b.keypoints
                .push(keypoint(k, &spec.child, &joint_from_link, &units, line));
        }
        b.joints.push(joint);
    }
    if let Some(root) = &file.base.link
        && b.joints.iter().any(|j| &j.child == root)
    {
        let line = link_lines.get(root).copied().unwrap_or(1);
        return Err(ModelError::Toml {
            path: path.to_path_buf(),
            line,
            column: 1,
            message: format!(
                "base.link \"{root}\" is the child of a joint; the base link must be the root"
            ),
        });
    }
    b.links = links;
    b.build()
}

struct Ctx<'a> {
    path: &'a Path,
    units: &'a Units,
    #[allow(dead_code)]
    text: &'a str,
}

/// The row's numbers in the file's own units: finite, limits ordered (the model builder
/// checks them again after conversion, but would show radians and metres).
fn check_row(j: &JointToml) -> Result<(), String> {
    let origin = j.origin.as_ref();
    let numbers = [
        ("theta", j.theta),
        ("d", j.d),
        ("a", j.a),
        ("alpha", j.alpha),
    ];
    let origin_numbers = origin.into_iter().flat_map(|o| {
        let xyz = o.xyz.iter().map(|v| ("origin.xyz", *v));
        xyz.chain(o.rpy.iter().map(|v| ("origin.rpy", *v)))
    });
    if let Some((field, v)) = numbers
        .into_iter()
        .chain(origin_numbers)
        .find(|(_, v)| !v.is_finite())
    {
        return Err(format!("{field} = {v} is invalid; use a finite number"));
    }
    match j.limits {
        Some([lower, upper]) if !(lower.is_finite() && upper.is_finite() && lower <= upper) => {
            Err(format!(
                "limits = [{lower}, {upper}] is invalid; give finite [lower, upper] with \
                 lower <= upper, in the file's units"
            ))
        }
        _ => Ok(()),
    }
}

fn joint_spec(j: &JointToml, convention: Convention, u: &Units, line: usize) -> JointSpec {
    let origin = j
        .origin
        .as_ref()
        .map_or_else(Pose::identity, |o| u.pose(o.xyz, o.rpy));
    let (theta, d, a, alpha) = (
        j.theta * u.angle,
        j.d * u.length,
        j.a * u.length,
        j.alpha * u.angle,
    );
    let z = Vector3::z_axis();
    let rz = |t: f64| pose_from_parts(Vector3::zeros(), rotation_about(&z, t));
    let tz = |t: f64| crate::pose::translation(Vector3::new(0.0, 0.0, t));
    let joint_type = match j.kind {
        JointTypeToml::Revolute => JointType::Revolute,
        JointTypeToml::Continuous => JointType::Continuous,
        JointTypeToml::Prismatic => JointType::Prismatic,
        JointTypeToml::Fixed => JointType::Fixed,
    };
    // Split the DH row into (fixed part before the motion, motion about/along z, fixed tail).
    let (pre, tail) = match (convention, joint_type) {
        (Convention::Standard, JointType::Prismatic) => {
            (rz(theta) * tz(d), dh_standard(0.0, 0.0, a, alpha))
        }
        (Convention::Standard, JointType::Fixed) => {
            (dh_standard(theta, d, a, alpha), Pose::identity())
        }
        (Convention::Standard, _) => (rz(theta), dh_standard(0.0, d, a, alpha)),
        (Convention::Modified, JointType::Prismatic) => {
            (dh_modified(alpha, a, theta, d), Pose::identity())
        }
        (Convention::Modified, JointType::Fixed) => {
            (dh_modified(alpha, a, theta, d), Pose::identity())
        }
        (Convention::Modified, _) => (dh_modified(alpha, a, theta, 0.0), tz(d)),
    };
    let limit_scale = if joint_type == JointType::Prismatic {
        u.length
    } else {
        u.angle
    };
    JointSpec {
        name: j.name.clone(),
        joint_type,
        parent: j.parent.clone(),
        child: j.child.clone(),
        parent_from_joint: origin * pre,
        joint_from_child: tail,
        axis: Vector3::z(),
        limits: j.limits.map(|[lo, hi]| JointLimits {
            lower: lo * limit_scale,
            upper: hi * limit_scale,
        }),
        mimic: j.mimic.as_ref().map(|m| MimicSpec {
            joint: m.joint.clone(),
            multiplier: m.multiplier,
            offset: m.offset * limit_scale,
        }),
        line: Some(line),
    }
}

fn keypoint(
    k: &KeypointToml,
    link: &str,
    joint_from_link_inv: &Pose,
    u: &Units,
    line: usize,
) -> KeypointSpec {
    let p = Point3::from(u.xyz(k.xyz));
    let point_in_link = match k.frame {
        ShapeFrame::Link => p,
        ShapeFrame::Joint => joint_from_link_inv * p,
    };
    KeypointSpec {
        name: k.name.clone(),
        link: link.to_string(),
        point_in_link,
        line: Some(line),
    }
}

fn add_shapes(
    link: &mut LinkSpec,
    shapes: &[ShapeToml],
    link_from_joint: &Pose,
    ctx: &Ctx,
    b: &mut ModelBuilder,
    line: usize,
) -> Result<(), ModelError> {
    for s in shapes {
        let material = match &s.material {
            Some(name) => {
                if !b.materials.iter().any(|m| &m.name == name) {
                    return Err(ModelError::Toml {
                        path: ctx.path.to_path_buf(),
                        line,
                        column: 1,
                        message: format!(
                            "shape material \"{name}\" is not declared; add [[material]] name = \"{name}\" srgb = [r, g, b]"
                        ),
                    });
                }
                b.material(name, None)
            }
            None => b.material("default", None),
        };
        let kind = shape_kind(s, ctx, line)?;
        let placed = ctx.units.pose(s.xyz, s.rpy);
        let link_from_shape = match s.frame {
            ShapeFrame::Link => placed,
            ShapeFrame::Joint => link_from_joint * placed,
        };
        let shape = Shape {
            kind,
            link_from_shape,
            material,
        };
        if s.role != ShapeRole::Collision {
            link.visuals.push(shape.clone());
        }
        if s.role != ShapeRole::Visual {
            link.collisions.get_or_insert_with(Vec::new).push(shape);
        }
    }
    Ok(())
}

fn shape_kind(s: &ShapeToml, ctx: &Ctx, line: usize) -> Result<ShapeKind, ModelError> {
    let need = |field: &str, v: Option<f64>| {
        v.map(|x| x * ctx.units.length)
            .ok_or_else(|| ModelError::Toml {
                path: ctx.path.to_path_buf(),
                line,
                column: 1,
                message: format!("a shape of this type needs `{field}`"),
            })
    };
    Ok(match s.kind {
        ShapeTypeToml::Sphere => ShapeKind::Sphere {
            radius: need("radius", s.radius)?,
        },
        ShapeTypeToml::Hemisphere => ShapeKind::Hemisphere {
            radius: need("radius", s.radius)?,
        },
        ShapeTypeToml::Cylinder => ShapeKind::Cylinder {
            radius: need("radius", s.radius)?,
            length: need("length", s.length)?,
        },
        ShapeTypeToml::Capsule => ShapeKind::Capsule {
            radius: need("radius", s.radius)?,
            length: need("length", s.length)?,
        },
        ShapeTypeToml::CappedCylinder => ShapeKind::CappedCylinder {
            radius: need("radius", s.radius)?,
            length: need("length", s.length)?,
        },
        ShapeTypeToml::Box => {
            let size = s.size.ok_or_else(|| ModelError::Toml {
                path: ctx.path.to_path_buf(),
                line,
                column: 1,
                message: "a box needs `size = [x, y, z]`".into(),
            })?;
            ShapeKind::Box {
                half_extents: ctx.units.xyz(size) / 2.0,
            }
        }
        ShapeTypeToml::Mesh => {
            let file = s.file.as_ref().ok_or_else(|| ModelError::Toml {
                path: ctx.path.to_path_buf(),
                line,
                column: 1,
                message: "a mesh needs `file = \"relative/path.stl\"`".into(),
            })?;
            let mesh_err = |message: String| ModelError::Mesh {
                path: ctx.path.to_path_buf(),
                mesh: file.clone(),
                message: format!("line {line}: {message}"),
            };
            let base = crate::urdf::mesh_folder(ctx.path);
            let resolved =
                crate::mesh::resolve_mesh_path(&base, file).map_err(|e| mesh_err(e.to_string()))?;
            let scale = s.scale.unwrap_or([1.0; 3]).map(|v| v * ctx.units.length);
            let mesh =
                crate::mesh::load_mesh(&resolved, scale).map_err(|e| mesh_err(e.to_string()))?;
            ShapeKind::Mesh(Arc::new(mesh))
        }
    })
}
