//! From 2-D image forces to 3-D forces and generalized forces (seed 001, sec. 3.3).
//!
//! Eq. 3 `x = R_c x_c + T_c`; eq. 4 [R] `x_p' = H R_c^-1 x'` with
//! `H = [[fx / z, 0, -fx x_c / z^2], [0, fy / z, -fy y_c / z^2]]` (the camera model's
//! [`kinematics::Camera::projection_jacobian`]: fx and fy kept apart, as the reading says).
//! So `J_p = H R_c^T` (world to pixel), a 2-D force `f` becomes the 3-D force
//! `f_3 = J_p^T f = R_c H^T f` on the model point (orthogonal to the viewing ray: no depth
//! force), and the generalized force is `f_q = (J_p J)^T f` with `J` the point's Jacobian.
//!
//! The dynamics takes link wrenches rather than `f_q` (Featherstone's form, the paper's
//! "total force and torque for each hand segment"); [`wrench_of_point_force`] gives the wrench
//! whose generalized force is exactly `J^T f_3`, which the tests check against finite
//! differences of the projection.
//!
//! Units ([C]): a 2-D force in pixels is turned into the 3-D displacement it asks for by
//! scaling `J_p^T f` with `(z / f)^2` ([`displacement_of_pixel_force`]), so that cues measured
//! in pixels and the contact penalty measured in metres share one stiffness scale.

use kinematics::Camera;
use kinematics::dynamics::inertia::wrench_at;
use nalgebra::{Matrix2x3, Point3, Vector2, Vector3, Vector6};

/// `J_p = H R_c^T`: pixel velocity per world velocity of the point `point_world`.
pub fn world_projection_jacobian(camera: &Camera, point_world: &Point3<f64>) -> Matrix2x3<f64> {
    let in_camera = camera.point_in_camera(point_world);
    let h = camera.projection_jacobian(&in_camera);
    h * camera.camera_from_world().rotation.matrix()
}

/// The 3-D force `J_p^T f` of 2-D force `f` (pixels) at `point_world`.
pub fn lift(camera: &Camera, point_world: &Point3<f64>, f: &Vector2<f64>) -> Vector3<f64> {
    world_projection_jacobian(camera, point_world).transpose() * f
}

/// The 3-D displacement (m) a pixel force asks for: `J_p^T f (z / f)^2`, with `f` the
/// geometric mean focal length.
pub fn displacement_of_pixel_force(
    camera: &Camera,
    point_world: &Point3<f64>,
    f: &Vector2<f64>,
) -> Vector3<f64> {
    let z = camera.point_in_camera(point_world).z;
    let k = camera.intrinsics();
    lift(camera, point_world, f) * (z * z / (k.fx * k.fy))
}

/// The link wrench `(f, p x f)` of a 3-D force at a world point.
pub fn wrench_of_point_force(point_world: &Point3<f64>, force: &Vector3<f64>) -> Vector6<f64> {
    wrench_at(point_world, force)
}
