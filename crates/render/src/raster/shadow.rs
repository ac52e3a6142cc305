//! Shadow maps for directional lights.
//!
//! Each shadow-casting light gets an orthographic view along its direction, fitted to the
//! light-space bounding box of the casters' bounding spheres (so texels are spent on the
//! casters only), and a depth map rendered with the main kernel. The map keeps the *far* side
//! of the casters (front faces culled): a lit surface of a closed caster is then always in
//! front of its own stored depth, which removes self-shadowing acne without a large bias.
//! Depths are stored as 16-bit codes over the casters' depth range (about 0.03 mm steps for a
//! 2 m range), halving the memory the per-pixel look-ups walk through.

use super::kernel::Target;
use super::setup::{Cull, TriangleSet};
use super::view::{Affine, EMPTY_KEY, View};
use crate::scene::Instance;
use crate::scene::floor_i32;
use kinematics::Pose;
use nalgebra::{Point3, Vector3};

/// Code of a texel no caster covers.
const EMPTY_CODE: u16 = u16::MAX;

/// The 16-bit code of depth key `key` (orthographic: `-z`): `(z - z0) * codes_per_m`
/// truncated and clamped to `0..EMPTY_CODE`, or [`EMPTY_CODE`] for an empty texel. The
/// clamps are selects (NaN gives 0) and the cast is from an `i32` in range, so that the loop
/// over a map vectorises.
#[inline(always)]
fn depth_code(key: f32, z0: f32, codes_per_m: f32) -> u16 {
    let scaled = (-key - z0) * codes_per_m;
    let scaled = if scaled > 0.0 { scaled } else { 0.0 };
    let top = f32::from(EMPTY_CODE - 1);
    let scaled = if scaled < top { scaled } else { top };
    if key == EMPTY_KEY {
        EMPTY_CODE
    } else {
        scaled as i32 as u16
    }
}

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
    let rotation = kinematics::pose::rotation_with_z_axis(&z);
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

/// Renders the shadow map of the casters of `instances` in `frame` (front faces culled: the
/// casters' far side), for look-ups from a camera whose camera_from_world is
/// `camera_from_world`. `target` and `triangles` are reused buffers.
pub fn render_map(
    target: &mut Target,
    triangles: &mut TriangleSet,
    frame: &LightFrame,
    instances: &[Instance],
    camera_from_world: &Pose,
) -> ShadowMap {
    triangles.build(
        &frame.view,
        instances,
        |inst| inst.casts_shadows,
        Cull::Front,
        false,
    );
    target.draw(frame.view.width, frame.view.height, &triangles.tris, false);
    ShadowMap::new(frame, &target.keys, camera_from_world)
}

/// The cast shadows of a caller's own instances under one directional light, queried at world
/// points: the shadow map the colour renderer uses (same fit, bias and percentage-closer
/// filter), without rendering an image. For a tracker that predicts where its own model
/// shadows itself under the light it has estimated.
pub struct ShadowCaster {
    size: usize,
    target: Target,
    triangles: TriangleSet,
    map: Option<ShadowMap>,
}

impl ShadowCaster {
    /// A caster with `size x size` texel maps (at least 16).
    pub fn new(size: usize) -> Self {
        Self {
            size: size.max(16),
            target: Target::default(),
            triangles: TriangleSet::default(),
            map: None,
        }
    }

    /// Renders the map of the shadow-casting `instances` lit by a light that travels along
    /// `travel_world` (the light's direction, pointing away from it, as
    /// `DirectionalLight::direction_world`). Returns whether anything casts: with no caster,
    /// a zero or non-finite direction, every point is lit.
    pub fn update(&mut self, travel_world: &Vector3<f64>, instances: &[Instance]) -> bool {
        let norm = travel_world.norm();
        self.map = (norm.is_finite() && norm > 0.0)
            .then(|| fit_light_view(&(travel_world / norm), instances, self.size))
            .flatten()
            .map(|frame| {
                render_map(
                    &mut self.target,
                    &mut self.triangles,
                    &frame,
                    instances,
                    &Pose::identity(),
                )
            });
        self.map.is_some()
    }

    /// Fraction of the light (0..=1) that reaches world point `p` past the casters of the last
    /// [`Self::update`]; 1 with no map.
    pub fn visibility(&self, p: &Point3<f64>) -> f64 {
        self.map.as_ref().map_or(1.0, |m| {
            f64::from(m.visibility([p.x as f32, p.y as f32, p.z as f32]))
        })
    }
}

impl ShadowMap {
    /// A map from the depth keys rendered in `frame.view` (orthographic keys are -z), seen
    /// from a camera whose camera_from_world is `camera_from_world`.
    pub fn new(frame: &LightFrame, keys: &[f32], camera_from_world: &Pose) -> Self {
        let (z0, z1) = frame.z_range;
        let codes_per_m = f32::from(EMPTY_CODE - 1) / (z1 - z0).max(1e-6);
        let codes = keys
            .iter()
            .map(|&k| depth_code(k, z0, codes_per_m))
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
        // A texel shadows q when its caster's far side is nearer the light than q - bias.
        // Empty texels (and those outside the map) hold EMPTY_CODE, which no threshold at or
        // below it exceeds: with the threshold capped there, one compare per texel does.
        let threshold = (q[2] - self.bias_m - self.z0) * self.codes_per_m;
        let cap = f32::from(EMPTY_CODE);
        let threshold = if threshold > cap { cap } else { threshold };
        let lit = |code: u16| {
            if f32::from(code) < threshold {
                0.0
            } else {
                1.0
            }
        };
        let [a, b, c, d] = self.texel_block(x0, y0).map(lit);
        let top = a + (b - a) * fx;
        let bottom = c + (d - c) * fx;
        top + (bottom - top) * fy
    }

    /// The codes of texels (x0, y0), (x0 + 1, y0), (x0, y0 + 1) and (x0 + 1, y0 + 1), with
    /// [`EMPTY_CODE`] for those outside the map.
    #[inline(always)]
    fn texel_block(&self, x0: i32, y0: i32) -> [u16; 4] {
        let (w, h) = (self.view.width, self.view.height);
        if x0 >= 0 && y0 >= 0 && (x0 as usize) + 1 < w && (y0 as usize) + 1 < h {
            let i = y0 as usize * w + x0 as usize;
            if let (Some(top), Some(bottom)) =
                (self.codes.get(i..i + 2), self.codes.get(i + w..i + w + 2))
            {
                return [top[0], top[1], bottom[0], bottom[1]];
            }
        }
        let at = |x: i32, y: i32| {
            let inside = x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h;
            if inside {
                self.codes[y as usize * w + x as usize]
            } else {
                EMPTY_CODE
            }
        };
        [
            at(x0, y0),
            at(x0 + 1, y0),
            at(x0, y0 + 1),
            at(x0 + 1, y0 + 1),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::ShadowCaster;
    use crate::mesh::{Tessellation, tessellate};
    use crate::scene::{Instance, Surface};
    use kinematics::{Pose, ShapeKind};
    use nalgebra::{Point3, Translation3, Vector3};
    use proptest::prelude::*;
    use std::sync::Arc;

    /// A shadow-casting ball of radius `r` (m) at `centre`.
    fn ball(centre: [f64; 3], r: f64) -> Instance {
        Instance {
            label: 1,
            mesh: Arc::new(tessellate(
                &ShapeKind::Sphere { radius: r },
                &Tessellation::default(),
            )),
            world_from_mesh: Pose::from_parts(
                Translation3::new(centre[0], centre[1], centre[2]),
                nalgebra::Rotation3::identity(),
            ),
            surface: Surface::plain([1.0; 3]),
            casts_shadows: true,
        }
    }

    #[test]
    fn nothing_casts_without_a_caster_or_a_direction() {
        let mut caster = ShadowCaster::new(64);
        assert!(!caster.update(&Vector3::new(0.0, 0.0, -1.0), &[]));
        assert_eq!(caster.visibility(&Point3::origin()), 1.0);
        let mut no_caster = ball([0.0; 3], 0.05);
        no_caster.casts_shadows = false;
        assert!(!caster.update(&Vector3::new(0.0, 0.0, -1.0), &[no_caster]));
        assert!(!caster.update(&Vector3::zeros(), &[ball([0.0; 3], 0.05)]));
        assert!(!caster.update(&Vector3::new(f64::NAN, 0.0, 1.0), &[ball([0.0; 3], 0.05)]));
        assert_eq!(caster.visibility(&Point3::new(0.0, 0.0, -1.0)), 1.0);
    }

    proptest! {
        /// A ball lit along a random direction: points on the axis behind it (beyond its far
        /// side) are in full shadow, points well off the axis and the ball's own lit
        /// hemisphere are fully lit (no self-shadowing acne).
        #[test]
        fn a_ball_shadows_the_cylinder_behind_it_and_nothing_else(
            theta in 0.0f64..std::f64::consts::PI,
            phi in 0.0f64..std::f64::consts::TAU,
            behind in 0.06f64..0.5,
            side in 0.07f64..0.3,
        ) {
            let r = 0.05;
            let centre = Vector3::new(0.1, -0.2, 0.4);
            let (s, c) = theta.sin_cos();
            let travel = Vector3::new(s * phi.cos(), s * phi.sin(), c);
            let mut caster = ShadowCaster::new(256);
            prop_assert!(caster.update(&(travel * 3.0), &[ball(centre.into(), r)]));
            let shadowed = Point3::from(centre + travel * behind);
            prop_assert_eq!(caster.visibility(&shadowed), 0.0);
            let off_axis = travel.cross(&Vector3::new(0.3, -0.7, 0.2)).normalize();
            let beside = Point3::from(centre + travel * behind + off_axis * side);
            prop_assert_eq!(caster.visibility(&beside), 1.0);
            // the lit cap of the ball itself (the tessellation's vertices lie on the sphere)
            let lit_surface = Point3::from(centre - travel * (r * 0.999));
            prop_assert_eq!(caster.visibility(&lit_surface), 1.0);
        }
    }
}
