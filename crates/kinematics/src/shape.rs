//! Link shapes: the geometry the renderer draws and the collision checks use.
//!
//! Every shape is expressed in its own *shape frame*, placed on its link by `link_from_shape`.
//! Conventions (shared with URDF where URDF has the shape): cylinders and capsules lie along the
//! shape frame's z axis, centred on its origin; boxes are centred; a hemisphere has its flat face
//! on z = 0 and its dome towards +z; a capped cylinder (a DigitEyes finger tip) is a cylinder
//! from z = -length/2 to +length/2 closed at +z by a hemisphere of the same radius.

use crate::pose::Pose;
use nalgebra::{Point3, Vector3};
use std::path::PathBuf;
use std::sync::Arc;

/// Index into a model's material table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct MaterialId(pub u16);

/// A surface material: a name and a linear-RGB Lambertian albedo in [0, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name, as given in the model file.
    pub name: String,
    /// Linear-RGB diffuse albedo.
    pub albedo: [f32; 3],
}

impl Material {
    /// A material from an sRGB colour (as URDF and most model files write colours).
    ///
    /// Components are clamped to [0, 1]; model loaders refuse colours outside that range
    /// before they get here, so clamping only guards programmatic callers.
    pub fn from_srgb(name: impl Into<String>, srgb: [f64; 3]) -> Self {
        let lin = |c: f64| {
            let c = c.clamp(0.0, 1.0);
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        Self {
            name: name.into(),
            albedo: srgb.map(|c| lin(c) as f32),
        }
    }
}

/// A triangle mesh, already scaled, in its shape frame.
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh {
    /// Vertex positions (metres).
    pub vertices: Vec<Point3<f64>>,
    /// Counter-clockwise (outward-facing) triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// Where the mesh was read from (for messages and export).
    pub source: PathBuf,
}

impl TriMesh {
    /// Axis-aligned bounds (min, max) of the vertices; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Point3<f64>, Point3<f64>)> {
        let first = *self.vertices.first()?;
        Some(
            self.vertices
                .iter()
                .fold((first, first), |(lo, hi), v| (lo.inf(v), hi.sup(v))),
        )
    }

    /// The mesh mirrored through the plane y = 0 of its frame, with triangles re-wound so that
    /// they still face outwards.
    pub fn mirrored_y(&self) -> Self {
        Self {
            vertices: self
                .vertices
                .iter()
                .map(|v| Point3::new(v.x, -v.y, v.z))
                .collect(),
            triangles: self.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect(),
            source: self.source.clone(),
        }
    }
}

/// The geometry of a shape, in its shape frame.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeKind {
    /// A sphere centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along z, centred on the origin.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along z (m).
        length: f64,
    },
    /// A cylinder along z with hemispherical caps at both ends; `length` excludes the caps.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part (m).
        length: f64,
    },
    /// A half ball: flat face on z = 0, dome towards +z.
    Hemisphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along z, centred on the origin, closed at +z by a hemisphere.
    CappedCylinder {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part (m).
        length: f64,
    },
    /// A box centred on the origin.
    Box {
        /// Half the side lengths along x, y, z (m).
        half_extents: Vector3<f64>,
    },
    /// A triangle mesh.
    Mesh(Arc<TriMesh>),
}

impl ShapeKind {
    /// A short lower-case name (`"cylinder"`), as model files spell it.
    pub fn type_name(&self) -> &'static str {
        match self {
            ShapeKind::Sphere { .. } => "sphere",
            ShapeKind::Cylinder { .. } => "cylinder",
            ShapeKind::Capsule { .. } => "capsule",
            ShapeKind::Hemisphere { .. } => "hemisphere",
            ShapeKind::CappedCylinder { .. } => "capped_cylinder",
            ShapeKind::Box { .. } => "box",
            ShapeKind::Mesh(_) => "mesh",
        }
    }

    /// Signed distance from `p` (shape frame) to the surface: negative inside.
    ///
    /// Exact for spheres, cylinders, capsules and boxes. For the hemisphere and the capped
    /// cylinder (built from intersections and unions of simpler shapes) the sign is exact but
    /// the magnitude is only a lower bound on the true distance near their seams (outside the
    /// hemisphere; inside and outside the capped cylinder): `|d| <= true distance`, so a
    /// sphere-tracing step of `|d|` never crosses the surface. For meshes it is the unsigned
    /// distance to the nearest triangle (brute force: meant for tests and load-time checks,
    /// not for hot loops).
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        match self {
            ShapeKind::Sphere { radius } => p.coords.norm() - radius,
            ShapeKind::Cylinder { radius, length } => {
                cylinder_distance(p, *radius, -length / 2.0, length / 2.0)
            }
            ShapeKind::Capsule { radius, length } => {
                let z = p.z.clamp(-length / 2.0, length / 2.0);
                (p.coords - Vector3::new(0.0, 0.0, z)).norm() - radius
            }
            ShapeKind::Hemisphere { radius } => {
                let ball = p.coords.norm() - radius;
                ball.max(-p.z)
            }
            ShapeKind::CappedCylinder { radius, length } => {
                let cyl = cylinder_distance(p, *radius, -length / 2.0, length / 2.0);
                let cap_centre = Vector3::new(0.0, 0.0, length / 2.0);
                let cap = ((p.coords - cap_centre).norm() - radius).max(length / 2.0 - p.z);
                cyl.min(cap)
            }
            ShapeKind::Box { half_extents } => {
                let q = p.coords.abs() - half_extents;
                let outside = q.sup(&Vector3::zeros()).norm();
                outside + q.max().min(0.0)
            }
            ShapeKind::Mesh(mesh) => mesh_distance(mesh, p),
        }
    }

    /// Radius of a ball about the shape-frame origin that contains the shape.
    pub fn bounding_radius(&self) -> f64 {
        match self {
            ShapeKind::Sphere { radius } | ShapeKind::Hemisphere { radius } => *radius,
            ShapeKind::Cylinder { radius, length } => radius.hypot(length / 2.0),
            ShapeKind::Capsule { radius, length }
            | ShapeKind::CappedCylinder { radius, length } => length / 2.0 + radius,
            ShapeKind::Box { half_extents } => half_extents.norm(),
            ShapeKind::Mesh(mesh) => mesh
                .vertices
                .iter()
                .map(|v| v.coords.norm())
                .fold(0.0, f64::max),
        }
    }

    /// The shape's characteristic dimensions, all strictly positive and finite when valid.
    pub(crate) fn dimensions(&self) -> Vec<(&'static str, f64)> {
        match self {
            ShapeKind::Sphere { radius } | ShapeKind::Hemisphere { radius } => {
                vec![("radius", *radius)]
            }
            ShapeKind::Cylinder { radius, length }
            | ShapeKind::Capsule { radius, length }
            | ShapeKind::CappedCylinder { radius, length } => {
                vec![("radius", *radius), ("length", *length)]
            }
            ShapeKind::Box { half_extents } => vec![
                ("size x", 2.0 * half_extents.x),
                ("size y", 2.0 * half_extents.y),
                ("size z", 2.0 * half_extents.z),
            ],
            ShapeKind::Mesh(_) => vec![],
        }
    }
}

fn cylinder_distance(p: &Point3<f64>, radius: f64, z0: f64, z1: f64) -> f64 {
    let radial = p.x.hypot(p.y) - radius;
    let axial = (z0 - p.z).max(p.z - z1);
    let outside = radial.max(0.0).hypot(axial.max(0.0));
    outside + radial.max(axial).min(0.0)
}

fn mesh_distance(mesh: &TriMesh, p: &Point3<f64>) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
            point_triangle_distance(p, &a, &b, &c)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Distance from `p` to the triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
pub fn point_triangle_distance(
    p: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.norm();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.norm();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (p - (a + ab * v)).norm();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.norm();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (p - (a + ac * w)).norm();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).norm();
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    (p - (a + ab * v + ac * w)).norm()
}

/// A shape placed on a link.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// The geometry.
    pub kind: ShapeKind,
    /// Placement of the shape frame on the link.
    pub link_from_shape: Pose,
    /// Surface material (index into the model's material table).
    pub material: MaterialId,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Independent inside test and surface samples of the two composite primitives, for the
    /// properties of [`ShapeKind::signed_distance`] documented as lower bounds.
    fn composite_inside(kind: &ShapeKind, p: &Point3<f64>) -> bool {
        match kind {
            ShapeKind::Hemisphere { radius } => p.coords.norm() < *radius && p.z > 0.0,
            ShapeKind::CappedCylinder { radius, length } => {
                let h = length / 2.0;
                let in_cylinder = p.x.hypot(p.y) < *radius && p.z.abs() < h;
                let in_cap = (p.coords - Vector3::new(0.0, 0.0, h)).norm() < *radius && p.z > h;
                in_cylinder || in_cap
            }
            _ => unreachable!("only composite primitives are sampled"),
        }
    }

    /// Points on the surface of a composite primitive, from a grid over each patch.
    fn composite_surface(kind: &ShapeKind) -> Vec<Point3<f64>> {
        let n = 24;
        let angles = |k: usize| 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        let fractions = |k: usize| k as f64 / n as f64;
        let mut points = Vec::new();
        let (radius, dome_z, disk_z, side) = match kind {
            ShapeKind::Hemisphere { radius } => (*radius, 0.0, 0.0, None),
            ShapeKind::CappedCylinder { radius, length } => {
                (*radius, length / 2.0, -length / 2.0, Some(*length))
            }
            _ => unreachable!("only composite primitives are sampled"),
        };
        for i in 0..n {
            for j in 0..=n {
                let (phi, t) = (angles(i), fractions(j));
                let polar = t * std::f64::consts::FRAC_PI_2;
                points.push(Point3::new(
                    radius * polar.sin() * phi.cos(),
                    radius * polar.sin() * phi.sin(),
                    dome_z + radius * polar.cos(),
                ));
                points.push(Point3::new(
                    radius * t * phi.cos(),
                    radius * t * phi.sin(),
                    disk_z,
                ));
                if let Some(length) = side {
                    points.push(Point3::new(
                        radius * phi.cos(),
                        radius * phi.sin(),
                        disk_z + t * length,
                    ));
                }
            }
        }
        points
    }

    fn composite_kind() -> impl Strategy<Value = ShapeKind> {
        (0.2f64..2.0, 0.2f64..3.0, any::<bool>()).prop_map(|(radius, length, capped)| {
            if capped {
                ShapeKind::CappedCylinder { radius, length }
            } else {
                ShapeKind::Hemisphere { radius }
            }
        })
    }

    proptest! {
        #[test]
        fn composite_distances_have_the_right_sign_and_never_overshoot(
            kind in composite_kind(),
            xyz in prop::array::uniform3(-3.5f64..3.5),
        ) {
            let p = Point3::from(xyz);
            let d = kind.signed_distance(&p);
            let nearest_sample = composite_surface(&kind)
                .iter()
                .map(|s| (s - p).norm())
                .fold(f64::INFINITY, f64::min);
            // Away from the surface (farther than the sampling gap) the sign must match.
            if d.abs() > 1e-9 {
                prop_assert_eq!(d < 0.0, composite_inside(&kind, &p), "d = {}", d);
            }
            prop_assert!(d.abs() <= nearest_sample + 1e-12, "|d| = {} > {}", d.abs(), nearest_sample);
        }
    }

    fn sd(kind: &ShapeKind, x: f64, y: f64, z: f64) -> f64 {
        kind.signed_distance(&Point3::new(x, y, z))
    }

    #[test]
    fn primitive_distances() {
        let s = ShapeKind::Sphere { radius: 1.0 };
        assert!((sd(&s, 2.0, 0.0, 0.0) - 1.0).abs() < 1e-12);
        let c = ShapeKind::Cylinder {
            radius: 1.0,
            length: 2.0,
        };
        assert!((sd(&c, 0.0, 0.0, 0.0) + 1.0).abs() < 1e-12);
        assert!((sd(&c, 0.0, 0.0, 3.0) - 2.0).abs() < 1e-12);
        assert!((sd(&c, 2.0, 0.0, 0.0) - 1.0).abs() < 1e-12);
        let b = ShapeKind::Box {
            half_extents: Vector3::new(1.0, 2.0, 3.0),
        };
        assert!((sd(&b, 2.0, 0.0, 0.0) - 1.0).abs() < 1e-12);
        assert!((sd(&b, 0.0, 0.0, 0.0) + 1.0).abs() < 1e-12);
        let h = ShapeKind::Hemisphere { radius: 1.0 };
        assert!((sd(&h, 0.0, 0.0, 2.0) - 1.0).abs() < 1e-12);
        assert!((sd(&h, 0.0, 0.0, -0.5) - 0.5).abs() < 1e-12);
        let cc = ShapeKind::CappedCylinder {
            radius: 0.5,
            length: 2.0,
        };
        assert!((sd(&cc, 0.0, 0.0, 2.0) - 0.5).abs() < 1e-12);
        assert!((sd(&cc, 0.0, 0.0, -2.0) - 1.0).abs() < 1e-12);
        let cap = ShapeKind::Capsule {
            radius: 0.5,
            length: 2.0,
        };
        assert!((sd(&cap, 0.0, 0.0, -2.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn mesh_distance_of_a_triangle() {
        let mesh = TriMesh {
            vertices: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
            ],
            triangles: vec![[0, 1, 2]],
            source: PathBuf::from("test"),
        };
        let kind = ShapeKind::Mesh(Arc::new(mesh));
        assert!((sd(&kind, 0.2, 0.2, 0.5) - 0.5).abs() < 1e-12);
        assert!((sd(&kind, -1.0, 0.0, 0.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn srgb_to_linear() {
        let m = Material::from_srgb("grey", [0.5, 0.0, 1.0]);
        assert!((m.albedo[0] - 0.214).abs() < 1e-3);
        assert_eq!(m.albedo[1], 0.0);
        assert_eq!(m.albedo[2], 1.0);
    }
}
