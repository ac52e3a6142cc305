//! The feature model (Rehg & Kanade 1993, section 3.2), derived from a body model's shapes.
//!
//! * Every **cylinder** (and the cylindrical part of a capped cylinder or a capsule) on a link
//!   predicts a *link feature*: the image line that is the projection of its central axis.
//! * Every **hemisphere** (and the cap of a capped cylinder) predicts a *tip feature*: the
//!   image point that is the projection of its centre.
//!
//! Boxes (the palm), spheres and meshes give no feature, as in the paper. The derivation is
//! generic, so the 27-DOF hand (`hand27`) and the reduced 3D-mouse hand (`mouse_hand`) both
//! work, and so would any model built the same way.
//!
//! Each feature also records which state columns can move it (its link's *support*: the base
//! parameters and the joints between the link and the root), so that the estimator can
//! accumulate its normal equations over those columns only.

use crate::error::DigitEyesError;
use kinematics::{JointId, LinkId, Model, ParamKind, Pose, ShapeKind, Wrt};
use nalgebra::{Point3, Vector3};

/// A link feature: the central axis of a cylinder fixed to a link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkFeature {
    /// `link/cylinder` (with an index when a link has several).
    pub name: String,
    /// The link the cylinder is fixed to.
    pub link: LinkId,
    /// Cylinder radius (m).
    pub radius_m: f64,
    /// Axis end at the cylinder's shape-frame z = -length / 2, link frame (m).
    pub start_in_link: Point3<f64>,
    /// Axis end at z = +length / 2, link frame (m).
    pub end_in_link: Point3<f64>,
}

impl LinkFeature {
    /// The point at fraction `t` (0 = start, 1 = end) of the axis, link frame.
    pub fn axis_point_in_link(&self, t: f64) -> Point3<f64> {
        self.start_in_link + (self.end_in_link - self.start_in_link) * t
    }
}

/// A tip feature: the centre of a hemispherical finger tip.
#[derive(Clone, Debug, PartialEq)]
pub struct TipFeature {
    /// `link/tip` (with an index when a link has several).
    pub name: String,
    /// The link the tip is fixed to.
    pub link: LinkId,
    /// Hemisphere radius (m).
    pub radius_m: f64,
    /// Centre of the hemisphere (of its flat face), link frame (m).
    pub centre_in_link: Point3<f64>,
    /// Unit direction of the dome (shape-frame +z), link frame.
    pub dome_in_link: Vector3<f64>,
}

/// The state columns that can move a link, for raw and tangent Jacobians.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ActiveColumns {
    /// Columns of a raw-state Jacobian (base parameters first, then joints), ascending.
    pub raw: Vec<usize>,
    /// Columns of a tangent-space Jacobian, ascending.
    pub tangent: Vec<usize>,
}

impl ActiveColumns {
    /// The columns for `wrt`.
    pub fn get(&self, wrt: Wrt) -> &[usize] {
        match wrt {
            Wrt::Raw => &self.raw,
            Wrt::Tangent => &self.tangent,
        }
    }
}

/// Every link and tip feature of a model, and the columns each link's features depend on.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureModel {
    /// Link (line) features, in link order.
    pub links: Vec<LinkFeature>,
    /// Tip (point) features, in link order.
    pub tips: Vec<TipFeature>,
    /// Per model link: the state columns that move it.
    columns: Vec<ActiveColumns>,
}

impl FeatureModel {
    /// Derives the features of `model` from its visual shapes (see the module docs).
    pub fn of_model(model: &Model) -> Result<Self, DigitEyesError> {
        let mut links = Vec::new();
        let mut tips = Vec::new();
        for (index, link) in model.links().iter().enumerate() {
            let id = LinkId(index);
            let mut cylinders = 0;
            let mut domes = 0;
            for shape in &link.visuals {
                let pose = &shape.link_from_shape;
                match shape.kind {
                    ShapeKind::Cylinder { radius, length }
                    | ShapeKind::Capsule { radius, length } => {
                        links.push(link_feature(
                            &link.name, cylinders, id, pose, radius, length,
                        ));
                        cylinders += 1;
                    }
                    ShapeKind::CappedCylinder { radius, length } => {
                        links.push(link_feature(
                            &link.name, cylinders, id, pose, radius, length,
                        ));
                        cylinders += 1;
                        let cap = Point3::new(0.0, 0.0, length / 2.0);
                        tips.push(tip_feature(&link.name, domes, id, pose, radius, cap));
                        domes += 1;
                    }
                    ShapeKind::Hemisphere { radius } => {
                        tips.push(tip_feature(
                            &link.name,
                            domes,
                            id,
                            pose,
                            radius,
                            Point3::origin(),
                        ));
                        domes += 1;
                    }
                    ShapeKind::Sphere { .. } | ShapeKind::Box { .. } | ShapeKind::Mesh(_) => {}
                }
            }
        }
        if links.is_empty() && tips.is_empty() {
            return Err(DigitEyesError::NoFeatures {
                model: model.name().to_string(),
            });
        }
        let columns = (0..model.links().len())
            .map(|l| active_columns(model, LinkId(l)))
            .collect();
        Ok(Self {
            links,
            tips,
            columns,
        })
    }

    /// The state columns that move `link`.
    pub fn columns_of(&self, link: LinkId) -> &ActiveColumns {
        &self.columns[link.0]
    }

    /// Number of features (links plus tips).
    pub fn len(&self) -> usize {
        self.links.len() + self.tips.len()
    }

    /// Whether there is no feature at all (never true for a model that loaded).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

fn numbered(link: &str, what: &str, index: usize) -> String {
    if index == 0 {
        format!("{link}/{what}")
    } else {
        format!("{link}/{what}{index}")
    }
}

fn link_feature(
    link_name: &str,
    index: usize,
    link: LinkId,
    link_from_shape: &Pose,
    radius: f64,
    length: f64,
) -> LinkFeature {
    LinkFeature {
        name: numbered(link_name, "cylinder", index),
        link,
        radius_m: radius,
        start_in_link: link_from_shape * Point3::new(0.0, 0.0, -length / 2.0),
        end_in_link: link_from_shape * Point3::new(0.0, 0.0, length / 2.0),
    }
}

fn tip_feature(
    link_name: &str,
    index: usize,
    link: LinkId,
    link_from_shape: &Pose,
    radius: f64,
    centre_in_shape: Point3<f64>,
) -> TipFeature {
    TipFeature {
        name: numbered(link_name, "tip", index),
        link,
        radius_m: radius,
        centre_in_link: link_from_shape * centre_in_shape,
        dome_in_link: link_from_shape.rotation * Vector3::z(),
    }
}

/// The raw parameter that drives `joint` (following mimic chains), if any.
fn driving_param(model: &Model, joint: JointId) -> Option<usize> {
    let mut current = joint;
    for _ in 0..=model.joints().len() {
        match &model.joint(current).mimic {
            Some(m) => current = m.joint,
            None => break,
        }
    }
    model.layout().params().iter().position(|p| {
        matches!(p.kind, ParamKind::JointAngle(j) | ParamKind::JointDisplacement(j) if j == current)
    })
}

/// The raw and tangent columns that move `link`: all base columns, then the parameters of the
/// joints between the link and the root.
fn active_columns(model: &Model, link: LinkId) -> ActiveColumns {
    let layout = model.layout();
    let base = layout.base();
    let (raw_base, tangent_base) = (base.raw_len(), base.tangent_len());
    let mut raw: Vec<usize> = (0..raw_base).collect();
    let mut tangent: Vec<usize> = (0..tangent_base).collect();
    let mut joints: Vec<usize> = model
        .ancestors(link)
        .iter()
        .filter_map(|&j| driving_param(model, j))
        .collect();
    joints.sort_unstable();
    joints.dedup();
    raw.extend(&joints);
    tangent.extend(joints.iter().map(|p| p - raw_base + tangent_base));
    ActiveColumns { raw, tangent }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robots() -> std::path::PathBuf {
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots")
    }

    #[test]
    fn hand27_has_fifteen_links_and_five_tips() {
        let model = kinematics::load_model(robots().join("hand27.dh.toml")).expect("hand27");
        let f = FeatureModel::of_model(&model).expect("features");
        assert_eq!(f.links.len(), 15);
        assert_eq!(f.tips.len(), 5);
        // The index distal phalanx: 24 mm long, radius 9 mm, tip centre at the link origin
        // with the dome along the phalanx (link x).
        let distal = model.link_id("index_distal").expect("link");
        let link = f.links.iter().find(|l| l.link == distal).expect("cylinder");
        assert!(((link.end_in_link - link.start_in_link).norm() - 0.024).abs() < 1e-12);
        assert!((link.radius_m - 0.009).abs() < 1e-12);
        let tip = f.tips.iter().find(|t| t.link == distal).expect("tip");
        assert!(tip.centre_in_link.coords.norm() < 1e-12);
        assert!((tip.dome_in_link - Vector3::x()).norm() < 1e-12);
        // The cylinder ends at the tip centre and points towards the dome.
        assert!((link.end_in_link - tip.centre_in_link).norm() < 1e-12);
        // Its columns: 7 base parameters and the finger's 4 joints.
        let cols = f.columns_of(distal);
        assert_eq!(cols.raw.len(), 11);
        assert_eq!(cols.tangent.len(), 10);
        assert_eq!(&cols.raw[..7], &[0, 1, 2, 3, 4, 5, 6]);
        let abd = model.layout().index_of("index_abd").expect("param");
        let dip = model.layout().index_of("index_dip").expect("param");
        assert_eq!(&cols.raw[7..], &[abd, abd + 1, abd + 2, dip]);
        assert_eq!(cols.tangent[6], abd - 1);
    }

    #[test]
    fn mouse_hand_has_five_links_and_three_tips() {
        let model = kinematics::load_model(robots().join("mouse_hand.dh.toml")).expect("mouse");
        let f = FeatureModel::of_model(&model).expect("features");
        assert_eq!(f.links.len(), 5);
        assert_eq!(f.tips.len(), 3);
        let thumb = model.link_id("thumb").expect("thumb");
        let cols = f.columns_of(thumb);
        let abd = model.layout().index_of("thumb_abd").expect("param");
        assert_eq!(cols.raw, vec![0, 1, 2, abd]);
        assert_eq!(cols.raw, cols.tangent);
    }
}
