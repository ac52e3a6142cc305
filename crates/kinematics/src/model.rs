//! The in-memory kinematic tree every loader builds and every other room reads.
//!
//! A [`Model`] is immutable once built and cheap to share (`Arc<Model>`). Links are stored with
//! the root first and joints in an order where every joint's parent link is the root or the
//! child of an earlier joint, so forward kinematics is one pass over the joints.
//!
//! Each joint maps its parent link's frame to its child link's frame as
//! `parent_from_child = parent_from_joint * motion(value) * joint_from_child`: URDF fills
//! `parent_from_joint` (its `<origin>`) and leaves `joint_from_child` at the identity; a
//! standard DH row `Rz(theta) Tz(d) Tx(a) Rx(alpha)` puts its fixed part after the motion.

use crate::error::{LookupError, ModelError};
use crate::pose::Pose;
use crate::shape::{Material, MaterialId, Shape, ShapeKind};
use crate::state::{BaseKind, ParamKind, StateLayout, StateParam};
use crate::urdf::describe;
use nalgebra::{Matrix3, Point3, Unit, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Index of a link in [`Model::links`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub usize);

/// Index of a joint in [`Model::joints`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub usize);

/// The kind of motion a joint allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    /// Rotation about the axis within limits.
    Revolute,
    /// Rotation about the axis without limits.
    Continuous,
    /// Translation along the axis within limits.
    Prismatic,
    /// No motion.
    Fixed,
}

impl JointType {
    /// The URDF spelling.
    pub fn name(self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
        }
    }

    /// Whether the joint rotates.
    pub fn is_rotational(self) -> bool {
        matches!(self, JointType::Revolute | JointType::Continuous)
    }
}

/// Joint limits (radians or metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit.
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
}

/// A mimic relation: `value = multiplier * value(joint) + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    /// The driving joint.
    pub joint: JointId,
    /// Multiplier.
    pub multiplier: f64,
    /// Offset (radians or metres).
    pub offset: f64,
}

/// Mass properties (for the dynamics-driven tracker), in the link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Point3<f64>,
    /// Inertia tensor about the centre of mass, link axes (kg m^2).
    pub inertia: Matrix3<f64>,
}

/// A rigid link.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Unique name.
    pub name: String,
    /// The joint that moves this link (None for the root).
    pub parent_joint: Option<JointId>,
    /// Visual shapes (rendered and tracked).
    pub visuals: Vec<Shape>,
    /// Collision shapes (plausibility checks); the visuals when the file gives none.
    pub collisions: Vec<Shape>,
    /// Mass properties, if the file gives them.
    pub inertial: Option<Inertial>,
}

/// A joint between two links.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Unique name.
    pub name: String,
    /// Motion type.
    pub joint_type: JointType,
    /// Parent link.
    pub parent: LinkId,
    /// Child link.
    pub child: LinkId,
    /// Fixed transform from the parent link frame to the joint frame (URDF `<origin>`).
    pub parent_from_joint: Pose,
    /// Fixed transform from the moved joint frame to the child link frame (DH's tail).
    pub joint_from_child: Pose,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Position limits (revolute, prismatic).
    pub limits: Option<JointLimits>,
    /// Mimic relation, if this joint follows another.
    pub mimic: Option<Mimic>,
}

/// A named point on a link (a detector keypoint, a DigitEyes tip centre...).
#[derive(Clone, Debug, PartialEq)]
pub struct Keypoint {
    /// Unique name.
    pub name: String,
    /// The link it is fixed to.
    pub link: LinkId,
    /// Its position in the link frame (m).
    pub point_in_link: Point3<f64>,
}

/// How a joint's value follows the raw state: `multiplier * q[param] + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Drive {
    pub param: usize,
    pub multiplier: f64,
    pub offset: f64,
}

/// One joint in a link's support (the joints between it and the root) that moves it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SupportEntry {
    pub joint: JointId,
    pub drive: Drive,
    pub prismatic: bool,
    /// The Jacobian column of the driving parameter, raw state.
    pub raw_column: usize,
    /// The Jacobian column of the driving parameter, tangent space.
    pub tangent_column: usize,
}

/// A kinematic tree with shapes, keypoints, materials and a named state layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) source: PathBuf,
    pub(crate) links: Vec<Link>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) base: BaseKind,
    /// Fixed base: world_from_root; planar base: world_from_plane; floating: identity.
    pub(crate) world_from_base: Pose,
    pub(crate) keypoints: Vec<Keypoint>,
    pub(crate) materials: Vec<Material>,
    pub(crate) layout: StateLayout,
    pub(crate) drives: Vec<Option<Drive>>,
    pub(crate) support: Vec<Vec<SupportEntry>>,
    /// Per joint: how forward kinematics applies it (axis-aligned fast paths).
    pub(crate) motions: Vec<crate::fk::Motion>,
    /// `ancestors[link]`: every joint between the link and the root.
    pub(crate) ancestors: Vec<Vec<JointId>>,
}

impl Model {
    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file it was read from (empty for models built in memory).
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// Links, root first.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Joints, parents before children.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Named keypoints.
    pub fn keypoints(&self) -> &[Keypoint] {
        &self.keypoints
    }

    /// The material table ([`MaterialId`] indexes it).
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The state layout.
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }

    /// The base kind.
    pub fn base(&self) -> BaseKind {
        self.base
    }

    /// Fixed base: world_from_root; planar base: world_from_plane; floating base: identity.
    pub fn world_from_base(&self) -> &Pose {
        &self.world_from_base
    }

    /// A copy of the model placed elsewhere: sets world_from_root (fixed base) or
    /// world_from_plane (planar base). A floating base's pose is part of the state and is
    /// left unchanged.
    pub fn with_world_from_base(&self, world_from_base: Pose) -> Model {
        let mut m = self.clone();
        if m.base != BaseKind::Floating {
            m.world_from_base = world_from_base;
        }
        m
    }

    /// The root link.
    pub fn root(&self) -> LinkId {
        LinkId(0)
    }

    /// Link by name.
    pub fn link_id(&self, name: &str) -> Result<LinkId, LookupError> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .map(LinkId)
            .ok_or_else(|| LookupError::Link {
                model: self.name.clone(),
                name: name.to_string(),
                known: join_names(self.links.iter().map(|l| l.name.as_str())),
            })
    }

    /// Joint by name.
    pub fn joint_id(&self, name: &str) -> Result<JointId, LookupError> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .map(JointId)
            .ok_or_else(|| LookupError::Joint {
                model: self.name.clone(),
                name: name.to_string(),
                known: join_names(self.joints.iter().map(|j| j.name.as_str())),
            })
    }

    /// The link with this id.
    pub fn link(&self, id: LinkId) -> &Link {
        &self.links[id.0]
    }

    /// The joint with this id.
    pub fn joint(&self, id: JointId) -> &Joint {
        &self.joints[id.0]
    }

    /// Every joint between `link` and the root, root side first.
    pub fn ancestors(&self, link: LinkId) -> &[JointId] {
        &self.ancestors[link.0]
    }

    /// Whether moving `joint` moves `link`.
    pub fn moves(&self, joint: JointId, link: LinkId) -> bool {
        self.ancestors[link.0].contains(&joint)
    }

    /// The joints whose value follows raw parameter `param` (the joint itself and its mimics).
    pub fn joints_driven_by(&self, param: usize) -> Vec<JointId> {
        self.drives
            .iter()
            .enumerate()
            .filter(|(_, d)| d.is_some_and(|d| d.param == param))
            .map(|(j, _)| JointId(j))
            .collect()
    }

    /// The value of every joint (0 for fixed joints) at raw state `q`.
    pub fn joint_values(&self, q: &[f64]) -> Vec<f64> {
        self.drives
            .iter()
            .map(|d| d.map_or(0.0, |d| d.multiplier * q[d.param] + d.offset))
            .collect()
    }

    /// The model mirrored through its root link's x-z plane (y -> -y): a left hand from a
    /// right hand. Joint axes are reflected so that the same state gives the mirror image,
    /// `root_from_link' = M root_from_link M` with `M = diag(1, -1, 1)`. Mirroring twice gives
    /// the model back exactly.
    pub fn mirrored(&self) -> Model {
        let mut m = self.clone();
        m.name = match self.name.strip_suffix("-mirrored") {
            Some(original) => original.to_string(),
            None => format!("{}-mirrored", self.name),
        };
        for joint in &mut m.joints {
            joint.parent_from_joint = mirror_pose(&joint.parent_from_joint);
            joint.joint_from_child = mirror_pose(&joint.joint_from_child);
            let reflected = mirror_vector(joint.axis.as_ref());
            // M R(a, t) M = R(M a, -t) = R(-M a, t); M Trans(a d) M = Trans(M a d).
            let axis = if joint.joint_type.is_rotational() {
                -reflected
            } else {
                reflected
            };
            joint.axis = Unit::new_unchecked(axis);
        }
        for link in &mut m.links {
            for shape in link.visuals.iter_mut().chain(link.collisions.iter_mut()) {
                *shape = mirror_shape(shape);
            }
            if let Some(inertial) = &mut link.inertial {
                let mm = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
                inertial.com = Point3::from(mirror_vector(&inertial.com.coords));
                inertial.inertia = mm * inertial.inertia * mm;
            }
        }
        for kp in &mut m.keypoints {
            kp.point_in_link = Point3::from(mirror_vector(&kp.point_in_link.coords));
        }
        m.motions = m.joints.iter().map(crate::fk::Motion::of).collect();
        m
    }
}

fn join_names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    names.collect::<Vec<_>>().join(", ")
}

fn mirror_vector(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, -v.y, v.z)
}

/// `M T M` with `M = diag(1, -1, 1)`: the same transform seen in the mirror.
pub(crate) fn mirror_pose(p: &Pose) -> Pose {
    let mm = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    let r = mm * p.rotation.matrix() * mm;
    crate::pose::pose_from_parts(
        mirror_vector(&p.translation.vector),
        nalgebra::Rotation3::from_matrix_unchecked(r),
    )
}

fn mirror_shape(shape: &Shape) -> Shape {
    // Every primitive is symmetric under y -> -y in its own frame; meshes are reflected.
    let kind = match &shape.kind {
        ShapeKind::Mesh(mesh) => ShapeKind::Mesh(Arc::new(mesh.mirrored_y())),
        other => other.clone(),
    };
    Shape {
        kind,
        link_from_shape: mirror_pose(&shape.link_from_shape),
        material: shape.material,
    }
}

/// A link as handed to the builder.
#[derive(Clone, Debug, Default)]
pub struct LinkSpec {
    /// Unique name.
    pub name: String,
    /// Visual shapes.
    pub visuals: Vec<Shape>,
    /// Collision shapes (None: use the visuals).
    pub collisions: Option<Vec<Shape>>,
    /// Mass properties.
    pub inertial: Option<Inertial>,
    /// Line in the source file, for messages.
    pub line: Option<usize>,
}

/// A mimic relation as handed to the builder, by joint name.
#[derive(Clone, Debug)]
pub struct MimicSpec {
    /// Name of the driving joint.
    pub joint: String,
    /// Multiplier.
    pub multiplier: f64,
    /// Offset.
    pub offset: f64,
}

/// A joint as handed to the builder, by link names.
#[derive(Clone, Debug)]
pub struct JointSpec {
    /// Unique name.
    pub name: String,
    /// Motion type.
    pub joint_type: JointType,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// Fixed transform before the motion.
    pub parent_from_joint: Pose,
    /// Fixed transform after the motion.
    pub joint_from_child: Pose,
    /// Axis in the joint frame (normalised by the builder).
    pub axis: Vector3<f64>,
    /// Limits (required for revolute and prismatic joints).
    pub limits: Option<JointLimits>,
    /// Mimic relation.
    pub mimic: Option<MimicSpec>,
    /// Line in the source file, for messages.
    pub line: Option<usize>,
}

/// A keypoint as handed to the builder.
#[derive(Clone, Debug)]
pub struct KeypointSpec {
    /// Unique name.
    pub name: String,
    /// Link name.
    pub link: String,
    /// Position in the link frame.
    pub point_in_link: Point3<f64>,
    /// Line in the source file, for messages.
    pub line: Option<usize>,
}

/// Assembles and validates a [`Model`]; both the URDF and the DH loaders go through it.
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    /// Model name.
    pub name: String,
    /// Source file (for messages).
    pub source: PathBuf,
    /// Base kind.
    pub base: BaseKind,
    /// See [`Model::world_from_base`].
    pub world_from_base: Pose,
    /// Links.
    pub links: Vec<LinkSpec>,
    /// Joints.
    pub joints: Vec<JointSpec>,
    /// Keypoints.
    pub keypoints: Vec<KeypointSpec>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Limits of the base parameters (translation, planar x/y/yaw); infinite by default.
    pub base_limits: Vec<(f64, f64)>,
    /// Every colour given to [`ModelBuilder::material`], as written, for validation.
    colours_given: Vec<ColourGiven>,
}

/// A colour as written in the model file, kept so that `build` can refuse bad ones.
#[derive(Clone, Debug)]
struct ColourGiven {
    /// Where it was written (e.g. `material "skin"`, or `link "palm" material "skin"`).
    element: String,
    /// The field as the file spells it (`srgb`, `rgba`).
    field: &'static str,
    srgb: [f64; 3],
}

impl ModelBuilder {
    /// An empty builder for a model read from `source`.
    pub fn new(name: impl Into<String>, source: impl Into<PathBuf>) -> Self {
        Self {
            name: name.into(),
            source: source.into(),
            base: BaseKind::Fixed,
            world_from_base: Pose::identity(),
            links: Vec::new(),
            joints: Vec::new(),
            keypoints: Vec::new(),
            materials: Vec::new(),
            base_limits: Vec::new(),
            colours_given: Vec::new(),
        }
    }

    /// The id of material `name`, adding it with `srgb` if it is new.
    ///
    /// `srgb` components must be finite and in [0, 1]; `build` refuses the model otherwise.
    pub fn material(&mut self, name: &str, srgb: Option<[f64; 3]>) -> MaterialId {
        self.material_at(describe("material", name, None), "srgb", name, srgb)
    }

    /// [`ModelBuilder::material`], with the place and field name of the colour in the file
    /// (for the error message if the colour is invalid).
    pub(crate) fn material_at(
        &mut self,
        element: String,
        field: &'static str,
        name: &str,
        srgb: Option<[f64; 3]>,
    ) -> MaterialId {
        if let Some(srgb) = srgb {
            self.colours_given.push(ColourGiven {
                element,
                field,
                srgb,
            });
        }
        if let Some(i) = self.materials.iter().position(|m| m.name == name) {
            if let (Some(c), true) = (srgb, self.materials[i].albedo == [0.5f32; 3]) {
                self.materials[i] = Material::from_srgb(name, c);
            }
            return MaterialId(i as u16);
        }
        let material = match srgb {
            Some(c) => Material::from_srgb(name, c),
            None => Material {
                name: name.to_string(),
                albedo: [0.5; 3],
            },
        };
        self.materials.push(material);
        MaterialId((self.materials.len() - 1) as u16)
    }

    fn invalid(&self, element: String, field: &str, value: impl ToString, fix: &str) -> ModelError {
        ModelError::InvalidValue {
            path: self.source.clone(),
            element,
            field: field.to_string(),
            value: value.to_string(),
            fix: fix.to_string(),
        }
    }

    /// Validates everything and builds the model.
    pub fn build(mut self) -> Result<Model, ModelError> {
        if self.materials.is_empty() {
            self.material("default", None);
        }
        self.check_unique()?;
        self.check_values()?;
        if self.base == BaseKind::Floating {
            // A floating base's pose is its state; there is no fixed placement to keep.
            self.world_from_base = Pose::identity();
        }
        let link_index: HashMap<&str, usize> = self
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let (root, parent_joint) = self.tree_structure(&link_index)?;
        let order = self.topological_order(root, &parent_joint, &link_index)?;

        // New link order: root first, then children in joint order.
        let mut new_link_of = vec![usize::MAX; self.links.len()];
        new_link_of[root] = 0;
        for (k, &j) in order.iter().enumerate() {
            new_link_of[link_index[self.joints[j].child.as_str()]] = k + 1;
        }
        let new_joint_of: HashMap<&str, usize> = order
            .iter()
            .enumerate()
            .map(|(k, &j)| (self.joints[j].name.as_str(), k))
            .collect();

        let mut links: Vec<Link> = vec![
            Link {
                name: String::new(),
                parent_joint: None,
                visuals: vec![],
                collisions: vec![],
                inertial: None,
            };
            self.links.len()
        ];
        for (old, spec) in self.links.iter().enumerate() {
            let new = new_link_of[old];
            links[new] = Link {
                name: spec.name.clone(),
                parent_joint: None,
                visuals: spec.visuals.clone(),
                collisions: spec
                    .collisions
                    .clone()
                    .unwrap_or_else(|| spec.visuals.clone()),
                inertial: spec.inertial.clone(),
            };
        }
        let mut joints = Vec::with_capacity(order.len());
        for (k, &j) in order.iter().enumerate() {
            let spec = &self.joints[j];
            let child = new_link_of[link_index[spec.child.as_str()]];
            links[child].parent_joint = Some(JointId(k));
            let mimic = match &spec.mimic {
                None => None,
                Some(m) => Some(Mimic {
                    joint: JointId(*new_joint_of.get(m.joint.as_str()).ok_or_else(|| {
                        ModelError::UnknownReference {
                            path: self.source.clone(),
                            element: format!(
                                "{} <mimic>",
                                describe("joint", &spec.name, spec.line)
                            ),
                            kind: "joint",
                            name: m.joint.clone(),
                            fix: "name an existing joint in the mimic's joint attribute".into(),
                        }
                    })?),
                    multiplier: m.multiplier,
                    offset: m.offset,
                }),
            };
            joints.push(Joint {
                name: spec.name.clone(),
                joint_type: spec.joint_type,
                parent: LinkId(new_link_of[link_index[spec.parent.as_str()]]),
                child: LinkId(child),
                parent_from_joint: spec.parent_from_joint,
                joint_from_child: spec.joint_from_child,
                axis: Unit::new_normalize(spec.axis),
                limits: spec.limits,
                mimic,
            });
        }
        let keypoints = self
            .keypoints
            .iter()
            .map(|k| {
                let link = link_index.get(k.link.as_str()).ok_or_else(|| {
                    ModelError::UnknownReference {
                        path: self.source.clone(),
                        element: describe("keypoint", &k.name, k.line),
                        kind: "link",
                        name: k.link.clone(),
                        fix: "attach the keypoint to one of the model's links".into(),
                    }
                })?;
                Ok(Keypoint {
                    name: k.name.clone(),
                    link: LinkId(new_link_of[*link]),
                    point_in_link: k.point_in_link,
                })
            })
            .collect::<Result<Vec<_>, ModelError>>()?;
        let layout = self.layout(&joints)?;
        let drives = resolve_drives(&self, &joints, &layout)?;
        let ancestors = ancestors_of(&links, &joints);
        let support = support_of(&ancestors, &joints, &drives, &layout);
        let motions = joints.iter().map(crate::fk::Motion::of).collect();
        Ok(Model {
            name: self.name,
            source: self.source,
            links,
            joints,
            base: self.base,
            world_from_base: self.world_from_base,
            keypoints,
            materials: self.materials,
            layout,
            drives,
            support,
            motions,
            ancestors,
        })
    }

    fn check_unique(&self) -> Result<(), ModelError> {
        let dup = |kind: &'static str, names: Vec<&str>| -> Result<(), ModelError> {
            let mut seen = std::collections::HashSet::new();
            for n in names {
                if !seen.insert(n) {
                    return Err(ModelError::DuplicateName {
                        path: self.source.clone(),
                        kind,
                        name: n.to_string(),
                    });
                }
            }
            Ok(())
        };
        dup("link", self.links.iter().map(|l| l.name.as_str()).collect())?;
        dup(
            "joint",
            self.joints.iter().map(|j| j.name.as_str()).collect(),
        )?;
        dup(
            "keypoint",
            self.keypoints.iter().map(|k| k.name.as_str()).collect(),
        )?;
        dup(
            "material",
            self.materials.iter().map(|m| m.name.as_str()).collect(),
        )
    }

    fn check_values(&self) -> Result<(), ModelError> {
        if self.links.is_empty() {
            return Err(ModelError::NotATree {
                path: self.source.clone(),
                detail: "the model has no links".into(),
            });
        }
        self.check_base()?;
        self.check_colours()?;
        for j in &self.joints {
            let element = describe("joint", &j.name, j.line);
            let n = j.axis.norm();
            if j.joint_type != JointType::Fixed && !(n.is_finite() && n > 1e-9) {
                return Err(self.invalid(
                    element,
                    "axis",
                    format!("{:?}", j.axis.as_slice()),
                    "give a non-zero finite axis such as \"0 0 1\"",
                ));
            }
            for (what, p) in [
                ("origin", &j.parent_from_joint),
                ("tail", &j.joint_from_child),
            ] {
                if !p.to_homogeneous().iter().all(|v| v.is_finite()) {
                    return Err(self.invalid(
                        element.clone(),
                        what,
                        "non-finite",
                        "use finite numbers",
                    ));
                }
            }
            match (j.joint_type, j.limits) {
                (JointType::Revolute | JointType::Prismatic, None) => {
                    return Err(self.invalid(
                        element,
                        "limit",
                        "missing",
                        "give <limit lower=\"..\" upper=\"..\"/> (or make the joint continuous)",
                    ));
                }
                (_, Some(l))
                    if !(l.lower.is_finite() && l.upper.is_finite() && l.lower <= l.upper) =>
                {
                    return Err(self.invalid(
                        element,
                        "limit",
                        format!("[{}, {}]", l.lower, l.upper),
                        "limits must be finite with lower <= upper",
                    ));
                }
                _ => {}
            }
            if let Some(m) = &j.mimic {
                if m.joint == j.name {
                    return Err(self.invalid(
                        element,
                        "mimic",
                        &m.joint,
                        "a joint cannot mimic itself",
                    ));
                }
                if !(m.multiplier.is_finite() && m.offset.is_finite()) {
                    return Err(self.invalid(
                        element,
                        "mimic",
                        format!("multiplier {} offset {}", m.multiplier, m.offset),
                        "use finite numbers",
                    ));
                }
            }
        }
        for l in &self.links {
            let shapes = l.visuals.iter().chain(l.collisions.iter().flatten());
            for s in shapes {
                for (field, v) in s.kind.dimensions() {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(self.invalid(
                            format!(
                                "{} {}",
                                describe("link", &l.name, l.line),
                                s.kind.type_name()
                            ),
                            field,
                            v,
                            "shape dimensions must be positive and finite",
                        ));
                    }
                }
            }
        }
        for k in &self.keypoints {
            if !k.point_in_link.iter().all(|v| v.is_finite()) {
                return Err(self.invalid(
                    describe("keypoint", &k.name, k.line),
                    "xyz",
                    format!("{:?}", k.point_in_link.coords.as_slice()),
                    "use finite numbers",
                ));
            }
        }
        Ok(())
    }

    /// The base placement is finite and the base limits fit the base: one `[lower, upper]`
    /// pair per limited base parameter (planar x, y, yaw; floating tx, ty, tz), each finite
    /// or infinite but never NaN, with lower <= upper.
    fn check_base(&self) -> Result<(), ModelError> {
        if !self
            .world_from_base
            .to_homogeneous()
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(self.invalid(
                "[base]".into(),
                "xyz/rpy",
                "non-finite",
                "use finite numbers for the base placement",
            ));
        }
        let limited = match self.base {
            BaseKind::Fixed => 0,
            BaseKind::Planar | BaseKind::Floating => 3,
        };
        if self.base_limits.len() > limited {
            return Err(self.invalid(
                "[base]".into(),
                "limits",
                format!("{} pairs", self.base_limits.len()),
                &format!(
                    "a {:?} base takes at most {limited} [lower, upper] pairs \
                     (planar: x, y, yaw; floating: tx, ty, tz); remove the extra ones",
                    self.base
                ),
            ));
        }
        for (k, &(lower, upper)) in self.base_limits.iter().enumerate() {
            if lower.is_nan() || upper.is_nan() || lower > upper {
                return Err(self.invalid(
                    "[base]".into(),
                    &format!("limits[{k}]"),
                    format!("[{lower}, {upper}]"),
                    "base limits must be numbers with lower <= upper",
                ));
            }
        }
        Ok(())
    }

    /// Every colour component is finite and in [0, 1] (not 0-255).
    fn check_colours(&self) -> Result<(), ModelError> {
        for c in &self.colours_given {
            if !c.srgb.iter().all(|v| (0.0..=1.0).contains(v)) {
                return Err(self.invalid(
                    c.element.clone(),
                    c.field,
                    format!("{:?}", c.srgb),
                    "colour components must be finite and in [0, 1] \
                     (divide 0-255 values by 255)",
                ));
            }
        }
        Ok(())
    }

    /// The root link and each link's parent joint.
    fn tree_structure(
        &self,
        link_index: &HashMap<&str, usize>,
    ) -> Result<(usize, Vec<Option<usize>>), ModelError> {
        let mut parent_joint = vec![None; self.links.len()];
        for (ji, j) in self.joints.iter().enumerate() {
            for (role, name) in [("parent", &j.parent), ("child", &j.child)] {
                if !link_index.contains_key(name.as_str()) {
                    return Err(ModelError::UnknownReference {
                        path: self.source.clone(),
                        element: format!("{} <{role}>", describe("joint", &j.name, j.line)),
                        kind: "link",
                        name: name.clone(),
                        fix: format!("declare a link named \"{name}\" or fix the {role}'s name"),
                    });
                }
            }
            let child = link_index[j.child.as_str()];
            if let Some(prev) = parent_joint[child] {
                let prev: &JointSpec = &self.joints[prev];
                return Err(ModelError::NotATree {
                    path: self.source.clone(),
                    detail: format!(
                        "link \"{}\" is the child of both joint \"{}\" and joint \"{}\"",
                        j.child, prev.name, j.name
                    ),
                });
            }
            parent_joint[child] = Some(ji);
        }
        let roots: Vec<usize> = (0..self.links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        match roots.as_slice() {
            [root] => Ok((*root, parent_joint)),
            [] => Err(ModelError::NotATree {
                path: self.source.clone(),
                detail: "every link has a parent joint, so the joints form a cycle".into(),
            }),
            many => Err(ModelError::NotATree {
                path: self.source.clone(),
                detail: format!(
                    "links {} have no parent joint; connect all but one of them",
                    many.iter()
                        .map(|&l| format!("\"{}\"", self.links[l].name))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }),
        }
    }

    /// Joints ordered parents first (depth-first from the root, children in file order).
    fn topological_order(
        &self,
        root: usize,
        parent_joint: &[Option<usize>],
        link_index: &HashMap<&str, usize>,
    ) -> Result<Vec<usize>, ModelError> {
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); self.links.len()];
        for (ji, j) in self.joints.iter().enumerate() {
            children[link_index[j.parent.as_str()]].push(ji);
        }
        let mut order = Vec::with_capacity(self.joints.len());
        let mut stack = vec![root];
        while let Some(link) = stack.pop() {
            for &ji in children[link].iter().rev() {
                stack.push(link_index[self.joints[ji].child.as_str()]);
            }
            if let Some(j) = parent_joint[link] {
                order.push(j);
            }
        }
        // depth-first pre-order: parents come before children; reorder to keep file order
        // among siblings (the stack reversed them once, pushing reversed restores it).
        if order.len() != self.joints.len() {
            let reached: std::collections::HashSet<usize> = order.iter().copied().collect();
            let stray = (0..self.joints.len())
                .filter(|j| !reached.contains(j))
                .map(|j| format!("\"{}\"", self.joints[j].name))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(ModelError::NotATree {
                path: self.source.clone(),
                detail: format!("joints {stray} form a cycle not connected to the root"),
            });
        }
        Ok(order)
    }

    fn layout(&self, joints: &[Joint]) -> Result<StateLayout, ModelError> {
        let mut params = Vec::new();
        let base_names: &[(&str, ParamKind)] = match self.base {
            BaseKind::Fixed => &[],
            BaseKind::Planar => &[
                ("base_x", ParamKind::PlanarPosition(0)),
                ("base_y", ParamKind::PlanarPosition(1)),
                ("base_yaw", ParamKind::PlanarYaw),
            ],
            BaseKind::Floating => &[
                ("base_tx", ParamKind::BaseTranslation(0)),
                ("base_ty", ParamKind::BaseTranslation(1)),
                ("base_tz", ParamKind::BaseTranslation(2)),
                ("base_qw", ParamKind::BaseQuaternion(0)),
                ("base_qx", ParamKind::BaseQuaternion(1)),
                ("base_qy", ParamKind::BaseQuaternion(2)),
                ("base_qz", ParamKind::BaseQuaternion(3)),
            ],
        };
        let mut limit_iter = self.base_limits.iter();
        for (name, kind) in base_names {
            let (lower, upper) = match kind {
                ParamKind::BaseQuaternion(_) => (-1.0, 1.0),
                _ => limit_iter
                    .next()
                    .copied()
                    .unwrap_or((f64::NEG_INFINITY, f64::INFINITY)),
            };
            params.push(StateParam {
                name: name.to_string(),
                kind: *kind,
                lower,
                upper,
            });
        }
        for (k, j) in joints.iter().enumerate() {
            if j.mimic.is_some() || j.joint_type == JointType::Fixed {
                continue;
            }
            let kind = match j.joint_type {
                JointType::Prismatic => ParamKind::JointDisplacement(JointId(k)),
                _ => ParamKind::JointAngle(JointId(k)),
            };
            let (lower, upper) = match (j.joint_type, j.limits) {
                (JointType::Continuous, _) | (_, None) => (f64::NEG_INFINITY, f64::INFINITY),
                (_, Some(l)) => (l.lower, l.upper),
            };
            if params.iter().any(|p: &StateParam| p.name == j.name) {
                return Err(ModelError::DuplicateName {
                    path: self.source.clone(),
                    kind: "joint",
                    name: j.name.clone(),
                });
            }
            params.push(StateParam {
                name: j.name.clone(),
                kind,
                lower,
                upper,
            });
        }
        Ok(StateLayout {
            model: self.name.clone(),
            base: self.base,
            params,
        })
    }
}

/// Each joint's drive, with mimic chains composed down to a state parameter.
fn resolve_drives(
    builder: &ModelBuilder,
    joints: &[Joint],
    layout: &StateLayout,
) -> Result<Vec<Option<Drive>>, ModelError> {
    let param_of: HashMap<usize, usize> = layout
        .params
        .iter()
        .enumerate()
        .filter_map(|(i, p)| match p.kind {
            ParamKind::JointAngle(j) | ParamKind::JointDisplacement(j) => Some((j.0, i)),
            _ => None,
        })
        .collect();
    let mut drives = Vec::with_capacity(joints.len());
    for (k, joint) in joints.iter().enumerate() {
        if joint.joint_type == JointType::Fixed {
            drives.push(None);
            continue;
        }
        let (mut multiplier, mut offset, mut cur) = (1.0, 0.0, k);
        let mut steps = 0;
        while let Some(m) = &joints[cur].mimic {
            // value(cur) = m.mult * value(m.joint) + m.offset
            offset += multiplier * m.offset;
            multiplier *= m.multiplier;
            cur = m.joint.0;
            steps += 1;
            if steps > joints.len() {
                return Err(ModelError::NotATree {
                    path: builder.source.clone(),
                    detail: format!("mimic joints loop back to joint \"{}\"", joint.name),
                });
            }
        }
        let param = *param_of.get(&cur).ok_or_else(|| ModelError::InvalidValue {
            path: builder.source.clone(),
            element: format!("joint \"{}\"", joint.name),
            field: "mimic".into(),
            value: joints[cur].name.clone(),
            fix: "a mimic joint must follow a revolute, continuous or prismatic joint".into(),
        })?;
        drives.push(Some(Drive {
            param,
            multiplier,
            offset,
        }));
    }
    Ok(drives)
}

fn ancestors_of(links: &[Link], joints: &[Joint]) -> Vec<Vec<JointId>> {
    let mut ancestors: Vec<Vec<JointId>> = vec![Vec::new(); links.len()];
    for (k, j) in joints.iter().enumerate() {
        let mut chain = ancestors[j.parent.0].clone();
        chain.push(JointId(k));
        ancestors[j.child.0] = chain;
    }
    ancestors
}

fn support_of(
    ancestors: &[Vec<JointId>],
    joints: &[Joint],
    drives: &[Option<Drive>],
    layout: &StateLayout,
) -> Vec<Vec<SupportEntry>> {
    ancestors
        .iter()
        .map(|chain| {
            chain
                .iter()
                .filter_map(|&j| {
                    drives[j.0].map(|drive| SupportEntry {
                        joint: j,
                        drive,
                        prismatic: joints[j.0].joint_type == JointType::Prismatic,
                        raw_column: drive.param,
                        tangent_column: layout.tangent_column_of_joint(drive.param),
                    })
                })
                .collect()
        })
        .collect()
}
