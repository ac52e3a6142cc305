//! Mass properties of links and world-frame spatial inertias.
//!
//! A link's mass properties come from its `<inertial>` when the file gives one, otherwise from
//! its visual shapes filled with a uniform density (the hand models list no masses; seed 001
//! gives none either, so solid bodies of 1000 kg/m^3 are the choice). Box, sphere and cylinder
//! are exact; a capsule, hemisphere and capped cylinder are exact solids of their own formula
//! below; a mesh is approximated by its bounding box (no shipped tracked model uses one for
//! dynamics). Several shapes on one link are combined with the parallel-axis theorem.
//!
//! Spatial vectors follow [`crate::spatial`]: a twist is `(v, w)` (linear velocity of the body
//! point at the world origin, then angular velocity), a wrench is `(f, n)` (force, then moment
//! about the world origin), so power is `v . f + w . n`.

use crate::model::{Inertial, Link};
use crate::pose::Pose;
use crate::shape::ShapeKind;
use nalgebra::{Matrix3, Matrix6, Point3, Vector3, Vector6};
use std::f64::consts::PI;

/// The skew matrix `[a]x` with `[a]x b = a x b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Motion cross product `a x_m b` of two twists `(v, w)`.
pub fn cross_motion(a: &Vector6<f64>, b: &Vector6<f64>) -> Vector6<f64> {
    let (va, wa) = split(a);
    let (vb, wb) = split(b);
    join(&(wa.cross(&vb) + va.cross(&wb)), &wa.cross(&wb))
}

/// Force cross product `a x_f f` of a twist `a = (v, w)` and a wrench `f = (f, n)`.
pub fn cross_force(a: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (va, wa) = split(a);
    let (ff, nf) = split(f);
    join(&wa.cross(&ff), &(wa.cross(&nf) + va.cross(&ff)))
}

/// The linear and angular halves of a spatial vector.
pub fn split(x: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(x[0], x[1], x[2]),
        Vector3::new(x[3], x[4], x[5]),
    )
}

/// A spatial vector from its linear and angular halves.
pub fn join(linear: &Vector3<f64>, angular: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(
        linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
    )
}

/// The wrench of a force `force` applied at `point` (world): `(f, p x f)`.
pub fn wrench_at(point: &Point3<f64>, force: &Vector3<f64>) -> Vector6<f64> {
    join(force, &point.coords.cross(force))
}

/// The 6 x 6 world-frame spatial inertia of mass `mass` with centre `com` and rotational
/// inertia `inertia_at_com` (world axes), mapping a twist `(v, w)` to momentum `(h, L)`:
/// `h = m (v + w x c)`, `L = I_c w + c x h`.
pub fn spatial_inertia(
    mass: f64,
    com: &Point3<f64>,
    inertia_at_com: &Matrix3<f64>,
) -> Matrix6<f64> {
    let c = skew(&com.coords);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * mass));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-c * mass));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(c * mass));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(inertia_at_com - c * c * mass));
    out
}

/// `inertial` (link frame) placed in the world by `world_from_link`, as a spatial inertia.
pub fn world_inertia(inertial: &Inertial, world_from_link: &Pose) -> Matrix6<f64> {
    let r = world_from_link.rotation.matrix();
    let com = world_from_link * inertial.com;
    spatial_inertia(inertial.mass, &com, &(r * inertial.inertia * r.transpose()))
}

/// Mass, centre (shape frame) and inertia about the centre (shape axes) of a solid shape of
/// `density` (kg/m^3).
pub fn solid_of(kind: &ShapeKind, density: f64) -> (f64, Point3<f64>, Matrix3<f64>) {
    let diag = |x: f64, y: f64, z: f64| Matrix3::from_diagonal(&Vector3::new(x, y, z));
    match kind {
        ShapeKind::Sphere { radius } => {
            let m = density * 4.0 / 3.0 * PI * radius.powi(3);
            let i = 0.4 * m * radius * radius;
            (m, Point3::origin(), diag(i, i, i))
        }
        ShapeKind::Cylinder { radius, length } => cylinder(*radius, *length, density),
        ShapeKind::Box { half_extents } => box_solid(half_extents, density),
        ShapeKind::Capsule { radius, length } => {
            // a cylinder plus a full sphere split into the two caps (each cap's centre of mass
            // at 3r/8 beyond its end; Steiner from there)
            let (mc, _, ic) = cylinder(*radius, *length, density);
            let ms = density * 4.0 / 3.0 * PI * radius.powi(3);
            let h = length / 2.0 + 3.0 * radius / 8.0;
            let cap_axial = 0.4 * ms * radius * radius;
            let cap_transverse = (0.4 - 9.0 / 64.0) * ms * radius * radius + ms * h * h;
            let extra = diag(cap_transverse, cap_transverse, cap_axial);
            (mc + ms, Point3::origin(), ic + extra)
        }
        ShapeKind::Hemisphere { radius } => hemisphere(*radius, density),
        ShapeKind::CappedCylinder { radius, length } => {
            let (mc, cc, ic) = cylinder(*radius, *length, density);
            let (mh, mut ch, ih) = hemisphere(*radius, density);
            ch.z += length / 2.0;
            combine(&[(mc, cc, ic), (mh, ch, ih)])
        }
        ShapeKind::Mesh(mesh) => match mesh.bounds() {
            Some((lo, hi)) => {
                let (m, _, i) = box_solid(&((hi - lo) / 2.0), density);
                (m, Point3::from((lo.coords + hi.coords) / 2.0), i)
            }
            None => (0.0, Point3::origin(), Matrix3::zeros()),
        },
    }
}

fn cylinder(radius: f64, length: f64, density: f64) -> (f64, Point3<f64>, Matrix3<f64>) {
    let m = density * PI * radius * radius * length;
    let axial = 0.5 * m * radius * radius;
    let transverse = m * (3.0 * radius * radius + length * length) / 12.0;
    (
        m,
        Point3::origin(),
        Matrix3::from_diagonal(&Vector3::new(transverse, transverse, axial)),
    )
}

fn box_solid(half: &Vector3<f64>, density: f64) -> (f64, Point3<f64>, Matrix3<f64>) {
    let s = half * 2.0;
    let m = density * s.x * s.y * s.z;
    let i = |a: f64, b: f64| m * (a * a + b * b) / 12.0;
    (
        m,
        Point3::origin(),
        Matrix3::from_diagonal(&Vector3::new(i(s.y, s.z), i(s.x, s.z), i(s.x, s.y))),
    )
}

fn hemisphere(radius: f64, density: f64) -> (f64, Point3<f64>, Matrix3<f64>) {
    let m = density * 2.0 / 3.0 * PI * radius.powi(3);
    let zc = 3.0 * radius / 8.0;
    let axial = 0.4 * m * radius * radius;
    let transverse = 0.4 * m * radius * radius - m * zc * zc;
    (
        m,
        Point3::new(0.0, 0.0, zc),
        Matrix3::from_diagonal(&Vector3::new(transverse, transverse, axial)),
    )
}

/// Several bodies `(mass, centre, inertia about centre)` in one frame as one body.
pub fn combine(parts: &[(f64, Point3<f64>, Matrix3<f64>)]) -> (f64, Point3<f64>, Matrix3<f64>) {
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    if mass <= 0.0 {
        return (0.0, Point3::origin(), Matrix3::zeros());
    }
    let com = Point3::from(parts.iter().map(|p| p.1.coords * p.0).sum::<Vector3<f64>>() / mass);
    let inertia = parts
        .iter()
        .map(|(m, c, i)| {
            let d = c - com;
            i + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m
        })
        .sum();
    (mass, com, inertia)
}

/// The mass properties of `link` in its frame: its own `<inertial>` if given, else its
/// visual shapes as solids of `density`.
pub fn link_inertial(link: &Link, density: f64) -> Inertial {
    if let Some(i) = &link.inertial {
        return i.clone();
    }
    let parts: Vec<_> = link
        .visuals
        .iter()
        .map(|s| {
            let (m, c, i) = solid_of(&s.kind, density);
            let r = s.link_from_shape.rotation.matrix();
            (m, s.link_from_shape * c, r * i * r.transpose())
        })
        .collect();
    let (mass, com, inertia) = combine(&parts);
    Inertial { mass, com, inertia }
}
