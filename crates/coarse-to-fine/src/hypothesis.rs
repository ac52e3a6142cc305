//! Rendering the estimated state (the hypothesis) with artrack's renderer, only where needed.
//!
//! The body is rendered alone (the tracker knows no scene objects) into depth and labels (the
//! renderer's fast path without shading; [`crate::edges`] says why normals are not needed).
//! Two savings, both exact in geometry:
//!
//! * **Region of interest**: only the image rectangle covered by the projected corners of the
//!   visual shapes' bounding boxes (plus a margin) is rendered, through a camera whose principal
//!   point is shifted into the rectangle: its pixels are exactly the full camera's pixels.
//! * **Scale**: with `scale` s > 1 the region is rendered at 1/s resolution (focal lengths
//!   divided by s): region pixel (x', y') is centred on full-resolution pixel
//!   `(x0 + s x' + (s - 1) / 2, y0 + s y' + (s - 1) / 2)`. Model edges then come every s
//!   pixels along the contour; each still carries its exact 3-D surface point.

use kinematics::{Camera, Intrinsics, Model, Pose, Poses, Projection};
use nalgebra::Point3;
use render::{BodyMeshes, Instance, Renderer, Tessellation};
use vision::{DepthImage, LabelImage, Rect};

/// Depth below which a bounding box corner counts as touching the camera (m): the whole image
/// is then rendered.
const NEAR_M: f64 = 0.05;

/// The rendered region and the camera that renders it.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// The full-resolution pixel rectangle.
    pub rect: Rect,
    /// Downscale factor (1 = full resolution).
    pub scale: usize,
    /// The camera of the region (same pose as the full camera).
    pub camera: Camera,
}

impl Region {
    /// The full-resolution pixel centre of region pixel (x, y).
    #[inline]
    pub fn full_pixel(&self, x: usize, y: usize) -> [f64; 2] {
        let s = self.scale as f64;
        let half = (s - 1.0) / 2.0;
        [
            self.rect.x as f64 + s * x as f64 + half,
            self.rect.y as f64 + s * y as f64 + half,
        ]
    }
}

/// The corners of a visual shape's bounding box, in its link's frame.
#[derive(Clone, Debug, PartialEq)]
struct ShapeBox {
    link: usize,
    corners_in_link: [Point3<f64>; 8],
}

impl ShapeBox {
    /// The box of `mesh` (axis-aligned in the mesh frame) placed on its link.
    fn of(link: usize, mesh: &render::RenderMesh, link_from_mesh: &Pose) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in &mesh.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(f64::from(p[k]));
                hi[k] = hi[k].max(f64::from(p[k]));
            }
        }
        if !lo[0].is_finite() {
            (lo, hi) = ([0.0; 3], [0.0; 3]);
        }
        let corners_in_link = std::array::from_fn(|i| {
            let pick = |k: usize| if i >> k & 1 == 0 { lo[k] } else { hi[k] };
            link_from_mesh * Point3::new(pick(0), pick(1), pick(2))
        });
        Self {
            link,
            corners_in_link,
        }
    }
}

/// Renders hypotheses of one model; keep one per camera (it reuses its buffers).
pub struct HypothesisRenderer {
    body: BodyMeshes,
    boxes: Vec<ShapeBox>,
    renderer: Renderer,
    instances: Vec<Instance>,
}

impl HypothesisRenderer {
    /// Tessellates `model`'s visual shapes once (the renderer's default quality, the same the
    /// scenes are rendered with).
    pub fn new(model: &Model) -> Self {
        let body = BodyMeshes::new(model, &Tessellation::default());
        let boxes = body
            .shapes()
            .iter()
            .map(|s| ShapeBox::of(s.link, &s.mesh, &s.link_from_mesh))
            .collect();
        Self {
            body,
            boxes,
            renderer: Renderer::new(1, 1),
            instances: Vec::new(),
        }
    }

    /// The full-resolution rectangle that the body at `poses` can cover in `camera`: the
    /// projected corners of every visual shape's bounding box (their convex hull contains the
    /// shape's projection), grown by `margin_px` and clipped to the image; the whole image when
    /// a box reaches behind the camera's near plane; `None` when nothing is in view.
    pub fn bounds(&self, camera: &Camera, poses: &Poses, margin_px: usize) -> Option<Rect> {
        let k = camera.intrinsics();
        let (w, h) = (f64::from(k.width), f64::from(k.height));
        let full = Rect::new(0, 0, k.width as usize, k.height as usize);
        if camera.projection() == Projection::Orthographic {
            return Some(full);
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for b in &self.boxes {
            let Some(world_from_link) = poses.all().get(b.link) else {
                continue;
            };
            let corners = b
                .corners_in_link
                .map(|c| camera.point_in_camera(&(world_from_link * c)));
            if corners.iter().all(|c| c.z <= NEAR_M) {
                continue; // entirely behind the camera
            }
            if corners.iter().any(|c| c.z <= NEAR_M) {
                return Some(full);
            }
            for c in corners {
                let (u, v) = (k.fx * c.x / c.z + k.cx, k.fy * c.y / c.z + k.cy);
                lo = [lo[0].min(u), lo[1].min(v)];
                hi = [hi[0].max(u), hi[1].max(v)];
            }
        }
        let m = margin_px as f64;
        let x0 = (lo[0] - m).floor().max(0.0);
        let y0 = (lo[1] - m).floor().max(0.0);
        let x1 = (hi[0] + m).ceil().min(w - 1.0);
        let y1 = (hi[1] + m).ceil().min(h - 1.0);
        (x1 >= x0 && y1 >= y0 && x0.is_finite() && y0.is_finite()).then(|| {
            Rect::new(
                x0 as usize,
                y0 as usize,
                (x1 - x0) as usize + 1,
                (y1 - y0) as usize + 1,
            )
        })
    }

    /// The region camera for full-resolution rectangle `rect` at `scale`.
    pub fn region(camera: &Camera, rect: Rect, scale: usize) -> Option<Region> {
        let s = scale.max(1);
        let k = camera.intrinsics();
        let sf = s as f64;
        let half = (sf - 1.0) / 2.0;
        let intrinsics = Intrinsics {
            fx: k.fx / sf,
            fy: k.fy / sf,
            cx: (k.cx - rect.x as f64 - half) / sf,
            cy: (k.cy - rect.y as f64 - half) / sf,
            width: u32::try_from(rect.width.div_ceil(s)).ok()?,
            height: u32::try_from(rect.height.div_ceil(s)).ok()?,
        };
        let world_from_camera: Pose = *camera.world_from_camera();
        let camera = Camera::new(
            camera.name(),
            intrinsics,
            camera.projection(),
            world_from_camera,
        )
        .ok()?;
        Some(Region {
            rect,
            scale: s,
            camera,
        })
    }

    /// Renders z-depth and labels of the body at `poses` over `region`.
    pub fn render(
        &mut self,
        model: &Model,
        poses: &Poses,
        region: &Region,
    ) -> (&DepthImage, &LabelImage) {
        self.instances.clear();
        self.body.instances(model, poses, &mut self.instances);
        self.renderer
            .render_depth_labels(&region.camera, &self.instances)
    }
}
