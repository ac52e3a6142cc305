//! No finger inter-penetration (seed 001, sec. 5 claims it; the mechanism is the reading's
//! [R]): every cylinder link is a capsule (its segment and radius), capsules of different
//! chains (fingers, thumb) are tested pairwise, and a pair that overlaps by `depth` gets equal
//! and opposite penalty forces `k depth` along the contact normal at the two contact points.
//!
//! The capsule-capsule contact is the closed form (closest points of the two segments, in
//! f64), not parry3d's contact query, which the first version used. parry3d 0.31's f32
//! GJK / EPA got nearly parallel finger capsules wrong at the hand's distance from the
//! world origin: two capsules 1.1 mm apart came back as overlapping by 2.6 mm (its distance
//! query said 0), so the penalty pushed apart fingers that did not touch, at 573 substeps of
//! one 48-frame sequence (`hand20_palm_rotation_side` at 640 x 480). The closed form is exact
//! and cheaper; the regression test below holds that pair.

use kinematics::{LinkId, Model, Poses, ShapeKind};
use nalgebra::{Point3, Vector3};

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
            let (a, b) = (&world[i], &world[j]);
            let (s, t) = closest_segment_parameters(a, b);
            let p = a.0 + (a.1 - a.0) * s;
            let q = b.0 + (b.1 - b.0) * t;
            let gap = (q - p).norm();
            let depth = ci.radius + cj.radius - gap;
            if depth <= 0.0 {
                continue;
            }
            let normal = if gap > 1e-12 {
                (q - p) / gap
            } else {
                crossing_normal(&(a.1 - a.0), &(b.1 - b.0))
            };
            out.push(Penetration {
                link_a: ci.link,
                link_b: cj.link,
                point_a: p + normal * ci.radius,
                point_b: q - normal * cj.radius,
                normal,
                depth,
            });
        }
    }
}

/// A unit normal for two segments that meet: across both axes, or any normal of the one
/// axis when they are parallel (or points).
fn crossing_normal(u: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let across = u.cross(v);
    if across.norm() > 1e-12 {
        return across.normalize();
    }
    let axis = if u.norm() > 1e-12 { *u } else { *v };
    let other = if axis.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let n = axis.cross(&other);
    if n.norm() > 1e-12 {
        n.normalize()
    } else {
        Vector3::z()
    }
}

/// The parameters (s, t) in [0, 1] of the closest points `a.0 + s (a.1 - a.0)` and
/// `b.0 + t (b.1 - b.0)` of two segments (Ericson, Real-Time Collision Detection, 5.1.9).
fn closest_segment_parameters(
    a: &(Point3<f64>, Point3<f64>),
    b: &(Point3<f64>, Point3<f64>),
) -> (f64, f64) {
    let (d1, d2, r) = (a.1 - a.0, b.1 - b.0, a.0 - b.0);
    let (aa, ee, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let eps = 1e-18;
    let (s, t) = if aa <= eps && ee <= eps {
        (0.0, 0.0)
    } else if aa <= eps {
        (0.0, (f / ee).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if ee <= eps {
            ((-c / aa).clamp(0.0, 1.0), 0.0)
        } else {
            let bb = d1.dot(&d2);
            let denom = aa * ee - bb * bb;
            let s = if denom > eps {
                ((bb * f - c * ee) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t = (bb * s + f) / ee;
            if t < 0.0 {
                ((-c / aa).clamp(0.0, 1.0), 0.0)
            } else if t > 1.0 {
                (((bb - c) / aa).clamp(0.0, 1.0), 1.0)
            } else {
                (s, t)
            }
        }
    };
    (s, t)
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

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::testing::shipped_model;
    use proptest::prelude::*;

    fn segment_distance(a: &(Point3<f64>, Point3<f64>), b: &(Point3<f64>, Point3<f64>)) -> f64 {
        let (s, t) = closest_segment_parameters(a, b);
        ((a.0 + (a.1 - a.0) * s) - (b.0 + (b.1 - b.0) * t)).norm()
    }

    fn capsule(link: usize, chain: usize, a: Point3<f64>, b: Point3<f64>, r: f64) -> LinkCapsule {
        LinkCapsule {
            link,
            chain,
            a_in_link: a,
            b_in_link: b,
            radius: r,
        }
    }

    /// The overlaps of two capsules fixed to the root link, in the root's frame.
    fn overlaps(c: [LinkCapsule; 2]) -> Vec<Penetration> {
        let capsules = Capsules {
            capsules: c.to_vec(),
            pairs: vec![(0, 1)],
        };
        let model = shipped_model("hand20.dh.toml");
        let poses = model
            .forward(&model.layout().neutral())
            .unwrap_or_else(|e| panic!("{e}"));
        let mut out = Vec::new();
        capsules.penetrations(&poses, &mut out);
        let link_from_world = poses.world_from_link(LinkId(0)).inverse();
        out.iter_mut().for_each(|p| {
            p.point_a = link_from_world * p.point_a;
            p.point_b = link_from_world * p.point_b;
            p.normal = link_from_world.rotation * p.normal;
        });
        out
    }

    #[test]
    fn crossed_capsules_overlap_by_their_radii_less_the_axes_gap() {
        let a = capsule(
            0,
            1,
            Point3::new(-1.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            0.3,
        );
        let b = capsule(
            0,
            2,
            Point3::new(0.0, -1.0, 0.5),
            Point3::new(0.0, 1.0, 0.5),
            0.4,
        );
        let p = overlaps([a, b]);
        assert_eq!(p.len(), 1);
        assert!((p[0].depth - 0.2).abs() < 1e-12, "depth {}", p[0].depth);
        assert!((p[0].normal - Vector3::z()).norm() < 1e-12);
        assert!((p[0].point_a - Point3::new(0.0, 0.0, 0.3)).norm() < 1e-12);
        assert!((p[0].point_b - Point3::new(0.0, 0.0, 0.1)).norm() < 1e-12);
        let far = capsule(
            0,
            2,
            Point3::new(0.0, -1.0, 0.75),
            Point3::new(0.0, 1.0, 0.75),
            0.4,
        );
        assert!(overlaps([a, far]).is_empty());
    }

    #[test]
    fn nearly_parallel_capsules_a_millimetre_apart_do_not_overlap() {
        // the pair parry3d 0.31 reported as 2.6 mm deep (module docs), radii 9.5 mm
        let a = capsule(
            0,
            1,
            Point3::new(
                -0.0180114541370975,
                -0.0011282304034179909,
                0.4342413593364318,
            ),
            Point3::new(
                -0.019286128219123524,
                -0.0005245408651209782,
                0.44211605075425653,
            ),
            0.0095,
        );
        let b = capsule(
            0,
            2,
            Point3::new(
                -0.0031886423107535273,
                0.012928834496730938,
                0.429058919402828,
            ),
            Point3::new(
                -0.005114290559992479,
                0.014198067931856753,
                0.4367192669998605,
            ),
            0.0095,
        );
        let gap = segment_distance(&(a.a_in_link, a.b_in_link), &(b.a_in_link, b.b_in_link));
        assert!((gap - 0.0201118).abs() < 1e-6, "axes {gap} m apart");
        assert!(overlaps([a, b]).is_empty());
    }

    proptest! {
        /// The segment distance is the minimum over both segments, checked on a dense grid
        /// of their points (which can only overestimate it, by at most half a grid step of
        /// each segment's length).
        #[test]
        fn segment_distance_is_the_closest_approach(
            p in proptest::array::uniform12(-1.0f64..1.0),
            degenerate in 0usize..3,
        ) {
            let pt = |k: usize| Point3::new(p[k], p[k + 1], p[k + 2]);
            let a = (pt(0), if degenerate == 1 { pt(0) } else { pt(3) });
            let b = (pt(6), if degenerate == 2 { pt(6) } else { pt(9) });
            let exact = segment_distance(&a, &b);
            let n = 400;
            let mut grid = f64::INFINITY;
            for i in 0..=n {
                let pa = a.0 + (a.1 - a.0) * (i as f64 / n as f64);
                for j in 0..=n {
                    let pb = b.0 + (b.1 - b.0) * (j as f64 / n as f64);
                    grid = grid.min((pa - pb).norm());
                }
            }
            let step = ((a.1 - a.0).norm() + (b.1 - b.0).norm()) / n as f64;
            prop_assert!(exact <= grid + 1e-12, "exact {exact} above the grid's {grid}");
            prop_assert!(grid <= exact + step, "grid {grid} far above exact {exact}");
        }
    }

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
