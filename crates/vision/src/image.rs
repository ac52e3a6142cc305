//! Owned, row-major image buffers.
//!
//! One generic [`Image<T>`] serves every pixel type: `f32` depth in metres or grey levels,
//! `[u8; 3]` sRGB colour, `u16` link ids, `[f32; 3]` normals. Pixel (x, y) is column x, row y,
//! stored at `y * width + x`; x grows to the right and y downwards, as in the camera model.
//!
//! # Sub-pixel coordinates
//!
//! Everywhere in this crate, **pixel centres sit at integer coordinates**: pixel (x, y) covers
//! the square [x - 0.5, x + 0.5] x [y - 0.5, y + 0.5], and a continuous position (2.0, 3.0) is
//! the centre of pixel (2, 3). [`Image::bilinear`] interpolates between pixel centres, so it is
//! defined on [0, width - 1] x [0, height - 1]. Image pyramids keep the same convention at every
//! level: pixel (x, y) of level l is centred on (2^l x, 2^l y) of level 0.

/// A row-major image of `T`.
#[derive(Clone, Debug, PartialEq)]
pub struct Image<T> {
    width: usize,
    height: usize,
    data: Vec<T>,
}

/// Grey level or any scalar field (f32).
pub type GrayF32 = Image<f32>;
/// z-depth in metres; 0 means no return.
pub type DepthImage = Image<f32>;
/// 8-bit sRGB colour.
pub type Rgb8 = Image<[u8; 3]>;
/// Segmentation: one id per pixel (0 = background).
pub type LabelImage = Image<u16>;
/// Unit normals (camera frame), zero where nothing was hit.
pub type NormalImage = Image<[f32; 3]>;
/// A binary mask: `true` marks the pixels of interest (edges, foreground, features).
pub type Mask = Image<bool>;

/// An axis-aligned pixel rectangle: columns `x..x + width`, rows `y..y + height` (half-open).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Rect {
    /// Leftmost column.
    pub x: usize,
    /// Top row.
    pub y: usize,
    /// Number of columns.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
}

impl Rect {
    /// A rectangle from its top-left pixel and its size.
    pub const fn new(x: usize, y: usize, width: usize, height: usize) -> Self {
        Self {
            x,
            y,
            width,
            height,
        }
    }

    /// The smallest rectangle holding the inclusive pixel range `min..=max`.
    pub fn from_corners(min: (usize, usize), max: (usize, usize)) -> Self {
        Self::new(min.0, min.1, max.0 + 1 - min.0, max.1 + 1 - min.1)
    }

    /// One past the rightmost column.
    pub const fn x_end(&self) -> usize {
        self.x + self.width
    }

    /// One past the bottom row.
    pub const fn y_end(&self) -> usize {
        self.y + self.height
    }

    /// Number of pixels.
    pub const fn area(&self) -> usize {
        self.width * self.height
    }

    /// Whether the rectangle holds no pixel.
    pub const fn is_empty(&self) -> bool {
        self.width == 0 || self.height == 0
    }

    /// Whether pixel (x, y) lies inside.
    pub const fn contains(&self, x: usize, y: usize) -> bool {
        x >= self.x && x < self.x_end() && y >= self.y && y < self.y_end()
    }

    /// The part of the rectangle inside a `width` x `height` image (possibly empty).
    pub fn clipped(&self, width: usize, height: usize) -> Self {
        let x = self.x.min(width);
        let y = self.y.min(height);
        Self::new(
            x,
            y,
            self.x_end().min(width) - x,
            self.y_end().min(height) - y,
        )
    }
}

impl<T: Clone> Image<T> {
    /// An image filled with `value`.
    pub fn new(width: usize, height: usize, value: T) -> Self {
        Self {
            width,
            height,
            data: vec![value; width * height],
        }
    }

    /// Sets every pixel to `value` (keeps the allocation).
    pub fn fill(&mut self, value: T) {
        self.data.fill(value);
    }

    /// Makes the image `width` x `height` filled with `value`, reusing the allocation when it
    /// is large enough. Use it to keep output buffers alive across frames.
    pub fn reset(&mut self, width: usize, height: usize, value: T) {
        self.width = width;
        self.height = height;
        self.data.clear();
        self.data.resize(width * height, value);
    }

    /// Makes the image `width` x `height`, reusing the allocation; unlike [`Image::reset`] the
    /// pixels are left as they are (new ones set to `value`), so it is for buffers about to be
    /// overwritten entirely.
    pub fn resize(&mut self, width: usize, height: usize, value: T) {
        self.width = width;
        self.height = height;
        self.data.resize(width * height, value);
    }

    /// Writes into `out` (allocation reused) the window of `size` (width, height) pixels whose
    /// top-left pixel is `origin`, cut to the image: row by row, as slices.
    pub fn crop_into(&self, origin: [usize; 2], size: [usize; 2], out: &mut Image<T>) {
        let x0 = origin[0].min(self.width);
        let y0 = origin[1].min(self.height);
        let w = size[0].min(self.width - x0);
        let h = size[1].min(self.height - y0);
        out.width = w;
        out.height = h;
        out.data.clear();
        for y in y0..y0 + h {
            out.data.extend_from_slice(&self.row(y)[x0..x0 + w]);
        }
    }

    /// Makes `self` a copy of `src`, reusing the allocation.
    pub fn copy_from(&mut self, src: &Self) {
        self.width = src.width;
        self.height = src.height;
        self.data.clone_from(&src.data);
    }

    /// Applies `f` to every pixel, writing into `out` (resized as needed, allocation reused).
    pub fn map_into<U: Clone + Default, F: FnMut(&T) -> U>(&self, out: &mut Image<U>, mut f: F) {
        out.resize(self.width, self.height, U::default());
        for (o, p) in out.data.iter_mut().zip(&self.data) {
            *o = f(p);
        }
    }

    /// Applies `f` to every pixel, producing a new image.
    pub fn map<U, F: FnMut(&T) -> U>(&self, f: F) -> Image<U> {
        Image {
            width: self.width,
            height: self.height,
            data: self.data.iter().map(f).collect(),
        }
    }
}

impl<T> Image<T> {
    /// Wraps a row-major buffer; `None` when `data.len() != width * height`.
    pub fn from_vec(width: usize, height: usize, data: Vec<T>) -> Option<Self> {
        (data.len() == width * height).then_some(Self {
            width,
            height,
            data,
        })
    }

    /// Builds an image by calling `f(x, y)` for every pixel, row by row.
    pub fn from_fn<F: FnMut(usize, usize) -> T>(width: usize, height: usize, mut f: F) -> Self {
        let mut data = Vec::with_capacity(width * height);
        for y in 0..height {
            data.extend((0..width).map(|x| f(x, y)));
        }
        Self {
            width,
            height,
            data,
        }
    }

    /// Width in pixels.
    #[inline]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    #[inline]
    pub fn height(&self) -> usize {
        self.height
    }

    /// (width, height).
    #[inline]
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The pixels, row-major.
    #[inline]
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }

    /// The pixels, row-major, mutable.
    #[inline]
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.data
    }

    /// Consumes the image, returning its buffer.
    pub fn into_vec(self) -> Vec<T> {
        self.data
    }

    /// Row `y`.
    #[inline]
    pub fn row(&self, y: usize) -> &[T] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// Row `y`, mutable.
    #[inline]
    pub fn row_mut(&mut self, y: usize) -> &mut [T] {
        &mut self.data[y * self.width..(y + 1) * self.width]
    }

    /// Whether (x, y) is inside the image (signed coordinates allowed).
    #[inline]
    pub fn contains(&self, x: i64, y: i64) -> bool {
        x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height
    }

    /// The pixel at (x, y); panics outside the image (use [`Image::get`] for checked access).
    #[inline]
    pub fn at(&self, x: usize, y: usize) -> &T {
        &self.data[y * self.width + x]
    }

    /// The pixel at (x, y), mutable.
    #[inline]
    pub fn at_mut(&mut self, x: usize, y: usize) -> &mut T {
        &mut self.data[y * self.width + x]
    }

    /// The pixel at signed (x, y), or `None` outside the image.
    #[inline]
    pub fn get(&self, x: i64, y: i64) -> Option<&T> {
        self.contains(x, y)
            .then(|| &self.data[y as usize * self.width + x as usize])
    }

    /// Whether `other` has the same width and height.
    #[inline]
    pub fn same_size<U>(&self, other: &Image<U>) -> bool {
        self.size() == other.size()
    }

    /// The rectangle covering the whole image.
    pub fn rect(&self) -> Rect {
        Rect::new(0, 0, self.width, self.height)
    }

    /// Iterates over the rows, top to bottom.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = &[T]> + '_ {
        // `max(1)`: `chunks_exact(0)` panics; an image of width 0 has no pixels anyway.
        self.data.chunks_exact(self.width.max(1))
    }

    /// Converts a linear index into `as_slice()` back to (x, y).
    #[inline]
    pub fn coords_of(&self, index: usize) -> (usize, usize) {
        (index % self.width, index / self.width)
    }
}

impl<T: Send + Sync> Image<T> {
    /// Calls `f(y, row)` for every row, rows processed in parallel with rayon.
    ///
    /// Each row is produced by the same code whatever thread runs it, so as long as `f`
    /// depends only on `y` and its captured read-only inputs the result is bit-identical for any
    /// thread count.
    pub(crate) fn par_rows_mut<F>(&mut self, f: F)
    where
        F: Fn(usize, &mut [T]) + Send + Sync,
    {
        self.par_rows_mut_with(|| (), |(), y, row| f(y, row));
    }

    /// Like [`Image::par_rows_mut`] with a per-task scratch value made by `init` (row buffers).
    /// `f` must fully overwrite whatever it reads from the scratch, so that results do not
    /// depend on which rows shared a task.
    pub(crate) fn par_rows_mut_with<S, I, F>(&mut self, init: I, f: F)
    where
        I: Fn() -> S + Send + Sync,
        F: Fn(&mut S, usize, &mut [T]) + Send + Sync,
    {
        use rayon::prelude::*;
        if self.width == 0 || self.height == 0 {
            return;
        }
        // Rows per rayon task: enough work per task that scheduling costs are negligible.
        let rows_per_task = (16_384 / self.width).max(1);
        self.data
            .par_chunks_mut(self.width)
            .with_min_len(rows_per_task)
            .enumerate()
            .for_each_init(init, |scratch, (y, row)| f(scratch, y, row));
    }
}

/// Calls `f(scratch, y, row_a, row_b)` for every row of two images of the same size in
/// parallel; the two-output version of [`Image::par_rows_mut_with`], with the same determinism.
pub(crate) fn par_rows_mut_pair<A, B, S, I, F>(a: &mut Image<A>, b: &mut Image<B>, init: I, f: F)
where
    A: Send,
    B: Send,
    I: Fn() -> S + Send + Sync,
    F: Fn(&mut S, usize, &mut [A], &mut [B]) + Send + Sync,
{
    use rayon::prelude::*;
    assert!(
        a.same_size(b),
        "par_rows_mut_pair needs images of the same size"
    );
    if a.width == 0 || a.height == 0 {
        return;
    }
    let rows_per_task = (16_384 / a.width).max(1);
    a.data
        .par_chunks_mut(a.width)
        .zip(b.data.par_chunks_mut(b.width))
        .with_min_len(rows_per_task)
        .enumerate()
        .for_each_init(init, |scratch, (y, (row_a, row_b))| {
            f(scratch, y, row_a, row_b)
        });
}

impl Image<f32> {
    /// Bilinear interpolation at the continuous position (x, y), or `None` outside
    /// [0, width - 1] x [0, height - 1] (pixel centres at integer coordinates) or for NaN input.
    #[inline]
    pub fn bilinear(&self, x: f32, y: f32) -> Option<f32> {
        BilinearCell::of(self.size(), x, y).map(|cell| self.blend_cell(&cell))
    }

    /// Bilinear interpolation with the position clamped into the image first, i.e. the border
    /// pixels repeat outwards. An empty image samples as 0.
    #[inline]
    pub fn bilinear_clamped(&self, x: f32, y: f32) -> f32 {
        if self.data.is_empty() {
            return 0.0;
        }
        // `max` then `min` also maps NaN to 0.
        let x = x.max(0.0).min(self.width as f32 - 1.0);
        let y = y.max(0.0).min(self.height as f32 - 1.0);
        self.interpolate(x, y)
    }

    /// Bilinear interpolation for a position already known to lie inside the image.
    #[inline]
    fn interpolate(&self, x: f32, y: f32) -> f32 {
        self.blend_cell(&BilinearCell::inside(self.size(), x, y))
    }

    /// The bilinear blend of the image's four pixels of `cell`.
    #[inline]
    pub(crate) fn blend_cell(&self, cell: &BilinearCell) -> f32 {
        let (top, bottom) = (self.row(cell.y0), self.row(cell.y1));
        cell.blend([top[cell.x0], top[cell.x1], bottom[cell.x0], bottom[cell.x1]])
    }
}

/// The four pixels around a position inside an image and its fractional offsets: the one
/// place the bilinear weights are computed, so that an interpolation of values computed on
/// demand ([`crate::filter::central_difference_bilinear`]) is bit for bit
/// [`Image::bilinear`] of the image of those values.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BilinearCell {
    pub(crate) x0: usize,
    pub(crate) x1: usize,
    pub(crate) y0: usize,
    pub(crate) y1: usize,
    fx: f32,
    fy: f32,
}

impl BilinearCell {
    /// The cell of (x, y) in an image of `(width, height)`, or `None` outside
    /// [0, width - 1] x [0, height - 1] or for NaN input (as [`Image::bilinear`]).
    #[inline]
    pub(crate) fn of(size: (usize, usize), x: f32, y: f32) -> Option<Self> {
        let inside =
            x >= 0.0 && y >= 0.0 && x <= (size.0 as f32 - 1.0) && y <= (size.1 as f32 - 1.0);
        inside.then(|| Self::inside(size, x, y))
    }

    /// The cell of a position already known to lie inside the image.
    #[inline]
    fn inside(size: (usize, usize), x: f32, y: f32) -> Self {
        let x0 = x as usize; // floor, since x >= 0
        let y0 = y as usize;
        Self {
            x0,
            x1: (x0 + 1).min(size.0 - 1),
            y0,
            y1: (y0 + 1).min(size.1 - 1),
            fx: x - x0 as f32,
            fy: y - y0 as f32,
        }
    }

    /// The interpolated value of the corner values `[(x0, y0), (x1, y0), (x0, y1), (x1, y1)]`.
    #[inline]
    pub(crate) fn blend(&self, [a, b, c, d]: [f32; 4]) -> f32 {
        let t = a + self.fx * (b - a);
        let u = c + self.fx * (d - c);
        t + self.fy * (u - t)
    }
}

/// The observed depth at the pixel nearest `pixel` (metres), `None` where there is no return
/// (0, negative, NaN or outside the image).
pub fn depth_reading(depth: &DepthImage, pixel: [f64; 2]) -> Option<f64> {
    depth
        .get(pixel[0].round() as i64, pixel[1].round() as i64)
        .copied()
        .filter(|z| *z > 0.0 && z.is_finite())
        .map(f64::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crop_is_the_window_cut_to_the_image() {
        let img = Image::from_fn(7, 5, |x, y| 10 * y + x);
        let mut out = Image::new(2, 2, 0);
        img.crop_into([2, 1], [3, 2], &mut out);
        assert_eq!(out.size(), (3, 2));
        assert_eq!(out.as_slice(), &[12, 13, 14, 22, 23, 24]);
        img.crop_into([5, 3], [9, 9], &mut out);
        assert_eq!(out.as_slice(), &[35, 36, 45, 46]);
        img.crop_into([9, 0], [2, 2], &mut out);
        assert_eq!(out.size(), (0, 2));
    }

    #[test]
    fn depth_comes_from_the_observed_image() {
        let mut depth = DepthImage::new(10, 10, 0.8);
        *depth.at_mut(3, 4) = 0.0;
        assert_eq!(depth_reading(&depth, [5.2, 5.4]), Some(f64::from(0.8f32)));
        assert_eq!(depth_reading(&depth, [3.4, 3.6]), None);
        assert_eq!(depth_reading(&depth, [30.0, 3.0]), None);
    }

    #[test]
    fn indexing_is_row_major() {
        let mut img = Image::new(3, 2, 0u16);
        *img.at_mut(2, 1) = 7;
        assert_eq!(img.as_slice()[5], 7);
        assert_eq!(img.row(1), &[0, 0, 7]);
        assert_eq!(img.get(2, 1), Some(&7));
        assert_eq!(img.get(3, 1), None);
        assert_eq!(img.get(-1, 0), None);
    }

    #[test]
    fn bilinear_interpolates_between_pixel_centres() {
        let img = Image::from_fn(3, 2, |x, y| (x + 10 * y) as f32);
        assert_eq!(img.bilinear(1.0, 1.0), Some(11.0));
        assert_eq!(img.bilinear(0.5, 0.5), Some(5.5));
        assert_eq!(img.bilinear(2.0, 1.0), Some(12.0));
        assert_eq!(img.bilinear(2.01, 1.0), None);
        assert_eq!(img.bilinear(-0.01, 0.0), None);
        assert_eq!(img.bilinear(f32::NAN, 0.0), None);
        assert_eq!(img.bilinear_clamped(-5.0, 0.25), 2.5);
        assert_eq!(img.bilinear_clamped(9.0, 9.0), 12.0);
    }

    #[test]
    fn rect_clipping_and_corners() {
        let r = Rect::from_corners((2, 3), (4, 3));
        assert_eq!(r, Rect::new(2, 3, 3, 1));
        assert_eq!(r.area(), 3);
        assert!(r.contains(4, 3) && !r.contains(5, 3));
        assert_eq!(Rect::new(8, 1, 5, 5).clipped(10, 4), Rect::new(8, 1, 2, 3));
        assert!(Rect::new(20, 0, 5, 5).clipped(10, 4).is_empty());
    }

    #[test]
    fn reset_resizes_and_fills() {
        let mut img = Image::new(4, 4, 1u8);
        img.reset(2, 3, 9);
        assert_eq!(img.size(), (2, 3));
        assert!(img.as_slice().iter().all(|&v| v == 9));
    }

    #[test]
    fn from_vec_checks_length() {
        assert!(Image::from_vec(2, 2, vec![0u8; 3]).is_none());
        assert!(Image::from_vec(2, 2, vec![0u8; 4]).is_some());
    }
}
