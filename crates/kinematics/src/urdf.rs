//! URDF reading (through urdf-rs) and writing.
//!
//! Supported: links with visual and collision boxes, cylinders, capsules (URDF 1.1), spheres
//! and meshes (Collada, STL, OBJ, glTF; `package://` and relative references resolved and
//! contained as [`crate::options`] describes), materials with colours, inertials, and
//! revolute, continuous, prismatic, fixed and mimic joints (mimic chains compose). A `floating`
//! or `planar` joint from a root link named `world` becomes the model's floating or planar
//! base. Elements that are not kinematics (`<gazebo>`, `<transmission>`, `<ros2_control>`,
//! any unknown element or attribute) are ignored, and so is a `xmlns:xacro` declaration on a
//! file xacro generated: only real xacro content (`<xacro:...>` elements, `${...}` and `$(...)`
//! substitutions) is refused, naming its line. artrack's extension: `<keypoint name=".."
//! xyz=".."/>` inside a `<link>` (or with a `link=".."` attribute under `<robot>`) declares a
//! named keypoint; other URDF readers ignore it. Refused with a clear error: spherical joints,
//! floating or planar joints elsewhere than at the root.

use crate::LoadedModel;
use crate::error::ModelError;
use crate::mesh::load_mesh;
use crate::model::{
    Inertial, JointLimits, JointSpec, JointType, KeypointSpec, LinkSpec, MimicSpec, Model,
    ModelBuilder,
};
use crate::options::{LoadOptions, MeshPolicy, MeshResolver};
use crate::pose::{Pose, pose_from_xyz_rpy, rpy_of};
use crate::shape::{Shape, ShapeKind};
use crate::state::BaseKind;
use nalgebra::{Matrix3, Point3, Vector3};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Reads a URDF file with the default [`LoadOptions`] (every mesh required).
pub fn load_urdf(path: &Path) -> Result<Model, ModelError> {
    load_urdf_with(path, &LoadOptions::default()).map(|l| l.model)
}

/// Reads a URDF file with `options`; skipped meshes are listed in the result's warnings.
pub fn load_urdf_with(path: &Path, options: &LoadOptions) -> Result<LoadedModel, ModelError> {
    let text = crate::limits::read_model_text(path, options.limits.max_model_bytes)?;
    parse_urdf_with(&text, path, options)
}

/// Parses URDF text; `path` is used in messages and `base_dir` to resolve relative meshes.
pub fn parse_urdf(text: &str, path: &Path, base_dir: &Path) -> Result<Model, ModelError> {
    let name = path
        .file_name()
        .map_or_else(|| PathBuf::from("model.urdf"), PathBuf::from);
    let model_file = base_dir.join(name);
    parse_at(text, path, &model_file, &LoadOptions::default()).map(|l| l.model)
}

/// Parses URDF text read from `path` (its folder and ancestors resolve meshes) with `options`.
pub fn parse_urdf_with(
    text: &str,
    path: &Path,
    options: &LoadOptions,
) -> Result<LoadedModel, ModelError> {
    parse_at(text, path, path, options)
}

/// The first piece of xacro content in the document: its line and what it is.
fn xacro_content(doc: &roxmltree::Document) -> Option<(usize, String)> {
    let line = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row as usize;
    for n in doc.descendants() {
        if n.is_element() {
            let tag = n.tag_name();
            if tag.namespace().is_some_and(|ns| ns.contains("xacro")) {
                return Some((line(n), format!("the element <xacro:{}>", tag.name())));
            }
            for a in n.attributes() {
                if let Some(expr) = substitution(a.value()) {
                    return Some((
                        line(n),
                        format!("the attribute {}=\"{}\" ({expr})", a.name(), a.value()),
                    ));
                }
            }
        } else if n.is_text()
            && let Some(expr) = n.text().and_then(substitution)
        {
            return Some((
                line(n),
                format!("the text \"{}\" ({expr})", n.text().unwrap_or("").trim()),
            ));
        }
    }
    None
}

/// Whether a value holds a xacro expression `${...}` or substitution `$(...)`.
fn substitution(value: &str) -> Option<&'static str> {
    if value.contains("${") {
        Some("a xacro expression")
    } else if value.contains("$(") {
        Some("a xacro substitution")
    } else {
        None
    }
}

/// The line of the first `<xacro:` in text that does not parse (an undeclared prefix).
fn xacro_prefix_line(text: &str) -> Option<usize> {
    let at = text.find("<xacro:")?;
    Some(text[..at].matches('\n').count() + 1)
}

fn parse_at(
    text: &str,
    path: &Path,
    model_file: &Path,
    options: &LoadOptions,
) -> Result<LoadedModel, ModelError> {
    if path.to_string_lossy().ends_with(".xacro") {
        return Err(ModelError::Xacro {
            path: path.to_path_buf(),
            line: None,
            what: "the file is a .xacro macro file".into(),
        });
    }
    let doc = roxmltree::Document::parse(text).map_err(|e| match xacro_prefix_line(text) {
        Some(line) => ModelError::Xacro {
            path: path.to_path_buf(),
            line: Some(line),
            what: "a <xacro:...> element".into(),
        },
        None => ModelError::Urdf {
            path: path.to_path_buf(),
            message: e.to_string(),
        },
    })?;
    let root = doc.root_element();
    if let Some((line, what)) = xacro_content(&doc) {
        return Err(ModelError::Xacro {
            path: path.to_path_buf(),
            line: Some(line),
            what,
        });
    }
    if root.tag_name().name() != "robot" {
        return Err(ModelError::Urdf {
            path: path.to_path_buf(),
            message: format!(
                "the root element is <{}>, not <robot>",
                root.tag_name().name()
            ),
        });
    }
    let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Urdf {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    crate::limits::check_link_count(path, robot.links.len(), options.limits.max_links)?;
    let lines = LineIndex { doc: &doc };
    let mut b = ModelBuilder::new(robot.name.clone(), path);
    for m in &robot.materials {
        if let Some(c) = &m.color {
            b.material_at(
                describe("material", &m.name, None),
                "rgba",
                &m.name,
                Some([c.rgba[0], c.rgba[1], c.rgba[2]]),
            );
        }
    }
    let mut ctx = Ctx {
        path,
        resolver: MeshResolver {
            model_file,
            options,
        },
        warnings: Vec::new(),
    };
    let base = base_of(&robot, &ctx, &lines)?;
    b.base = base.kind;
    b.world_from_base = base.world_from_base;
    let skip_link = base.world_joint.map(|_| "world");
    for link in robot
        .links
        .iter()
        .filter(|l| Some(l.name.as_str()) != skip_link)
    {
        let spec = link_spec(link, &mut ctx, &mut b, lines.line("link", &link.name))?;
        b.links.push(spec);
    }
    for (k, joint) in robot.joints.iter().enumerate() {
        if Some(k) == base.world_joint {
            continue;
        }
        b.joints
            .push(joint_spec(joint, &ctx, lines.line("joint", &joint.name))?);
    }
    b.keypoints = keypoints(&doc, &ctx)?;
    Ok(LoadedModel {
        model: b.build()?,
        warnings: ctx.warnings,
    })
}

struct Ctx<'a> {
    path: &'a Path,
    resolver: MeshResolver<'a>,
    /// Meshes skipped under [`MeshPolicy::SkipUnusable`].
    warnings: Vec<String>,
}

/// Finds the source line of `<tag name="...">` for messages.
struct LineIndex<'a, 'input> {
    doc: &'a roxmltree::Document<'input>,
}

impl LineIndex<'_, '_> {
    fn line(&self, tag: &str, name: &str) -> Option<usize> {
        self.doc
            .descendants()
            .find(|n| n.has_tag_name(tag) && n.attribute("name") == Some(name))
            .map(|n| self.doc.text_pos_at(n.range().start).row as usize)
    }
}

fn unsupported(ctx: &Ctx, element: String, what: &str, fix: &str) -> ModelError {
    ModelError::Unsupported {
        path: ctx.path.to_path_buf(),
        element,
        what: what.into(),
        fix: fix.into(),
    }
}

/// How the URDF's root is placed: the base kind, world_from_base, and the `world` joint and
/// link that are absorbed into it.
struct BaseOf {
    kind: BaseKind,
    world_from_base: Pose,
    world_joint: Option<usize>,
}

/// A root link named `world` without geometry whose only joint is floating, planar or fixed
/// becomes the base (floating: the pose is the state; planar: the plane is the joint's origin;
/// fixed: world_from_root is the joint's origin). Floating and planar joints anywhere else, and
/// spherical joints, are refused.
fn base_of(robot: &urdf_rs::Robot, ctx: &Ctx, lines: &LineIndex) -> Result<BaseOf, ModelError> {
    let world_is_root = robot
        .links
        .iter()
        .any(|l| l.name == "world" && l.visual.is_empty() && l.collision.is_empty())
        && !robot.joints.iter().any(|j| j.child.link == "world");
    let from_world: Vec<usize> = (0..robot.joints.len())
        .filter(|&k| robot.joints[k].parent.link == "world")
        .collect();
    let world_joint = match (world_is_root, from_world.as_slice()) {
        (true, [k]) => Some(*k),
        _ => None,
    };
    for (k, j) in robot.joints.iter().enumerate() {
        let element = describe("joint", &j.name, lines.line("joint", &j.name));
        match j.joint_type {
            urdf_rs::JointType::Spherical => {
                return Err(unsupported(
                    ctx,
                    element,
                    "a spherical joint",
                    "model it as three revolute joints with zero-length links between them",
                ));
            }
            urdf_rs::JointType::Floating | urdf_rs::JointType::Planar if Some(k) != world_joint => {
                return Err(unsupported(
                    ctx,
                    element,
                    "a floating or planar joint inside the tree",
                    "only a single floating or planar joint from a root link named \"world\" (a link without geometry) is allowed, and it becomes the base; model an inner 6-DOF or planar joint as prismatic and revolute joints with zero-length links between them",
                ));
            }
            _ => {}
        }
    }
    let Some(k) = world_joint else {
        return Ok(BaseOf {
            kind: BaseKind::Fixed,
            world_from_base: Pose::identity(),
            world_joint: None,
        });
    };
    let j = &robot.joints[k];
    let origin = pose_of(&j.origin);
    let element = describe("joint", &j.name, None);
    let base = match j.joint_type {
        urdf_rs::JointType::Floating => {
            if !is_identity(&origin) {
                return Err(unsupported(
                    ctx,
                    element,
                    "an <origin> on the floating base joint",
                    "remove it: a floating base's pose is its state",
                ));
            }
            BaseOf {
                kind: BaseKind::Floating,
                world_from_base: Pose::identity(),
                world_joint,
            }
        }
        urdf_rs::JointType::Planar => {
            if (Vector3::from(j.axis.xyz.0) - Vector3::z()).norm() > 1e-12 {
                return Err(unsupported(
                    ctx,
                    element,
                    "a planar joint whose normal is not z",
                    "rotate the joint's <origin> so that the plane's normal is its z axis",
                ));
            }
            BaseOf {
                kind: BaseKind::Planar,
                world_from_base: origin,
                world_joint,
            }
        }
        urdf_rs::JointType::Fixed => BaseOf {
            kind: BaseKind::Fixed,
            world_from_base: origin,
            world_joint,
        },
        _ => BaseOf {
            kind: BaseKind::Fixed,
            world_from_base: Pose::identity(),
            world_joint: None,
        },
    };
    Ok(base)
}

fn pose_of(p: &urdf_rs::Pose) -> Pose {
    pose_from_xyz_rpy(p.xyz.0, p.rpy.0)
}

fn link_spec(
    link: &urdf_rs::Link,
    ctx: &mut Ctx,
    b: &mut ModelBuilder,
    line: Option<usize>,
) -> Result<LinkSpec, ModelError> {
    let element = describe("link", &link.name, line);
    let mut visuals = Vec::new();
    for v in &link.visual {
        let material = match &v.material {
            Some(m) => b.material_at(
                format!("{element} material \"{}\"", m.name),
                "rgba",
                &m.name,
                m.color.as_ref().map(|c| [c.rgba[0], c.rgba[1], c.rgba[2]]),
            ),
            None => b.material("default", None),
        };
        let Some(kind) = shape_kind(&v.geometry, ctx, &element)? else {
            continue;
        };
        visuals.push(Shape {
            kind,
            link_from_shape: pose_of(&v.origin),
            material,
        });
    }
    let default = b.material("default", None);
    let mut collisions = Vec::new();
    for c in &link.collision {
        let Some(kind) = shape_kind(&c.geometry, ctx, &element)? else {
            continue;
        };
        collisions.push(Shape {
            kind,
            link_from_shape: pose_of(&c.origin),
            material: default,
        });
    }
    let i = &link.inertial;
    let inertial = (i.mass.value > 0.0).then(|| {
        let rot = pose_of(&i.origin).rotation;
        let t = &i.inertia;
        let local = Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        );
        Inertial {
            mass: i.mass.value,
            com: Point3::from(Vector3::from(i.origin.xyz.0)),
            inertia: rot.matrix() * local * rot.matrix().transpose(),
        }
    });
    Ok(LinkSpec {
        name: link.name.clone(),
        visuals,
        collisions: (!collisions.is_empty()).then_some(collisions),
        inertial,
        line,
    })
}

/// `link "name" (line 12)`, or without the line when unknown.
pub(crate) fn describe(kind: &str, name: &str, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{kind} \"{name}\" (line {l})"),
        None => format!("{kind} \"{name}\""),
    }
}

/// The shape of a geometry; `None` for a mesh skipped under the options' [`MeshPolicy`].
fn shape_kind(
    g: &urdf_rs::Geometry,
    ctx: &mut Ctx,
    element: &str,
) -> Result<Option<ShapeKind>, ModelError> {
    Ok(Some(match g {
        urdf_rs::Geometry::Box { size } => ShapeKind::Box {
            half_extents: Vector3::from(size.0) / 2.0,
        },
        urdf_rs::Geometry::Cylinder { radius, length } => ShapeKind::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => ShapeKind::Capsule {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => ShapeKind::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let policy = ctx.resolver.options.meshes;
            if policy == MeshPolicy::Skip {
                return Ok(None);
            }
            let scale = scale.as_ref().map_or([1.0; 3], |s| s.0);
            let loaded = ctx
                .resolver
                .resolve(filename)
                .and_then(|file| load_mesh(&file, scale));
            match loaded {
                Ok(mesh) => ShapeKind::Mesh(Arc::new(mesh)),
                Err(e) if policy == MeshPolicy::SkipUnusable => {
                    ctx.warnings.push(format!(
                        "{}: {element}: mesh \"{filename}\" skipped: {e}; the kinematics do not need it",
                        crate::error::display_source(ctx.path)
                    ));
                    return Ok(None);
                }
                Err(e) => {
                    return Err(ModelError::Mesh {
                        path: ctx.path.to_path_buf(),
                        mesh: filename.clone(),
                        message: format!(
                            "{element}: {e}; or load without meshes (--no-meshes) for kinematics only"
                        ),
                    });
                }
            }
        }
    }))
}

fn joint_spec(j: &urdf_rs::Joint, ctx: &Ctx, line: Option<usize>) -> Result<JointSpec, ModelError> {
    let element = describe("joint", &j.name, line);
    let joint_type = match j.joint_type {
        urdf_rs::JointType::Revolute => JointType::Revolute,
        urdf_rs::JointType::Continuous => JointType::Continuous,
        urdf_rs::JointType::Prismatic => JointType::Prismatic,
        urdf_rs::JointType::Fixed => JointType::Fixed,
        _ => {
            return Err(unsupported(
                ctx,
                element,
                "this joint type here",
                "use revolute, continuous, prismatic or fixed",
            ));
        }
    };
    let limits = match joint_type {
        JointType::Revolute | JointType::Prismatic => {
            let (lower, upper) = (j.limit.lower, j.limit.upper);
            if lower == 0.0 && upper == 0.0 {
                return Err(ModelError::InvalidValue {
                    path: ctx.path.to_path_buf(),
                    element,
                    field: "limit".into(),
                    value: "missing or [0, 0]".into(),
                    fix: "give <limit lower=\"..\" upper=\"..\" effort=\"..\" velocity=\"..\"/>, or make the joint fixed".into(),
                });
            }
            Some(JointLimits { lower, upper })
        }
        _ => None,
    };
    Ok(JointSpec {
        name: j.name.clone(),
        joint_type,
        parent: j.parent.link.clone(),
        child: j.child.link.clone(),
        parent_from_joint: pose_of(&j.origin),
        joint_from_child: Pose::identity(),
        axis: Vector3::from(j.axis.xyz.0),
        limits,
        mimic: j.mimic.as_ref().map(|m| MimicSpec {
            joint: m.joint.clone(),
            multiplier: m.multiplier.unwrap_or(1.0),
            offset: m.offset.unwrap_or(0.0),
        }),
        line,
    })
}

fn parse_xyz(s: &str) -> Option<Point3<f64>> {
    let v: Vec<f64> = s
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    (v.len() == 3).then(|| Point3::new(v[0], v[1], v[2]))
}

fn keypoints(doc: &roxmltree::Document, ctx: &Ctx) -> Result<Vec<KeypointSpec>, ModelError> {
    let mut out = Vec::new();
    for node in doc.descendants().filter(|n| n.has_tag_name("keypoint")) {
        let line = doc.text_pos_at(node.range().start).row as usize;
        let parent_link = node
            .parent_element()
            .filter(|p| p.has_tag_name("link"))
            .and_then(|p| p.attribute("name"));
        let bad = |field: &str, value: &str, fix: &str| ModelError::InvalidValue {
            path: ctx.path.to_path_buf(),
            element: format!("<keypoint> (line {line})"),
            field: field.into(),
            value: value.into(),
            fix: fix.into(),
        };
        let name = node
            .attribute("name")
            .ok_or_else(|| bad("name", "missing", "give name=\"...\""))?;
        let link = node.attribute("link").or(parent_link).ok_or_else(|| {
            bad(
                "link",
                "missing",
                "put the keypoint inside a <link> or give link=\"...\"",
            )
        })?;
        let xyz_text = node.attribute("xyz").unwrap_or("0 0 0");
        let xyz = parse_xyz(xyz_text)
            .ok_or_else(|| bad("xyz", xyz_text, "give three numbers, e.g. xyz=\"0 0 0.1\""))?;
        out.push(KeypointSpec {
            name: name.into(),
            link: link.into(),
            point_in_link: xyz,
            line: Some(line),
        });
    }
    Ok(out)
}

/// Writes `model` as URDF. Joints with a DH tail (`joint_from_child`) are written as the
/// moving joint into an intermediate link `<child>__joint`, then a fixed joint with the tail,
/// so that every link frame is exactly the model's. A floating or planar base is written as a
/// joint from a `world` link. Mesh shapes are written with their source path.
pub fn to_urdf_string(model: &Model) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    // Capsules are URDF 1.1: declare it so that urdfdom (ROS, Pinocchio) reads them.
    let capsules = model.links().iter().any(|l| {
        l.visuals.iter().chain(&l.collisions).any(|shape| {
            matches!(
                shape.kind,
                ShapeKind::Capsule { .. } | ShapeKind::CappedCylinder { .. }
            )
        })
    });
    let version = if capsules { " version=\"1.1\"" } else { "" };
    let _ = writeln!(
        s,
        "<?xml version=\"1.0\"?>\n<robot name=\"{}\"{version}>",
        xml_escape(model.name())
    );
    for m in model.materials() {
        let srgb = m.albedo.map(|c| {
            let c = c as f64;
            if c <= 0.003_130_8 {
                12.92 * c
            } else {
                1.055 * c.powf(1.0 / 2.4) - 0.055
            }
        });
        let _ = writeln!(
            s,
            "  <material name=\"{}\"><color rgba=\"{} {} {} 1\"/></material>",
            xml_escape(&m.name),
            srgb[0],
            srgb[1],
            srgb[2]
        );
    }
    let root = model.link(model.root());
    let placed = !is_identity(model.world_from_base());
    match model.base() {
        BaseKind::Fixed if !placed => {}
        kind => {
            let t = match kind {
                BaseKind::Floating => "floating",
                BaseKind::Planar => "planar",
                BaseKind::Fixed => "fixed",
            };
            let _ = writeln!(s, "  <link name=\"world\"/>");
            let origin = origin_xml(model.world_from_base());
            let _ = writeln!(
                s,
                "  <joint name=\"world_to_{0}\" type=\"{t}\">{origin}<parent link=\"world\"/><child link=\"{0}\"/><axis xyz=\"0 0 1\"/></joint>",
                xml_escape(&root.name)
            );
        }
    }
    for link in model.links() {
        write_link(&mut s, model, link);
    }
    for joint in model.joints() {
        let tail = !is_identity(&joint.joint_from_child);
        let moved_child = if tail {
            format!("{}__joint", joint.child_name(model))
        } else {
            joint.child_name(model).to_string()
        };
        if tail {
            let _ = writeln!(s, "  <link name=\"{}\"/>", xml_escape(&moved_child));
        }
        let _ = write!(
            s,
            "  <joint name=\"{}\" type=\"{}\">{}<parent link=\"{}\"/><child link=\"{}\"/>",
            xml_escape(&joint.name),
            joint.joint_type.name(),
            origin_xml(&joint.parent_from_joint),
            xml_escape(&model.link(joint.parent).name),
            xml_escape(&moved_child)
        );
        let a = joint.axis;
        let _ = write!(s, "<axis xyz=\"{} {} {}\"/>", a.x, a.y, a.z);
        if let Some(l) = joint.limits {
            let _ = write!(
                s,
                "<limit lower=\"{}\" upper=\"{}\" effort=\"0\" velocity=\"0\"/>",
                l.lower, l.upper
            );
        }
        if let Some(m) = &joint.mimic {
            let _ = write!(
                s,
                "<mimic joint=\"{}\" multiplier=\"{}\" offset=\"{}\"/>",
                xml_escape(&model.joint(m.joint).name),
                m.multiplier,
                m.offset
            );
        }
        let _ = writeln!(s, "</joint>");
        if tail {
            let _ = writeln!(
                s,
                "  <joint name=\"{}__tail\" type=\"fixed\">{}<parent link=\"{}\"/><child link=\"{}\"/></joint>",
                xml_escape(&joint.name),
                origin_xml(&joint.joint_from_child),
                xml_escape(&moved_child),
                xml_escape(joint.child_name(model))
            );
        }
    }
    let _ = writeln!(s, "</robot>");
    s
}

impl crate::model::Joint {
    fn child_name<'m>(&self, model: &'m Model) -> &'m str {
        &model.link(self.child).name
    }
}

fn write_link(s: &mut String, model: &Model, link: &crate::model::Link) {
    use std::fmt::Write;
    let _ = writeln!(s, "  <link name=\"{}\">", xml_escape(&link.name));
    for v in &link.visuals {
        let mat = &model.materials()[v.material.0 as usize].name;
        let _ = writeln!(
            s,
            "    <visual>{}<geometry>{}</geometry><material name=\"{}\"/></visual>",
            origin_xml(&v.link_from_shape),
            geometry_xml(&v.kind),
            xml_escape(mat)
        );
    }
    for c in &link.collisions {
        let _ = writeln!(
            s,
            "    <collision>{}<geometry>{}</geometry></collision>",
            origin_xml(&c.link_from_shape),
            geometry_xml(&c.kind)
        );
    }
    for k in model
        .keypoints()
        .iter()
        .filter(|k| model.link(k.link).name == link.name)
    {
        let p = k.point_in_link;
        let _ = writeln!(
            s,
            "    <keypoint name=\"{}\" xyz=\"{} {} {}\"/>",
            xml_escape(&k.name),
            p.x,
            p.y,
            p.z
        );
    }
    let _ = writeln!(s, "  </link>");
}

fn geometry_xml(kind: &ShapeKind) -> String {
    match kind {
        ShapeKind::Sphere { radius } => format!("<sphere radius=\"{radius}\"/>"),
        ShapeKind::Cylinder { radius, length } => {
            format!("<cylinder radius=\"{radius}\" length=\"{length}\"/>")
        }
        ShapeKind::Capsule { radius, length } => {
            format!("<capsule radius=\"{radius}\" length=\"{length}\"/>")
        }
        // URDF has no hemisphere or capped cylinder: write the closest standard shape.
        ShapeKind::Hemisphere { radius } => format!("<sphere radius=\"{radius}\"/>"),
        ShapeKind::CappedCylinder { radius, length } => {
            format!("<capsule radius=\"{radius}\" length=\"{length}\"/>")
        }
        ShapeKind::Box { half_extents: h } => {
            format!("<box size=\"{} {} {}\"/>", 2.0 * h.x, 2.0 * h.y, 2.0 * h.z)
        }
        ShapeKind::Mesh(m) => format!(
            "<mesh filename=\"{}\"/>",
            xml_escape(&m.source.to_string_lossy())
        ),
    }
}

fn origin_xml(p: &Pose) -> String {
    let t = p.translation.vector;
    let r = rpy_of(&p.rotation);
    format!(
        "<origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>",
        t.x, t.y, t.z, r[0], r[1], r[2]
    )
}

fn is_identity(p: &Pose) -> bool {
    (p.to_homogeneous() - nalgebra::Matrix4::identity())
        .abs()
        .max()
        < 1e-15
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The folder a URDF's meshes are resolved against.
pub fn mesh_folder(path: &Path) -> PathBuf {
    path.parent().map(Path::to_path_buf).unwrap_or_default()
}
