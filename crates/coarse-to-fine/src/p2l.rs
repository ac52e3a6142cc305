//! Point-to-line (P2L) tasks, Rauch et al. eqs. 1-4 (MATH.md "Point-to-line").
//!
//! A task pairs a model point `p` (world, fixed to a link) with the line of sight of an
//! observed 2-D feature: start `l_s`, direction `l` pointing **away from the camera**. With
//! `t* = (p - l_s) . l / |l|^2` (the foot of the perpendicular from `p`):
//!
//! ```text
//! t   = max(0, t*)          (the paper prints min(0, -(l_s - p) . l / |l|^2) for the same clamp)
//! p_v = l_s + t l
//! d_v = p_v - p
//! ```
//!
//! **Clamp side.** The start `l_s` is the back-projected depth reading where one exists: the
//! first surface the sensor hit along the line of sight. The true model point can lie at that
//! surface or *behind* it (hidden by something in front, `t* >= 0`), but not *in front* of it
//! (`t* < 0`): there it would itself have been the first surface hit. So a point behind the
//! start is pulled perpendicularly onto the ray (the occlusion is allowed), and a point in
//! front of it is pulled to the start itself, `d_v = l_s - p`, which also corrects its depth.
//! Without a depth reading, `l_s` is the camera centre and the clamp only keeps `p_v` in
//! front of the camera.
//!
//! Gradient (eq. 4), with `J = d p / d q` the 3 x n kinematic Jacobian of the model point:
//! unclamped, `d d_v / d q = (l l^T / |l|^2 - I) J`; clamped (`t* < 0`), `d d_v / d q = -J`.
//! At `t* = 0` both branches give the same `d_v`; the clamped branch is taken for `t* < 0`
//! only.

use kinematics::Camera;
use nalgebra::{Matrix3, Matrix3xX, Point3, Vector3};

/// A line of sight in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineOfSight {
    /// Start `l_s`: the back-projected depth reading, or the camera centre.
    pub start: Point3<f64>,
    /// Direction `l`, pointing away from the camera (any non-zero length).
    pub direction: Vector3<f64>,
}

/// The evaluated task of one model point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct P2lTask {
    /// The line parameter `t` after the clamp.
    pub t: f64,
    /// Whether the clamp is active (`t* < 0`: the point is in front of the start).
    pub clamped: bool,
    /// `d_v = p_v - p` (m, world).
    pub d_v: Vector3<f64>,
}

impl LineOfSight {
    /// The line of sight of pixel (u, v) of `camera`, started at the back-projection of
    /// `depth_m` when given, at the camera centre otherwise.
    pub fn of_pixel(camera: &Camera, u: f64, v: f64, depth_m: Option<f64>) -> Self {
        let (origin, direction) = camera.ray_in_camera(u, v);
        let start = match depth_m {
            Some(z) => camera.backproject(u, v, z),
            None => origin,
        };
        let world_from_camera = camera.world_from_camera();
        Self {
            start: world_from_camera * start,
            direction: world_from_camera.rotation * direction,
        }
    }

    /// The unclamped foot-of-perpendicular parameter `t*` of `p`.
    #[inline]
    pub fn foot_parameter(&self, p: &Point3<f64>) -> f64 {
        (p - self.start).dot(&self.direction) / self.direction.norm_squared()
    }

    /// The task of model point `p` (eqs. 1-3 with the clamp of the module docs).
    #[inline]
    pub fn task(&self, p: &Point3<f64>) -> P2lTask {
        let t_star = self.foot_parameter(p);
        let clamped = t_star < 0.0;
        let t = if clamped { 0.0 } else { t_star };
        P2lTask {
            t,
            clamped,
            d_v: (self.start + self.direction * t) - p,
        }
    }

    /// The 3 x 3 matrix `M` with `d d_v / d q = M J` for this task (eq. 4).
    #[inline]
    pub fn task_projector(&self, task: &P2lTask) -> Matrix3<f64> {
        if task.clamped {
            -Matrix3::identity()
        } else {
            let l = self.direction;
            l * l.transpose() / l.norm_squared() - Matrix3::identity()
        }
    }

    /// `d d_v / d q` from the model point's kinematic Jacobian `point_jacobian` (3 x n).
    pub fn task_jacobian(&self, task: &P2lTask, point_jacobian: &Matrix3xX<f64>) -> Matrix3xX<f64> {
        self.task_projector(task) * point_jacobian
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> LineOfSight {
        LineOfSight {
            start: Point3::new(0.0, 0.0, 1.0),
            direction: Vector3::new(0.0, 0.0, 2.0),
        }
    }

    #[test]
    fn a_point_behind_the_start_is_pulled_onto_the_ray_only() {
        let task = line().task(&Point3::new(0.03, -0.04, 1.5));
        assert!(!task.clamped);
        assert!((task.t - 0.25).abs() < 1e-12);
        assert!((task.d_v - Vector3::new(-0.03, 0.04, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn a_point_in_front_of_the_start_is_pulled_to_the_start() {
        let task = line().task(&Point3::new(0.03, -0.04, 0.8));
        assert!(task.clamped);
        assert_eq!(task.t, 0.0);
        assert!((task.d_v - Vector3::new(-0.03, 0.04, 0.2)).norm() < 1e-12);
    }

    #[test]
    fn unclamped_projector_removes_the_along_ray_component() {
        let l = line();
        let task = l.task(&Point3::new(0.0, 0.0, 2.0));
        let m = l.task_projector(&task);
        assert!((m * Vector3::z()).norm() < 1e-12);
        assert!((m * Vector3::x() + Vector3::x()).norm() < 1e-12);
    }
}
