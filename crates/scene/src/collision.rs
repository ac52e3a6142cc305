//! The boundary to parry3d and rapier3d: artrack shapes as parry shapes, nalgebra poses as
//! parry's glam poses (f32) and back.
//!
//! Our geometry stays in nalgebra `f64`; parry and rapier 0.31/0.36 take glam `f32` types, so
//! every conversion happens here and nowhere else. f32 is ample for contact depths of
//! scenes a few metres across (about 0.1 micrometre of rounding).
//!
//! Shape conventions differ: artrack cylinders lie along their frame's z axis, parry's along
//! y, so cylinders get a fixed quarter turn about x. Parry has no hemisphere or capped
//! cylinder primitive: those, and meshes, become convex hulls (of 24 x 6 points on curved
//! parts; the hull is inscribed in the true surface, at most 0.9 % of the radius inside).
//! A non-convex mesh is therefore checked as its convex hull, a conservative choice.

use kinematics::{Pose, ShapeKind};
use nalgebra::{Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d::math::{Pose as GlamPose, Rot3, Vec3};
use parry3d::shape::SharedShape;

/// A nalgebra vector as glam.
pub(crate) fn vec3(v: &Vector3<f64>) -> Vec3 {
    Vec3::new(v.x as f32, v.y as f32, v.z as f32)
}

/// A nalgebra pose as parry's glam pose.
pub(crate) fn to_glam(pose: &Pose) -> GlamPose {
    let q = UnitQuaternion::from_rotation_matrix(&pose.rotation);
    let c = q.quaternion();
    GlamPose::from_parts(
        vec3(&pose.translation.vector),
        Rot3::from_xyzw(c.i as f32, c.j as f32, c.k as f32, c.w as f32).normalize(),
    )
}

/// Parry's glam pose as a nalgebra pose.
pub(crate) fn from_glam(pose: &GlamPose) -> Pose {
    let r = pose.rotation;
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        f64::from(r.w),
        f64::from(r.x),
        f64::from(r.y),
        f64::from(r.z),
    ));
    let t = pose.translation;
    Pose::from_parts(
        Translation3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)),
        q.to_rotation_matrix(),
    )
}

/// Points around curved parts of convex hulls.
const HULL_SEGMENTS: usize = 24;
/// Latitude rings of hemispherical caps.
const HULL_RINGS: usize = 6;

/// A parry shape for `kind` and the pose of the parry shape in the artrack shape frame.
/// `None` for a degenerate mesh (no hull).
pub(crate) fn parry_shape(kind: &ShapeKind) -> Option<(SharedShape, Pose)> {
    let identity = Pose::identity();
    let y_to_z = Pose::from_parts(
        Translation3::identity(),
        Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    );
    Some(match kind {
        ShapeKind::Sphere { radius } => (SharedShape::ball(*radius as f32), identity),
        ShapeKind::Cylinder { radius, length } => (
            SharedShape::cylinder((*length / 2.0) as f32, *radius as f32),
            y_to_z,
        ),
        ShapeKind::Capsule { radius, length } => (
            SharedShape::capsule_z((*length / 2.0) as f32, *radius as f32),
            identity,
        ),
        ShapeKind::Box { half_extents } => (
            SharedShape::cuboid(
                half_extents.x as f32,
                half_extents.y as f32,
                half_extents.z as f32,
            ),
            identity,
        ),
        ShapeKind::Hemisphere { radius } => {
            let mut points = dome(*radius, 0.0);
            points.extend(ring(*radius, 0.0));
            (hull(&points)?, identity)
        }
        ShapeKind::CappedCylinder { radius, length } => {
            let mut points = dome(*radius, length / 2.0);
            points.extend(ring(*radius, -length / 2.0));
            points.extend(ring(*radius, length / 2.0));
            (hull(&points)?, identity)
        }
        ShapeKind::Mesh(mesh) => {
            let points: Vec<Point3<f64>> = mesh.vertices.clone();
            (hull(&points)?, identity)
        }
    })
}

fn hull(points: &[Point3<f64>]) -> Option<SharedShape> {
    let pts: Vec<Vec3> = points.iter().map(|p| vec3(&p.coords)).collect();
    SharedShape::convex_hull(&pts)
}

/// A circle of `HULL_SEGMENTS` points of radius `r` at height `z`.
fn ring(r: f64, z: f64) -> Vec<Point3<f64>> {
    (0..HULL_SEGMENTS)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / HULL_SEGMENTS as f64;
            Point3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect()
}

/// The upper half sphere of radius `r` centred at height `z0`, rings and pole.
fn dome(r: f64, z0: f64) -> Vec<Point3<f64>> {
    let mut points = Vec::new();
    for ring_index in 1..HULL_RINGS {
        let polar = std::f64::consts::FRAC_PI_2 * ring_index as f64 / HULL_RINGS as f64;
        points.extend(ring(r * polar.cos(), z0 + r * polar.sin()));
    }
    points.push(Point3::new(0.0, 0.0, z0 + r));
    points
}

/// The floor as a solid: a 100 m square slab 1 m thick whose top is the floor plane. (A
/// parry half-space would do, but parry 0.31's `contact` gives wrong depths when the
/// half-space is the second shape, so a box keeps every query symmetric.)
pub(crate) fn floor_slab(z: f64) -> (SharedShape, Pose) {
    (
        SharedShape::cuboid(FLOOR_HALF_SIDE_M as f32, FLOOR_HALF_SIDE_M as f32, 0.5),
        kinematics::pose::translation(Vector3::new(0.0, 0.0, z - 0.5)),
    )
}

/// Half the side of the floor slab (m).
const FLOOR_HALF_SIDE_M: f64 = 50.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_round_trip_through_glam() {
        let p = kinematics::pose::pose_from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.5, 1.2]);
        let back = from_glam(&to_glam(&p));
        assert!((back.to_homogeneous() - p.to_homogeneous()).abs().max() < 1e-6);
    }

    #[test]
    fn cylinders_lie_along_z() {
        let kind = ShapeKind::Cylinder {
            radius: 0.01,
            length: 0.1,
        };
        let (shape, fix) = parry_shape(&kind).expect("primitive");
        let aabb = shape.compute_aabb(&to_glam(&fix));
        let extent = aabb.maxs - aabb.mins;
        assert!((extent.z - 0.1).abs() < 1e-6, "{extent:?}");
        assert!((extent.x - 0.02).abs() < 1e-6, "{extent:?}");
    }

    #[test]
    fn contacts_do_not_depend_on_argument_order() {
        let (cyl, fix) = parry_shape(&ShapeKind::Cylinder {
            radius: 0.09,
            length: 0.11,
        })
        .expect("primitive");
        let link = kinematics::pose::translation(Vector3::new(0.0, 0.0, 0.045)) * fix;
        let (floor, floor_pose) = floor_slab(0.0);
        let depth = |p1: &Pose, g1: &SharedShape, p2: &Pose, g2: &SharedShape| {
            parry3d::query::contact(&to_glam(p1), g1.as_ref(), &to_glam(p2), g2.as_ref(), 0.0)
                .ok()
                .flatten()
                .map(|c| c.dist)
        };
        let a = depth(&link, &cyl, &floor_pose, &floor).expect("touching");
        let b = depth(&floor_pose, &floor, &link, &cyl).expect("touching");
        assert!(
            (a + 0.01).abs() < 1e-5 && (b + 0.01).abs() < 1e-5,
            "{a} {b}"
        );
    }

    #[test]
    fn hulls_stay_inside_the_true_surface() {
        let kind = ShapeKind::CappedCylinder {
            radius: 0.01,
            length: 0.04,
        };
        let (shape, _) = parry_shape(&kind).expect("hull");
        let aabb = shape.compute_aabb(&GlamPose::IDENTITY);
        assert!((aabb.maxs.z - 0.03).abs() < 1e-6);
        assert!((aabb.mins.z + 0.02).abs() < 1e-6);
        assert!(aabb.maxs.x <= 0.01 + 1e-6);
    }
}
