//! The model's own view of itself: the hand at the current estimate rendered (z-buffered,
//! depth and link labels, with artrack's renderer) into the tracker's own buffers, and the
//! samples the cues use, each fixed to the link that produced it:
//!
//! * **contour samples** (eq. 1's model side): body pixels on the projected occluding contour
//!   (a 4-neighbour is background or a farther surface of another link), one every
//!   `stride` contour pixels per link, with the outward image normal;
//! * **interior samples** (eq. 2 and eq. 9): body pixels at least `band` pixels inside their
//!   segment in each axis direction (so away from silhouettes and internal occlusion edges),
//!   on a `stride` grid, with the surface normal of the model shape (the gradient of the
//!   shape's signed distance, [`kinematics::ShapeKind::signed_distance`]).
//!
//! Only the tracker's model is rendered: never the sequence's label or normal buffers (the
//! observation does not carry them). Occluded links get no samples, so no forces; they move
//! with their parents (seed 001, sec. 3.1).

use kinematics::{Camera, Model, Poses, Shape};
use nalgebra::{Point3, Vector2, Vector3};
use render::{
    BodyMeshes, Instance, LINK_LABEL_BASE, OBJECT_LABEL_BASE, Renderer, ShadowCaster, Tessellation,
};
use vision::{DepthImage, LabelImage};

/// A point on the model's occluding contour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContourSample {
    /// Link index.
    pub link: usize,
    /// The surface point, link frame.
    pub point_in_link: Point3<f64>,
    /// Outward unit normal of the contour in the image.
    pub normal_px: Vector2<f64>,
    /// Whether the model's own projection shows another (farther) link beyond this contour
    /// pixel rather than background: an occlusion edge between two links, where the image
    /// may have no edge at all (finger against finger of the same shade).
    pub against_link: bool,
}

/// A visible point inside a projected segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InteriorSample {
    /// Link index.
    pub link: usize,
    /// The surface point, link frame.
    pub point_in_link: Point3<f64>,
    /// Unit outward surface normal, link frame.
    pub normal_in_link: Vector3<f64>,
    /// Pixel where it was seen (x, y).
    pub pixel: [f64; 2],
    /// Monitor region (link, palm split into four quadrants).
    pub region: usize,
}

/// Samples of one rendered estimate.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelView {
    /// Contour samples.
    pub contour: Vec<ContourSample>,
    /// Interior samples.
    pub interior: Vec<InteriorSample>,
    /// Pixel bounds of the body (x0, y0, x1, y1), inclusive; `None` when it is not in view.
    pub bounds: Option<[usize; 4]>,
}

/// Renders the model and extracts samples; keep one per tracker (buffers are reused).
pub struct SegmentRenderer {
    body: BodyMeshes,
    renderer: Renderer,
    instances: Vec<Instance>,
    shadows: ShadowCaster,
}

/// Side (texels) of the model's shadow map: the renderer's default, so that a map framing the
/// hand alone has the scene renderer's texel size when it frames the hand alone too.
pub const SHADOW_MAP_TEXELS: usize = render::raster::DEFAULT_SHADOW_MAP_SIZE;

/// How samples are taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// Contour stride (contour pixels).
    pub contour_stride: usize,
    /// Interior grid step (px).
    pub interior_stride: usize,
    /// Interior band (px).
    pub band_px: usize,
    /// Interior samples kept per link at most (0: none, the interior is not scanned).
    pub max_interior_per_link: usize,
}

impl Sampling {
    /// The sampling the tracker runs with `params`.
    pub fn of(params: &crate::Params) -> Self {
        Self {
            contour_stride: params.edges.stride_px,
            interior_stride: params.flow.stride_px,
            band_px: params.flow.band_px,
            max_interior_per_link: params.flow.max_samples_per_link,
        }
    }
}

/// Depth step (m) above which a neighbour of another link counts as behind.
pub const OCCLUSION_STEP_M: f32 = 0.004;

impl SegmentRenderer {
    /// Tessellates the model once.
    pub fn new(model: &Model) -> Self {
        Self {
            body: BodyMeshes::new(model, &Tessellation::default()),
            renderer: Renderer::new(1, 1),
            instances: Vec::new(),
            shadows: ShadowCaster::new(SHADOW_MAP_TEXELS),
        }
    }

    /// Renders the shadow map of `model` at `poses` under a directional light travelling along
    /// `travel_world`; [`Self::light_visibility`] then answers for it. Returns whether the
    /// model casts anything.
    pub fn cast_shadows(
        &mut self,
        model: &Model,
        poses: &Poses,
        travel_world: &Vector3<f64>,
    ) -> bool {
        self.instances.clear();
        self.body.instances(model, poses, &mut self.instances);
        self.shadows.update(travel_world, &self.instances)
    }

    /// Fraction of the light of the last [`Self::cast_shadows`] that reaches world point `p`
    /// past the model (1 before any map).
    pub fn light_visibility(&self, p: &Point3<f64>) -> f64 {
        self.shadows.visibility(p)
    }

    /// Renders `model` at `poses` in `camera` and samples it.
    pub fn view(
        &mut self,
        model: &Model,
        poses: &Poses,
        camera: &Camera,
        sampling: &Sampling,
    ) -> ModelView {
        self.instances.clear();
        self.body.instances(model, poses, &mut self.instances);
        // only the window that holds the model's triangles: the same pixels as a whole-image
        // render there, background around it (`render::Renderer::render_depth_labels_cropped`)
        let (origin, _, _) = self
            .renderer
            .render_depth_labels_cropped(camera, &self.instances);
        let frame = self.renderer.frame();
        let (depth, labels) = (&frame.depth, &frame.labels);
        let mut view = ModelView {
            // every drawn pixel is a link's: the bounds come from the rasteriser, no scan
            bounds: self.renderer.drawn_bounds(),
            ..ModelView::default()
        };
        let Some(bounds) = view.bounds else {
            return view;
        };
        let grid = Grid {
            depth,
            labels,
            origin,
            camera,
            poses,
        };
        view.contour = contour_samples(&grid, bounds, sampling.contour_stride.max(1));
        view.interior = interior_samples(model, &grid, bounds, sampling);
        view
    }
}

/// The rendered buffers (a window of the image whose top-left pixel is `origin`) and what
/// turns a pixel into a link-frame point. Pixels are image pixels; outside the window is
/// background.
struct Grid<'a> {
    depth: &'a DepthImage,
    labels: &'a LabelImage,
    origin: [usize; 2],
    camera: &'a Camera,
    poses: &'a Poses,
}

impl Grid<'_> {
    /// Image pixel (x, y) in the buffers' coordinates.
    fn in_window(&self, x: i64, y: i64) -> (i64, i64) {
        (x - self.origin[0] as i64, y - self.origin[1] as i64)
    }

    fn link_at(&self, x: i64, y: i64) -> Option<usize> {
        let (x, y) = self.in_window(x, y);
        let label = *self.labels.get(x, y)?;
        is_link_label(label).then(|| usize::from(label - LINK_LABEL_BASE))
    }

    fn depth_at(&self, x: i64, y: i64) -> Option<f32> {
        let (x, y) = self.in_window(x, y);
        self.depth.get(x, y).copied()
    }

    fn point_in_link(&self, link: usize, x: usize, y: usize) -> Point3<f64> {
        let z = f64::from(self.depth_at(x as i64, y as i64).unwrap_or(f32::NAN));
        let in_camera = self.camera.backproject(x as f64, y as f64, z);
        let world = self.camera.world_from_camera() * in_camera;
        self.poses
            .world_from_link(kinematics::LinkId(link))
            .inverse()
            * world
    }

    /// Whether the neighbour at (nx, ny) is outside the segment of `link` at (x, y) for the
    /// contour: background, or another link farther away.
    fn outside(&self, link: usize, x: usize, y: usize, nx: i64, ny: i64) -> bool {
        match self.link_at(nx, ny) {
            None => true,
            Some(other) if other == link => false,
            Some(_) => {
                let here = self.depth_at(x as i64, y as i64).unwrap_or(f32::INFINITY);
                let there = self.depth_at(nx, ny).unwrap_or(f32::INFINITY);
                there > here + OCCLUSION_STEP_M
            }
        }
    }
}

fn is_link_label(label: u16) -> bool {
    (LINK_LABEL_BASE..OBJECT_LABEL_BASE).contains(&label)
}

const NEIGHBOURS_4: [(i64, i64); 4] = [(1, 0), (-1, 0), (0, 1), (0, -1)];

fn contour_samples(grid: &Grid, bounds: [usize; 4], stride: usize) -> Vec<ContourSample> {
    let mut out = Vec::new();
    let mut count_per_link: Vec<usize> = Vec::new();
    // the rows are read in the buffers' window (wx, wy); the samples keep image pixels
    let (w, h) = grid.labels.size();
    let [ox, oy] = grid.origin;
    for y in bounds[1]..=bounds[3] {
        let wy = y - oy;
        let row = grid.labels.row(wy);
        let up = grid.labels.row(wy.saturating_sub(1));
        let down = grid.labels.row((wy + 1).min(h - 1));
        for x in bounds[0]..=bounds[2] {
            let wx = x - ox;
            let label = row[wx];
            if !is_link_label(label) {
                continue;
            }
            // most body pixels have their own link on all four sides: no contour, no lookups
            let inner = wx > 0
                && wx + 1 < w
                && wy > 0
                && wy + 1 < h
                && row[wx - 1] == label
                && row[wx + 1] == label
                && up[wx] == label
                && down[wx] == label;
            if inner {
                continue;
            }
            let link = usize::from(label - LINK_LABEL_BASE);
            let mut normal = Vector2::zeros();
            let mut against_link = false;
            for (dx, dy) in NEIGHBOURS_4 {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                if grid.outside(link, x, y, nx, ny) {
                    normal += Vector2::new(dx as f64, dy as f64);
                    against_link |= grid.link_at(nx, ny).is_some();
                }
            }
            if normal == Vector2::zeros() {
                continue;
            }
            if count_per_link.len() <= link {
                count_per_link.resize(link + 1, 0);
            }
            count_per_link[link] += 1;
            if !count_per_link[link].is_multiple_of(stride) {
                continue;
            }
            out.push(ContourSample {
                link,
                point_in_link: grid.point_in_link(link, x, y),
                normal_px: normal.normalize(),
                against_link,
            });
        }
    }
    out
}

fn interior_samples(
    model: &Model,
    grid: &Grid,
    bounds: [usize; 4],
    sampling: &Sampling,
) -> Vec<InteriorSample> {
    if sampling.max_interior_per_link == 0 {
        return Vec::new();
    }
    let step = sampling.interior_stride.max(1);
    let band = sampling.band_px as i64;
    // Pixels first, thinned per link; the link-frame point and the surface normal (the
    // costly part: several signed distances each) only for the pixels kept. A pixel whose
    // normal is undefined (no gradient of the signed distance: never seen on a rendered
    // surface) is dropped after thinning, where the first version dropped it before.
    let mut per_link: Vec<Vec<[usize; 2]>> = vec![Vec::new(); model.links().len()];
    let y0 = bounds[1].div_ceil(step) * step;
    let x0 = bounds[0].div_ceil(step) * step;
    for y in (y0..=bounds[3]).step_by(step) {
        for x in (x0..=bounds[2]).step_by(step) {
            let Some(link) = grid.link_at(x as i64, y as i64) else {
                continue;
            };
            let inside = NEIGHBOURS_4.iter().all(|(dx, dy)| {
                (1..=band).all(|r| grid.link_at(x as i64 + dx * r, y as i64 + dy * r) == Some(link))
            });
            if inside && let Some(pixels) = per_link.get_mut(link) {
                pixels.push([x, y]);
            }
        }
    }
    per_link
        .into_iter()
        .enumerate()
        .flat_map(|(link, pixels)| {
            thin(pixels, sampling.max_interior_per_link)
                .into_iter()
                .filter_map(move |[x, y]| interior_sample(model, grid, link, x, y))
        })
        .collect()
}

/// The interior sample of `link` seen at pixel (x, y); `None` where the shape's normal is
/// undefined.
fn interior_sample(
    model: &Model,
    grid: &Grid,
    link: usize,
    x: usize,
    y: usize,
) -> Option<InteriorSample> {
    let point_in_link = grid.point_in_link(link, x, y);
    let normal_in_link = surface_normal(&model.links().get(link)?.visuals, &point_in_link)?;
    Some(InteriorSample {
        link,
        point_in_link,
        normal_in_link,
        pixel: [x as f64, y as f64],
        region: region_of(link, &point_in_link),
    })
}

/// At most `max` of `samples`, evenly spread over their order.
fn thin<T: Copy>(samples: Vec<T>, max: usize) -> Vec<T> {
    if samples.len() <= max {
        return samples;
    }
    let n = samples.len();
    (0..max).map(|i| samples[i * n / max]).collect()
}

/// Monitor region: one per link, the palm (the root, link 0) in four quadrants of its frame.
pub fn region_of(link: usize, point_in_link: &Point3<f64>) -> usize {
    if link == 0 {
        usize::from(point_in_link.x > 0.0) + 2 * usize::from(point_in_link.y > 0.0)
    } else {
        link + 3
    }
}

/// The outward normal (link frame) of the visual shape nearest to `p`: the central-difference
/// gradient of its signed distance.
fn surface_normal(visuals: &[Shape], p: &Point3<f64>) -> Option<Vector3<f64>> {
    let (shape, local) = visuals
        .iter()
        .map(|s| (s, s.link_from_shape.inverse() * p))
        .min_by(|a, b| {
            let da = a.0.kind.signed_distance(&a.1).abs();
            let db = b.0.kind.signed_distance(&b.1).abs();
            da.total_cmp(&db)
        })?;
    let h = 1e-4;
    let d = |v: Vector3<f64>| {
        shape.kind.signed_distance(&(local + v * h)) - shape.kind.signed_distance(&(local - v * h))
    };
    let g = Vector3::new(d(Vector3::x()), d(Vector3::y()), d(Vector3::z()));
    let n = shape.link_from_shape.rotation * g;
    (n.norm() > 1e-9).then(|| n.normalize())
}
