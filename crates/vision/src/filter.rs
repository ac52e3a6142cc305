//! Linear filtering of grey images: Gaussian blur, image gradients and Gaussian pyramids.
//!
//! All three are one operation, a separable correlation with replicated borders evaluated on
//! a regular output grid ([`correlate_separable`]), so there is exactly one inner loop to get
//! right and to make fast.
//!
//! Conventions:
//!
//! * Kernels are applied **as correlations, as written**: `out[x] = sum_j k[j] in[x + j - r]`
//!   for a kernel of odd length 2r + 1. So the derivative kernel `[-0.5, 0, 0.5]` gives
//!   `dI/dx`, positive where the image gets brighter to the right.
//! * Borders replicate the edge pixel (clamp-to-edge); a constant image stays constant.
//! * Gradients are in grey units **per pixel**: the Sobel operator is normalised by 1/8 so that
//!   it and the central difference both estimate the same derivative. x grows to the right,
//!   y grows downwards; orientations are `atan2(gy, gx)` in radians, [-pi, pi], measured from
//!   +x towards +y (clockwise on screen), pointing from dark to bright.
//! * Rows are filtered in parallel with rayon; every output row is computed by the same code
//!   whatever thread runs it, so results are bit-identical for any thread count.

use crate::image::{BilinearCell, GrayF32};

/// Gaussian kernel of standard deviation `sigma_px` pixels, radius `ceil(3 sigma)`,
/// normalised to sum 1. `sigma_px <= 0` (or NaN) gives the identity kernel `[1]`.
pub fn gaussian_kernel(sigma_px: f32) -> Vec<f32> {
    if sigma_px.is_nan() || sigma_px <= 0.0 {
        return vec![1.0];
    }
    let radius = (3.0 * sigma_px).ceil() as isize;
    let inv_two_var = 1.0 / (2.0 * f64::from(sigma_px).powi(2));
    let weights: Vec<f64> = (-radius..=radius)
        .map(|i| (-(i * i) as f64 * inv_two_var).exp())
        .collect();
    let total: f64 = weights.iter().sum();
    weights.iter().map(|w| (w / total) as f32).collect()
}

/// Separable correlation of `src` with `row_kernel` (along x) and `col_kernel` (along y),
/// replicated borders, sampled every `step` pixels: output pixel (x, y) is centred on input
/// pixel (step x, step y), and the output is `ceil(width / step)` x `ceil(height / step)`.
/// `dst` is resized as needed. `step` 1 is plain filtering; `step` 2 is pyramid decimation.
///
/// # Panics
/// If a kernel has even length or `step` is 0 (programming errors, not input errors).
pub fn correlate_separable(
    src: &GrayF32,
    row_kernel: &[f32],
    col_kernel: &[f32],
    step: usize,
    dst: &mut GrayF32,
) {
    assert!(
        row_kernel.len() % 2 == 1 && col_kernel.len() % 2 == 1,
        "kernels must have odd length"
    );
    assert!(step > 0, "step must be at least 1");
    let (width, height) = src.size();
    dst.resize(width.div_ceil(step), height.div_ceil(step), 0.0); // every pixel is written
    dst.par_rows_mut_with(
        || vec![0.0f32; width],
        |column_sums, y, out_row| {
            correlate_column(src, col_kernel, step * y, column_sums);
            correlate_row(column_sums, row_kernel, step, out_row);
        },
    );
}

/// `out[x] = sum_j kernel[j] src[clamp(centre + j - r)]` down every column, i.e. the vertical
/// pass for one output row centred on input row `centre`. Overwrites all of `out`.
fn correlate_column(src: &GrayF32, kernel: &[f32], centre: usize, out: &mut [f32]) {
    let radius = kernel.len() / 2;
    weighted_sum_into(out, kernel, 1, |j| {
        src.row(clamped_offset(centre, j, radius, src.height()))
    });
}

/// Horizontal pass: `out[x] = sum_j kernel[j] src[clamp(step x + j - r)]`. Interior outputs
/// use a vectorisable kernel-outer loop; the few border outputs clamp their taps.
fn correlate_row(src: &[f32], kernel: &[f32], step: usize, out: &mut [f32]) {
    let radius = kernel.len() / 2;
    // Interior outputs x satisfy step x >= radius and step x + radius < src.len().
    let inner_start = radius.div_ceil(step).min(out.len());
    let inner_end = if src.len() > radius {
        (src.len() - 1 - radius) / step + 1
    } else {
        0
    };
    let inner_end = inner_end.clamp(inner_start, out.len());

    let inner = &mut out[inner_start..inner_end];
    if !inner.is_empty() {
        weighted_sum_into(inner, kernel, step, |j| {
            &src[step * inner_start + j - radius..]
        });
    }
    for x in (0..inner_start).chain(inner_end..out.len()) {
        // Same accumulation order as the interior, so both paths agree bit for bit.
        out[x] = kernel.iter().enumerate().fold(0.0, |acc, (j, &k)| {
            acc + k * src[clamped_offset(step * x, j, radius, src.len())]
        });
    }
}

/// Outputs accumulated per register-sized chunk by [`weighted_sum_into`].
const LANES: usize = 8;

/// `out[i] = sum_j kernel[j] taps(j)[step i]`, each output accumulated from `0.0` one tap after
/// another in kernel order: the roundings of zeroing `out` and adding the taps' scaled rows one
/// by one, so the result is that loop's bit for bit. Chunks of [`LANES`] outputs are summed in
/// registers (one store per output instead of a load and a store per tap).
#[inline]
fn weighted_sum_into<'a>(
    out: &mut [f32],
    kernel: &[f32],
    step: usize,
    taps: impl Fn(usize) -> &'a [f32],
) {
    let mut chunks = out.chunks_exact_mut(LANES);
    let mut start = 0;
    for chunk in &mut chunks {
        let mut acc = [0.0f32; LANES];
        for (j, &k) in kernel.iter().enumerate() {
            let src = taps(j);
            if step == 1 {
                let src = &src[start..start + LANES];
                for (a, &v) in acc.iter_mut().zip(src) {
                    *a += k * v;
                }
            } else {
                for (i, a) in acc.iter_mut().enumerate() {
                    *a += k * src[step * (start + i)];
                }
            }
        }
        chunk.copy_from_slice(&acc);
        start += LANES;
    }
    for (i, o) in chunks.into_remainder().iter_mut().enumerate() {
        let x = step * (start + i);
        *o = kernel
            .iter()
            .enumerate()
            .fold(0.0, |acc, (j, &k)| acc + k * taps(j)[x]);
    }
}

/// `clamp(centre + j - radius, 0, len - 1)` without signed arithmetic overflow.
#[inline]
fn clamped_offset(centre: usize, j: usize, radius: usize, len: usize) -> usize {
    (centre + j).saturating_sub(radius).min(len - 1)
}

/// A Gaussian blur of fixed sigma; cheap to keep and share between threads.
#[derive(Clone, Debug, PartialEq)]
pub struct GaussianBlur {
    sigma_px: f32,
    kernel: Vec<f32>,
}

impl GaussianBlur {
    /// A blur of standard deviation `sigma_px` pixels (<= 0: identity).
    pub fn new(sigma_px: f32) -> Self {
        Self {
            sigma_px,
            kernel: gaussian_kernel(sigma_px),
        }
    }

    /// Standard deviation in pixels.
    pub fn sigma_px(&self) -> f32 {
        self.sigma_px
    }

    /// The 1-D kernel applied along x and then y.
    pub fn kernel(&self) -> &[f32] {
        &self.kernel
    }

    /// Blurs `src` into `dst` (resized as needed, allocation reused).
    pub fn apply(&self, src: &GrayF32, dst: &mut GrayF32) {
        correlate_separable(src, &self.kernel, &self.kernel, 1, dst);
    }
}

/// Gaussian blur of standard deviation `sigma_px` pixels with replicated borders.
pub fn gaussian_blur(src: &GrayF32, sigma_px: f32) -> GrayF32 {
    let mut dst = GrayF32::new(0, 0, 0.0);
    GaussianBlur::new(sigma_px).apply(src, &mut dst);
    dst
}

/// Which discrete derivative [`Gradients`] uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum GradientOperator {
    /// 3x3 Sobel, normalised by 1/8: central difference along the derivative axis,
    /// `[1, 2, 1] / 4` smoothing across it. Less noisy; the usual choice before Canny.
    #[default]
    Sobel,
    /// Plain central difference `(I(x + 1) - I(x - 1)) / 2`, no smoothing across.
    CentralDifference,
}

/// Derivative kernel (correlation form) shared by both operators.
const CENTRAL_DIFFERENCE: [f32; 3] = [-0.5, 0.0, 0.5];

/// The central difference of three consecutive samples as [`correlate_separable`] accumulates
/// it, from `0.0` tap by tap: the one expression every central-difference path evaluates.
#[inline]
fn central_tap(p: f32, q: f32, r: f32) -> f32 {
    let [a, b, c] = CENTRAL_DIFFERENCE;
    ((0.0 + a * p) + b * q) + c * r
}

impl GradientOperator {
    /// The smoothing kernel applied across the derivative axis.
    fn cross_kernel(self) -> &'static [f32] {
        match self {
            Self::Sobel => &[0.25, 0.5, 0.25],
            Self::CentralDifference => &[1.0],
        }
    }
}

/// Image gradient (gx, gy) = (dI/dx, dI/dy) in grey units per pixel; see the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradients {
    gx: GrayF32,
    gy: GrayF32,
}

impl Default for Gradients {
    fn default() -> Self {
        Self::new()
    }
}

impl Gradients {
    /// Empty gradients, to be filled by [`Gradients::compute_into`].
    pub fn new() -> Self {
        Self {
            gx: GrayF32::new(0, 0, 0.0),
            gy: GrayF32::new(0, 0, 0.0),
        }
    }

    /// Gradients of `src` with `operator`.
    pub fn compute(src: &GrayF32, operator: GradientOperator) -> Self {
        let mut gradients = Self::new();
        gradients.compute_into(src, operator);
        gradients
    }

    /// Recomputes the gradients of `src` in place, reusing the buffers.
    pub fn compute_into(&mut self, src: &GrayF32, operator: GradientOperator) {
        if operator == GradientOperator::CentralDifference {
            self.central_difference_into(src);
            return;
        }
        let cross = operator.cross_kernel();
        correlate_separable(src, &CENTRAL_DIFFERENCE, cross, 1, &mut self.gx);
        correlate_separable(src, cross, &CENTRAL_DIFFERENCE, 1, &mut self.gy);
    }

    /// The central difference in one pass per output (its cross kernel `[1]` makes two of the
    /// separable passes plain copies). Every output is the separable correlation's own
    /// expression in its order of accumulation from `0.0`, so bit-identical to
    /// [`correlate_separable`] (tested, signed zeros and non-finite inputs included: an
    /// accumulator started as `0.0 + a p` is never `-0.0`, so the copies' `0.0 + 1.0 v` of
    /// the inputs cannot change a bit of it). The loops run over whole rows so the compiler
    /// vectorises them.
    fn central_difference_into(&mut self, src: &GrayF32) {
        let (width, height) = src.size();
        let tap = central_tap;
        self.gx.resize(width, height, 0.0); // every pixel is written
        self.gx.par_rows_mut(|y, out| {
            let row = src.row(y);
            let last = width - 1;
            if width < 3 {
                for (x, o) in out.iter_mut().enumerate() {
                    *o = tap(row[x.saturating_sub(1)], row[x], row[(x + 1).min(last)]);
                }
                return;
            }
            out[0] = tap(row[0], row[0], row[1]);
            out[last] = tap(row[last - 1], row[last], row[last]);
            let inner = out[1..last].iter_mut();
            for (((o, &p), &q), &r) in inner
                .zip(&row[..last - 1])
                .zip(&row[1..last])
                .zip(&row[2..])
            {
                *o = tap(p, q, r);
            }
        });
        self.gy.resize(width, height, 0.0);
        self.gy.par_rows_mut(|y, out| {
            let (up, here) = (src.row(y.saturating_sub(1)), src.row(y));
            let down = src.row((y + 1).min(height - 1));
            for (((o, &p), &q), &r) in out.iter_mut().zip(up).zip(here).zip(down) {
                *o = 0.0 + 1.0 * tap(p, q, r);
            }
        });
    }

    /// dI/dx, grey units per pixel (positive: brighter to the right).
    pub fn gx(&self) -> &GrayF32 {
        &self.gx
    }

    /// dI/dy, grey units per pixel (positive: brighter downwards).
    pub fn gy(&self) -> &GrayF32 {
        &self.gy
    }

    /// (width, height).
    pub fn size(&self) -> (usize, usize) {
        self.gx.size()
    }

    /// Gradient magnitude `hypot(gx, gy)` at pixel (x, y).
    #[inline]
    pub fn magnitude_at(&self, x: usize, y: usize) -> f32 {
        self.gx.at(x, y).hypot(*self.gy.at(x, y))
    }

    /// Gradient orientation `atan2(gy, gx)` in radians at pixel (x, y).
    #[inline]
    pub fn orientation_at(&self, x: usize, y: usize) -> f32 {
        self.gy.at(x, y).atan2(*self.gx.at(x, y))
    }

    /// Gradient magnitude image, grey units per pixel.
    pub fn magnitude(&self) -> GrayF32 {
        let mut out = GrayF32::new(0, 0, 0.0);
        self.magnitude_into(&mut out);
        out
    }

    /// Writes the gradient magnitude into `out` (resized as needed).
    pub fn magnitude_into(&self, out: &mut GrayF32) {
        self.combine_into(out, |gx, gy| (gx * gx + gy * gy).sqrt());
    }

    /// Gradient orientation image, radians in [-pi, pi].
    pub fn orientation(&self) -> GrayF32 {
        let mut out = GrayF32::new(0, 0, 0.0);
        self.combine_into(&mut out, |gx, gy| gy.atan2(gx));
        out
    }

    /// `out = f(gx, gy)` pixel by pixel.
    fn combine_into(&self, out: &mut GrayF32, f: impl Fn(f32, f32) -> f32 + Send + Sync) {
        let (width, height) = self.size();
        out.resize(width, height, 0.0); // every pixel is written
        out.par_rows_mut(|y, row| {
            for ((o, &gx), &gy) in row.iter_mut().zip(self.gx.row(y)).zip(self.gy.row(y)) {
                *o = f(gx, gy);
            }
        });
    }
}

/// The central-difference gradient (gx, gy) of `src` at pixel (x, y) (inside the image): the
/// values [`Gradients::compute`] with [`GradientOperator::CentralDifference`] writes there, bit
/// for bit (the same taps in the same order, the same replicated borders).
#[inline]
pub fn central_difference_at(src: &GrayF32, x: usize, y: usize) -> [f32; 2] {
    let (width, height) = src.size();
    let row = src.row(y);
    let gx = central_tap(
        row[x.saturating_sub(1)],
        row[x],
        row[(x + 1).min(width - 1)],
    );
    let up = src.row(y.saturating_sub(1))[x];
    let down = src.row((y + 1).min(height - 1))[x];
    [gx, 0.0 + 1.0 * central_tap(up, row[x], down)]
}

/// The central-difference gradient of `src` bilinearly interpolated at (x, y), computed from
/// `src` alone: bit for bit `gx().bilinear(x, y)` and `gy().bilinear(x, y)` of
/// [`Gradients::compute`] with [`GradientOperator::CentralDifference`], and `None` where those
/// are. For a reader that samples the gradient at a few thousand points of a large image, this
/// is cheaper than the two gradient images and reads only the image's own cache lines.
#[inline]
pub fn central_difference_bilinear(src: &GrayF32, x: f32, y: f32) -> Option<[f32; 2]> {
    BilinearCell::of(src.size(), x, y).map(|cell| gradient_in_cell(src, &cell))
}

/// `src.bilinear(x, y)` and [`central_difference_bilinear`] together, bit for bit both, from
/// one cell: for a reader that needs the intensity and its gradient at the same point.
#[inline]
pub fn bilinear_with_central_difference(src: &GrayF32, x: f32, y: f32) -> Option<(f32, [f32; 2])> {
    let cell = BilinearCell::of(src.size(), x, y)?;
    Some((src.blend_cell(&cell), gradient_in_cell(src, &cell)))
}

/// The central-difference gradient of `src` interpolated in `cell`.
#[inline]
fn gradient_in_cell(src: &GrayF32, cell: &BilinearCell) -> [f32; 2] {
    let corners = [
        central_difference_at(src, cell.x0, cell.y0),
        central_difference_at(src, cell.x1, cell.y0),
        central_difference_at(src, cell.x0, cell.y1),
        central_difference_at(src, cell.x1, cell.y1),
    ];
    [0, 1].map(|axis| cell.blend(corners.map(|g| g[axis])))
}

/// Binomial approximation of a Gaussian (sigma about 1 px) used before decimation.
const BINOMIAL_5: [f32; 5] = [1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0];

/// Halves the resolution: blur with the 5-tap binomial `[1 4 6 4 1] / 16`, keep every other
/// pixel. Output pixel (x, y) is centred on input pixel (2x, 2y); the output is
/// `ceil(w / 2)` x `ceil(h / 2)`. `dst` is resized as needed.
pub fn downsample2_into(src: &GrayF32, dst: &mut GrayF32) {
    correlate_separable(src, &BINOMIAL_5, &BINOMIAL_5, 2, dst);
}

/// Halves the resolution; see [`downsample2_into`].
pub fn downsample2(src: &GrayF32) -> GrayF32 {
    let mut dst = GrayF32::new(0, 0, 0.0);
    downsample2_into(src, &mut dst);
    dst
}

/// A Gaussian image pyramid: level 0 is the input, level l + 1 is [`downsample2`] of level l.
///
/// Coordinates: a position p at level 0 is p / 2^l at level l (pixel centres at integers at
/// every level).
#[derive(Clone, Debug, PartialEq)]
pub struct Pyramid {
    levels: Vec<GrayF32>,
}

impl Pyramid {
    /// No level is made whose width or height would be smaller than this many pixels.
    pub const MIN_SIDE_PX: usize = 8;

    /// A pyramid of at most `max_levels` levels (at least 1, the input itself).
    pub fn new(base: &GrayF32, max_levels: usize) -> Self {
        let mut pyramid = Self { levels: Vec::new() };
        pyramid.rebuild(base, max_levels);
        pyramid
    }

    /// A pyramid whose level 0 is `base` itself (moved in, not copied).
    pub fn from_base(base: GrayF32, max_levels: usize) -> Self {
        let mut pyramid = Self { levels: vec![base] };
        pyramid.build_levels(max_levels);
        pyramid
    }

    /// Rebuilds the pyramid for a new input, reusing the level buffers.
    pub fn rebuild(&mut self, base: &GrayF32, max_levels: usize) {
        if self.levels.is_empty() {
            self.levels.push(GrayF32::new(0, 0, 0.0));
        }
        self.levels[0].copy_from(base);
        self.build_levels(max_levels);
    }

    /// Levels 1.. from level 0: at most `max_levels` in all, none with a side under
    /// [`Self::MIN_SIDE_PX`].
    fn build_levels(&mut self, max_levels: usize) {
        let mut count = 1;
        let (mut width, mut height) = self.levels[0].size();
        while count < max_levels
            && width.div_ceil(2) >= Self::MIN_SIDE_PX
            && height.div_ceil(2) >= Self::MIN_SIDE_PX
        {
            (width, height) = (width.div_ceil(2), height.div_ceil(2));
            count += 1;
        }
        self.levels.resize_with(count, || GrayF32::new(0, 0, 0.0));
        for l in 1..count {
            let (finer, coarser) = self.levels.split_at_mut(l);
            downsample2_into(&finer[l - 1], &mut coarser[0]);
        }
    }

    /// Number of levels (>= 1).
    pub fn len(&self) -> usize {
        self.levels.len()
    }

    /// Always false: a pyramid holds at least its base level.
    pub fn is_empty(&self) -> bool {
        self.levels.is_empty()
    }

    /// Level `l` (0 = full resolution).
    pub fn level(&self, l: usize) -> &GrayF32 {
        &self.levels[l]
    }

    /// All levels, finest first.
    pub fn levels(&self) -> &[GrayF32] {
        &self.levels
    }
}

/// Builds a smooth synthetic test image: a few Gaussian blobs and a gentle ramp, values in
/// about [0, 1]. Shared by the tests of several modules.
#[cfg(test)]
pub(crate) fn smooth_test_image(width: usize, height: usize, shift: (f32, f32)) -> GrayF32 {
    GrayF32::from_fn(width, height, |x, y| {
        smooth_test_value(x as f32 - shift.0, y as f32 - shift.1)
    })
}

/// The continuous function behind [`smooth_test_image`].
#[cfg(test)]
pub(crate) fn smooth_test_value(x: f32, y: f32) -> f32 {
    let blob = |cx: f32, cy: f32, s: f32, a: f32| {
        a * (-((x - cx).powi(2) + (y - cy).powi(2)) / (2.0 * s * s)).exp()
    };
    0.2 + 0.002 * x
        + blob(20.0, 18.0, 5.0, 0.5)
        + blob(42.0, 30.0, 7.0, -0.3)
        + blob(30.0, 44.0, 4.0, 0.4)
        + 0.05 * (0.3 * x).sin() * (0.2 * y).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The direct (unfused, unoptimised) definition of a separable correlation.
    fn correlate_reference(src: &GrayF32, kr: &[f32], kc: &[f32], step: usize) -> GrayF32 {
        let (w, h) = src.size();
        let (rr, rc) = ((kr.len() / 2) as isize, (kc.len() / 2) as isize);
        let clamp = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
        GrayF32::from_fn(w.div_ceil(step), h.div_ceil(step), |x, y| {
            let (cx, cy) = ((step * x) as isize, (step * y) as isize);
            let mut sum = 0.0f64;
            for (j, &a) in kc.iter().enumerate() {
                for (i, &b) in kr.iter().enumerate() {
                    let v = src.at(
                        clamp(cx + i as isize - rr, w),
                        clamp(cy + j as isize - rc, h),
                    );
                    sum += f64::from(a) * f64::from(b) * f64::from(*v);
                }
            }
            sum as f32
        })
    }

    /// The separable correlation in f32 with the documented order of accumulation: down the
    /// column from 0.0 tap by tap, then along the row of column sums from 0.0 tap by tap.
    fn correlate_in_tap_order(src: &GrayF32, kr: &[f32], kc: &[f32], step: usize) -> GrayF32 {
        let (w, h) = src.size();
        let clamp = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
        let (rr, rc) = ((kr.len() / 2) as isize, (kc.len() / 2) as isize);
        GrayF32::from_fn(w.div_ceil(step), h.div_ceil(step), |x, y| {
            let (cx, cy) = ((step * x) as isize, (step * y) as isize);
            let column_sum = |sx: usize| {
                kc.iter().enumerate().fold(0.0f32, |acc, (j, &k)| {
                    acc + k * src.at(sx, clamp(cy + j as isize - rc, h))
                })
            };
            kr.iter().enumerate().fold(0.0f32, |acc, (i, &k)| {
                acc + k * column_sum(clamp(cx + i as isize - rr, w))
            })
        })
    }

    fn random_image(w: usize, h: usize, seed: u64) -> GrayF32 {
        let mut state = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        GrayF32::from_fn(w, h, |_, _| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        })
    }

    #[test]
    fn gaussian_kernel_is_normalised_symmetric_and_sized() {
        let k = gaussian_kernel(1.5);
        assert_eq!(k.len(), 2 * 5 + 1);
        assert!((k.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        for i in 0..k.len() {
            assert_eq!(k[i], k[k.len() - 1 - i]);
        }
        assert!(k[5] > k[4] && k[4] > k[3]);
        assert_eq!(gaussian_kernel(0.0), vec![1.0]);
        assert_eq!(gaussian_kernel(f32::NAN), vec![1.0]);
    }

    #[test]
    fn sobel_and_central_difference_measure_a_ramp_in_grey_per_pixel() {
        let ramp = GrayF32::from_fn(9, 7, |x, y| 0.1 * x as f32 - 0.05 * y as f32);
        for op in [GradientOperator::Sobel, GradientOperator::CentralDifference] {
            let g = Gradients::compute(&ramp, op);
            assert!((g.gx().at(4, 3) - 0.1).abs() < 1e-6, "{op:?}");
            assert!((g.gy().at(4, 3) + 0.05).abs() < 1e-6, "{op:?}");
            // Replicated border: one-sided half difference.
            assert!((g.gx().at(0, 3) - 0.05).abs() < 1e-6, "{op:?}");
            let expected = 0.1f32.hypot(0.05);
            assert!((g.magnitude().at(4, 3) - expected).abs() < 1e-6);
            assert!((g.orientation().at(4, 3) - (-0.05f32).atan2(0.1)).abs() < 1e-5);
        }
    }

    #[test]
    fn downsample_halves_size_rounding_up() {
        let img = GrayF32::new(11, 8, 0.25);
        let half = downsample2(&img);
        assert_eq!(half.size(), (6, 4));
        assert!(half.as_slice().iter().all(|&v| (v - 0.25).abs() < 1e-7));
    }

    #[test]
    fn pyramid_stops_at_minimum_side() {
        let img = GrayF32::new(64, 40, 0.5);
        let pyramid = Pyramid::new(&img, 10);
        let sizes: Vec<_> = pyramid.levels().iter().map(GrayF32::size).collect();
        assert_eq!(sizes, vec![(64, 40), (32, 20), (16, 10)]);
        assert_eq!(Pyramid::new(&img, 1).len(), 1);
        assert_eq!(Pyramid::new(&img, 0).len(), 1);
    }

    #[test]
    fn pyramid_level_samples_base_at_twice_the_coordinates() {
        // A linear ramp survives binomial smoothing exactly away from the borders, so level 1
        // pixel x must equal the base value at 2x: the integer-centre convention.
        let img = GrayF32::from_fn(40, 20, |x, y| 0.01 * x as f32 + 0.02 * y as f32);
        let pyramid = Pyramid::new(&img, 2);
        let level = pyramid.level(1);
        for (x, y) in [(3, 3), (10, 5), (15, 7)] {
            assert!((level.at(x, y) - img.at(2 * x, 2 * y)).abs() < 1e-6);
        }
    }

    #[test]
    fn a_pyramid_from_its_base_is_the_pyramid_of_a_copy() {
        for (w, h, levels) in [(40, 30, 4), (9, 9, 3), (1, 1, 2), (64, 17, 1)] {
            let img = random_image(w, h, 7);
            let copied = Pyramid::new(&img, levels);
            let moved = Pyramid::from_base(img, levels);
            assert_eq!(moved, copied, "{w} x {h}, {levels} levels");
        }
    }

    /// Image sizes for the gradient tests: degenerate widths and heights, and odd sizes.
    fn gradient_test_sizes() -> Vec<(usize, usize)> {
        let mut sizes = vec![(1, 1), (1, 7), (7, 1), (2, 2), (33, 17)];
        sizes.extend((0..4).map(|k| (5 + 11 * k, 3 + 7 * k)));
        sizes
    }

    #[test]
    fn the_central_difference_is_the_separable_correlation_bit_for_bit() {
        for (i, (w, h)) in gradient_test_sizes().into_iter().enumerate() {
            let mut img = random_image(w, h, 40 + i as u64);
            // signed zeros and non-finite values come out as the separable passes make them
            *img.at_mut(0, 0) = -0.0;
            if w > 2 {
                *img.at_mut(w - 1, h - 1) = f32::INFINITY;
            }
            let fast = Gradients::compute(&img, GradientOperator::CentralDifference);
            let mut gx = GrayF32::new(0, 0, 0.0);
            let mut gy = GrayF32::new(0, 0, 0.0);
            correlate_separable(&img, &CENTRAL_DIFFERENCE, &[1.0], 1, &mut gx);
            correlate_separable(&img, &[1.0], &CENTRAL_DIFFERENCE, 1, &mut gy);
            let bits = |g: &GrayF32| g.as_slice().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(fast.gx()), bits(&gx), "gx of {w} x {h}");
            assert_eq!(bits(fast.gy()), bits(&gy), "gy of {w} x {h}");
        }
    }

    #[test]
    fn the_central_difference_on_demand_is_the_gradient_images_bit_for_bit() {
        for (i, (w, h)) in gradient_test_sizes().into_iter().enumerate() {
            let mut img = random_image(w, h, 80 + i as u64);
            *img.at_mut(0, 0) = -0.0;
            let g = Gradients::compute(&img, GradientOperator::CentralDifference);
            for y in 0..h {
                for x in 0..w {
                    let [gx, gy] = central_difference_at(&img, x, y);
                    assert_eq!(
                        gx.to_bits(),
                        g.gx().at(x, y).to_bits(),
                        "gx ({x}, {y}) of {w} x {h}"
                    );
                    assert_eq!(
                        gy.to_bits(),
                        g.gy().at(x, y).to_bits(),
                        "gy ({x}, {y}) of {w} x {h}"
                    );
                }
            }
            // the last pixel exactly, outside on each side, and NaN
            let (wf, hf) = ((w - 1) as f32, (h - 1) as f32);
            for (x, y) in [
                (wf, hf),
                (-0.5, 0.0),
                (0.0, -0.01),
                (w as f32, 0.0),
                (f32::NAN, 1.0),
            ] {
                assert_eq!(
                    on_demand_bits(&img, x, y),
                    image_bits(&g, x, y),
                    "({x}, {y})"
                );
            }
        }
    }

    /// The gradient at (x, y) from the two gradient images, as bits.
    fn image_bits(g: &Gradients, x: f32, y: f32) -> Option<[u32; 2]> {
        let both = g.gx().bilinear(x, y).zip(g.gy().bilinear(x, y));
        both.map(|(a, b)| [a.to_bits(), b.to_bits()])
    }

    /// The gradient at (x, y) computed on demand, as bits.
    fn on_demand_bits(img: &GrayF32, x: f32, y: f32) -> Option<[u32; 2]> {
        central_difference_bilinear(img, x, y).map(|v| v.map(f32::to_bits))
    }

    #[test]
    fn filtering_is_bit_identical_across_thread_counts() {
        let img = random_image(203, 97, 7);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            pool.install(|| {
                let blurred = gaussian_blur(&img, 1.3);
                let g = Gradients::compute(&blurred, GradientOperator::Sobel);
                (blurred, g, Pyramid::new(&img, 4))
            })
        };
        let bits = |r: &(GrayF32, Gradients, Pyramid)| -> Vec<u32> {
            let mut v: Vec<u32> = r.0.as_slice().iter().map(|x| x.to_bits()).collect();
            v.extend(
                r.1.gx()
                    .as_slice()
                    .iter()
                    .chain(r.1.gy().as_slice())
                    .map(|x| x.to_bits()),
            );
            for level in r.2.levels() {
                v.extend(level.as_slice().iter().map(|x| x.to_bits()));
            }
            v
        };
        assert_eq!(bits(&run(1)), bits(&run(3)));
    }

    proptest! {
        /// Within rounding of the f64 definition, and bit for bit the f32 sum in the documented
        /// order of accumulation.
        #[test]
        fn correlation_matches_direct_definition(
            w in 1usize..40, h in 1usize..24, seed: u64, step in 1usize..3,
            kr in prop::collection::vec(-1.0f32..1.0, 0..4),
            kc in prop::collection::vec(-1.0f32..1.0, 0..4),
        ) {
            // Odd lengths 1, 3, 5, 7 built from the half-kernels.
            let odd = |k: &[f32]| -> Vec<f32> { let mut v = k.to_vec(); v.push(0.5); v.extend(k.iter().rev()); v };
            let (kr, kc) = (odd(&kr), odd(&kc));
            let img = random_image(w, h, seed);
            let mut fast = GrayF32::new(0, 0, 0.0);
            correlate_separable(&img, &kr, &kc, step, &mut fast);
            let slow = correlate_reference(&img, &kr, &kc, step);
            prop_assert_eq!(fast.size(), slow.size());
            for (a, b) in fast.as_slice().iter().zip(slow.as_slice()) {
                prop_assert!((a - b).abs() < 1e-5, "{} vs {}", a, b);
            }
            let in_order = correlate_in_tap_order(&img, &kr, &kc, step);
            let bits = |g: &GrayF32| g.as_slice().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&fast), bits(&in_order));
        }

        #[test]
        fn the_gradient_on_demand_interpolates_as_the_gradient_images(
            w in 1usize..12, h in 1usize..12, seed: u64,
            points in prop::collection::vec((-1.0f32..13.0, -1.0f32..13.0), 1..40),
        ) {
            let img = random_image(w, h, seed);
            let g = Gradients::compute(&img, GradientOperator::CentralDifference);
            for (x, y) in points {
                prop_assert_eq!(on_demand_bits(&img, x, y), image_bits(&g, x, y));
                let both = bilinear_with_central_difference(&img, x, y)
                    .map(|(i, [gx, gy])| [i.to_bits(), gx.to_bits(), gy.to_bits()]);
                let apart = img.bilinear(x, y).zip(central_difference_bilinear(&img, x, y))
                    .map(|(i, [gx, gy])| [i.to_bits(), gx.to_bits(), gy.to_bits()]);
                prop_assert_eq!(both, apart);
            }
        }

        #[test]
        fn blur_preserves_a_constant_image(w in 1usize..40, h in 1usize..40, value in -10.0f32..10.0, sigma in 0.0f32..4.0) {
            let img = GrayF32::new(w, h, value);
            let blurred = gaussian_blur(&img, sigma);
            for &v in blurred.as_slice() {
                prop_assert!((v - value).abs() <= 1e-5 * value.abs().max(1.0));
            }
        }

    }
}
