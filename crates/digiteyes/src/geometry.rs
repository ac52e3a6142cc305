//! Where a link's silhouette and a tip's outline fall in the image, exactly, for both camera
//! models.
//!
//! * A cylinder's two occluding edges are the projections of the two *generator lines* where
//!   the lines of sight are tangent to it. For an orthographic camera they are the axis shifted
//!   by `± r w`, `w` the unit normal of the plane through the axis and the viewing direction
//!   (DigitEyes' model: the axis projects exactly half-way between the edges). For a pinhole
//!   camera at distance `D` from the axis they are the axis shifted by
//!   `-(r^2 / D) v + ± r sqrt(1 - r^2 / D^2) w`, `v` the unit perpendicular from the camera
//!   centre to the axis and `w = u x v`; the projected axis is then only approximately the
//!   bisector, which is why [`crate::measure`] compares measured edges with these predicted
//!   ones instead of assuming the midpoint is the axis.
//! * A sphere's outline along a 2-D direction from its projected centre is the pixel where the
//!   line of sight grazes it: a quadratic for a pinhole camera, `r` scaled by the focal lengths
//!   for an orthographic one.
//!
//! Everything here works in camera coordinates (OpenCV axes) and pixels.

use kinematics::{Camera, Projection};
use nalgebra::{Point2, Point3, Vector2, Vector3};

/// Points closer to a pinhole camera than this (z, metres) are not projected.
pub const MIN_DEPTH_M: f64 = 1e-3;

/// The projected axis and occluding edges of a cylinder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectedCylinder {
    /// Projection of the axis start.
    pub start_px: Point2<f64>,
    /// Projection of the axis end.
    pub end_px: Point2<f64>,
    /// The two projected occluding edges (start, end of each generator line).
    pub edges_px: [[Point2<f64>; 2]; 2],
}

impl ProjectedCylinder {
    /// Unit direction of the projected axis, start to end.
    pub fn direction(&self) -> Vector2<f64> {
        (self.end_px - self.start_px).normalize()
    }

    /// Projected axis length (px).
    pub fn length_px(&self) -> f64 {
        (self.end_px - self.start_px).norm()
    }
}

/// Pixel of a camera-frame point, `None` behind a pinhole camera.
#[inline]
pub fn project(camera: &Camera, p: &Point3<f64>) -> Option<Point2<f64>> {
    (camera.projection() == Projection::Orthographic || p.z > MIN_DEPTH_M)
        .then(|| camera.project_camera_point(p))
}

/// The offsets from the axis of a cylinder of radius `r` (axis through `start`, unit
/// direction `u`, camera frame) to its two occluding generator lines; `None` when the camera
/// is inside or almost on the cylinder, or looks along its axis.
pub fn silhouette_offsets(
    camera: &Camera,
    start: &Point3<f64>,
    u: &Vector3<f64>,
    r: f64,
) -> Option<[Vector3<f64>; 2]> {
    match camera.projection() {
        Projection::Orthographic => {
            let w = u.cross(&Vector3::z());
            let n = w.norm();
            (n > 1e-6).then(|| {
                let w = w / n * r;
                [w, -w]
            })
        }
        Projection::Pinhole => {
            let perpendicular = start.coords - u * start.coords.dot(u);
            let d = perpendicular.norm();
            if d <= r * 1.01 {
                return None;
            }
            let v = perpendicular / d;
            let w = u.cross(&v);
            let towards = v * (-r * r / d);
            let across = w * (r * (1.0 - (r * r) / (d * d)).sqrt());
            Some([towards + across, towards - across])
        }
    }
}

/// The projected axis and occluding edges of the cylinder from `start` to `end` (camera
/// frame) with radius `r`; `None` when any of it cannot be projected.
pub fn project_cylinder(
    camera: &Camera,
    start: &Point3<f64>,
    end: &Point3<f64>,
    r: f64,
) -> Option<ProjectedCylinder> {
    let axis = end - start;
    let length = axis.norm();
    if length <= 0.0 {
        return None;
    }
    let u = axis / length;
    let offsets = silhouette_offsets(camera, start, &u, r)?;
    let edge = |o: &Vector3<f64>| -> Option<[Point2<f64>; 2]> {
        Some([project(camera, &(start + o))?, project(camera, &(end + o))?])
    };
    Some(ProjectedCylinder {
        start_px: project(camera, start)?,
        end_px: project(camera, end)?,
        edges_px: [edge(&offsets[0])?, edge(&offsets[1])?],
    })
}

/// Signed position along the line `origin + s * direction` (unit direction) where it crosses
/// the line through `a` and `b`; `None` when they are (nearly) parallel.
pub fn crossing(
    origin: &Point2<f64>,
    direction: &Vector2<f64>,
    a: &Point2<f64>,
    b: &Point2<f64>,
) -> Option<f64> {
    let e = b - a;
    let denom = direction.perp(&e);
    (denom.abs() > 1e-9 * e.norm()).then(|| (a - origin).perp(&e) / denom)
}

/// Distance (px) from the projection `centre_px` of a sphere's centre (`centre`, camera frame,
/// radius `r`) to its outline along the unit image direction `direction`; `None` if the camera
/// is inside the sphere or the outline is not crossed.
pub fn sphere_outline_distance(
    camera: &Camera,
    centre: &Point3<f64>,
    r: f64,
    centre_px: &Point2<f64>,
    direction: &Vector2<f64>,
) -> Option<f64> {
    let k = camera.intrinsics();
    let step = Vector3::new(direction.x / k.fx, direction.y / k.fy, 0.0);
    match camera.projection() {
        Projection::Orthographic => {
            let n = step.norm();
            (n > 0.0).then(|| r / n)
        }
        Projection::Pinhole => {
            // Line of sight through centre_px + t direction: r0 + t r1 (unit z). Tangency:
            // (ray . c)^2 = |ray|^2 (|c|^2 - r^2).
            let (_, r0) = camera.ray_in_camera(centre_px.x, centre_px.y);
            let c = centre.coords;
            let kk = c.norm_squared() - r * r;
            if kk <= 0.0 {
                return None;
            }
            let (a0, a1) = (r0.dot(&c), step.dot(&c));
            let (b0, b1, b2) = (r0.norm_squared(), r0.dot(&step), step.norm_squared());
            let qa = a1 * a1 - kk * b2;
            let qb = 2.0 * (a0 * a1 - kk * b1);
            let qc = a0 * a0 - kk * b0;
            let disc = qb * qb - 4.0 * qa * qc;
            if disc.is_nan() || disc < 0.0 || qa.abs() < 1e-300 {
                return None;
            }
            let sq = disc.sqrt();
            let roots = [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)];
            roots
                .into_iter()
                .filter(|t| *t > 0.0 && t.is_finite())
                .reduce(f64::min)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::{Intrinsics, Pose};

    fn camera(projection: Projection) -> Camera {
        let k = match projection {
            Projection::Pinhole => Intrinsics::from_fov(640, 480, 50.0),
            Projection::Orthographic => Intrinsics {
                fx: 1200.0,
                fy: 1200.0,
                cx: 319.5,
                cy: 239.5,
                width: 640,
                height: 480,
            },
        };
        Camera::new("c", k, projection, Pose::identity()).expect("camera")
    }

    /// The occluding generator lines are tangent to the cylinder: the line of sight through
    /// their points touches the surface there, so it is perpendicular to the surface normal.
    #[test]
    fn generator_lines_are_tangent_to_the_cylinder() {
        let start = Point3::new(0.03, -0.02, 0.45);
        let end = Point3::new(0.06, 0.01, 0.5);
        let r = 0.01;
        for projection in [Projection::Pinhole, Projection::Orthographic] {
            let cam = camera(projection);
            let u = (end - start).normalize();
            for o in silhouette_offsets(&cam, &start, &u, r).expect("offsets") {
                assert!((o.norm() - r).abs() < 1e-12 && o.dot(&u).abs() < 1e-12);
                let p = start + o;
                let sight = match projection {
                    Projection::Pinhole => p.coords,
                    Projection::Orthographic => Vector3::z(),
                };
                assert!(
                    sight.normalize().dot(&(o / r)).abs() < 1e-9,
                    "{projection:?}"
                );
            }
        }
    }

    /// The outline distance puts the pixel on a line of sight tangent to the sphere.
    #[test]
    fn sphere_outline_is_tangent() {
        let centre = Point3::new(0.05, 0.03, 0.4);
        let r = 0.009;
        for projection in [Projection::Pinhole, Projection::Orthographic] {
            let cam = camera(projection);
            let c_px = project(&cam, &centre).expect("in front");
            for angle in [0.0f64, 0.7, 2.0, 4.0] {
                let dir = Vector2::new(angle.cos(), angle.sin());
                let t = sphere_outline_distance(&cam, &centre, r, &c_px, &dir).expect("outline");
                let px = c_px + dir * t;
                let (o, d) = cam.ray_in_camera(px.x, px.y);
                // distance from the centre to the line of sight equals r
                let d = d.normalize();
                let oc = centre - o;
                let dist = (oc - d * oc.dot(&d)).norm();
                assert!((dist - r).abs() < 1e-9, "{projection:?} {angle}: {dist}");
            }
        }
    }

    #[test]
    fn crossing_of_two_lines() {
        let s = crossing(
            &Point2::new(0.0, 0.0),
            &Vector2::new(0.0, 1.0),
            &Point2::new(-1.0, 3.0),
            &Point2::new(1.0, 5.0),
        );
        assert!((s.expect("crosses") - 4.0).abs() < 1e-12);
        let parallel = crossing(
            &Point2::new(0.0, 0.0),
            &Vector2::new(1.0, 0.0),
            &Point2::new(0.0, 1.0),
            &Point2::new(2.0, 1.0),
        );
        assert_eq!(parallel, None);
    }
}
