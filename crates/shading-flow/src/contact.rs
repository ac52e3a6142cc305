//! No finger inter-penetration (seed 001, sec. 5 claims it; the mechanism is the reading's
//! [R]): every cylinder link is a capsule (its segment and radius), capsules of different
//! chains (fingers, thumb) are tested pairwise with parry3d's contact query, and a pair that
//! overlaps by `depth` gets equal and opposite penalty forces `k depth` along the contact
//! normal at the two contact points. Hand-written here only the pairing and the penalty; the
//! geometry is parry's.

use kinematics::{LinkId, Model, Poses, ShapeKind};
use nalgebra::{Point3, Vector3};
use parry3d::math::{Pose as GlamPose, Vec3};
use parry3d::shape::Capsule;

/// A capsule fixed to a link.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LinkCapsule {
    link: usize,
    /// The chain (the link below the root that starts it).
    chain: usize,
    a_in_link: Point3<f64>,
    b_in_link: Point3<f64>,
    radius: f64,
}

/// One overlap of two capsules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penetration {
    /// First link.
    pub link_a: usize,
    /// Second link.
    pub link_b: usize,
    /// Contact point on the first capsule (world).
    pub point_a: Point3<f64>,
    /// Contact point on the second capsule (world).
    pub point_b: Point3<f64>,
    /// Unit normal from the first capsule towards the second (world).
    pub normal: Vector3<f64>,
    /// Overlap (m, positive).
    pub depth: f64,
}

impl Penetration {
    /// The penalty force on the first link (the second gets its opposite): pushes it away
    /// from the second, `stiffness * depth`.
    pub fn force_on_a(&self, stiffness: f64) -> Vector3<f64> {
        -self.normal * (stiffness * self.depth)
    }
}

/// The capsules of a model and the pairs that may collide.
#[derive(Clone, Debug, PartialEq)]
pub struct Capsules {
    capsules: Vec<LinkCapsule>,
    pairs: Vec<(usize, usize)>,
}

impl Capsules {
    /// Every cylinder or capsule visual of `model` as a capsule; pairs across chains.
    pub fn of_model(model: &Model) -> Self {
        let mut capsules = Vec::new();
        for (l, link) in model.links().iter().enumerate() {
            for shape in &link.visuals {
                // a cylinder's capsule is the one inscribed in it (segment shortened by the
                // radius at each end): the first version capped the full-length segment, so
                // neighbouring knuckles overlapped at the true pose and the penalty pushed
                // the fingers apart at rest (study `shading_flow_diagnose`, mode `still`)
                let (radius, half_segment) = match shape.kind {
                    ShapeKind::Cylinder { radius, length } => {
                        (radius, (length / 2.0 - radius).max(0.0))
                    }
                    ShapeKind::Capsule { radius, length } => (radius, length / 2.0),
                    _ => continue,
                };
                let half = Point3::new(0.0, 0.0, half_segment);
                capsules.push(LinkCapsule {
                    link: l,
                    chain: chain_of(model, l),
                    a_in_link: shape.link_from_shape * Point3::from(-half.coords),
                    b_in_link: shape.link_from_shape * half,
                    radius,
                });
            }
        }
        let mut pairs = Vec::new();
        for i in 0..capsules.len() {
            for j in i + 1..capsules.len() {
                if capsules[i].chain != capsules[j].chain {
                    pairs.push((i, j));
                }
            }
        }
        Self { capsules, pairs }
    }

    /// Number of capsule pairs tested.
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// Every overlapping pair at `poses`.
    pub fn penetrations(&self, poses: &Poses, out: &mut Vec<Penetration>) {
        out.clear();
        let world: Vec<(Point3<f64>, Point3<f64>)> = self
            .capsules
            .iter()
            .map(|c| {
                let pose = poses.world_from_link(LinkId(c.link));
                (pose * c.a_in_link, pose * c.b_in_link)
            })
            .collect();
        for &(i, j) in &self.pairs {
            let (ci, cj) = (&self.capsules[i], &self.capsules[j]);
            if !bounding_spheres_touch(&world[i], ci.radius, &world[j], cj.radius) {
                continue;
            }
            let gi = Capsule::new(glam(&world[i].0), glam(&world[i].1), ci.radius as f32);
            let gj = Capsule::new(glam(&world[j].0), glam(&world[j].1), cj.radius as f32);
            let contact =
                parry3d::query::contact(&GlamPose::IDENTITY, &gi, &GlamPose::IDENTITY, &gj, 0.0);
            let Ok(Some(c)) = contact else { continue };
            if c.dist >= 0.0 {
                continue;
            }
            out.push(Penetration {
                link_a: ci.link,
                link_b: cj.link,
                point_a: point(c.point1),
                point_b: point(c.point2),
                normal: point(c.normal1).coords,
                depth: -f64::from(c.dist),
            });
        }
    }
}

fn bounding_spheres_touch(
    a: &(Point3<f64>, Point3<f64>),
    ra: f64,
    b: &(Point3<f64>, Point3<f64>),
    rb: f64,
) -> bool {
    let (ca, cb) = (nalgebra::center(&a.0, &a.1), nalgebra::center(&b.0, &b.1));
    let reach = (a.1 - a.0).norm() / 2.0 + ra + (b.1 - b.0).norm() / 2.0 + rb;
    (ca - cb).norm() <= reach
}

/// The link just below the root on the way from `link` to the root.
fn chain_of(model: &Model, link: usize) -> usize {
    let mut l = link;
    while let Some(j) = model.links()[l].parent_joint {
        let parent = model.joint(j).parent.0;
        if parent == model.root().0 {
            return l;
        }
        l = parent;
    }
    l
}

fn glam(p: &Point3<f64>) -> Vec3 {
    Vec3::new(p.x as f32, p.y as f32, p.z as f32)
}

fn point(v: Vec3) -> Point3<f64> {
    Point3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::testing::shipped_model;

    #[test]
    fn a_cylinder_capsule_stays_inside_its_cylinder() {
        let model = shipped_model("hand20.dh.toml");
        let capsules = Capsules::of_model(&model);
        assert!(!capsules.capsules.is_empty());
        for c in &capsules.capsules {
            let axis = (c.b_in_link - c.a_in_link).normalize();
            // the caps' far points along the axis, in the link frame
            for p in [c.a_in_link - axis * c.radius, c.b_in_link + axis * c.radius] {
                let inside = model.links()[c.link]
                    .visuals
                    .iter()
                    .any(|s| s.kind.signed_distance(&(s.link_from_shape.inverse() * p)) <= 1e-9);
                assert!(
                    inside,
                    "link {}: cap point {p:?} outside its cylinder",
                    c.link
                );
            }
        }
    }
}
