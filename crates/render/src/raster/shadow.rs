//! Shadow maps for directional lights.
//!
//! Each shadow-casting light gets an orthographic view along its direction, fitted to the
//! light-space bounding box of the casters' bounding spheres (so texels are spent on the
//! casters only), and a depth map rendered with the main kernel. The map keeps the *far* side
//! of the casters (front faces culled): a lit surface of a closed caster is then always in
//! front of its own stored depth, which removes self-shadowing acne without a large bias.
//! Depths are stored as 16-bit codes over the casters' depth range (about 0.03 mm steps for a
//! 2 m range), halving the memory the per-pixel look-ups walk through.

use super::view::{Affine, EMPTY_KEY, View};
use crate::scene::Instance;
use crate::scene::floor_i32;
use kinematics::Pose;
use nalgebra::{Matrix3, Point3, Rotation3, Vector3};

/// Code of a texel no caster covers.
const EMPTY_CODE: u16 = u16::MAX;

/// An orthographic depth map seen from a light.
pub struct ShadowMap {
    view: View,
    codes: Vec<u16>,
    /// Light-frame z of code 0 and codes per metre.
    z0: f32,
    codes_per_m: f32,
    /// Main camera frame to light frame.
    light_from_camera: Affine,
    /// Depth tolerance (m) before a point counts as behind a caster.
    bias_m: f32,
}

/// A light view framing the casters: the view and the light-frame depth range of the casters.
pub struct LightFrame {
    pub view: View,
    pub z_range: (f32, f32),
}

/// The orthographic view along `travel` (unit) that frames the casters of `instances` in a
/// `size x size` map, `None` when nothing casts shadows.
pub fn fit_light_view(
    travel: &Vector3<f64>,
    instances: &[Instance],
    size: usize,
) -> Option<LightFrame> {
    let z = *travel;
    let helper = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = helper.cross(&z).normalize();
    let y = z.cross(&x);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for inst in instances
        .iter()
        .filter(|i| i.casts_shadows && !i.mesh.triangles.is_empty())
    {
        let (c, r) = inst.mesh.bounding_sphere();
        let c =
            inst.world_from_mesh * Point3::new(f64::from(c[0]), f64::from(c[1]), f64::from(c[2]));
        let q = rotation.inverse() * c.coords;
        let r = f64::from(r);
        lo = lo.inf(&(q - Vector3::repeat(r)));
        hi = hi.sup(&(q + Vector3::repeat(r)));
    }
    let extent = hi - lo;
    if !(extent.iter().all(|e| e.is_finite() && *e > 0.0)) {
        return None;
    }
    let margin = 1e-3 + 0.01 * extent.max();
    let (lo, hi) = (lo - Vector3::repeat(margin), hi + Vector3::repeat(margin));
    let centre = (lo + hi) / 2.0;
    // The light frame's origin sits on the near face of the box, centred on it.
    let eye = rotation * Vector3::new(centre.x, centre.y, lo.z);
    let world_from_light = kinematics::pose::pose_from_parts(eye, rotation);
    let fx = (size as f64 / (hi.x - lo.x)) as f32;
    let fy = (size as f64 / (hi.y - lo.y)) as f32;
    let c = (size as f32 - 1.0) / 2.0;
    Some(LightFrame {
        view: View::new(
            [fx, fy, c, c],
            (size, size),
            true,
            world_from_light.inverse(),
        ),
        z_range: (0.0, (hi.z - lo.z) as f32),
    })
}

impl ShadowMap {
    /// A map from the depth keys rendered in `frame.view` (orthographic keys are -z), seen
    /// from a camera whose camera_from_world is `camera_from_world`.
    pub fn new(frame: &LightFrame, keys: &[f32], camera_from_world: &Pose) -> Self {
        let (z0, z1) = frame.z_range;
        let codes_per_m = f32::from(EMPTY_CODE - 1) / (z1 - z0).max(1e-6);
        let codes = keys
            .iter()
            .map(|&k| {
                if k == EMPTY_KEY {
                    EMPTY_CODE
                } else {
                    ((-k - z0) * codes_per_m).clamp(0.0, f32::from(EMPTY_CODE - 1)) as u16
                }
            })
            .collect();
        let view = frame.view.clone();
        let light_from_camera =
            Affine::of_pose(&(view.camera_from_world * camera_from_world.inverse()));
        let bias_m = 1.5 / view.fx.min(view.fy) + 2.0 / codes_per_m;
        Self {
            view,
            codes,
            z0,
            codes_per_m,
            light_from_camera,
            bias_m,
        }
    }

    /// Fraction of the light reaching camera point `p` (bilinear percentage-closer filtering
    /// over the four nearest texels; 1 outside the map).
    #[inline(always)]
    pub fn visibility(&self, p: [f32; 3]) -> f32 {
        let q = self.light_from_camera.point(p);
        let [u, v] = self.view.project(q);
        let (x0, y0) = (floor_i32(u), floor_i32(v));
        let (fx, fy) = (u - x0 as f32, v - y0 as f32);
        let (w, h) = (self.view.width as i32, self.view.height as i32);
        // A texel shadows q when its caster's far side is nearer the light than q - bias.
        let threshold = (q[2] - self.bias_m - self.z0) * self.codes_per_m;
        let lit = |x: i32, y: i32| -> f32 {
            if x < 0 || y < 0 || x >= w || y >= h {
                return 1.0;
            }
            let code = self.codes[y as usize * self.view.width + x as usize];
            if code != EMPTY_CODE && f32::from(code) < threshold {
                0.0
            } else {
                1.0
            }
        };
        let (a, b) = (lit(x0, y0), lit(x0 + 1, y0));
        let (c, d) = (lit(x0, y0 + 1), lit(x0 + 1, y0 + 1));
        let top = a + (b - a) * fx;
        let bottom = c + (d - c) * fx;
        top + (bottom - top) * fy
    }
}
