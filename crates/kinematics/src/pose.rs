//! Rigid transforms and the small constructors the loaders need.
//!
//! Poses are `nalgebra::IsometryMatrix3<f64>`: a rotation matrix and a translation, named after
//! the frames they map between (`world_from_link` maps link coordinates to world coordinates).
//! A matrix-backed rotation is used rather than a quaternion because forward kinematics and
//! Jacobians compose and apply far more transforms than they create.

use nalgebra::{Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

/// A rigid transform, named `target_from_source` at every use.
pub type Pose = nalgebra::IsometryMatrix3<f64>;

/// Builds a pose from a translation and a rotation matrix.
#[inline]
pub fn pose_from_parts(translation: Vector3<f64>, rotation: Rotation3<f64>) -> Pose {
    Pose::from_parts(Translation3::from(translation), rotation)
}

/// URDF's `xyz` + `rpy`: rotation `Rz(yaw) * Ry(pitch) * Rx(roll)` (fixed-axis roll, pitch, yaw).
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    pose_from_parts(
        Vector3::from(xyz),
        Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// The roll, pitch, yaw of a rotation, inverse of [`pose_from_xyz_rpy`].
pub fn rpy_of(rotation: &Rotation3<f64>) -> [f64; 3] {
    let (r, p, y) = rotation.euler_angles();
    [r, p, y]
}

/// A pure rotation about `axis` (unit) by `angle` radians.
#[inline]
pub fn rotation_about(axis: &Unit<Vector3<f64>>, angle: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(axis, angle)
}

/// A pure translation.
#[inline]
pub fn translation(v: Vector3<f64>) -> Pose {
    Pose::from_parts(Translation3::from(v), Rotation3::identity())
}

/// Rotation matrix of the unit quaternion (w, x, y, z), after normalising it.
///
/// artrack's floating base uses this *normalised* map `R(q / |q|)`; its derivative with respect
/// to the raw components at a unit quaternion is the DigitEyes eq. 10 Jacobian (see
/// [`quaternion_rate_matrix`]). `None` when |q| is zero or not finite.
pub fn rotation_from_quaternion(wxyz: [f64; 4]) -> Option<Rotation3<f64>> {
    let [w, x, y, z] = wxyz;
    let n2 = w * w + x * x + y * y + z * z;
    if !(n2.is_finite() && n2 > 1e-24) {
        return None;
    }
    Some(rotation_from_raw_quaternion([w, x, y, z]).map(|m| m / n2))
        .map(Rotation3::from_matrix_unchecked)
}

/// The polynomial rotation matrix of a raw quaternion, *without* normalisation:
/// `|q|^2 R(q / |q|)`. Only a rotation when |q| = 1; exposed so that tests can show how its
/// derivative differs from the normalised map off the unit sphere.
pub fn rotation_from_raw_quaternion(wxyz: [f64; 4]) -> Matrix3<f64> {
    let [w, x, y, z] = wxyz;
    Matrix3::new(
        w * w + x * x - y * y - z * z,
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        w * w - x * x + y * y - z * z,
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        w * w - x * x - y * y + z * z,
    )
}

/// `E(q)` of MATH.md: world angular velocity `omega = 2 E(q) qdot` for a unit quaternion
/// (w, x, y, z) moving on the unit sphere. Column j times 2 is the world rotation axis-rate
/// produced by a unit rate of component j.
pub fn quaternion_rate_matrix(wxyz: [f64; 4]) -> nalgebra::Matrix3x4<f64> {
    let [w, x, y, z] = wxyz;
    nalgebra::Matrix3x4::new(-x, w, -z, y, -y, z, w, -x, -z, -y, x, w)
}

/// The (w, x, y, z) components of a rotation.
pub fn quaternion_of(rotation: &Rotation3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(rotation);
    [q.w, q.i, q.j, q.k]
}

/// Standard (distal) DH transform `Rz(theta) Tz(d) Tx(a) Rx(alpha)`.
pub fn dh_standard(theta: f64, d: f64, a: f64, alpha: f64) -> Pose {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    let rotation = Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca);
    pose_from_parts(
        Vector3::new(a * ct, a * st, d),
        Rotation3::from_matrix_unchecked(rotation),
    )
}

/// Modified (proximal, Craig) DH transform `Rx(alpha) Tx(a) Rz(theta) Tz(d)`.
pub fn dh_modified(alpha: f64, a: f64, theta: f64, d: f64) -> Pose {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    let rotation = Matrix3::new(ct, -st, 0.0, st * ca, ct * ca, -sa, st * sa, ct * sa, ca);
    pose_from_parts(
        Vector3::new(a, -sa * d, ca * d),
        Rotation3::from_matrix_unchecked(rotation),
    )
}

/// The 4 x 4 homogeneous matrix of a pose, row-major.
pub fn to_rows(pose: &Pose) -> [[f64; 4]; 4] {
    let m = pose.to_homogeneous();
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// The largest deviation of `R^T R` from the identity, and of `det R` from 1.
pub fn orthonormality_error(rotation: &Rotation3<f64>) -> f64 {
    let m = rotation.matrix();
    let gram = (m.transpose() * m - Matrix3::identity()).abs().max();
    gram.max((m.determinant() - 1.0).abs())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: &Pose, b: &Pose) -> bool {
        (a.to_homogeneous() - b.to_homogeneous()).abs().max() < 1e-12
    }

    #[test]
    fn standard_dh_matches_its_factors() {
        let (theta, d, a, alpha) = (0.3, 0.2, 0.1, -0.7);
        let z = Vector3::z_axis();
        let x = Vector3::x_axis();
        let composed = pose_from_parts(Vector3::zeros(), rotation_about(&z, theta))
            * translation(Vector3::new(0.0, 0.0, d))
            * translation(Vector3::new(a, 0.0, 0.0))
            * pose_from_parts(Vector3::zeros(), rotation_about(&x, alpha));
        assert!(close(&dh_standard(theta, d, a, alpha), &composed));
    }

    #[test]
    fn modified_dh_matches_its_factors() {
        let (alpha, a, theta, d) = (FRAC_PI_2, 0.1, 0.4, 0.25);
        let z = Vector3::z_axis();
        let x = Vector3::x_axis();
        let composed = pose_from_parts(Vector3::zeros(), rotation_about(&x, alpha))
            * translation(Vector3::new(a, 0.0, 0.0))
            * pose_from_parts(Vector3::zeros(), rotation_about(&z, theta))
            * translation(Vector3::new(0.0, 0.0, d));
        assert!(close(&dh_modified(alpha, a, theta, d), &composed));
    }

    #[test]
    fn quaternion_round_trip() {
        let r = Rotation3::from_euler_angles(0.3, -0.2, 1.1);
        let q = quaternion_of(&r);
        let back = rotation_from_quaternion(q).expect("unit quaternion");
        assert!((back.matrix() - r.matrix()).abs().max() < 1e-12);
        assert!(rotation_from_quaternion([0.0; 4]).is_none());
        assert!(rotation_from_quaternion([f64::NAN, 0.0, 0.0, 1.0]).is_none());
    }

    #[test]
    fn rate_matrix_matches_finite_difference_of_rotation() {
        // omega_hat = Rdot R^T for a tangent quaternion rate.
        let q = quaternion_of(&Rotation3::from_euler_angles(0.5, 0.1, -0.8));
        let e = quaternion_rate_matrix(q);
        for j in 0..4 {
            let h = 1e-6;
            let mut qp = q;
            let mut qm = q;
            qp[j] += h;
            qm[j] -= h;
            let rp = rotation_from_quaternion(qp).expect("unit");
            let rm = rotation_from_quaternion(qm).expect("unit");
            let rdot = (rp.matrix() - rm.matrix()) / (2.0 * h);
            let r = rotation_from_quaternion(q).expect("unit");
            let skew = rdot * r.matrix().transpose();
            let omega = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
            let expected = 2.0 * e.column(j);
            assert!((omega - expected).abs().max() < 1e-8, "component {j}");
        }
    }

    #[test]
    fn rpy_round_trip() {
        let p = pose_from_xyz_rpy([1.0, 2.0, 3.0], [0.1, -0.4, 2.0]);
        let rpy = rpy_of(&p.rotation);
        let back = pose_from_xyz_rpy([1.0, 2.0, 3.0], rpy);
        assert!(close(&p, &back));
    }
}
