//! A camera reduced to what the rasteriser's hot loops need, in f32: intrinsics, projection
//! kind, clip planes, and the conversions between camera points, pixels and depth keys.
//!
//! The z-buffer stores a *depth key* that is affine in screen space over a planar triangle,
//! so that interpolating it per pixel is exact: `1 / z` for a pinhole camera and `-z` for an
//! orthographic one. Larger keys are nearer; an empty pixel holds `-inf`.

use kinematics::{Camera, Pose, Projection};

/// Nearest z (m) a camera sees; triangles are clipped there.
pub const NEAR_M: f32 = 1e-3;

/// Key of a pixel that nothing covers.
pub const EMPTY_KEY: f32 = f32::NEG_INFINITY;

/// An affine clip plane: a camera point p is inside when `n . p + d >= 0`.
pub type Plane = [f32; 4];

/// The rasteriser's view of a camera.
#[derive(Clone, Debug)]
pub struct View {
    pub fx: f32,
    pub fy: f32,
    /// 1 / fx and 1 / fy.
    pub inv_fx: f32,
    pub inv_fy: f32,
    pub cx: f32,
    pub cy: f32,
    pub width: usize,
    pub height: usize,
    pub orthographic: bool,
    pub camera_from_world: Pose,
    /// Near plane and the four sides of the guard band (the image widened by one image size
    /// on every side), used to clip triangles so that fixed-point screen coordinates stay
    /// small.
    pub clip_planes: [Plane; 5],
    /// Near plane and the four image borders, with unit normals, used to cull instances by
    /// their bounding spheres.
    pub cull_planes: [Plane; 5],
}

impl View {
    /// The view of a kinematics camera.
    pub fn of_camera(camera: &Camera) -> Self {
        let k = camera.intrinsics();
        Self::new(
            [k.fx as f32, k.fy as f32, k.cx as f32, k.cy as f32],
            (k.width as usize, k.height as usize),
            camera.projection() == Projection::Orthographic,
            *camera.camera_from_world(),
        )
    }

    /// A view from raw intrinsics `[fx, fy, cx, cy]` and an image size.
    pub fn new(
        intrinsics: [f32; 4],
        (width, height): (usize, usize),
        orthographic: bool,
        camera_from_world: Pose,
    ) -> Self {
        let [fx, fy, cx, cy] = intrinsics;
        let guard = width.max(height) as f32;
        let side_planes = |margin: f32| -> [Plane; 4] {
            let (lo_u, hi_u) = (-0.5 - margin, width as f32 - 0.5 + margin);
            let (lo_v, hi_v) = (-0.5 - margin, height as f32 - 0.5 + margin);
            if orthographic {
                // u = fx x + cx >= lo  <=>  fx x + (cx - lo) >= 0, and so on.
                [
                    [fx, 0.0, 0.0, cx - lo_u],
                    [-fx, 0.0, 0.0, hi_u - cx],
                    [0.0, fy, 0.0, cy - lo_v],
                    [0.0, -fy, 0.0, hi_v - cy],
                ]
            } else {
                // u = fx x / z + cx >= lo  <=>  fx x + (cx - lo) z >= 0 for z > 0.
                [
                    [fx, 0.0, cx - lo_u, 0.0],
                    [-fx, 0.0, hi_u - cx, 0.0],
                    [0.0, fy, cy - lo_v, 0.0],
                    [0.0, -fy, hi_v - cy, 0.0],
                ]
            }
        };
        let near: Plane = [0.0, 0.0, 1.0, -NEAR_M];
        let [a, b, c, d] = side_planes(guard);
        let clip_planes = [near, a, b, c, d];
        let [a, b, c, d] = side_planes(0.5).map(unit_plane);
        let cull_planes = [near, a, b, c, d];
        Self {
            fx,
            fy,
            inv_fx: 1.0 / fx,
            inv_fy: 1.0 / fy,
            cx,
            cy,
            width,
            height,
            orthographic,
            camera_from_world,
            clip_planes,
            cull_planes,
        }
    }

    /// Screen position (pixels) of a camera point in front of the near plane.
    #[inline]
    pub fn project(&self, p: [f32; 3]) -> [f32; 2] {
        if self.orthographic {
            [self.fx * p[0] + self.cx, self.fy * p[1] + self.cy]
        } else {
            let iz = 1.0 / p[2];
            [self.fx * p[0] * iz + self.cx, self.fy * p[1] * iz + self.cy]
        }
    }

    /// Depth key of a camera point (see the module docs).
    #[inline]
    pub fn key_of(&self, z: f32) -> f32 {
        if self.orthographic { -z } else { 1.0 / z }
    }

    /// Perspective weight of a vertex for attribute interpolation (1 / z or 1).
    #[inline]
    pub fn perspective_weight(&self, z: f32) -> f32 {
        if self.orthographic { 1.0 } else { 1.0 / z }
    }

    /// The camera point seen at pixel (x, y) at z-depth `z`.
    #[inline]
    pub fn backproject(&self, x: f32, y: f32, z: f32) -> [f32; 3] {
        let (u, v) = ((x - self.cx) * self.inv_fx, (y - self.cy) * self.inv_fy);
        if self.orthographic {
            [u, v, z]
        } else {
            [u * z, v * z, z]
        }
    }

    /// Direction of the line of sight through pixel (x, y) (camera frame, z component 1).
    #[inline]
    pub fn ray(&self, x: f32, y: f32) -> [f32; 3] {
        if self.orthographic {
            [0.0, 0.0, 1.0]
        } else {
            [
                (x - self.cx) * self.inv_fx,
                (y - self.cy) * self.inv_fy,
                1.0,
            ]
        }
    }

    /// Whether a camera-frame ball can touch the image (in front of the near plane and
    /// inside every image border plane).
    pub fn sphere_visible(&self, centre: [f32; 3], radius: f32) -> bool {
        self.cull_planes
            .iter()
            .all(|pl| plane_distance(pl, centre) >= -radius)
    }

    /// Whether a camera-frame ball lies entirely inside every clip plane (no triangle of it
    /// needs clipping).
    pub fn sphere_inside_clip(&self, centre: [f32; 3], radius: f32) -> bool {
        self.clip_planes.iter().all(|pl| {
            let norm = (pl[0] * pl[0] + pl[1] * pl[1] + pl[2] * pl[2]).sqrt();
            plane_distance(pl, centre) >= radius * norm
        })
    }

    /// Bit k set when `p` is outside clip plane k.
    #[inline]
    pub fn outcode(&self, p: [f32; 3]) -> u8 {
        let mut code = 0;
        for (k, pl) in self.clip_planes.iter().enumerate() {
            if plane_distance(pl, p) < 0.0 {
                code |= 1 << k;
            }
        }
        code
    }
}

/// `n . p + d`.
#[inline]
pub fn plane_distance(pl: &Plane, p: [f32; 3]) -> f32 {
    pl[0] * p[0] + pl[1] * p[1] + pl[2] * p[2] + pl[3]
}

fn unit_plane(pl: Plane) -> Plane {
    let n = (pl[0] * pl[0] + pl[1] * pl[1] + pl[2] * pl[2]).sqrt();
    pl.map(|c| c / n)
}

/// A rigid transform as an f32 3 x 4 matrix (rotation columns then translation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine {
    pub m: [[f32; 4]; 3],
}

impl Affine {
    /// The matrix of a pose.
    pub fn of_pose(pose: &Pose) -> Self {
        let h = pose.to_homogeneous();
        Self {
            m: std::array::from_fn(|r| std::array::from_fn(|c| h[(r, c)] as f32)),
        }
    }

    /// Transforms a point.
    #[inline]
    pub fn point(&self, p: [f32; 3]) -> [f32; 3] {
        let m = &self.m;
        std::array::from_fn(|r| m[r][0] * p[0] + m[r][1] * p[1] + m[r][2] * p[2] + m[r][3])
    }

    /// Rotates a vector.
    #[inline]
    pub fn vector(&self, v: [f32; 3]) -> [f32; 3] {
        let m = &self.m;
        std::array::from_fn(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
    }
}
