//! Camera models shared by the renderer and the trackers: pinhole (perspective) and
//! orthographic (DigitEyes' model), with projection Jacobians and lines of sight.
//!
//! Camera frame convention (OpenCV): x to the right, y down, z forward along the optical axis.
//! Pixel (u, v) has its centre at integer coordinates: pixel (0, 0) covers [-0.5, 0.5)^2.
//! Depth is z-depth (the camera-frame Z of the surface point), never the ray length.

use crate::pose::{Pose, pose_from_parts};
use nalgebra::{Matrix2x3, Point2, Point3, Rotation3, Vector3};

/// Largest image side accepted, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 16_384;

/// How camera-frame points map to pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// `u = fx X / Z + cx`, `v = fy Y / Z + cy`.
    Pinhole,
    /// `u = fx X + cx`, `v = fy Y + cy` (fx, fy in pixels per metre); lines of sight are
    /// parallel to the optical axis.
    Orthographic,
}

/// Intrinsic parameters and image size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    /// Horizontal focal length (pixels; pixels per metre for orthographic).
    pub fx: f64,
    /// Vertical focal length.
    pub fy: f64,
    /// Principal point, x (pixels).
    pub cx: f64,
    /// Principal point, y (pixels).
    pub cy: f64,
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
}

impl Intrinsics {
    /// Intrinsics for a horizontal field of view (degrees) with the principal point at the
    /// image centre and square pixels.
    pub fn from_fov(width: u32, height: u32, horizontal_fov_deg: f64) -> Self {
        let f = width as f64 / 2.0 / (horizontal_fov_deg.to_radians() / 2.0).tan();
        Self {
            fx: f,
            fy: f,
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
            width,
            height,
        }
    }
}

/// A camera's parameters are physically impossible.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// An intrinsic parameter is invalid.
    #[error("camera \"{camera}\": {field} = {value} is invalid; {fix}")]
    Intrinsic {
        /// Camera name.
        camera: String,
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What a valid value looks like.
        fix: &'static str,
    },
    /// The pose is not a finite rigid transform.
    #[error("camera \"{camera}\": the pose is not a finite rigid transform; {fix}")]
    Pose {
        /// Camera name.
        camera: String,
        /// What to do.
        fix: &'static str,
    },
}

/// A calibrated camera placed in the world.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    name: String,
    intrinsics: Intrinsics,
    projection: Projection,
    world_from_camera: Pose,
    camera_from_world: Pose,
}

impl Camera {
    /// A validated camera: focal lengths positive, principal point finite, image size in
    /// 1..=16384, pose finite and orthonormal.
    pub fn new(
        name: impl Into<String>,
        intrinsics: Intrinsics,
        projection: Projection,
        world_from_camera: Pose,
    ) -> Result<Self, CameraError> {
        let name = name.into();
        let bad = |field, value: f64, fix| CameraError::Intrinsic {
            camera: name.clone(),
            field,
            value,
            fix,
        };
        for (field, v) in [("fx", intrinsics.fx), ("fy", intrinsics.fy)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(
                    field,
                    v,
                    "focal lengths must be positive and finite (pixels)",
                ));
            }
        }
        for (field, v) in [("cx", intrinsics.cx), ("cy", intrinsics.cy)] {
            if !v.is_finite() {
                return Err(bad(field, v, "the principal point must be finite (pixels)"));
            }
        }
        for (field, v) in [("width", intrinsics.width), ("height", intrinsics.height)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                return Err(bad(
                    field,
                    v as f64,
                    "image sides must be 1 to 16384 pixels",
                ));
            }
        }
        let h = world_from_camera.to_homogeneous();
        let finite = h.iter().all(|v| v.is_finite());
        if !finite || crate::pose::orthonormality_error(&world_from_camera.rotation) > 1e-6 {
            return Err(CameraError::Pose {
                camera: name,
                fix: "give a finite position and a proper rotation (or look_at with distinct eye and target)",
            });
        }
        Ok(Self {
            name,
            intrinsics,
            projection,
            world_from_camera,
            camera_from_world: world_from_camera.inverse(),
        })
    }

    /// A camera at `eye` looking at `target`, with `up` (world) pointing up in the image
    /// (the image y axis points away from `up`).
    pub fn look_at(
        name: impl Into<String>,
        intrinsics: Intrinsics,
        projection: Projection,
        eye: Point3<f64>,
        target: Point3<f64>,
        up: Vector3<f64>,
    ) -> Result<Self, CameraError> {
        let name = name.into();
        let z = target - eye;
        let x = z.cross(&up);
        if !(z.norm() > 1e-9
            && x.norm() > 1e-9 * z.norm() * up.norm()
            && x.iter().all(|v| v.is_finite()))
        {
            return Err(CameraError::Pose {
                camera: name,
                fix: "eye and target must differ and `up` must not be parallel to the viewing direction",
            });
        }
        let z = z.normalize();
        let x = x.normalize();
        let y = z.cross(&x);
        let rotation =
            Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[x, y, z]));
        Self::new(
            name,
            intrinsics,
            projection,
            pose_from_parts(eye.coords, rotation),
        )
    }

    /// Name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Intrinsics.
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// Projection model.
    pub fn projection(&self) -> Projection {
        self.projection
    }

    /// world_from_camera.
    pub fn world_from_camera(&self) -> &Pose {
        &self.world_from_camera
    }

    /// camera_from_world.
    pub fn camera_from_world(&self) -> &Pose {
        &self.camera_from_world
    }

    /// Image width and height.
    pub fn size(&self) -> (u32, u32) {
        (self.intrinsics.width, self.intrinsics.height)
    }

    /// A world point in camera coordinates.
    #[inline]
    pub fn point_in_camera(&self, point_world: &Point3<f64>) -> Point3<f64> {
        self.camera_from_world * point_world
    }

    /// Pixel of a camera-frame point (no check of Z; see [`Camera::project`]).
    #[inline]
    pub fn project_camera_point(&self, p: &Point3<f64>) -> Point2<f64> {
        let k = &self.intrinsics;
        match self.projection {
            Projection::Pinhole => Point2::new(k.fx * p.x / p.z + k.cx, k.fy * p.y / p.z + k.cy),
            Projection::Orthographic => Point2::new(k.fx * p.x + k.cx, k.fy * p.y + k.cy),
        }
    }

    /// Pixel of a world point; `None` when a pinhole camera sees it at Z <= 1 mm (behind or
    /// at the camera).
    pub fn project(&self, point_world: &Point3<f64>) -> Option<Point2<f64>> {
        let p = self.point_in_camera(point_world);
        (self.projection == Projection::Orthographic || p.z > 1e-3)
            .then(|| self.project_camera_point(&p))
    }

    /// `d(u, v) / d(X, Y, Z)` at a camera-frame point (MATH.md, Projection).
    #[inline]
    pub fn projection_jacobian(&self, p: &Point3<f64>) -> Matrix2x3<f64> {
        let k = &self.intrinsics;
        match self.projection {
            Projection::Pinhole => {
                let iz = 1.0 / p.z;
                Matrix2x3::new(
                    k.fx * iz,
                    0.0,
                    -k.fx * p.x * iz * iz,
                    0.0,
                    k.fy * iz,
                    -k.fy * p.y * iz * iz,
                )
            }
            Projection::Orthographic => Matrix2x3::new(k.fx, 0.0, 0.0, 0.0, k.fy, 0.0),
        }
    }

    /// The camera-frame point at pixel (u, v) and z-depth `z`.
    #[inline]
    pub fn backproject(&self, u: f64, v: f64, z: f64) -> Point3<f64> {
        let k = &self.intrinsics;
        match self.projection {
            Projection::Pinhole => Point3::new((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z),
            Projection::Orthographic => Point3::new((u - k.cx) / k.fx, (v - k.cy) / k.fy, z),
        }
    }

    /// The line of sight of pixel (u, v) in camera coordinates: a start point and a direction
    /// with unit z component (so a point at depth Z is `start + Z * direction` for pinhole).
    #[inline]
    pub fn ray_in_camera(&self, u: f64, v: f64) -> (Point3<f64>, Vector3<f64>) {
        let k = &self.intrinsics;
        match self.projection {
            Projection::Pinhole => (
                Point3::origin(),
                Vector3::new((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0),
            ),
            Projection::Orthographic => (
                Point3::new((u - k.cx) / k.fx, (v - k.cy) / k.fy, 0.0),
                Vector3::z(),
            ),
        }
    }

    /// The line of sight of pixel (u, v) in world coordinates (start, unit direction).
    pub fn ray_in_world(&self, u: f64, v: f64) -> (Point3<f64>, Vector3<f64>) {
        let (s, d) = self.ray_in_camera(u, v);
        (
            self.world_from_camera * s,
            (self.world_from_camera.rotation * d).normalize(),
        )
    }

    /// Whether pixel coordinates fall inside the image.
    #[inline]
    pub fn in_image(&self, px: &Point2<f64>) -> bool {
        let (w, h) = (self.intrinsics.width as f64, self.intrinsics.height as f64);
        px.x >= -0.5 && px.y >= -0.5 && px.x < w - 0.5 && px.y < h - 0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam(projection: Projection) -> Camera {
        Camera::look_at(
            "c",
            Intrinsics {
                fx: 500.0,
                fy: 510.0,
                cx: 320.0,
                cy: 240.0,
                width: 640,
                height: 480,
            },
            projection,
            Point3::new(0.1, -0.2, 1.0),
            Point3::new(0.0, 0.0, 0.0),
            Vector3::z(),
        )
        .expect("valid camera")
    }

    #[test]
    fn projection_jacobian_matches_finite_differences() {
        for projection in [Projection::Pinhole, Projection::Orthographic] {
            let c = cam(projection);
            let p = Point3::new(0.05, -0.03, 0.8);
            let j = c.projection_jacobian(&p);
            for k in 0..3 {
                let h = 1e-6;
                let mut a = p;
                let mut b = p;
                a[k] += h;
                b[k] -= h;
                let fd = (c.project_camera_point(&a) - c.project_camera_point(&b)) / (2.0 * h);
                assert!(
                    (fd - j.column(k)).abs().max() < 1e-4,
                    "{projection:?} column {k}"
                );
            }
        }
    }

    #[test]
    fn backprojection_inverts_projection() {
        for projection in [Projection::Pinhole, Projection::Orthographic] {
            let c = cam(projection);
            let p = Point3::new(0.05, -0.03, 0.8);
            let px = c.project_camera_point(&p);
            let back = c.backproject(px.x, px.y, p.z);
            assert!((back - p).norm() < 1e-12);
            let (s, d) = c.ray_in_camera(px.x, px.y);
            let on_ray = s + d * (p.z - s.z);
            assert!((on_ray - p).norm() < 1e-12);
        }
    }

    #[test]
    fn look_at_points_the_optical_axis_at_the_target() {
        let c = cam(Projection::Pinhole);
        let target = c.point_in_camera(&Point3::origin());
        assert!(target.x.abs() < 1e-12 && target.y.abs() < 1e-12 && target.z > 0.0);
        let up = c.camera_from_world().rotation * Vector3::z();
        assert!(
            up.y < 0.0,
            "world up must point up in the image (negative v)"
        );
    }

    #[test]
    fn impossible_parameters_are_refused() {
        let mut k = Intrinsics::from_fov(640, 480, 60.0);
        k.fx = -1.0;
        let e = Camera::new("bad", k, Projection::Pinhole, Pose::identity());
        assert!(matches!(e, Err(CameraError::Intrinsic { field: "fx", .. })));
        let k = Intrinsics {
            width: 0,
            ..Intrinsics::from_fov(640, 480, 60.0)
        };
        assert!(Camera::new("bad", k, Projection::Pinhole, Pose::identity()).is_err());
        let k = Intrinsics::from_fov(640, 480, 60.0);
        let same = Camera::look_at(
            "bad",
            k,
            Projection::Pinhole,
            Point3::origin(),
            Point3::origin(),
            Vector3::z(),
        );
        assert!(matches!(same, Err(CameraError::Pose { .. })));
    }
}
