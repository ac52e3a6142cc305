//! Drawings over a colour frame for reports (tiny-skia): projected model wireframes, contours of
//! a label or depth image, and keypoint markers, so that an estimate and the ground truth can
//! be shown in two colours on the same picture.
//!
//! Coordinates follow the camera convention (pixel centres at integers); tiny-skia's pixel
//! squares start at integers, so every drawing is shifted by half a pixel internally.

use crate::raster::NEAR_M;
use crate::scene::Instance;
use kinematics::Camera;
use std::path::{Path, PathBuf};
use tiny_skia::{Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};
use vision::{DepthImage, LabelImage, Rgb8};

/// Why an overlay could not be made or saved.
#[derive(Debug, thiserror::Error)]
pub enum OverlayError {
    /// The image has no pixels or is too large for tiny-skia.
    #[error("cannot draw on a {width} x {height} image; overlays need 1 to 16384 pixels a side")]
    Size {
        /// Width.
        width: usize,
        /// Height.
        height: usize,
    },
    /// The PNG could not be encoded or written.
    #[error("cannot write overlay PNG {path}: {message}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
}

/// Marker shapes for keypoints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// A diagonal cross.
    Cross,
    /// A circle outline.
    Circle,
    /// A filled square.
    Square,
}

/// A colour frame being drawn on.
pub struct Overlay {
    pixmap: Pixmap,
}

impl Overlay {
    /// Starts from a copy of `frame`.
    pub fn new(frame: &Rgb8) -> Result<Self, OverlayError> {
        let (width, height) = frame.size();
        let mut pixmap = u32::try_from(width)
            .ok()
            .zip(u32::try_from(height).ok())
            .and_then(|(w, h)| Pixmap::new(w, h))
            .ok_or(OverlayError::Size { width, height })?;
        for (dst, src) in pixmap.data_mut().chunks_exact_mut(4).zip(frame.as_slice()) {
            dst.copy_from_slice(&[src[0], src[1], src[2], 255]);
        }
        Ok(Self { pixmap })
    }

    fn paint(colour: [u8; 3]) -> Paint<'static> {
        let mut paint = Paint::default();
        paint.set_color_rgba8(colour[0], colour[1], colour[2], 255);
        paint.anti_alias = true;
        paint
    }

    fn stroke(&mut self, path: PathBuilder, colour: [u8; 3], width_px: f32) {
        if let Some(path) = path.finish() {
            let stroke = Stroke {
                width: width_px,
                ..Stroke::default()
            };
            self.pixmap.stroke_path(
                &path,
                &Self::paint(colour),
                &stroke,
                Transform::from_translate(0.5, 0.5),
                None,
            );
        }
    }

    /// Draws the edges of every triangle of `instances` that faces `camera` (no hidden-line
    /// removal: the wireframe shows the model's whole front-facing shell).
    pub fn draw_wireframe(
        &mut self,
        camera: &Camera,
        instances: &[Instance],
        colour: [u8; 3],
        width_px: f32,
    ) {
        let mut path = PathBuilder::new();
        for inst in instances {
            let camera_from_mesh = camera.camera_from_world() * inst.world_from_mesh;
            let points: Vec<nalgebra::Point3<f64>> = inst
                .mesh
                .positions
                .iter()
                .map(|p| {
                    camera_from_mesh
                        * nalgebra::Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))
                })
                .collect();
            for t in &inst.mesh.triangles {
                let [a, b, c] = t.map(|i| points[i as usize]);
                if [a, b, c].iter().any(|p| p.z < f64::from(NEAR_M)) {
                    continue;
                }
                // Facing the camera: the outward normal points back towards the eye.
                let normal = (b - a).cross(&(c - a));
                let facing = match camera.projection() {
                    kinematics::Projection::Pinhole => normal.dot(&a.coords) < 0.0,
                    kinematics::Projection::Orthographic => normal.z < 0.0,
                };
                if !facing {
                    continue;
                }
                let [pa, pb, pc] = [a, b, c].map(|p| camera.project_camera_point(&p));
                path.move_to(pa.x as f32, pa.y as f32);
                path.line_to(pb.x as f32, pb.y as f32);
                path.line_to(pc.x as f32, pc.y as f32);
                path.close();
            }
        }
        self.stroke(path, colour, width_px);
    }

    /// Marks the boundary pixels of the region whose labels satisfy `select` (pixels of the
    /// region with a 4-neighbour outside it).
    pub fn draw_label_contour(
        &mut self,
        labels: &LabelImage,
        select: impl Fn(u16) -> bool,
        colour: [u8; 3],
    ) {
        self.draw_boundary(labels.size(), colour, |x, y| {
            let inside = |x: i64, y: i64| labels.get(x, y).is_some_and(|&l| select(l));
            inside(x, y)
                && [(-1, 0), (1, 0), (0, -1), (0, 1)]
                    .iter()
                    .any(|(dx, dy)| !inside(x + dx, y + dy))
        });
    }

    /// Marks the pixels of `depth` next to a depth jump of more than `jump_m` or to a pixel
    /// without a return (silhouette and occlusion contours).
    pub fn draw_depth_contour(&mut self, depth: &DepthImage, jump_m: f32, colour: [u8; 3]) {
        self.draw_boundary(depth.size(), colour, |x, y| {
            let z = depth.get(x, y).copied().unwrap_or(0.0);
            z > 0.0
                && [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|(dx, dy)| {
                    depth
                        .get(x + dx, y + dy)
                        .is_some_and(|&n| n <= 0.0 || n - z > jump_m)
                })
        });
    }

    fn draw_boundary(
        &mut self,
        (width, height): (usize, usize),
        colour: [u8; 3],
        on_boundary: impl Fn(i64, i64) -> bool,
    ) {
        let mut paint = Self::paint(colour);
        paint.anti_alias = false;
        for y in 0..height as i64 {
            for x in 0..width as i64 {
                if on_boundary(x, y)
                    && let Some(rect) = Rect::from_xywh(x as f32, y as f32, 1.0, 1.0)
                {
                    self.pixmap
                        .fill_rect(rect, &paint, Transform::identity(), None);
                }
            }
        }
    }

    /// Draws a marker of `size_px` at every pixel position (non-finite ones are skipped).
    pub fn draw_keypoints(
        &mut self,
        pixels: &[[f64; 2]],
        colour: [u8; 3],
        marker: Marker,
        size_px: f32,
    ) {
        let half = size_px / 2.0;
        let mut path = PathBuilder::new();
        for p in pixels
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            let (x, y) = (p[0] as f32, p[1] as f32);
            match marker {
                Marker::Cross => {
                    path.move_to(x - half, y - half);
                    path.line_to(x + half, y + half);
                    path.move_to(x - half, y + half);
                    path.line_to(x + half, y - half);
                }
                Marker::Circle => path.push_circle(x, y, half),
                Marker::Square => {
                    if let Some(rect) =
                        Rect::from_xywh(x - half + 0.5, y - half + 0.5, size_px, size_px)
                    {
                        self.pixmap.fill_rect(
                            rect,
                            &Self::paint(colour),
                            Transform::identity(),
                            None,
                        );
                    }
                }
            }
        }
        self.stroke(path, colour, (size_px / 6.0).max(1.0));
    }

    /// The drawing as an sRGB image.
    pub fn to_rgb8(&self) -> Rgb8 {
        let (w, h) = (self.pixmap.width() as usize, self.pixmap.height() as usize);
        let data = self
            .pixmap
            .data()
            .chunks_exact(4)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        Rgb8::from_vec(w, h, data).unwrap_or_else(|| Rgb8::new(w, h, [0; 3]))
    }

    /// Writes the drawing as a PNG file.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<(), OverlayError> {
        let path = path.as_ref();
        let bytes = self.pixmap.encode_png().map_err(|e| OverlayError::Write {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        std::fs::write(path, bytes).map_err(|e| OverlayError::Write {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }
}
