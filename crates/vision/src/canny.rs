//! Canny edge detection: Gaussian smoothing, Sobel gradient, non-maximum suppression and
//! hysteresis between a low and a high threshold.
//!
//! The output [`EdgeMap`] holds the one-pixel-wide edge mask and, for every edge pixel, the
//! gradient orientation (the edge *normal*, pointing from dark to bright, radians as in
//! [`crate::filter`]) and magnitude. Trackers that compare model edges with image edges (the
//! coarse-to-fine tracker accepts pairs whose normals agree within 8 degrees) pair this with
//! [`crate::distance`] to find each model point's nearest edge pixel and then compare normals
//! with [`line_angle_between`].
//!
//! Details that matter when comparing trackers:
//!
//! * thresholds are on the gradient magnitude of the *smoothed* image, in grey units per pixel
//!   (grey in [0, 1]); a unit step blurred with sigma s peaks at 1 / (s sqrt(2 pi)), about 0.28
//!   for s = 1.4;
//! * non-maximum suppression compares each pixel with its two neighbours along the gradient
//!   direction quantised to 0, 45, 90 or 135 degrees; a pixel survives if it is strictly
//!   greater than the neighbour on the negative side and at least the one on the positive side,
//!   so a plateau of two equal pixels across an edge yields exactly one edge pixel;
//! * the one-pixel image border never holds edges;
//! * hysteresis links through 8-connected neighbours.
//!
//! Smoothing, gradients and suppression run row-parallel (bit-identical for any thread count);
//! hysteresis is sequential. Reuse a [`Canny`] across frames to avoid allocations.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use crate::filter::{GaussianBlur, GradientOperator, Gradients};
use crate::image::{GrayF32, Image, Mask};

/// Parameters of the detector.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CannyParams {
    /// Standard deviation of the Gaussian pre-smoothing, pixels (<= 0: none).
    #[serde(with = "crate::serde_f32")]
    pub sigma_px: f32,
    /// Hysteresis low threshold on gradient magnitude, grey units per pixel.
    #[serde(with = "crate::serde_f32")]
    pub low_threshold: f32,
    /// Hysteresis high threshold (edge seeds), grey units per pixel; should be >= low.
    #[serde(with = "crate::serde_f32")]
    pub high_threshold: f32,
}

impl Default for CannyParams {
    /// sigma 1.4 px, thresholds 0.02 and 0.05 grey per pixel. A clean step of contrast c
    /// peaks at about 0.28 c after smoothing, so steps of contrast 0.18 and more seed edges and
    /// steps down to 0.07 continue them; smoothed 8-bit sensor noise stays near 0.001.
    fn default() -> Self {
        Self {
            sigma_px: 1.4,
            low_threshold: 0.02,
            high_threshold: 0.05,
        }
    }
}

/// One edge pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgePixel {
    /// Column.
    pub x: u32,
    /// Row.
    pub y: u32,
    /// Gradient orientation `atan2(gy, gx)`, radians in [-pi, pi]: the edge normal, pointing
    /// from dark to bright.
    pub normal_rad: f32,
    /// Gradient magnitude, grey units per pixel.
    pub magnitude: f32,
}

/// The result of edge detection; see the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeMap {
    mask: Mask,
    normal_rad: GrayF32,
    pixels: Vec<EdgePixel>,
}

impl Default for EdgeMap {
    fn default() -> Self {
        Self::new()
    }
}

impl EdgeMap {
    /// An empty edge map, to be filled by [`Canny::detect_into`].
    pub fn new() -> Self {
        Self {
            mask: Mask::new(0, 0, false),
            normal_rad: GrayF32::new(0, 0, 0.0),
            pixels: Vec::new(),
        }
    }

    /// `true` at edge pixels.
    pub fn mask(&self) -> &Mask {
        &self.mask
    }

    /// Edge normal at every pixel, radians; meaningful only where [`EdgeMap::mask`] is true
    /// (0 elsewhere). Prefer [`EdgeMap::normal_at`].
    pub fn normal_image(&self) -> &GrayF32 {
        &self.normal_rad
    }

    /// The edge normal (radians) at (x, y), or `None` if (x, y) is not an edge pixel.
    pub fn normal_at(&self, x: usize, y: usize) -> Option<f32> {
        self.is_edge(x, y).then(|| *self.normal_rad.at(x, y))
    }

    /// Whether (x, y) is an edge pixel (false outside the image).
    pub fn is_edge(&self, x: usize, y: usize) -> bool {
        x < self.mask.width() && y < self.mask.height() && *self.mask.at(x, y)
    }

    /// Every edge pixel in raster order.
    pub fn pixels(&self) -> &[EdgePixel] {
        &self.pixels
    }

    /// Number of edge pixels.
    pub fn len(&self) -> usize {
        self.pixels.len()
    }

    /// Whether no edge was found.
    pub fn is_empty(&self) -> bool {
        self.pixels.is_empty()
    }
}

/// Suppression / hysteresis state of a pixel.
const NOT_EDGE: u8 = 0;
const WEAK: u8 = 1;
const STRONG: u8 = 2;

/// tan(22.5 degrees): boundary between the quantised gradient sectors.
const TAN_22_5: f32 = 0.414_213_57;

/// A reusable Canny detector: holds the parameters and every intermediate buffer.
#[derive(Clone, Debug)]
pub struct Canny {
    params: CannyParams,
    blur: GaussianBlur,
    smoothed: GrayF32,
    gradients: Gradients,
    magnitude: GrayF32,
    state: Image<u8>,
    stack: Vec<usize>,
}

impl Canny {
    /// A detector with `params`.
    pub fn new(params: CannyParams) -> Self {
        Self {
            params,
            blur: GaussianBlur::new(params.sigma_px),
            smoothed: GrayF32::new(0, 0, 0.0),
            gradients: Gradients::new(),
            magnitude: GrayF32::new(0, 0, 0.0),
            state: Image::new(0, 0, NOT_EDGE),
            stack: Vec::new(),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &CannyParams {
        &self.params
    }

    /// Gradients of the smoothed image from the last detection (grey units per pixel).
    pub fn gradients(&self) -> &Gradients {
        &self.gradients
    }

    /// Detects the edges of `gray` (grey in [0, 1]).
    pub fn detect(&mut self, gray: &GrayF32) -> EdgeMap {
        let mut edges = EdgeMap::new();
        self.detect_into(gray, &mut edges);
        edges
    }

    /// Detects the edges of `gray` into `edges`, reusing its buffers.
    pub fn detect_into(&mut self, gray: &GrayF32, edges: &mut EdgeMap) {
        self.blur.apply(gray, &mut self.smoothed);
        self.gradients
            .compute_into(&self.smoothed, GradientOperator::Sobel);
        self.gradients.magnitude_into(&mut self.magnitude);
        self.suppress_non_maxima();
        self.link_by_hysteresis();
        self.write_edges(edges);
    }

    /// Marks every local maximum along the gradient as WEAK or STRONG (or NOT_EDGE).
    fn suppress_non_maxima(&mut self) {
        let (width, height) = self.magnitude.size();
        let (low, high) = (self.params.low_threshold, self.params.high_threshold);
        let magnitude = &self.magnitude;
        let (gx, gy) = (self.gradients.gx(), self.gradients.gy());
        self.state.reset(width, height, NOT_EDGE);
        if width < 3 || height < 3 {
            return;
        }
        self.state.par_rows_mut(|y, out| {
            if y == 0 || y == height - 1 {
                return;
            }
            let rows = [magnitude.row(y - 1), magnitude.row(y), magnitude.row(y + 1)];
            for x in 1..width - 1 {
                let m = rows[1][x];
                if m < low {
                    continue;
                }
                let (dx, dy) = gradient_step(*gx.at(x, y), *gy.at(x, y));
                // Neighbours one step against (`behind`) and along (`ahead`) the gradient.
                let behind = rows[(1 - dy) as usize][(x as isize - dx) as usize];
                let ahead = rows[(1 + dy) as usize][(x as isize + dx) as usize];
                // The neighbour with the smaller raster index must be beaten strictly; it is
                // `behind` except on the anti-diagonal (dx, dy) = (1, -1).
                let (first, second) = if dy < 0 {
                    (ahead, behind)
                } else {
                    (behind, ahead)
                };
                if m > first && m >= second {
                    out[x] = if m >= high { STRONG } else { WEAK };
                }
            }
        });
    }

    /// Grows STRONG pixels through 8-connected WEAK ones.
    fn link_by_hysteresis(&mut self) {
        let width = self.state.width();
        if width < 3 {
            return; // no interior pixel, hence no seed
        }
        let state = self.state.as_mut_slice();
        self.stack.clear();
        self.stack.extend(
            state
                .iter()
                .enumerate()
                .filter(|&(_, &s)| s == STRONG)
                .map(|(i, _)| i),
        );
        // Border pixels are never WEAK or STRONG, so the neighbours of a STRONG pixel are
        // always inside the image.
        let offsets = [width + 1, width, width - 1, 1];
        while let Some(i) = self.stack.pop() {
            for offset in offsets {
                for neighbour in [i - offset, i + offset] {
                    if state[neighbour] == WEAK {
                        state[neighbour] = STRONG;
                        self.stack.push(neighbour);
                    }
                }
            }
        }
    }

    /// Copies the STRONG pixels, their normals and magnitudes into `edges`.
    fn write_edges(&self, edges: &mut EdgeMap) {
        let (width, height) = self.state.size();
        edges.mask.reset(width, height, false);
        edges.normal_rad.reset(width, height, 0.0);
        edges.pixels.clear();
        for (i, _) in self
            .state
            .as_slice()
            .iter()
            .enumerate()
            .filter(|&(_, &s)| s == STRONG)
        {
            let (x, y) = self.state.coords_of(i);
            let normal_rad = self.gradients.orientation_at(x, y);
            edges.mask.as_mut_slice()[i] = true;
            edges.normal_rad.as_mut_slice()[i] = normal_rad;
            edges.pixels.push(EdgePixel {
                x: x as u32,
                y: y as u32,
                normal_rad,
                magnitude: self.magnitude.as_slice()[i],
            });
        }
    }
}

/// The gradient direction quantised to one of 8 neighbour steps (dx, dy), up to sign.
#[inline]
fn gradient_step(gx: f32, gy: f32) -> (isize, isize) {
    let (ax, ay) = (gx.abs(), gy.abs());
    if ay <= TAN_22_5 * ax {
        (1, 0)
    } else if ax <= TAN_22_5 * ay {
        (0, 1)
    } else if (gx > 0.0) == (gy > 0.0) {
        (1, 1)
    } else {
        (1, -1)
    }
}

/// Canny edges of `gray` with `params` (allocates a detector; keep a [`Canny`] per stream to
/// reuse buffers).
pub fn canny(gray: &GrayF32, params: &CannyParams) -> EdgeMap {
    Canny::new(*params).detect(gray)
}

/// The angle between two directions, radians in [0, pi].
pub fn angle_between(a_rad: f32, b_rad: f32) -> f32 {
    let d = (a_rad - b_rad).rem_euclid(TAU);
    d.min(TAU - d)
}

/// The angle between two undirected lines (normals compared up to sign, i.e. ignoring edge
/// polarity), radians in [0, pi / 2].
pub fn line_angle_between(a_rad: f32, b_rad: f32) -> f32 {
    let d = angle_between(a_rad, b_rad);
    if d > FRAC_PI_2 { PI - d } else { d }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A vertical (or, transposed, horizontal) step: dark before `at`, bright from `at` on.
    fn step_image(w: usize, h: usize, at: usize, vertical_edge: bool, rising: bool) -> GrayF32 {
        let (lo, hi) = if rising { (0.2, 0.8) } else { (0.8, 0.2) };
        GrayF32::from_fn(w, h, |x, y| {
            if (if vertical_edge { x } else { y }) < at {
                lo
            } else {
                hi
            }
        })
    }

    #[test]
    fn angle_helpers_wrap_correctly() {
        assert!((angle_between(0.1, TAU - 0.1) - 0.2).abs() < 1e-5);
        assert!((angle_between(PI, -PI)).abs() < 1e-5);
        assert!((line_angle_between(0.0, PI - 0.05) - 0.05).abs() < 1e-5);
        assert!((line_angle_between(0.3, -0.3) - 0.6).abs() < 1e-5);
    }

    #[test]
    fn constant_image_has_no_edges() {
        assert!(canny(&GrayF32::new(30, 20, 0.4), &CannyParams::default()).is_empty());
    }

    #[test]
    fn tiny_images_do_not_panic() {
        for (w, h) in [(0, 0), (1, 1), (2, 5), (5, 2), (3, 3)] {
            let edges = canny(
                &GrayF32::from_fn(w, h, |x, _| x as f32),
                &CannyParams::default(),
            );
            assert_eq!(edges.mask().size(), (w, h));
        }
    }

    #[test]
    fn weak_edges_survive_only_when_linked_to_strong_ones() {
        // A vertical step at x = 10 whose contrast fades from 0.5 (strong) at the top to 0.1
        // (weak) at the bottom, and a separate weak bar at x >= 28 that touches no strong edge.
        let img = GrayF32::from_fn(40, 40, |x, y| {
            let fading = if x >= 10 {
                0.5 - 0.4 * y as f32 / 39.0
            } else {
                0.0
            };
            let isolated = if x >= 28 && (10..30).contains(&y) {
                0.15
            } else {
                0.0
            };
            0.2 + fading + isolated
        });
        let params = CannyParams {
            sigma_px: 1.0,
            low_threshold: 0.02,
            high_threshold: 0.1,
        };
        let edges = canny(&img, &params);
        let strong = |y: usize| {
            edges
                .pixels()
                .iter()
                .any(|p| p.y as usize == y && p.magnitude >= 0.1)
        };
        assert!(
            strong(2) && !strong(37),
            "contrast must fade from strong to weak"
        );
        for y in 1..39 {
            assert!(
                edges.is_edge(9, y) || edges.is_edge(10, y),
                "fading edge broken at row {y}"
            );
        }
        assert!(
            edges.pixels().iter().all(|p| p.x < 20),
            "isolated weak edges must vanish"
        );
    }

    #[test]
    fn high_threshold_above_every_gradient_finds_nothing() {
        let img = step_image(30, 30, 15, true, true);
        let params = CannyParams {
            high_threshold: 10.0,
            ..CannyParams::default()
        };
        assert!(canny(&img, &params).is_empty());
    }

    proptest! {
        #[test]
        fn finds_a_step_edge_in_the_right_place_in_both_orientations(
            at in 6usize..34, vertical in any::<bool>(), rising in any::<bool>(), sigma in 0.7f32..2.0,
        ) {
            let (w, h) = (40, 40);
            let edges = canny(&step_image(w, h, at, vertical, rising), &CannyParams { sigma_px: sigma, ..CannyParams::default() });
            // The step lies between pixels at - 1 and at: exactly one of them per line is an
            // edge, and nothing else is.
            for line in 1..h - 1 {
                let along = |t: usize| if vertical { (t, line) } else { (line, t) };
                let hits: Vec<usize> = (0..w).filter(|&t| { let (x, y) = along(t); edges.is_edge(x, y) }).collect();
                prop_assert_eq!(hits.len(), 1, "line {}: {:?}", line, hits);
                prop_assert!(hits[0] == at - 1 || hits[0] == at, "line {}: edge at {} for step at {}", line, hits[0], at);
                let (x, y) = along(hits[0]);
                let normal = edges.normal_at(x, y).unwrap_or(f32::NAN);
                // Normal points from dark to bright.
                let expected = match (vertical, rising) { (true, true) => 0.0, (true, false) => PI, (false, true) => FRAC_PI_2, (false, false) => -FRAC_PI_2 };
                prop_assert!(angle_between(normal, expected) < 1e-3, "normal {} expected {}", normal, expected);
            }
            prop_assert_eq!(edges.len(), h - 2);
        }

        #[test]
        fn diagonal_edge_normals_are_within_a_few_degrees(angle in 0.0f32..TAU) {
            // A straight edge through the centre at an arbitrary angle: the detected normals
            // must agree with the true one well inside the 8 degree tolerance of the trackers.
            let (c, s) = (angle.cos(), angle.sin());
            let img = GrayF32::from_fn(64, 64, |x, y| {
                let d = (x as f32 - 31.7) * c + (y as f32 - 32.2) * s;
                0.5 + 0.4 * (d / 1.5).tanh()
            });
            let edges = canny(&img, &CannyParams::default());
            prop_assert!(edges.len() > 30);
            // Away from the border, where replication bends the gradient.
            for p in edges.pixels().iter().filter(|p| (8..56).contains(&p.x) && (8..56).contains(&p.y)) {
                let d = (p.x as f32 - 31.7) * c + (p.y as f32 - 32.2) * s;
                prop_assert!(d.abs() <= 1.0, "edge pixel {:?} is {} px off the line", p, d);
                prop_assert!(angle_between(p.normal_rad, angle) < 3f32.to_radians());
            }
        }
    }
}
