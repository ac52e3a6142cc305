//! Triangle setup: instances to screen-space triangles.
//!
//! Per instance: bounding-sphere frustum culling, one transform of every vertex to the camera
//! frame, and per-vertex clip outcodes (skipped when the bounding sphere is well inside). Per
//! triangle: trivial reject, Sutherland-Hodgman clipping against the near plane and the guard
//! band when needed, projection, snapping to 1/256 pixel, back- or front-face culling on the
//! snapped signed area, and the integer edge equations (top-left fill rule) and depth-key plane
//! the kernel evaluates.

use super::view::{Affine, EMPTY_KEY, View, plane_distance};
use crate::mesh::RenderMesh;
use crate::scene::Instance;

/// Sub-pixel resolution of snapped screen coordinates (8 bits).
pub const SUBPIXEL: i64 = 256;

/// Which faces are dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cull {
    /// Faces turned away from the camera (the normal case for closed meshes).
    Back,
    /// Faces turned towards the camera (shadow maps keep the far side of casters).
    Front,
    /// Keep every face.
    None,
}

/// A triangle ready for the kernel: counter-clockwise on screen (positive snapped area).
#[derive(Clone, Copy, Debug)]
pub struct ScreenTri {
    /// Edge k covers pixel centre (X, Y) (fixed point) when `a[k] X + b[k] Y + c[k] >= 0`;
    /// `c` already includes the top-left tie-break bias.
    pub a: [i64; 3],
    pub b: [i64; 3],
    pub c: [i64; 3],
    /// Inclusive pixel bounds, clipped to the image.
    pub min_x: i32,
    pub max_x: i32,
    pub min_y: i32,
    pub max_y: i32,
    /// Depth key at pixel (min_x, min_y) and its gradient per pixel.
    pub key0: f32,
    pub dkdx: f32,
    pub dkdy: f32,
    /// Range of the vertex keys (interpolated keys are clamped to it).
    pub key_lo: f32,
    pub key_hi: f32,
}

/// What the shading pass needs of a triangle: its interpolated normal as an affine function of
/// the pixel position.
///
/// The perspective-correct normal at pixel p is `sum_i w_i n_i` with
/// `w_i = l_i(p) q_i / sum_j l_j(p) q_j` (l: linear barycentrics, q: 1/z per vertex). The
/// shading pass normalises it anyway, so the common denominator can be dropped and the
/// direction `sum_i l_i(p) q_i n_i` is affine in p: `normal0 + dx ddx + dy ddy`, with
/// (dx, dy) = p - origin.
#[derive(Clone, Copy, Debug)]
pub struct TriShading {
    /// Screen position of vertex 0.
    pub origin: [f32; 2],
    /// Un-normalised normal direction at `origin`.
    pub normal0: [f32; 3],
    /// Its change per pixel in x.
    pub ddx: [f32; 3],
    /// Its change per pixel in y.
    pub ddy: [f32; 3],
    /// All three vertex normals are equal: `normal0` is that unit normal, constant over the
    /// triangle (flat faces: boxes, caps, planes).
    pub flat: bool,
}

/// The triangles of one frame and, optionally, their shading data and instances.
#[derive(Default)]
pub struct TriangleSet {
    pub tris: Vec<ScreenTri>,
    /// Instance index (into the slice given to [`TriangleSet::build`]) of every triangle.
    pub instance: Vec<u32>,
    /// Shading data, filled only when asked for.
    pub shading: Vec<TriShading>,
    scratch: VertexScratch,
}

#[derive(Default)]
struct VertexScratch {
    camera: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    outcode: Vec<u8>,
    projected: Vec<Projected>,
}

/// A camera-frame vertex projected and snapped.
#[derive(Clone, Copy, Debug, Default)]
struct Projected {
    x: i64,
    y: i64,
    key: f32,
    persp: f32,
}

/// A vertex during clipping.
#[derive(Clone, Copy, Debug, Default)]
struct ClipVertex {
    p: [f32; 3],
    n: [f32; 3],
}

/// Largest polygon Sutherland-Hodgman can make of a triangle and five planes.
const MAX_CLIPPED: usize = 8;

impl TriangleSet {
    /// Sets up every visible triangle of `instances` (in order) for `view`. `accept` filters
    /// instances (shadow maps skip non-casters); `shading` also records shading data.
    pub fn build(
        &mut self,
        view: &View,
        instances: &[Instance],
        accept: impl Fn(&Instance) -> bool,
        cull: Cull,
        shading: bool,
    ) {
        self.tris.clear();
        self.instance.clear();
        self.shading.clear();
        for (index, inst) in instances.iter().enumerate() {
            if !accept(inst) || inst.mesh.triangles.is_empty() {
                continue;
            }
            let camera_from_mesh =
                Affine::of_pose(&(view.camera_from_world * inst.world_from_mesh));
            let (centre, radius) = inst.mesh.bounding_sphere();
            let centre = camera_from_mesh.point(centre);
            if !view.sphere_visible(centre, radius) {
                continue;
            }
            let needs_clip = !view.sphere_inside_clip(centre, radius);
            self.add_mesh(
                view,
                &inst.mesh,
                &camera_from_mesh,
                index as u32,
                cull,
                shading,
                needs_clip,
            );
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &mut self,
        view: &View,
        mesh: &RenderMesh,
        camera_from_mesh: &Affine,
        instance: u32,
        cull: Cull,
        shading: bool,
        needs_clip: bool,
    ) {
        let s = &mut self.scratch;
        s.camera.clear();
        s.camera
            .extend(mesh.positions.iter().map(|&p| camera_from_mesh.point(p)));
        s.normals.clear();
        if shading {
            s.normals
                .extend(mesh.normals.iter().map(|&n| camera_from_mesh.vector(n)));
        }
        s.outcode.clear();
        if needs_clip {
            s.outcode.extend(s.camera.iter().map(|&p| view.outcode(p)));
        }
        s.projected.clear();
        s.projected
            .extend(s.camera.iter().enumerate().map(|(i, &p)| {
                if needs_clip && s.outcode[i] != 0 {
                    Projected::default()
                } else {
                    project(view, p)
                }
            }));
        let mut emitter = Emitter {
            view,
            cull,
            instance,
            tris: &mut self.tris,
            instances: &mut self.instance,
            shading: shading.then_some(&mut self.shading),
        };
        let s = &self.scratch;
        let normal_of = |i: usize| {
            if shading { s.normals[i] } else { [0.0; 3] }
        };
        for t in &mesh.triangles {
            let [i0, i1, i2] = t.map(|i| i as usize);
            if needs_clip {
                let codes = [s.outcode[i0], s.outcode[i1], s.outcode[i2]];
                if codes[0] & codes[1] & codes[2] != 0 {
                    continue;
                }
                if codes[0] | codes[1] | codes[2] != 0 {
                    let corners = [i0, i1, i2].map(|i| ClipVertex {
                        p: s.camera[i],
                        n: normal_of(i),
                    });
                    emitter.clipped(&corners);
                    continue;
                }
            }
            emitter.emit(
                [s.projected[i0], s.projected[i1], s.projected[i2]],
                [normal_of(i0), normal_of(i1), normal_of(i2)],
            );
        }
    }
}

fn project(view: &View, p: [f32; 3]) -> Projected {
    let [sx, sy] = view.project(p);
    Projected {
        x: (sx * SUBPIXEL as f32).round() as i64,
        y: (sy * SUBPIXEL as f32).round() as i64,
        key: view.key_of(p[2]),
        persp: view.perspective_weight(p[2]),
    }
}

struct Emitter<'a> {
    view: &'a View,
    cull: Cull,
    instance: u32,
    tris: &'a mut Vec<ScreenTri>,
    instances: &'a mut Vec<u32>,
    shading: Option<&'a mut Vec<TriShading>>,
}

impl Emitter<'_> {
    /// Clips a triangle against every clip plane and emits the fan of the remaining polygon.
    fn clipped(&mut self, corners: &[ClipVertex; 3]) {
        let mut poly = [ClipVertex::default(); MAX_CLIPPED];
        let mut next = [ClipVertex::default(); MAX_CLIPPED];
        poly[..3].copy_from_slice(corners);
        let mut len = 3;
        for plane in &self.view.clip_planes {
            let mut out = 0;
            for i in 0..len {
                let (a, b) = (poly[i], poly[(i + 1) % len]);
                let (da, db) = (plane_distance(plane, a.p), plane_distance(plane, b.p));
                if da >= 0.0 && out < MAX_CLIPPED {
                    next[out] = a;
                    out += 1;
                }
                if (da >= 0.0) != (db >= 0.0) && out < MAX_CLIPPED {
                    let t = da / (da - db);
                    next[out] = ClipVertex {
                        p: lerp(a.p, b.p, t),
                        n: lerp(a.n, b.n, t),
                    };
                    out += 1;
                }
            }
            std::mem::swap(&mut poly, &mut next);
            len = out;
            if len < 3 {
                return;
            }
        }
        let projected: [Projected; MAX_CLIPPED] = std::array::from_fn(|i| {
            if i < len {
                // Clipping leaves z >= NEAR_M up to rounding; keep it strictly positive.
                let mut p = poly[i].p;
                p[2] = p[2].max(super::view::NEAR_M * 0.5);
                project(self.view, p)
            } else {
                Projected::default()
            }
        });
        for k in 1..len - 1 {
            self.emit(
                [projected[0], projected[k], projected[k + 1]],
                [poly[0].n, poly[k].n, poly[k + 1].n],
            );
        }
    }

    /// Culls, orients and records one projected triangle.
    fn emit(&mut self, mut v: [Projected; 3], mut n: [[f32; 3]; 3]) {
        let area2 = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[1].y - v[0].y) * (v[2].x - v[0].x);
        // With image y pointing down, a face turned towards the camera has negative area.
        let front = area2 < 0;
        let keep = match self.cull {
            Cull::Back => front,
            Cull::Front => !front,
            Cull::None => true,
        };
        if !keep || area2 == 0 {
            return;
        }
        if area2 < 0 {
            v.swap(1, 2);
            n.swap(1, 2);
        }
        let area2 = area2.abs();
        let (w, h) = (self.view.width as i64, self.view.height as i64);
        let min_x = ceil_div(v.iter().map(|p| p.x).min().unwrap_or(0), SUBPIXEL).max(0);
        let max_x = v
            .iter()
            .map(|p| p.x)
            .max()
            .unwrap_or(0)
            .div_euclid(SUBPIXEL)
            .min(w - 1);
        let min_y = ceil_div(v.iter().map(|p| p.y).min().unwrap_or(0), SUBPIXEL).max(0);
        let max_y = v
            .iter()
            .map(|p| p.y)
            .max()
            .unwrap_or(0)
            .div_euclid(SUBPIXEL)
            .min(h - 1);
        if min_x > max_x || min_y > max_y {
            return;
        }
        let mut tri = ScreenTri {
            a: [0; 3],
            b: [0; 3],
            c: [0; 3],
            min_x: min_x as i32,
            max_x: max_x as i32,
            min_y: min_y as i32,
            max_y: max_y as i32,
            key0: 0.0,
            dkdx: 0.0,
            dkdy: 0.0,
            key_lo: v.iter().map(|p| p.key).fold(f32::INFINITY, f32::min),
            key_hi: v.iter().map(|p| p.key).fold(EMPTY_KEY, f32::max),
        };
        for k in 0..3 {
            let (p, q) = (v[k], v[(k + 1) % 3]);
            let (dx, dy) = (q.x - p.x, q.y - p.y);
            let top_left = dy < 0 || (dy == 0 && dx > 0);
            tri.a[k] = -dy;
            tri.b[k] = dx;
            tri.c[k] = dy * p.x - dx * p.y - i64::from(!top_left);
        }
        // Depth-key plane through the snapped vertices.
        let sub = SUBPIXEL as f64;
        let (x0, y0) = (v[0].x as f64 / sub, v[0].y as f64 / sub);
        let (dx1, dy1) = (v[1].x as f64 / sub - x0, v[1].y as f64 / sub - y0);
        let (dx2, dy2) = (v[2].x as f64 / sub - x0, v[2].y as f64 / sub - y0);
        let det = area2 as f64 / (sub * sub);
        let (dk1, dk2) = (
            f64::from(v[1].key) - f64::from(v[0].key),
            f64::from(v[2].key) - f64::from(v[0].key),
        );
        let dkdx = (dk1 * dy2 - dk2 * dy1) / det;
        let dkdy = (dx1 * dk2 - dx2 * dk1) / det;
        tri.dkdx = dkdx as f32;
        tri.dkdy = dkdy as f32;
        tri.key0 =
            (f64::from(v[0].key) + dkdx * (min_x as f64 - x0) + dkdy * (min_y as f64 - y0)) as f32;
        self.tris.push(tri);
        self.instances.push(self.instance);
        if let Some(shading) = self.shading.as_deref_mut() {
            // Barycentric gradients of vertices 1 and 2 (vertex 0 gets 1 - l1 - l2).
            if n[0] == n[1] && n[1] == n[2] {
                shading.push(TriShading {
                    origin: [x0 as f32, y0 as f32],
                    normal0: n[0],
                    ddx: [0.0; 3],
                    ddy: [0.0; 3],
                    flat: true,
                });
                return;
            }
            let inv = 1.0 / det;
            let grad1 = [dy2 * inv, -dx2 * inv];
            let grad2 = [-dy1 * inv, dx1 * inv];
            let q: [[f64; 3]; 3] =
                std::array::from_fn(|i| n[i].map(|c| f64::from(c) * f64::from(v[i].persp)));
            let (mut normal0, mut ddx, mut ddy) = ([0.0f32; 3], [0.0f32; 3], [0.0f32; 3]);
            for k in 0..3 {
                normal0[k] = q[0][k] as f32;
                ddx[k] = ((q[1][k] - q[0][k]) * grad1[0] + (q[2][k] - q[0][k]) * grad2[0]) as f32;
                ddy[k] = ((q[1][k] - q[0][k]) * grad1[1] + (q[2][k] - q[0][k]) * grad2[1]) as f32;
            }
            shading.push(TriShading {
                origin: [x0 as f32, y0 as f32],
                normal0,
                ddx,
                ddy,
                flat: false,
            });
        }
    }
}

fn lerp(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    std::array::from_fn(|k| a[k] + (b[k] - a[k]) * t)
}

fn ceil_div(a: i64, b: i64) -> i64 {
    -((-a).div_euclid(b))
}
