//! Triangle meshes the rasteriser draws, and the tessellation of every link shape into one.
//!
//! A [`RenderMesh`] lives in its own frame (the shape frame of `kinematics::shape`: cylinders,
//! capsules and capped cylinders along z and centred on the origin, a hemisphere's flat face on
//! z = 0 with the dome towards +z, boxes centred). Triangles wind counter-clockwise seen from
//! outside, so the rasteriser can cull back faces, and every vertex carries a unit normal:
//! smooth on curved surfaces, per face on flat caps and box sides.
//!
//! # Accuracy
//!
//! Curved surfaces are approximated by polygons of [`Tessellation::segments`] sides around the
//! axis and [`Tessellation::rings`] steps from pole to pole. The vertices sit slightly *outside*
//! the true surface, at `2 r / (1 + c)`, so that the largest outward error (at a vertex) equals
//! the largest inward error (at the deepest point of a facet): both are `r (1 - c) / (1 + c)`,
//! where `c = cos(pi / segments)` on a cylinder side (mid-edge) and
//! `c = cos(pi / segments) cos(pi / (2 rings))` on spherical parts (quad centre). With the
//! default 24 segments and 12 rings that is 0.43 % of the radius on cylinders and 0.86 % on
//! spheres and caps. For a 16 mm finger at 0.5 m seen with fx = 525 px (17 px radius) that is
//! 0.07 px; for the 90 mm KUKA base at 1 m (47 px radius) 0.2 px. [`surface_tolerance_m`]
//! gives the bound for any shape.

use kinematics::ShapeKind;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// A triangle mesh in its own frame, ready to rasterise.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderMesh {
    /// Vertex positions (m, mesh frame).
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals (mesh frame), one per position.
    pub normals: Vec<[f32; 3]>,
    /// Counter-clockwise (seen from outside) triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

impl RenderMesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// A sphere (centre, radius) in the mesh frame that contains every vertex: the centre of
    /// the axis-aligned bounds and the largest distance from it. Empty meshes give radius 0.
    pub fn bounding_sphere(&self) -> ([f32; 3], f32) {
        let Some(first) = self.positions.first() else {
            return ([0.0; 3], 0.0);
        };
        let (lo, hi) = self.positions.iter().fold((*first, *first), |(lo, hi), p| {
            (
                std::array::from_fn(|k| lo[k].min(p[k])),
                std::array::from_fn(|k| hi[k].max(p[k])),
            )
        });
        let centre: [f32; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let radius = self
            .positions
            .iter()
            .map(|p| {
                let d: [f32; 3] = std::array::from_fn(|k| p[k] - centre[k]);
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            })
            .fold(0.0f32, f32::max);
        // A relative margin so that f32 rounding of transformed vertices never leaves the ball.
        (centre, radius * (1.0 + 1e-5) + 1e-6)
    }

    fn push_vertex(&mut self, position: [f64; 3], normal: [f64; 3]) -> u32 {
        let index = self.positions.len() as u32;
        self.positions.push(position.map(|c| c as f32));
        self.normals.push(normal.map(|c| c as f32));
        index
    }
}

/// How finely curved shapes are tessellated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tessellation {
    /// Polygon sides around a cylinder's or sphere's axis (at least 3).
    pub segments: u32,
    /// Latitude steps of a full sphere from pole to pole (at least 2); a hemisphere or a
    /// capsule cap uses half of them (at least 1).
    pub rings: u32,
}

impl Default for Tessellation {
    /// 24 segments and 12 rings: 15 degree steps in both directions, so surfaces are within
    /// 0.43 % (cylinders) and 0.86 % (spheres, caps) of the radius (see the module docs) and
    /// the KUKA LWR4 + SDH2 model tessellates to about 4,700 triangles.
    fn default() -> Self {
        Self {
            segments: 24,
            rings: 12,
        }
    }
}

impl Tessellation {
    /// The counts actually used: `segments >= 3`, `rings >= 2` and even.
    fn effective(&self) -> (u32, u32) {
        let segments = self.segments.max(3);
        let rings = self.rings.max(2).div_ceil(2) * 2;
        (segments, rings)
    }

    /// Cosine of the largest angle between a vertex and the deepest point of its facets:
    /// half a segment around a cylinder, half a segment and half a ring on a sphere (a quad's
    /// centre).
    fn facet_cosines(&self) -> (f64, f64) {
        let (segments, rings) = self.effective();
        let around = (PI / segments as f64).cos();
        (around, around * (PI / 2.0 / rings as f64).cos())
    }

    /// Outward scale of vertices on a cylinder side and on a spherical cap, chosen so that the
    /// outward error at a vertex equals the inward error at the deepest facet point.
    fn radius_scales(&self) -> (f64, f64) {
        let (side, cap) = self.facet_cosines();
        (2.0 / (1.0 + side), 2.0 / (1.0 + cap))
    }
}

/// The largest distance (m) between the tessellated surface of `kind` and its true surface.
///
/// For curved shapes of radius `r` it is `1.01 r (1 - c) / (1 + c)`, where `c` is the cosine
/// of the largest angle between a vertex and the deepest point of its facets (`cos(pi /
/// segments)` around a cylinder, `cos(pi / segments) cos(pi / (2 rings))` on spherical parts):
/// vertices sit at `2 r / (1 + c)`, so the surface errs by `r (1 - c) / (1 + c)` both outward
/// (at the vertices) and inward (at the facet centres), and the 1% is a margin. Every shape
/// adds `1e-6` times its bounding radius (at least 1 mm) for float rounding, which is all that
/// boxes and meshes get.
pub fn surface_tolerance_m(kind: &ShapeKind, quality: &Tessellation) -> f64 {
    let (side, cap) = quality.facet_cosines();
    let bound = |r: f64, c: f64| r * (1.0 - c) / (1.0 + c) * 1.01;
    let float = 1e-6 * kind.bounding_radius().max(1e-3);
    float
        + match kind {
            ShapeKind::Cylinder { radius, .. } => bound(*radius, side),
            ShapeKind::Sphere { radius }
            | ShapeKind::Hemisphere { radius }
            | ShapeKind::Capsule { radius, .. }
            | ShapeKind::CappedCylinder { radius, .. } => bound(*radius, cap),
            ShapeKind::Box { .. } | ShapeKind::Mesh(_) => 0.0,
        }
}

/// Tessellates a shape into a mesh in its shape frame.
pub fn tessellate(kind: &ShapeKind, quality: &Tessellation) -> RenderMesh {
    let mut mesh = RenderMesh::default();
    let (segments, rings) = quality.effective();
    let (side_scale, cap_scale) = quality.radius_scales();
    let revolve = Revolver { segments };
    let half_rings = rings / 2;
    match kind {
        ShapeKind::Sphere { radius } => {
            let profile = arc(*radius, 0.0, -FRAC_PI_2, FRAC_PI_2, rings, cap_scale);
            revolve.surface(&mut mesh, &profile);
        }
        ShapeKind::Hemisphere { radius } => {
            let profile = arc(*radius, 0.0, 0.0, FRAC_PI_2, half_rings, cap_scale);
            revolve.surface(&mut mesh, &profile);
            revolve.disc(&mut mesh, *radius * cap_scale, 0.0, false);
        }
        ShapeKind::Cylinder { radius, length } => {
            let (z0, z1) = (-length / 2.0, length / 2.0);
            revolve.surface(&mut mesh, &side(*radius, z0, z1, side_scale));
            revolve.disc(&mut mesh, *radius * side_scale, z0, false);
            revolve.disc(&mut mesh, *radius * side_scale, z1, true);
        }
        ShapeKind::Capsule { radius, length } => {
            let (z0, z1) = (-length / 2.0, length / 2.0);
            let mut profile = arc(*radius, z0, -FRAC_PI_2, 0.0, half_rings, cap_scale);
            profile.extend(arc(*radius, z1, 0.0, FRAC_PI_2, half_rings, cap_scale));
            revolve.surface(&mut mesh, &profile);
        }
        ShapeKind::CappedCylinder { radius, length } => {
            let (z0, z1) = (-length / 2.0, length / 2.0);
            let mut profile = side(*radius, z0, z1, side_scale);
            profile.extend(
                arc(*radius, z1, 0.0, FRAC_PI_2, half_rings, cap_scale)
                    .into_iter()
                    .skip(1),
            );
            revolve.surface(&mut mesh, &profile);
            revolve.disc(&mut mesh, *radius * side_scale, z0, false);
        }
        ShapeKind::Box { half_extents } => {
            box_faces(&mut mesh, [half_extents.x, half_extents.y, half_extents.z]);
        }
        ShapeKind::Mesh(tri) => {
            mesh.positions = tri
                .vertices
                .iter()
                .map(|v| [v.x as f32, v.y as f32, v.z as f32])
                .collect();
            mesh.triangles = tri.triangles.clone();
            mesh.normals = area_weighted_normals(&mesh.positions, &mesh.triangles);
        }
    }
    mesh
}

/// A point of a meridian profile: distance from the axis, height, the outward normal's radial
/// and axial components, the height of the centre about which the point's offset is scaled
/// outwards (its own height on a straight side, the sphere centre on a cap), and that scale.
#[derive(Clone, Copy, Debug)]
struct ProfilePoint {
    r: f64,
    z: f64,
    normal_r: f64,
    normal_z: f64,
    centre_z: f64,
    scale: f64,
}

/// The straight side of a cylinder from z0 to z1.
fn side(radius: f64, z0: f64, z1: f64, scale: f64) -> Vec<ProfilePoint> {
    [z0, z1]
        .map(|z| ProfilePoint {
            r: radius,
            z,
            normal_r: 1.0,
            normal_z: 0.0,
            centre_z: z,
            scale,
        })
        .to_vec()
}

/// A circular arc of latitudes `from..=to` (radians, 0 = equator) around height `z_centre`.
fn arc(
    radius: f64,
    z_centre: f64,
    from: f64,
    to: f64,
    steps: u32,
    scale: f64,
) -> Vec<ProfilePoint> {
    (0..=steps)
        .map(|i| {
            let lat = from + (to - from) * i as f64 / steps as f64;
            let (s, c) = lat.sin_cos();
            // Exact zeros at the poles keep the pole vertices on the axis.
            let c = if c.abs() < 1e-12 { 0.0 } else { c };
            ProfilePoint {
                r: radius * c,
                z: z_centre + radius * s,
                normal_r: c,
                normal_z: s,
                centre_z: z_centre,
                scale,
            }
        })
        .collect()
}

/// Builds surfaces of revolution about z.
struct Revolver {
    segments: u32,
}

impl Revolver {
    fn angle(&self, j: u32) -> (f64, f64) {
        (TAU * j as f64 / self.segments as f64).sin_cos()
    }

    /// Revolves a profile (bottom to top) into quads; rings of zero radius become poles.
    fn surface(&self, mesh: &mut RenderMesh, profile: &[ProfilePoint]) {
        let first = mesh.positions.len() as u32;
        let n = self.segments;
        for p in profile {
            let r = p.r * p.scale;
            let z = p.centre_z + (p.z - p.centre_z) * p.scale;
            for j in 0..n {
                let (s, c) = self.angle(j);
                mesh.push_vertex(
                    [r * c, r * s, z],
                    [p.normal_r * c, p.normal_r * s, p.normal_z],
                );
            }
        }
        for i in 0..profile.len().saturating_sub(1) {
            let lower_pole = profile[i].r == 0.0;
            let upper_pole = profile[i + 1].r == 0.0;
            let i = i as u32;
            for j in 0..n {
                let k = (j + 1) % n;
                let a = first + i * n + j;
                let b = first + i * n + k;
                let c = first + (i + 1) * n + k;
                let d = first + (i + 1) * n + j;
                if !lower_pole {
                    mesh.triangles.push([a, b, c]);
                }
                if !upper_pole {
                    mesh.triangles.push([a, c, d]);
                }
            }
        }
    }

    /// A flat disc of (already scaled) rim radius `r` at height z facing +z (`up`) or -z.
    fn disc(&self, mesh: &mut RenderMesh, r: f64, z: f64, up: bool) {
        let normal = [0.0, 0.0, if up { 1.0 } else { -1.0 }];
        let centre = mesh.push_vertex([0.0, 0.0, z], normal);
        for j in 0..self.segments {
            let (s, c) = self.angle(j);
            mesh.push_vertex([r * c, r * s, z], normal);
        }
        for j in 0..self.segments {
            let a = centre + 1 + j;
            let b = centre + 1 + (j + 1) % self.segments;
            mesh.triangles
                .push(if up { [centre, a, b] } else { [centre, b, a] });
        }
    }
}

/// The six faces of a centred box, four vertices each with the face normal.
fn box_faces(mesh: &mut RenderMesh, half: [f64; 3]) {
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for sign in [1.0, -1.0] {
            let mut normal = [0.0; 3];
            normal[axis] = sign;
            // (u, v, axis) is right-handed, so this corner order is counter-clockwise about
            // +axis; it is reversed for the face looking down -axis.
            let mut corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
            if sign < 0.0 {
                corners.reverse();
            }
            let first = mesh.positions.len() as u32;
            for (cu, cv) in corners {
                let mut p = [0.0; 3];
                p[axis] = sign * half[axis];
                p[u] = cu * half[u];
                p[v] = cv * half[v];
                mesh.push_vertex(p, normal);
            }
            mesh.triangles.push([first, first + 1, first + 2]);
            mesh.triangles.push([first, first + 2, first + 3]);
        }
    }
}

/// Unit vertex normals as area-weighted sums of the adjacent faces' normals (a vertex no face
/// uses gets +z).
fn area_weighted_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut sums = vec![[0.0f64; 3]; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize].map(f64::from));
        let e1: [f64; 3] = std::array::from_fn(|k| b[k] - a[k]);
        let e2: [f64; 3] = std::array::from_fn(|k| c[k] - a[k]);
        let n = cross(e1, e2);
        for &i in t {
            for k in 0..3 {
                sums[i as usize][k] += n[k];
            }
        }
    }
    sums.into_iter()
        .map(|n| {
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if len > 0.0 {
                n.map(|c| (c / len) as f32)
            } else {
                [0.0, 0.0, 1.0]
            }
        })
        .collect()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Vector3};
    use proptest::prelude::*;
    use std::collections::BTreeMap;

    fn primitives(r: f64, l: f64, h: [f64; 3]) -> Vec<ShapeKind> {
        vec![
            ShapeKind::Sphere { radius: r },
            ShapeKind::Hemisphere { radius: r },
            ShapeKind::Cylinder {
                radius: r,
                length: l,
            },
            ShapeKind::Capsule {
                radius: r,
                length: l,
            },
            ShapeKind::CappedCylinder {
                radius: r,
                length: l,
            },
            ShapeKind::Box {
                half_extents: Vector3::from(h),
            },
        ]
    }

    fn point(p: [f32; 3]) -> Point3<f64> {
        Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))
    }

    /// Every directed edge between distinct positions (matched by position, so that the
    /// duplicated seam and pole vertices count as one) must meet its reverse exactly once.
    fn is_closed(mesh: &RenderMesh) -> bool {
        let key = |i: u32| mesh.positions[i as usize].map(|c| (c * 1e6).round() as i64);
        let mut edges: BTreeMap<_, i32> = BTreeMap::new();
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (key(t[k]), key(t[(k + 1) % 3]));
                if a != b {
                    *edges.entry((a, b)).or_default() += 1;
                }
            }
        }
        edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
    }

    proptest! {
        /// Vertices lie within the stated tolerance of the true surface, vertex normals are
        /// unit and point outwards, triangles wind outwards, and the surface is closed.
        #[test]
        fn tessellations_are_close_closed_and_outward(
            r in 0.005f64..0.2,
            l in 0.01f64..0.5,
            h in proptest::array::uniform3(0.005f64..0.3),
            segments in 3u32..40,
            rings in 2u32..24,
        ) {
            let quality = Tessellation { segments, rings };
            for kind in primitives(r, l, h) {
                let mesh = tessellate(&kind, &quality);
                let tol = surface_tolerance_m(&kind, &quality);
                prop_assert_eq!(mesh.positions.len(), mesh.normals.len());
                let interior = match kind {
                    ShapeKind::Hemisphere { radius } => Point3::new(0.0, 0.0, radius / 4.0),
                    _ => Point3::origin(),
                };
                for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                    let outward = (point(*p) - interior).dot(&point(*n).coords);
                    prop_assert!(outward > 0.0, "{}: inward normal {:?} at {:?}", kind.type_name(), n, p);
                    let sd = kind.signed_distance(&point(*p));
                    prop_assert!(sd.abs() <= tol, "{}: vertex {:?} is {} off (tol {})", kind.type_name(), p, sd, tol);
                    let len = n.iter().map(|c| c * c).sum::<f32>().sqrt();
                    prop_assert!((len - 1.0).abs() < 1e-5);
                }
                for t in &mesh.triangles {
                    let [a, b, c] = t.map(|i| point(mesh.positions[i as usize]));
                    let face = (b - a).cross(&(c - a));
                    if face.norm() < 1e-12 {
                        continue;
                    }
                    // Every primitive is convex: an interior point lies behind every face.
                    let grad = a - interior;
                    prop_assert!(face.dot(&grad) > 0.0, "{}: inward triangle {:?}", kind.type_name(), t);
                }
                prop_assert!(is_closed(&mesh), "{} is not closed", kind.type_name());
            }
        }
    }

    #[test]
    fn default_quality_keeps_the_kuka_model_at_a_few_thousand_triangles() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../robots/kuka_lwr4_sdh2.urdf");
        let model = kinematics::load_model(path).expect("shipped model");
        let total: usize = model
            .links()
            .iter()
            .flat_map(|l| &l.visuals)
            .map(|s| tessellate(&s.kind, &Tessellation::default()).triangle_count())
            .sum();
        assert!((3_000..6_000).contains(&total), "{total} triangles");
    }

    #[test]
    fn mesh_shapes_get_area_weighted_normals() {
        let tri = kinematics::TriMesh {
            vertices: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
            ],
            triangles: vec![[0, 1, 2]],
            source: "test".into(),
        };
        let mesh = tessellate(
            &ShapeKind::Mesh(std::sync::Arc::new(tri)),
            &Tessellation::default(),
        );
        assert_eq!(mesh.triangles, vec![[0, 1, 2]]);
        assert!(mesh.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));
        let (centre, radius) = mesh.bounding_sphere();
        assert!(mesh.positions.iter().all(|p| {
            let d: f32 = (0..3)
                .map(|k| (p[k] - centre[k]).powi(2))
                .sum::<f32>()
                .sqrt();
            d <= radius
        }));
    }
}
