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

/// `(sin x, cos x)` with an absolute error of at most 4e-16 for |x| < 1e5 rad, several times
/// faster than `f64::sin_cos` for the angles kinematics sees (it is the dominant cost of
/// forward kinematics).
///
/// The bound is absolute, not relative: near the zeros of sin and cos (multiples of pi/2) the
/// two-part Cody-Waite reduction leaves an absolute error of about 1e-16 in the reduced
/// argument, which is many ulp of a result that small. Cody-Waite reduction by pi/2 in two
/// parts, then the minimax polynomials of fdlibm's `__kernel_sin` / `__kernel_cos` on
/// [-pi/4, pi/4]. Arguments beyond 1e5 rad (never a joint angle) and non-finite ones fall back
/// to the standard library.
#[inline]
#[allow(clippy::excessive_precision)] // fdlibm's published constants, kept digit for digit
pub fn sin_cos(x: f64) -> (f64, f64) {
    const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
    const PIO2_HI: f64 = 1.570_796_326_734_125_614_17; // first 33 bits of pi/2
    const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11; // pi/2 - PIO2_HI
    const S: [f64; 6] = [
        -1.666_666_666_666_663_243_48e-01,
        8.333_333_333_322_489_461_24e-03,
        -1.984_126_982_985_794_931_34e-04,
        2.755_731_370_707_006_767_89e-06,
        -2.505_076_025_340_686_341_95e-08,
        1.589_690_995_211_550_102_21e-10,
    ];
    const C: [f64; 6] = [
        4.166_666_666_666_660_190_37e-02,
        -1.388_888_888_887_410_957_49e-03,
        2.480_158_728_947_672_941_78e-05,
        -2.755_731_435_139_066_330_35e-07,
        2.087_572_321_298_174_827_90e-09,
        -1.135_964_755_778_819_482_65e-11,
    ];
    if x.is_nan() || x.abs() >= 1e5 {
        return x.sin_cos();
    }
    // Round to nearest by the 1.5 * 2^52 trick: `f64::round` is a software call on baseline
    // x86-64 and would cost more than the polynomials.
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    let shifted = x * TWO_OVER_PI + ROUNDER;
    let n = shifted - ROUNDER;
    let r = (x - n * PIO2_HI) - n * PIO2_LO;
    let z = r * r;
    let sin_r = r + r * z * (S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])))));
    let cos_r = 1.0 - 0.5 * z
        + z * z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
    // Quadrant k = n mod 4: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s). Odd quadrants
    // swap the pair, quadrants 2 and 3 negate the sine, 1 and 2 the cosine; written as a
    // select and sign-bit flips (exactly a multiplication by -1) so that it compiles without
    // branches. `shifted` lies in [2^52, 2^53), where the ulp is 1: its low mantissa bits are
    // `2^51 + n`, so they give n mod 4 directly (2^51 is a multiple of 4), without the
    // saturating float-to-integer conversion `n as i64` compiles to.
    let k = shifted.to_bits();
    let (a, b) = if k & 1 != 0 {
        (cos_r, sin_r)
    } else {
        (sin_r, cos_r)
    };
    (
        flip_sign_if(a, k & 2 != 0),
        flip_sign_if(b, (k + 1) & 2 != 0),
    )
}

/// `-x` when `flip`, else `x`, by the sign bit alone.
#[inline(always)]
fn flip_sign_if(x: f64, flip: bool) -> f64 {
    f64::from_bits(x.to_bits() ^ (u64::from(flip) << 63))
}

/// A rotation whose z axis is the unit vector `z` (x and y completed from whichever of the
/// world x or y axes is farther from parallel to it): the frame of a directional light or any
/// view along `z` whose roll does not matter.
pub fn rotation_with_z_axis(z: &Vector3<f64>) -> Rotation3<f64> {
    let helper = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = helper.cross(z).normalize();
    let y = z.cross(&x);
    Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[x, y, *z]))
}

/// A pure rotation about `axis` (unit) by `angle` radians.
#[inline]
pub fn rotation_about(axis: &Unit<Vector3<f64>>, angle: f64) -> Rotation3<f64> {
    let (s, c) = sin_cos(angle);
    rotation_about_sin_cos(axis, s, c)
}

/// [`rotation_about`] from the angle's sine `s` and cosine `c`.
#[inline]
pub fn rotation_about_sin_cos(axis: &Unit<Vector3<f64>>, s: f64, c: f64) -> Rotation3<f64> {
    // Rodrigues: R = c I + s [a]x + (1 - c) a a^T.
    let (x, y, z) = (axis.x, axis.y, axis.z);
    let t = 1.0 - c;
    Rotation3::from_matrix_unchecked(Matrix3::new(
        c + t * x * x,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        c + t * y * y,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        c + t * z * z,
    ))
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
    let unit = rotation_from_raw_quaternion([w, x, y, z]) / n2;
    Some(Rotation3::from_matrix_unchecked(unit))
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

    /// The documented absolute bound of [`sin_cos`] (4e-16 on |x| < 1e5).
    fn assert_sin_cos_within_bound(x: f64) {
        const BOUND: f64 = 4e-16;
        let (s, c) = sin_cos(x);
        let (es, ec) = x.sin_cos();
        assert!(
            (s - es).abs() <= BOUND && (c - ec).abs() <= BOUND,
            "x = {x}: sin err {:e}, cos err {:e}",
            s - es,
            c - ec
        );
    }

    #[test]
    fn rotation_with_z_axis_is_a_frame_around_it() {
        for z in [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.6, -0.8, 0.0),
            Vector3::new(-0.3, 0.2, -0.9).normalize(),
        ] {
            let r = rotation_with_z_axis(&z);
            assert_eq!(r.matrix().column(2).into_owned(), z);
            assert!(orthonormality_error(&r) < 1e-12, "{z:?}");
            assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn fast_sin_cos_matches_the_standard_library() {
        let mut x = -20.0;
        while x < 20.0 {
            assert_sin_cos_within_bound(x);
            x += 0.000_731;
        }
        // The whole documented range, with a step incommensurate with pi.
        let mut x = -1e5;
        while x < 1e5 {
            assert_sin_cos_within_bound(x);
            x += 0.173_205_080_756_887_7;
        }
        // Next to multiples of pi/2, where the result is tiny and the bound is tightest.
        for k in [1.0, 2.0, 3.0, 4.0, 1e3, 12_345.0, 63_000.0] {
            let centre = k * std::f64::consts::FRAC_PI_2;
            for ulps in -3i64..=3 {
                let x = f64::from_bits((centre.to_bits() as i64 + ulps) as u64);
                assert_sin_cos_within_bound(x);
                assert_sin_cos_within_bound(-x);
            }
        }
        for x in [
            0.0,
            -0.0,
            1e-300,
            std::f64::consts::FRAC_PI_4,
            1e6,
            f64::NAN,
        ] {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            assert!((s - es).abs() <= 4.0 * f64::EPSILON || (s.is_nan() && es.is_nan()));
            assert!((c - ec).abs() <= 4.0 * f64::EPSILON || (c.is_nan() && ec.is_nan()));
        }
    }

    #[test]
    fn rodrigues_matches_nalgebra() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        for angle in [-3.0, -0.2, 0.0, 1.0, 2.5] {
            let ours = rotation_about(&axis, angle);
            let theirs = Rotation3::from_axis_angle(&axis, angle);
            assert!((ours.matrix() - theirs.matrix()).abs().max() < 1e-15);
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
