//! Owned, row-major image buffers.
//!
//! One generic [`Image<T>`] serves every pixel type: `f32` depth in metres or grey levels,
//! `[u8; 3]` sRGB colour, `u16` link ids, `[f32; 3]` normals. Pixel (x, y) is column x, row y,
//! stored at `y * width + x`; x grows to the right and y downwards, as in the camera model.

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

impl<T: Clone> Image<T> {
    /// An image filled with `value`.
    pub fn new(width: usize, height: usize, value: T) -> Self {
        Self { width, height, data: vec![value; width * height] }
    }

    /// Sets every pixel to `value` (keeps the allocation).
    pub fn fill(&mut self, value: T) {
        self.data.fill(value);
    }

    /// Applies `f` to every pixel, producing a new image.
    pub fn map<U, F: FnMut(&T) -> U>(&self, f: F) -> Image<U> {
        Image { width: self.width, height: self.height, data: self.data.iter().map(f).collect() }
    }
}

impl<T> Image<T> {
    /// Wraps a row-major buffer; `None` when `data.len() != width * height`.
    pub fn from_vec(width: usize, height: usize, data: Vec<T>) -> Option<Self> {
        (data.len() == width * height).then_some(Self { width, height, data })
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
        self.contains(x, y).then(|| &self.data[y as usize * self.width + x as usize])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn from_vec_checks_length() {
        assert!(Image::from_vec(2, 2, vec![0u8; 3]).is_none());
        assert!(Image::from_vec(2, 2, vec![0u8; 4]).is_some());
    }
}
