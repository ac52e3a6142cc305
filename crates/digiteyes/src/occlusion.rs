//! Self-occlusion reasoning in the predicted configuration, by casting lines of sight against
//! the body's own solids (analytically: no rendering).
//!
//! DigitEyes (section 2) assumes the nearest feature is the right one, which fails where one
//! finger passes in front of another. Before sampling a slice, the tracker asks this module two
//! questions about the configuration it predicts (the previous estimate):
//!
//! * is the link's own surface, just inside its predicted edge, hidden by a *nearer* solid of
//!   another link? Then the edge is not visible;
//! * is the line of sight just outside the predicted edge blocked by a solid *nearer* than the
//!   link? Then the visible boundary there is that solid's, not the link's.
//!
//! In either case the slice side is skipped. A solid *behind* the link (the palm under a
//! finger, a neighbouring finger at the same depth) does not hide the link's occluding contour,
//! whose shading rim still gives an edge of the expected sign, so such sides are searched.
//! (This is a choice: a stricter rule that also skips edges against any other link of the body
//! left most fingers of a spread hand with only their outer edges.)
//!
//! Solids are the model's visual shapes: cylinders, capsules and capped cylinders as finite
//! cylinders (plus their spherical caps), hemispheres as whole spheres (the missing half is
//! inside the phalanx it closes), boxes exactly, spheres exactly, meshes by their bounding
//! sphere (conservative). Each solid carries a pixel bounding box, and each feature first
//! selects the solids whose boxes overlap its own ([`OcclusionMap::candidates`]), so that a
//! line of sight is tested against a handful of solids only.
//!
//! Rendering the hypothesis (`render::raster::Renderer::render_depth_labels`) would answer the
//! same questions, but a depth-and-label render of the hand costs about 2.4 ms for two
//! 640 x 480 views on one core (measured with the render crate), more than twice the whole
//! DigitEyes frame budget of 1 ms; the analytic test costs a few microseconds per feature.
//!
//! Rays are camera-frame lines of sight `o + t d` with `d.z = 1` (from
//! `kinematics::Camera::ray_in_camera`), so the ray parameter `t` is the z-depth.

use kinematics::{Camera, Model, Pose, Poses, Projection, ShapeKind};
use nalgebra::{Matrix3, Point3, Vector3};

/// A solid of the body in its link frame.
#[derive(Clone, Debug, PartialEq)]
enum LocalSolid {
    Cylinder {
        start: Point3<f64>,
        end: Point3<f64>,
        radius: f64,
    },
    Sphere {
        centre: Point3<f64>,
        radius: f64,
    },
    Box {
        link_from_box: Pose,
        half_extents: Vector3<f64>,
    },
}

/// A solid of the body in camera coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Solid {
    Cylinder {
        start: Point3<f64>,
        axis: Vector3<f64>,
        length: f64,
        radius: f64,
    },
    Sphere {
        centre: Point3<f64>,
        radius: f64,
    },
    Box {
        centre: Point3<f64>,
        /// Columns: the box axes in camera coordinates.
        axes: Matrix3<f64>,
        half_extents: Vector3<f64>,
    },
}

/// A camera-frame solid, the link it belongs to and its pixel bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Placed {
    link: usize,
    solid: Solid,
    /// (u_min, v_min, u_max, v_max); `None` when it cannot be bounded (straddles the camera).
    bounds_px: Option<[f64; 4]>,
}

/// The body's solids, placed for one camera at one configuration.
#[derive(Clone, Debug, Default)]
pub struct OcclusionMap {
    solids: Vec<(usize, LocalSolid)>,
    placed: Vec<Placed>,
}

/// Depth tolerance (m) below which a nearer surface does not count as occluding.
const DEPTH_MARGIN_M: f64 = 1e-3;

impl OcclusionMap {
    /// The solids of `model`'s visual shapes (placed later with [`OcclusionMap::place`]).
    pub fn new(model: &Model) -> Self {
        let mut solids = Vec::new();
        for (link, l) in model.links().iter().enumerate() {
            for shape in &l.visuals {
                for solid in local_solids(&shape.kind, &shape.link_from_shape) {
                    solids.push((link, solid));
                }
            }
        }
        Self {
            placed: Vec::with_capacity(solids.len()),
            solids,
        }
    }

    /// Places every solid in `camera`'s frame at the link poses `poses` (no allocation once
    /// the buffers exist).
    pub fn place(&mut self, camera: &Camera, poses: &Poses) {
        self.placed.clear();
        let camera_from_world = camera.camera_from_world();
        for (link, local) in &self.solids {
            let camera_from_link =
                camera_from_world * poses.world_from_link(kinematics::LinkId(*link));
            let solid = match local {
                LocalSolid::Cylinder { start, end, radius } => {
                    let (s, e) = (camera_from_link * start, camera_from_link * end);
                    let length = (e - s).norm();
                    Solid::Cylinder {
                        start: s,
                        axis: (e - s) / length.max(f64::MIN_POSITIVE),
                        length,
                        radius: *radius,
                    }
                }
                LocalSolid::Sphere { centre, radius } => Solid::Sphere {
                    centre: camera_from_link * centre,
                    radius: *radius,
                },
                LocalSolid::Box {
                    link_from_box,
                    half_extents,
                } => {
                    let pose = camera_from_link * link_from_box;
                    Solid::Box {
                        centre: Point3::from(pose.translation.vector),
                        axes: *pose.rotation.matrix(),
                        half_extents: *half_extents,
                    }
                }
            };
            let (centre, radius) = bounding_sphere(&solid);
            self.placed.push(Placed {
                link: *link,
                solid,
                bounds_px: pixel_bounds(camera, &centre, radius),
            });
        }
    }

    /// Collects into `out` the solids that can matter for a feature of `link` whose slices all
    /// lie inside the pixel box `bounds_px` (u_min, v_min, u_max, v_max): the link's own
    /// solids, and the other links' solids whose pixel bounds overlap the box.
    pub fn candidates(&self, link: usize, bounds_px: [f64; 4], out: &mut Candidates) {
        out.own.clear();
        out.others.clear();
        for (i, p) in self.placed.iter().enumerate() {
            if p.link == link {
                out.own.push(i);
            } else if p.bounds_px.is_none_or(|b| overlaps(&b, &bounds_px)) {
                out.others.push(i);
            }
        }
    }

    /// The nearest depth (m) at which the line of sight through `(u, v)` enters one of the
    /// solids `indices`; `None` if it hits none.
    fn nearest(&self, camera: &Camera, indices: &[usize], u: f64, v: f64) -> Option<f64> {
        let (o, d) = camera.ray_in_camera(u, v);
        indices
            .iter()
            .map(|&i| &self.placed[i])
            .filter(|p| inside_bounds(p.bounds_px, u, v))
            .filter_map(|p| entry_depth(&p.solid, &o, &d))
            .reduce(f64::min)
    }

    /// Whether a feature's edge is visible between pixel `inside` (just inside its predicted
    /// edge) and `outside` (just beyond it): no solid of another link is nearer than the
    /// feature's own link at `inside` on either line of sight (module docs). `candidates`
    /// come from [`OcclusionMap::candidates`] for the feature's link and a box containing
    /// both pixels; `fallback_depth_m` is the link's depth if the line of sight through
    /// `inside` misses the link itself.
    pub fn edge_is_clear(
        &self,
        camera: &Camera,
        candidates: &Candidates,
        inside: [f64; 2],
        outside: [f64; 2],
        fallback_depth_m: f64,
    ) -> bool {
        if candidates.others.is_empty() {
            return true;
        }
        let own = self
            .nearest(camera, &candidates.own, inside[0], inside[1])
            .unwrap_or(fallback_depth_m);
        let in_front = |p: [f64; 2]| {
            self.nearest(camera, &candidates.others, p[0], p[1])
                .is_some_and(|t| t < own - DEPTH_MARGIN_M)
        };
        !in_front(inside) && !in_front(outside)
    }
}

/// The solids one feature's occlusion tests look at (see [`OcclusionMap::candidates`]).
#[derive(Clone, Debug, Default)]
pub struct Candidates {
    own: Vec<usize>,
    others: Vec<usize>,
}

#[inline]
fn overlaps(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
}

fn local_solids(kind: &ShapeKind, link_from_shape: &Pose) -> Vec<LocalSolid> {
    let at = |x: f64, y: f64, z: f64| link_from_shape * Point3::new(x, y, z);
    let cylinder = |radius: f64, length: f64| LocalSolid::Cylinder {
        start: at(0.0, 0.0, -length / 2.0),
        end: at(0.0, 0.0, length / 2.0),
        radius,
    };
    let sphere = |radius: f64, z: f64| LocalSolid::Sphere {
        centre: at(0.0, 0.0, z),
        radius,
    };
    match kind {
        ShapeKind::Cylinder { radius, length } => vec![cylinder(*radius, *length)],
        ShapeKind::Capsule { radius, length } => vec![
            cylinder(*radius, *length),
            sphere(*radius, -length / 2.0),
            sphere(*radius, length / 2.0),
        ],
        ShapeKind::CappedCylinder { radius, length } => {
            vec![cylinder(*radius, *length), sphere(*radius, length / 2.0)]
        }
        ShapeKind::Hemisphere { radius } | ShapeKind::Sphere { radius } => {
            vec![sphere(*radius, 0.0)]
        }
        ShapeKind::Box { half_extents } => vec![LocalSolid::Box {
            link_from_box: *link_from_shape,
            half_extents: *half_extents,
        }],
        ShapeKind::Mesh(_) => vec![sphere(kind.bounding_radius(), 0.0)],
    }
}

fn bounding_sphere(solid: &Solid) -> (Point3<f64>, f64) {
    match *solid {
        Solid::Cylinder {
            start,
            axis,
            length,
            radius,
        } => (start + axis * (length / 2.0), radius.hypot(length / 2.0)),
        Solid::Sphere { centre, radius } => (centre, radius),
        Solid::Box {
            centre,
            half_extents,
            ..
        } => (centre, half_extents.norm()),
    }
}

/// Pixel bounding box of a camera-frame ball: the projection of its bounding cube's corners
/// (which contains the projection of the ball). `None` if part of it is behind a pinhole.
fn pixel_bounds(camera: &Camera, centre: &Point3<f64>, radius: f64) -> Option<[f64; 4]> {
    if camera.projection() == Projection::Pinhole && centre.z - radius * 3f64.sqrt() <= 1e-3 {
        return None;
    }
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for corner in 0..8 {
        let sign = |bit: usize| if corner & bit == 0 { -radius } else { radius };
        let p = centre + Vector3::new(sign(1), sign(2), sign(4));
        let px = camera.project_camera_point(&p);
        b = [
            b[0].min(px.x),
            b[1].min(px.y),
            b[2].max(px.x),
            b[3].max(px.y),
        ];
    }
    Some(b)
}

#[inline]
fn inside_bounds(bounds: Option<[f64; 4]>, u: f64, v: f64) -> bool {
    bounds.is_none_or(|b| u >= b[0] && u <= b[2] && v >= b[1] && v <= b[3])
}

/// Ray parameter (z-depth) where `o + t d` enters the solid; `None` if it misses.
fn entry_depth(solid: &Solid, o: &Point3<f64>, d: &Vector3<f64>) -> Option<f64> {
    match *solid {
        Solid::Sphere { centre, radius } => enter_sphere(&centre, radius, o, d),
        Solid::Cylinder {
            start,
            axis,
            length,
            radius,
        } => enter_cylinder(&start, &axis, length, radius, o, d),
        Solid::Box {
            centre,
            axes,
            half_extents,
        } => enter_box(&centre, &axes, &half_extents, o, d),
    }
}

fn enter_sphere(c: &Point3<f64>, r: f64, o: &Point3<f64>, d: &Vector3<f64>) -> Option<f64> {
    let m = o - c;
    let a = d.norm_squared();
    let b = m.dot(d);
    let disc = b * b - a * (m.norm_squared() - r * r);
    (disc >= 0.0).then(|| (-b - disc.sqrt()) / a)
}

fn enter_cylinder(
    s: &Point3<f64>,
    u: &Vector3<f64>,
    length: f64,
    r: f64,
    o: &Point3<f64>,
    d: &Vector3<f64>,
) -> Option<f64> {
    let m = o - s;
    let (md, dd) = (m.dot(u), d.dot(u));
    let mp = m - u * md;
    let dp = d - u * dd;
    let mut best: Option<f64> = None;
    let mut consider = |t: f64| {
        best = Some(best.map_or(t, |b: f64| b.min(t)));
    };
    let a = dp.norm_squared();
    if a > 1e-18 {
        let b = mp.dot(&dp);
        let disc = b * b - a * (mp.norm_squared() - r * r);
        if disc >= 0.0 {
            let sq = disc.sqrt();
            for t in [(-b - sq) / a, (-b + sq) / a] {
                let axial = md + t * dd;
                if (0.0..=length).contains(&axial) {
                    consider(t);
                }
            }
        }
    }
    if dd.abs() > 1e-18 {
        for cap in [0.0, length] {
            let t = (cap - md) / dd;
            if (mp + dp * t).norm_squared() <= r * r {
                consider(t);
            }
        }
    }
    best
}

fn enter_box(
    c: &Point3<f64>,
    axes: &Matrix3<f64>,
    half: &Vector3<f64>,
    o: &Point3<f64>,
    d: &Vector3<f64>,
) -> Option<f64> {
    let ob = axes.transpose() * (o - c);
    let db = axes.transpose() * d;
    let (mut t_in, mut t_out) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..3 {
        if db[k].abs() < 1e-18 {
            if ob[k].abs() > half[k] {
                return None;
            }
            continue;
        }
        let (t1, t2) = ((-half[k] - ob[k]) / db[k], (half[k] - ob[k]) / db[k]);
        t_in = t_in.max(t1.min(t2));
        t_out = t_out.min(t1.max(t2));
    }
    (t_in <= t_out).then_some(t_in)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray() -> (Point3<f64>, Vector3<f64>) {
        (Point3::origin(), Vector3::new(0.0, 0.0, 1.0))
    }

    #[test]
    fn entry_depths_of_each_solid() {
        let (o, d) = ray();
        let t = enter_sphere(&Point3::new(0.0, 0.0, 1.0), 0.1, &o, &d);
        assert!((t.expect("hit") - 0.9).abs() < 1e-12);
        assert_eq!(enter_sphere(&Point3::new(0.5, 0.0, 1.0), 0.1, &o, &d), None);
        // A cylinder across the ray: entered at its near surface.
        let t = enter_cylinder(
            &Point3::new(-0.2, 0.0, 1.0),
            &Vector3::x(),
            0.4,
            0.05,
            &o,
            &d,
        );
        assert!((t.expect("hit") - 0.95).abs() < 1e-12);
        // Along the ray: entered at its near cap.
        let t = enter_cylinder(
            &Point3::new(0.0, 0.01, 1.0),
            &Vector3::z(),
            0.3,
            0.05,
            &o,
            &d,
        );
        assert!((t.expect("hit") - 1.0).abs() < 1e-12);
        // Beyond its end: missed.
        assert_eq!(
            enter_cylinder(
                &Point3::new(0.1, 0.0, 1.0),
                &Vector3::x(),
                0.4,
                0.05,
                &o,
                &d
            ),
            None
        );
        let t = enter_box(
            &Point3::new(0.0, 0.0, 2.0),
            &Matrix3::identity(),
            &Vector3::new(0.1, 0.1, 0.2),
            &o,
            &d,
        );
        assert!((t.expect("hit") - 1.8).abs() < 1e-12);
        assert_eq!(
            enter_box(
                &Point3::new(0.3, 0.0, 2.0),
                &Matrix3::identity(),
                &Vector3::new(0.1, 0.1, 0.2),
                &o,
                &d,
            ),
            None
        );
    }
}
