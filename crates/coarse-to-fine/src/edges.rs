//! Edge correspondences (Rauch et al. sec. III-E.2).
//!
//! * [`ObservedEdges`]: Canny edges of the observed colour image (on [`edge_intensity`],
//!   which keeps the edges between saturated and grey surfaces) and their
//!   exact distance transform with nearest-edge indices (`vision::canny`,
//!   `vision::distance`), computed once per frame over the region the body can reach. An
//!   edge pixel's position is refined to sub-pixel precision by a parabola through the
//!   smoothed gradient magnitudes across the edge.
//! * [`ModelEdges`]: the model edge pixels of a hypothesis render. A body pixel is an edge
//!   pixel when one of its 4-neighbours is background (the silhouette); with
//!   `occluding_contours`, also when it is farther by more than `depth_step_m` (a link in
//!   front of another); with `label_edges`, also when the neighbour is another link behind it
//!   (a link boundary). Each
//!   carries its link, its 3-D surface point (back-projected render depth) and an outward 2-D
//!   normal: the normal of the principal axis of the link's edge pixels within
//!   [`NORMAL_RADIUS_PX`] region pixels (a local line fit of the contour); where that fit is
//!   ill-conditioned (corners, specks: about 5 % of the pixels), the Sobel gradient of the
//!   link's mask. The mask gradient also fixes the sign (pointing out of the link).
//!
//!   Why not the rendered surface normals: at a smooth contour the camera-frame normal `n`
//!   gives the image normal exactly as `(n_x / f_x, n_y / f_y)` (the tangent plane contains
//!   the ray), but measured on the reference KUKA scene rendered at the true state (pairs
//!   within 2 px of their observed edge) that formula agreed with the observed Canny normals
//!   to a median of 7 degrees (90th percentile 35), the line fit to 2.5 degrees (90th
//!   percentile 13), with or without the rendered normal as the fallback; and rendering
//!   normals makes the hypothesis render about 40 % slower. So the hypothesis is rendered as
//!   depth and labels only.
//! * [`EdgeAssociation`]: each model edge pixel is paired with the nearest observed edge pixel
//!   if their normals agree within `edge_normal_tolerance_deg` as undirected lines (edge
//!   polarity depends on the background). The pair becomes a P2L task whose line of sight
//!   starts at the camera (depth readings at silhouettes mix foreground and background) and
//!   passes through the observed sub-pixel edge moved inwards by the model pixel's distance
//!   to its own contour (half a model pixel, `scale / 2` full pixels, along the outward
//!   normal): model point and line then refer to the same place, so a perfect hypothesis has
//!   no systematic pull. The pair is rejected when `|d_v| > edge_reject_m`.

use crate::hypothesis::Region;
use kinematics::{Camera, Pose, Poses};
use nalgebra::Point3;
use render::{LINK_LABEL_BASE, OBJECT_LABEL_BASE};
use vision::canny::{Canny, CannyParams, EdgeMap};
use vision::distance::DistanceTransform;
use vision::{DepthImage, GrayF32, LabelImage, Rect, Rgb8};

/// Radius (region pixels) of the neighbourhood whose edge pixels fit the local contour line.
pub const NORMAL_RADIUS_PX: i64 = 3;

/// The line fit is used when it has this many pixels and its principal variance is at least
/// this many times the other.
const FIT_MIN_PIXELS: usize = 4;
const FIT_MIN_ANISOTROPY: f64 = 4.0;

/// The scalar image Canny runs on: `max(luma, chroma)` of the 8-bit sRGB colour, both in
/// [0, 1] (luma: Rec. 601 on the encoded values, as `vision::convert::gray_of`; chroma: the
/// largest minus the smallest channel). Grey levels alone lose the edges between saturated
/// and grey surfaces of similar brightness: the LWR4's orange links against a grey wall have
/// nearly the luma of the wall (in the KUKA scenarios Canny on luma found almost none of the
/// arm's silhouette), while their chroma differs by about 0.8. Where chroma is low the image
/// is the grey image, so grey-on-grey edges are kept as they are.
pub fn edge_intensity(rgb: [u8; 3]) -> f32 {
    let luma = vision::convert::gray_of(rgb);
    let max = rgb.iter().copied().max().unwrap_or(0);
    let min = rgb.iter().copied().min().unwrap_or(0);
    let chroma = f32::from(max - min) / 255.0;
    luma.max(chroma)
}

/// An observed edge pixel, refined.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObservedEdge {
    /// Sub-pixel position (full image x, y).
    pub position: [f64; 2],
    /// Edge normal (radians, from dark to bright).
    pub normal_rad: f32,
}

/// Canny edges and their distance transform over a rectangle of the observed image.
pub struct ObservedEdges {
    canny: Canny,
    edges: EdgeMap,
    distance: DistanceTransform,
    crop: GrayF32,
    rect: Rect,
}

impl ObservedEdges {
    /// An empty set of edges.
    pub fn new(params: CannyParams) -> Self {
        Self {
            canny: Canny::new(params),
            edges: EdgeMap::new(),
            distance: DistanceTransform::new(),
            crop: GrayF32::new(0, 0, 0.0),
            rect: Rect::new(0, 0, 0, 0),
        }
    }

    /// Detects edges of the colour image `colour` inside `rect` (clipped to the image), on its
    /// [`edge_intensity`].
    pub fn detect(&mut self, colour: &Rgb8, rect: Rect) {
        let rect = rect.clipped(colour.width(), colour.height());
        self.rect = rect;
        self.crop.reset(rect.width, rect.height, 0.0);
        for y in 0..rect.height {
            let source = &colour.row(rect.y + y)[rect.x..rect.x + rect.width];
            for (out, &rgb) in self.crop.row_mut(y).iter_mut().zip(source) {
                *out = edge_intensity(rgb);
            }
        }
        self.canny.detect_into(&self.crop, &mut self.edges);
        self.distance.compute_into(self.edges.mask());
    }

    /// Number of edge pixels.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether no edge was found.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// The rectangle the edges were detected in.
    pub fn rect(&self) -> Rect {
        self.rect
    }

    /// The nearest observed edge of full-image pixel (x, y), refined to sub-pixel position;
    /// `None` outside the rectangle or without edges.
    pub fn nearest(&self, x: i64, y: i64) -> Option<ObservedEdge> {
        self.nearest_if(x, y, |_| true)
    }

    /// [`ObservedEdges::nearest`], refined only if `accept(normal)` holds (`None` otherwise).
    pub fn nearest_if(&self, x: i64, y: i64, accept: impl Fn(f32) -> bool) -> Option<ObservedEdge> {
        let (cx, cy) = (x - self.rect.x as i64, y - self.rect.y as i64);
        if cx < 0 || cy < 0 || cx >= self.rect.width as i64 || cy >= self.rect.height as i64 {
            return None;
        }
        let (ex, ey) = self.distance.nearest_at(cx as usize, cy as usize)?;
        let normal_rad = self.edges.normal_at(ex, ey).filter(|n| accept(*n))?;
        let [sx, sy] = self.subpixel(ex, ey, normal_rad);
        Some(ObservedEdge {
            position: [sx + self.rect.x as f64, sy + self.rect.y as f64],
            normal_rad,
        })
    }

    /// The edge position of crop pixel (x, y): the vertex of the parabola through the
    /// gradient magnitudes at the pixel and its two neighbours along the normal quantised to
    /// 45 degrees (as Canny's suppression uses), at most half a step away.
    fn subpixel(&self, x: usize, y: usize, normal_rad: f32) -> [f64; 2] {
        let sector = (normal_rad / std::f32::consts::FRAC_PI_4).round() as i64;
        let (dx, dy) = match sector.rem_euclid(4) {
            0 => (1, 0),
            1 => (1, 1),
            2 => (0, 1),
            _ => (-1, 1),
        };
        let g = self.canny.gradients();
        let magnitude = |x: i64, y: i64| {
            let inside = x >= 0 && y >= 0 && (x as usize) < g.size().0 && (y as usize) < g.size().1;
            inside.then(|| f64::from(g.magnitude_at(x as usize, y as usize)))
        };
        let (xi, yi) = (x as i64, y as i64);
        let centre = [x as f64, y as f64];
        let (Some(m0), Some(minus), Some(plus)) = (
            magnitude(xi, yi),
            magnitude(xi - dx, yi - dy),
            magnitude(xi + dx, yi + dy),
        ) else {
            return centre;
        };
        let curvature = minus - 2.0 * m0 + plus;
        if curvature >= 0.0 {
            return centre;
        }
        let offset = (0.5 * (minus - plus) / curvature).clamp(-0.5, 0.5);
        [
            centre[0] + offset * dx as f64,
            centre[1] + offset * dy as f64,
        ]
    }
}

/// One model edge pixel of a hypothesis render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelEdgePixel {
    /// Full-resolution pixel centre (x, y) where it is now (see [`ModelEdges::follow`]).
    pub pixel: [f64; 2],
    /// The surface point, camera frame (m), where it is now.
    pub point_camera: Point3<f64>,
    /// The surface point in its link's frame (m).
    pub point_in_link: Point3<f64>,
    /// The pixel it was rendered at.
    pub rendered_pixel: [f64; 2],
    /// The link it belongs to.
    pub link: usize,
    /// Its outward 2-D edge normal, radians (`atan2(n_y, n_x)` in pixel axes).
    pub normal_rad: f32,
    /// Distance from the pixel centre to the contour along the normal (full pixels).
    pub contour_offset_px: f64,
}

/// What makes a model edge pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeExtraction {
    /// Whether occluding contours inside the body (a link in front of another) count, not
    /// only the silhouette against the background.
    pub occluding_contours: bool,
    /// Minimum depth step of an occluding contour (m).
    pub depth_step_m: f64,
    /// Whether link boundaries count.
    pub label_edges: bool,
    /// Keep every `stride`-th edge pixel.
    pub stride: usize,
}

/// The model edge pixels of one render, with reusable buffers.
pub struct ModelEdges {
    /// Whether each region pixel shows a link.
    body: Vec<bool>,
    /// Edge pixels found (region x, y, link), before the stride.
    found: Vec<(usize, usize, usize)>,
    /// 1 + link of every edge pixel, 0 elsewhere, on the region grid padded by
    /// [`NORMAL_RADIUS_PX`] on every side (so the line fit needs no bounds checks).
    edge_link: Vec<u16>,
    /// Width of the padded grid.
    padded_width: usize,
    /// The line fit's neighbourhood: (dx, dy, offset in the padded grid).
    disc: Vec<(i32, i32, isize)>,
    /// The extracted edge pixels.
    pixels: Vec<ModelEdgePixel>,
}

impl Default for ModelEdges {
    fn default() -> Self {
        Self::new()
    }
}

impl ModelEdges {
    /// No edges yet.
    pub fn new() -> Self {
        Self {
            body: Vec::new(),
            found: Vec::new(),
            edge_link: Vec::new(),
            padded_width: 0,
            disc: Vec::new(),
            pixels: Vec::new(),
        }
    }

    /// The edge pixels of the last extraction.
    pub fn pixels(&self) -> &[ModelEdgePixel] {
        &self.pixels
    }

    /// Extracts the model edge pixels of a hypothesis render (`depth`, `labels`) over
    /// `region`, rendered at `poses`.
    pub fn extract(
        &mut self,
        depth: &DepthImage,
        labels: &LabelImage,
        region: &Region,
        poses: &Poses,
        rules: &EdgeExtraction,
    ) {
        self.extract_links(depth, labels, region, poses, rules, |_| true);
    }

    /// [`ModelEdges::extract`] keeping only the edge pixels of links with `wanted(link)`
    /// (the others still occlude and bound the silhouettes, but get no normal, no 3-D point
    /// and no pairing: the tracker skips the links that are not on edges).
    pub fn extract_links(
        &mut self,
        depth: &DepthImage,
        labels: &LabelImage,
        region: &Region,
        poses: &Poses,
        rules: &EdgeExtraction,
        wanted: impl Fn(usize) -> bool,
    ) {
        let camera_to_link: Vec<Pose> = poses
            .all()
            .iter()
            .map(|world_from_link| world_from_link.inverse() * region.camera.world_from_camera())
            .collect();
        self.pixels.clear();
        self.found.clear();
        let (w, h) = depth.size();
        if labels.size() != (w, h) {
            return;
        }
        let (d, l) = (depth.as_slice(), labels.as_slice());
        self.body.clear();
        self.body
            .extend(l.iter().zip(d).map(|(&label, &z)| is_body(label, z)));
        self.prepare_grid(w, h);
        let r = NORMAL_RADIUS_PX as usize;
        let contours_only = !(rules.occluding_contours || rules.label_edges);
        for y in 0..h {
            let row = &self.body[y * w..(y + 1) * w];
            let up = (y > 0).then(|| &self.body[(y - 1) * w..y * w]);
            let down = (y + 1 < h).then(|| &self.body[(y + 1) * w..(y + 2) * w]);
            for x in 0..w {
                // silhouette: a body pixel with a 4-neighbour (inside the region) off the body
                let silhouette = row[x]
                    && ((x > 0 && !row[x - 1])
                        || (x + 1 < w && !row[x + 1])
                        || up.is_some_and(|u| !u[x])
                        || down.is_some_and(|d| !d[x]));
                let edge = silhouette
                    || (!contours_only && row[x] && self.is_inner_edge(d, l, w, h, x, y, rules));
                let i = y * w + x;
                if edge && wanted(usize::from(l[i] - LINK_LABEL_BASE)) {
                    self.found.push((x, y, usize::from(l[i] - LINK_LABEL_BASE)));
                    self.edge_link[(y + r) * self.padded_width + x + r] = l[i];
                }
            }
        }
        let stride = rules.stride.max(1);
        for k in (0..self.found.len()).step_by(stride) {
            let (x, y, link) = self.found[k];
            let point_camera =
                region
                    .camera
                    .backproject(x as f64, y as f64, f64::from(d[y * w + x]));
            let outward = mask_gradient_outward(labels, x, y);
            let normal = match self.fitted_normal(x, y) {
                // point the fitted normal out of the link
                Some([nx, ny]) if nx * outward[0] + ny * outward[1] < 0.0 => [-nx, -ny],
                Some(fitted) => fitted,
                None => unit_or_x(outward),
            };
            let Some(link_from_camera) = camera_to_link.get(link) else {
                continue;
            };
            let pixel = region.full_pixel(x, y);
            self.pixels.push(ModelEdgePixel {
                pixel,
                point_camera,
                point_in_link: link_from_camera * point_camera,
                rendered_pixel: pixel,
                link,
                normal_rad: normal[1].atan2(normal[0]) as f32,
                contour_offset_px: contour_offset_of(normal, region.scale),
            });
        }
    }

    /// Moves every edge pixel rigidly with its link to `poses` (its surface point re-projected
    /// into `camera`), and returns the largest distance (px) of any from where it was
    /// rendered; infinite without edge pixels or when one falls behind the camera. For small
    /// motions this is what a new render would give, up to the contour sliding on the surface.
    pub fn follow(&mut self, camera: &Camera, poses: &Poses) -> f64 {
        if self.pixels.is_empty() {
            return f64::INFINITY;
        }
        let mut moved = 0.0f64;
        for p in &mut self.pixels {
            let Some(world_from_link) = poses.all().get(p.link) else {
                return f64::INFINITY;
            };
            let point_camera = camera.point_in_camera(&(world_from_link * p.point_in_link));
            if point_camera.z <= 1e-3 {
                return f64::INFINITY;
            }
            let pixel = camera.project_camera_point(&point_camera);
            p.point_camera = point_camera;
            p.pixel = [pixel.x, pixel.y];
            moved = moved.max((pixel.x - p.rendered_pixel[0]).hypot(pixel.y - p.rendered_pixel[1]));
        }
        moved
    }

    /// Clears the padded edge grid for a `w` x `h` region and builds the fit's neighbourhood.
    fn prepare_grid(&mut self, w: usize, h: usize) {
        let r = NORMAL_RADIUS_PX;
        self.padded_width = w + 2 * r as usize;
        self.edge_link.clear();
        self.edge_link
            .resize(self.padded_width * (h + 2 * r as usize), 0);
        let width = self.padded_width as isize;
        self.disc.clear();
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy <= r * r {
                    self.disc
                        .push((dx as i32, dy as i32, dy as isize * width + dx as isize));
                }
            }
        }
    }

    /// Whether body pixel (x, y) lies on an occluding contour or a link boundary inside the
    /// body (as `rules` ask); neighbours outside the region do not count.
    #[allow(clippy::too_many_arguments)]
    fn is_inner_edge(
        &self,
        depth: &[f32],
        labels: &[u16],
        w: usize,
        h: usize,
        x: usize,
        y: usize,
        rules: &EdgeExtraction,
    ) -> bool {
        let i = y * w + x;
        let breaks = |n: usize| {
            self.body[n]
                && ((rules.occluding_contours
                    && f64::from(depth[n]) > f64::from(depth[i]) + rules.depth_step_m)
                    || (rules.label_edges && labels[n] != labels[i] && depth[n] > depth[i]))
        };
        (x > 0 && breaks(i - 1))
            || (x + 1 < w && breaks(i + 1))
            || (y > 0 && breaks(i - w))
            || (y + 1 < h && breaks(i + w))
    }

    /// The unit normal (either sign) of the principal axis of the edge pixels of the same
    /// link as (x, y) within [`NORMAL_RADIUS_PX`], when the fit is well conditioned.
    fn fitted_normal(&self, x: usize, y: usize) -> Option<[f64; 2]> {
        let r = NORMAL_RADIUS_PX as usize;
        let centre = (y + r) * self.padded_width + x + r;
        let own = self.edge_link[centre];
        let (mut n, mut sx, mut sy, mut sxx, mut sxy, mut syy) =
            (0i32, 0i32, 0i32, 0i32, 0i32, 0i32);
        for &(dx, dy, offset) in &self.disc {
            if self.edge_link[centre.wrapping_add_signed(offset)] == own {
                n += 1;
                sx += dx;
                sy += dy;
                sxx += dx * dx;
                sxy += dx * dy;
                syy += dy * dy;
            }
        }
        if (n as usize) < FIT_MIN_PIXELS {
            return None;
        }
        let nf = f64::from(n);
        let (mx, my) = (f64::from(sx) / nf, f64::from(sy) / nf);
        let cxx = f64::from(sxx) / nf - mx * mx;
        let cxy = f64::from(sxy) / nf - mx * my;
        let cyy = f64::from(syy) / nf - my * my;
        let half_trace = 0.5 * (cxx + cyy);
        let spread = (0.25 * (cxx - cyy).powi(2) + cxy * cxy).sqrt();
        let (major, minor) = (half_trace + spread, half_trace - spread);
        if major <= 0.0 || major < FIT_MIN_ANISOTROPY * minor.max(0.0) {
            return None;
        }
        Some(principal_normal(cxx, cxy, cyy, spread))
    }
}

/// The mean distance along the normal from an edge pixel's centre to the contour, in full
/// pixels, for pixels of side `scale`: an edge pixel has a 4-neighbour outside, so for a
/// straight contour at normal angle theta its centre lies uniformly within `scale / (|cos| +
/// |sin|)` of the contour (`scale` for axis-aligned contours, `scale / sqrt 2` for diagonal
/// ones), on average half of that.
pub fn contour_offset_px(normal_rad: f32, scale: usize) -> f64 {
    let (s, c) = f64::from(normal_rad).sin_cos();
    contour_offset_of([c, s], scale)
}

/// The unit normal of the principal axis of the covariance `[[cxx, cxy], [cxy, cyy]]`, whose
/// eigenvalues differ by `2 spread > 0`: the axis lies at `theta = atan2(2 cxy, cxx - cyy) / 2`,
/// evaluated by the half-angle formulas (no trigonometry), and the normal at `theta + pi / 2`.
fn principal_normal(cxx: f64, cxy: f64, cyy: f64, spread: f64) -> [f64; 2] {
    let cos_2theta = ((cxx - cyy) / (2.0 * spread)).clamp(-1.0, 1.0);
    let cos_theta = (0.5 * (1.0 + cos_2theta)).sqrt();
    let sin_theta = (0.5 * (1.0 - cos_2theta)).sqrt().copysign(cxy);
    [-sin_theta, cos_theta]
}

/// [`contour_offset_px`] of the unit normal `normal`.
fn contour_offset_of(normal: [f64; 2], scale: usize) -> f64 {
    0.5 * scale as f64 / (normal[0].abs() + normal[1].abs())
}

/// `v` normalised; the x axis for a zero vector.
fn unit_or_x(v: [f64; 2]) -> [f64; 2] {
    let norm = v[0].hypot(v[1]);
    if norm > 0.0 {
        [v[0] / norm, v[1] / norm]
    } else {
        [1.0, 0.0]
    }
}

/// Whether a pixel with this label and depth shows a body link.
#[inline]
fn is_body(label: u16, depth_m: f32) -> bool {
    (LINK_LABEL_BASE..OBJECT_LABEL_BASE).contains(&label) && depth_m > 0.0
}

/// The Sobel gradient direction of the indicator "same label as (x, y)", pointing outwards
/// (radians).
#[cfg(test)]
fn mask_gradient_normal(labels: &LabelImage, x: usize, y: usize) -> f32 {
    let [x, y] = mask_gradient_outward(labels, x, y);
    y.atan2(x) as f32
}

/// The Sobel gradient of the indicator "same label as (x, y)", negated to point outwards (not
/// normalised).
fn mask_gradient_outward(labels: &LabelImage, x: usize, y: usize) -> [f64; 2] {
    let own = *labels.at(x, y);
    let inside = |dx: i64, dy: i64| -> f32 {
        let l = labels.get(x as i64 + dx, y as i64 + dy).copied();
        if l == Some(own) { 1.0 } else { 0.0 }
    };
    let gx = (inside(1, -1) + 2.0 * inside(1, 0) + inside(1, 1))
        - (inside(-1, -1) + 2.0 * inside(-1, 0) + inside(-1, 1));
    let gy = (inside(-1, 1) + 2.0 * inside(0, 1) + inside(1, 1))
        - (inside(-1, -1) + 2.0 * inside(0, -1) + inside(1, -1));
    [-f64::from(gx), -f64::from(gy)]
}

/// Pairing rules for model and observed edges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeAssociation {
    /// Largest angle between the two normals as undirected lines (radians).
    pub normal_tolerance_rad: f32,
}

impl EdgeAssociation {
    /// The image point (full-image x, y) whose line of sight pairs with `model`: the
    /// paired observed sub-pixel edge moved inwards by the model's contour offset; `None`
    /// when the nearest observed edge's normal disagrees.
    pub fn pair(&self, observed: &ObservedEdges, model: &ModelEdgePixel) -> Option<[f64; 2]> {
        let (x, y) = (model.pixel[0].round() as i64, model.pixel[1].round() as i64);
        let edge = observed.nearest(x, y)?;
        if vision::canny::line_angle_between(edge.normal_rad, model.normal_rad)
            >= self.normal_tolerance_rad
        {
            return None;
        }
        let (s, c) = f64::from(model.normal_rad).sin_cos();
        Some([
            edge.position[0] - model.contour_offset_px * c,
            edge.position[1] - model.contour_offset_px * s,
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn the_half_angle_normal_is_the_principal_axis_normal(
            cxx in 0.0f64..10.0,
            cyy in 0.0f64..10.0,
            cxy in -5.0f64..5.0,
        ) {
            let spread = (0.25 * (cxx - cyy).powi(2) + cxy * cxy).sqrt();
            prop_assume!(spread > 1e-6);
            let [nx, ny] = principal_normal(cxx, cxy, cyy, spread);
            let theta = 0.5 * (2.0 * cxy).atan2(cxx - cyy) + std::f64::consts::FRAC_PI_2;
            // the same line (either sign) and a unit vector
            prop_assert!((nx * theta.sin() - ny * theta.cos()).abs() < 1e-9);
            prop_assert!((nx.hypot(ny) - 1.0).abs() < 1e-12);
            // and it is the eigenvector of the smaller eigenvalue
            let minor = 0.5 * (cxx + cyy) - spread;
            prop_assert!((cxx * nx + cxy * ny - minor * nx).abs() < 1e-9 * (1.0 + cxx.abs() + cxy.abs()));
            prop_assert!((cxy * nx + cyy * ny - minor * ny).abs() < 1e-9 * (1.0 + cyy.abs() + cxy.abs()));
        }
    }

    #[test]
    fn mask_normal_points_out_of_the_link() {
        // link label 5 fills x < 4
        let labels = vision::LabelImage::from_fn(8, 8, |x, _| if x < 4 { 5 } else { 0 });
        let a = mask_gradient_normal(&labels, 3, 4);
        assert!(a.abs() < 1e-6, "outward normal along +x, got {a}");
        let labels = vision::LabelImage::from_fn(8, 8, |_, y| if y >= 4 { 5 } else { 0 });
        let a = mask_gradient_normal(&labels, 3, 4);
        assert!(
            (a + std::f32::consts::FRAC_PI_2).abs() < 1e-6,
            "outward normal along -y, got {a}"
        );
    }
}
