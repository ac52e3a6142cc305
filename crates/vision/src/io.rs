//! PNG files: 8-bit sRGB colour, 16-bit grey (depth in millimetres) and 8-bit grey (masks).
//!
//! These are the formats of the BOP dataset layout that artrack writes and reads:
//! `rgb/*.png` (8-bit RGB), `depth/*.png` (16-bit grey, millimetres, 0 = no return) and
//! `mask_visib/*.png` (8-bit grey, 0 or 255).
//!
//! Readers are strict: a file of another colour type or bit depth (RGBA, palette, 16-bit
//! colour, ...) is an error naming the file, what it holds and what was expected, rather than a
//! silent conversion. Every failure is a [`PngError`] whose message says which file, what is
//! wrong and what to do; nothing here panics on bad input.

use std::fs;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use png::{BitDepth, ColorType};

use crate::image::{DepthImage, Image, Mask};

/// Why reading or writing a PNG failed.
#[derive(Debug, thiserror::Error)]
pub enum PngError {
    /// The file could not be read.
    #[error("cannot read {}: {source}; check that the path is right and the file is readable", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file does not start with the PNG signature.
    #[error(
        "{} is not a PNG file (it does not start with the PNG signature); point at a .png image or convert the file to PNG",
        path.display()
    )]
    NotPng {
        /// The file.
        path: PathBuf,
    },
    /// The file ends before the image data does.
    #[error("{} is truncated (the PNG data ends early); copy or regenerate the file again", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
    },
    /// The PNG data is damaged or uses something the decoder refuses.
    #[error("{} is not a valid PNG: {source}; regenerate the file or re-save it with an image editor", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What the decoder said.
        source: png::DecodingError,
    },
    /// The PNG holds another pixel format than the one asked for.
    #[error(
        "{} holds {found} pixels but {expected} pixels are needed here; convert the file (e.g. `convert in.png {hint} out.png` with ImageMagick) or read it with the matching function",
        path.display()
    )]
    WrongFormat {
        /// The file.
        path: PathBuf,
        /// What the caller needs, e.g. "8-bit RGB".
        expected: &'static str,
        /// What the file holds, e.g. "8-bit RGBA".
        found: String,
        /// ImageMagick options that produce the expected format.
        hint: &'static str,
    },
    /// The image does not have the size the caller needs.
    #[error(
        "{} is {found_width}x{found_height} pixels but {expected_width}x{expected_height} is expected (the camera's resolution); check that the file belongs to this camera and dataset",
        path.display()
    )]
    WrongSize {
        /// The file.
        path: PathBuf,
        /// Width of the file, pixels.
        found_width: usize,
        /// Height of the file, pixels.
        found_height: usize,
        /// Width expected, pixels.
        expected_width: usize,
        /// Height expected, pixels.
        expected_height: usize,
    },
    /// A depth value cannot be stored as 16-bit millimetres.
    #[error(
        "cannot write {}: depth {depth_m} m at pixel ({x}, {y}) is not in 0..=65.535 m; set out-of-range or invalid depths to 0 (no return) before writing",
        path.display()
    )]
    DepthOutOfRange {
        /// The file.
        path: PathBuf,
        /// Column of the first bad pixel.
        x: usize,
        /// Row of the first bad pixel.
        y: usize,
        /// The bad value, metres.
        depth_m: f32,
    },
    /// The header announces an image beyond the reading budget ([`MAX_PNG_SIDE`] pixels a side,
    /// [`MAX_PNG_BYTES`] decoded bytes); refused before any pixel memory is allocated.
    #[error(
        "{} announces a {width}x{height} image ({bytes} decoded bytes), beyond the reader's budget of {MAX_PNG_SIDE} pixels a side and {MAX_PNG_BYTES} bytes; the file is damaged or is not a camera frame (crop or downscale it)",
        path.display()
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Width in the header, pixels.
        width: usize,
        /// Height in the header, pixels.
        height: usize,
        /// Decoded size the header implies, bytes (saturated at `u64::MAX`).
        bytes: u64,
    },
    /// The image has no pixels; PNG cannot store it.
    #[error("cannot write {}: the image is {width}x{height} and PNG needs at least one pixel", path.display())]
    EmptyImage {
        /// The file.
        path: PathBuf,
        /// Width, pixels.
        width: usize,
        /// Height, pixels.
        height: usize,
    },
    /// The file could not be written.
    #[error("cannot write {}: {source}; check that the folder exists and is writable and the disk is not full", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// The encoder refused the image.
    #[error("cannot encode {} as PNG: {source}", path.display())]
    Encode {
        /// The file.
        path: PathBuf,
        /// What the encoder said.
        source: png::EncodingError,
    },
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for [u8; 3] {}
    impl Sealed for u16 {}
    impl Sealed for u8 {}
}

/// A pixel type with a PNG storage format: `[u8; 3]` (8-bit RGB), `u16` (16-bit grey) and
/// `u8` (8-bit grey). Sealed: these three are the formats artrack stores.
pub trait PngPixel: sealed::Sealed + Copy + Default {
    /// Human-readable format name, e.g. "8-bit RGB".
    const NAME: &'static str;
    /// ImageMagick options converting to this format.
    const CONVERT_HINT: &'static str;
    /// PNG colour type.
    const COLOR: ColorType;
    /// PNG bit depth.
    const DEPTH: BitDepth;
    /// Bytes per pixel in PNG's (big-endian) sample order.
    const BYTES: usize;
    /// Decodes one pixel from exactly `BYTES` bytes.
    fn decode(bytes: &[u8]) -> Self;
    /// Appends the pixel's `BYTES` bytes.
    fn encode(self, out: &mut Vec<u8>);
}

impl PngPixel for [u8; 3] {
    const NAME: &'static str = "8-bit RGB";
    const CONVERT_HINT: &'static str = "-alpha off -depth 8 -type TrueColor PNG24:";
    const COLOR: ColorType = ColorType::Rgb;
    const DEPTH: BitDepth = BitDepth::Eight;
    const BYTES: usize = 3;
    fn decode(bytes: &[u8]) -> Self {
        [bytes[0], bytes[1], bytes[2]]
    }
    fn encode(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self);
    }
}

impl PngPixel for u16 {
    const NAME: &'static str = "16-bit grey";
    const CONVERT_HINT: &'static str = "-colorspace Gray -depth 16 PNG48:";
    const COLOR: ColorType = ColorType::Grayscale;
    const DEPTH: BitDepth = BitDepth::Sixteen;
    const BYTES: usize = 2;
    fn decode(bytes: &[u8]) -> Self {
        u16::from_be_bytes([bytes[0], bytes[1]])
    }
    fn encode(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_be_bytes());
    }
}

impl PngPixel for u8 {
    const NAME: &'static str = "8-bit grey";
    const CONVERT_HINT: &'static str = "-colorspace Gray -depth 8 PNG8:";
    const COLOR: ColorType = ColorType::Grayscale;
    const DEPTH: BitDepth = BitDepth::Eight;
    const BYTES: usize = 1;
    fn decode(bytes: &[u8]) -> Self {
        bytes[0]
    }
    fn encode(self, out: &mut Vec<u8>) {
        out.push(self);
    }
}

/// The eight bytes every PNG file starts with.
const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// Reads a PNG of pixel type `T`; any other colour type or bit depth is an error.
pub fn read_png<T: PngPixel>(path: impl AsRef<Path>) -> Result<Image<T>, PngError> {
    let path = path.as_ref();
    let bytes = fs::read(path).map_err(|source| PngError::Read {
        path: path.to_owned(),
        source,
    })?;
    decode_png(&bytes, path)
}

/// Reads a PNG of pixel type `T` that must be `width` x `height` pixels.
pub fn read_png_sized<T: PngPixel>(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
) -> Result<Image<T>, PngError> {
    let path = path.as_ref();
    let image = read_png(path)?;
    if image.size() != (width, height) {
        return Err(PngError::WrongSize {
            path: path.to_owned(),
            found_width: image.width(),
            found_height: image.height(),
            expected_width: width,
            expected_height: height,
        });
    }
    Ok(image)
}

/// Writes an image as a PNG of `T`'s format.
pub fn write_png<T: PngPixel>(path: impl AsRef<Path>, image: &Image<T>) -> Result<(), PngError> {
    let path = path.as_ref();
    let bytes = encode_png(image, path)?;
    fs::write(path, bytes).map_err(|source| PngError::Write {
        path: path.to_owned(),
        source,
    })
}

/// Reads an 8-bit RGB (sRGB) PNG.
pub fn read_rgb8(path: impl AsRef<Path>) -> Result<Image<[u8; 3]>, PngError> {
    read_png(path)
}

/// Writes an 8-bit RGB (sRGB) PNG.
pub fn write_rgb8(path: impl AsRef<Path>, image: &Image<[u8; 3]>) -> Result<(), PngError> {
    write_png(path, image)
}

/// Reads a 16-bit grey PNG of raw values.
pub fn read_gray16(path: impl AsRef<Path>) -> Result<Image<u16>, PngError> {
    read_png(path)
}

/// Writes a 16-bit grey PNG of raw values.
pub fn write_gray16(path: impl AsRef<Path>, image: &Image<u16>) -> Result<(), PngError> {
    write_png(path, image)
}

/// Reads an 8-bit grey PNG of raw values.
pub fn read_gray8(path: impl AsRef<Path>) -> Result<Image<u8>, PngError> {
    read_png(path)
}

/// Writes an 8-bit grey PNG of raw values.
pub fn write_gray8(path: impl AsRef<Path>, image: &Image<u8>) -> Result<(), PngError> {
    write_png(path, image)
}

/// Reads a depth PNG (16-bit grey, millimetres) as z-depth in metres; 0 stays 0 (no return).
pub fn read_depth_mm(path: impl AsRef<Path>) -> Result<DepthImage, PngError> {
    Ok(read_gray16(path)?.map(|&mm| f32::from(mm) * 1e-3))
}

/// Writes z-depth in metres as a depth PNG (16-bit grey, millimetres, rounded to the nearest
/// millimetre). Depths must be finite and within 0..=65.535 m; 0 means no return.
pub fn write_depth_mm(path: impl AsRef<Path>, depth: &DepthImage) -> Result<(), PngError> {
    let path = path.as_ref();
    let millimetres = depth_to_millimetres(depth, UnrepresentableDepth::Refuse).map_err(|bad| {
        PngError::DepthOutOfRange {
            path: path.to_owned(),
            x: bad.x,
            y: bad.y,
            depth_m: bad.depth_m,
        }
    })?;
    write_gray16(path, &millimetres)
}

/// Reads a mask PNG (8-bit grey): non-zero pixels are `true`.
pub fn read_mask(path: impl AsRef<Path>) -> Result<Mask, PngError> {
    Ok(read_gray8(path)?.map(|&v| v != 0))
}

/// Writes a mask as an 8-bit grey PNG: 255 where `true`, 0 elsewhere (the BOP convention).
pub fn write_mask(path: impl AsRef<Path>, mask: &Mask) -> Result<(), PngError> {
    write_gray8(path, &mask.map(|&m| if m { 255 } else { 0 }))
}

/// What [`depth_to_millimetres`] does with a depth that 16-bit millimetres cannot hold
/// (NaN, infinite, negative, or above 65.535 m once rounded).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnrepresentableDepth {
    /// Refuse the image, naming the first such pixel ([`write_depth_mm`]).
    Refuse,
    /// Store 0, the "no return" value (the BOP exporter: a sensor reports no depth there).
    NoReturn,
}

/// A depth pixel that does not fit in 16-bit millimetres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthNotRepresentable {
    /// Column.
    pub x: usize,
    /// Row.
    pub y: usize,
    /// The value, metres.
    pub depth_m: f32,
}

/// Depth in metres to whole millimetres (rounded to nearest, in f64), handling depths that do
/// not fit as `policy` says. Depths below half a millimetre become 0 (no return) either way.
pub fn depth_to_millimetres(
    depth: &DepthImage,
    policy: UnrepresentableDepth,
) -> Result<Image<u16>, DepthNotRepresentable> {
    let millimetres = |d: f32| {
        let mm = (f64::from(d) * 1e3).round();
        (d >= 0.0 && mm <= f64::from(u16::MAX)).then_some(mm as u16)
    };
    let first_unrepresentable = || {
        depth
            .as_slice()
            .iter()
            .position(|&d| millimetres(d).is_none())
    };
    if policy == UnrepresentableDepth::Refuse
        && let Some(i) = first_unrepresentable()
    {
        let (x, y) = depth.coords_of(i);
        return Err(DepthNotRepresentable {
            x,
            y,
            depth_m: depth.as_slice()[i],
        });
    }
    Ok(depth.map(|&d| millimetres(d).unwrap_or(0)))
}

/// Widest or tallest PNG the readers accept, pixels (far above any camera frame here).
pub const MAX_PNG_SIDE: usize = 16_384;

/// Largest decoded PNG the readers accept, bytes (256 MiB).
pub const MAX_PNG_BYTES: u64 = 1 << 28;

/// Whether a `width` x `height` image of `bytes_per_pixel` fits the reading budget.
fn within_png_budget(width: usize, height: usize, bytes_per_pixel: usize) -> Result<(), u64> {
    let bytes = (width as u64)
        .saturating_mul(height as u64)
        .saturating_mul(bytes_per_pixel as u64);
    if width <= MAX_PNG_SIDE && height <= MAX_PNG_SIDE && bytes <= MAX_PNG_BYTES {
        Ok(())
    } else {
        Err(bytes)
    }
}

/// Decodes PNG bytes (read from `path`, named in errors) as pixels of `T`.
pub fn decode_png<T: PngPixel>(bytes: &[u8], path: &Path) -> Result<Image<T>, PngError> {
    if !bytes.starts_with(&PNG_SIGNATURE) {
        return Err(PngError::NotPng {
            path: path.to_owned(),
        });
    }
    let decoding_error = |source: png::DecodingError| match source {
        png::DecodingError::IoError(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            PngError::Truncated {
                path: path.to_owned(),
            }
        }
        source => PngError::Corrupt {
            path: path.to_owned(),
            source,
        },
    };
    let mut reader = png::Decoder::new(Cursor::new(bytes))
        .read_info()
        .map_err(decoding_error)?;
    let info = reader.info();
    let (color, depth) = (info.color_type, info.bit_depth);
    let (width, height) = (info.width as usize, info.height as usize);
    if (color, depth) != (T::COLOR, T::DEPTH) {
        return Err(PngError::WrongFormat {
            path: path.to_owned(),
            expected: T::NAME,
            found: format_name(color, depth),
            hint: T::CONVERT_HINT,
        });
    }
    within_png_budget(width, height, T::BYTES).map_err(|bytes| PngError::TooLarge {
        path: path.to_owned(),
        width,
        height,
        bytes,
    })?;
    let mut buffer = vec![
        0;
        reader
            .output_buffer_size()
            .ok_or_else(|| decoding_error(png::DecodingError::LimitsExceeded))?
    ];
    let frame = reader.next_frame(&mut buffer).map_err(decoding_error)?;
    // Read on to the end marker, so that a file cut after its image data is still refused.
    reader.finish().map_err(decoding_error)?;
    let row_bytes = width * T::BYTES;
    let mut pixels = Vec::with_capacity(width * height);
    for row in buffer.chunks_exact(frame.line_size).take(height) {
        pixels.extend(row[..row_bytes].chunks_exact(T::BYTES).map(T::decode));
    }
    Image::from_vec(width, height, pixels).ok_or(PngError::Truncated {
        path: path.to_owned(),
    })
}

/// Encodes `image` as PNG bytes (`path` named in errors).
fn encode_png<T: PngPixel>(image: &Image<T>, path: &Path) -> Result<Vec<u8>, PngError> {
    let (width, height) = image.size();
    let empty = || PngError::EmptyImage {
        path: path.to_owned(),
        width,
        height,
    };
    let (Ok(w), Ok(h)) = (u32::try_from(width), u32::try_from(height)) else {
        return Err(empty());
    };
    if w == 0 || h == 0 {
        return Err(empty());
    }
    let encoding_error = |source| PngError::Encode {
        path: path.to_owned(),
        source,
    };
    let mut data = Vec::with_capacity(width * height * T::BYTES);
    for &p in image.as_slice() {
        p.encode(&mut data);
    }
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, w, h);
    encoder.set_color(T::COLOR);
    encoder.set_depth(T::DEPTH);
    let mut writer = encoder.write_header().map_err(encoding_error)?;
    writer.write_image_data(&data).map_err(encoding_error)?;
    writer.finish().map_err(encoding_error)?;
    Ok(bytes)
}

/// "8-bit RGBA", "16-bit grey", ...
fn format_name(color: ColorType, depth: BitDepth) -> String {
    let color = match color {
        ColorType::Grayscale => "grey",
        ColorType::Rgb => "RGB",
        ColorType::Indexed => "palette (indexed colour)",
        ColorType::GrayscaleAlpha => "grey + alpha",
        ColorType::Rgba => "RGBA",
    };
    format!("{}-bit {color}", depth as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh file path in the system temporary folder, removed when dropped.
    fn temp_path(name: &str) -> tempfile::TempPath {
        tempfile::Builder::new()
            .prefix(name)
            .suffix(".png")
            .tempfile()
            .unwrap_or_else(|e| panic!("temporary file: {e}"))
            .into_temp_path()
    }

    fn message(error: PngError) -> String {
        error.to_string()
    }

    #[test]
    fn every_format_round_trips() -> Result<(), PngError> {
        let rgb = Image::from_fn(5, 3, |x, y| [x as u8 * 50, y as u8 * 80, 7]);
        let path = temp_path("rgb.png");
        write_rgb8(&path, &rgb)?;
        assert_eq!(read_rgb8(&path)?, rgb);
        assert_eq!(read_png_sized::<[u8; 3]>(&path, 5, 3)?, rgb);

        let gray16 = Image::from_fn(4, 2, |x, y| (x * 20_000 + y * 3) as u16);
        let path16 = temp_path("g16.png");
        write_gray16(&path16, &gray16)?;
        assert_eq!(read_gray16(&path16)?, gray16);

        let mask = Mask::from_fn(3, 3, |x, y| x == y);
        let path_mask = temp_path("mask.png");
        write_mask(&path_mask, &mask)?;
        assert_eq!(read_mask(&path_mask)?, mask);
        assert_eq!(read_gray8(&path_mask)?.as_slice()[0], 255);
        for p in [path, path16, path_mask] {
            let _ = fs::remove_file(p);
        }
        Ok(())
    }

    #[test]
    fn depth_round_trips_to_the_millimetre() -> Result<(), PngError> {
        let depth = DepthImage::from_vec(3, 1, vec![0.0, 1.2344, 65.535])
            .ok_or(PngError::NotPng { path: "?".into() })?;
        let path = temp_path("depth.png");
        write_depth_mm(&path, &depth)?;
        let back = read_depth_mm(&path)?;
        assert_eq!(read_gray16(&path)?.as_slice(), &[0, 1234, 65_535]);
        assert!((back.as_slice()[1] - 1.234).abs() < 1e-6);
        assert_eq!(back.as_slice()[0], 0.0);
        let _ = fs::remove_file(path);
        Ok(())
    }

    #[test]
    fn the_two_depth_policies_agree_on_every_representable_depth() -> Result<(), PngError> {
        let values = [
            0.0,
            0.0004,
            0.0005,
            1.2344,
            1.2345,
            65.535,
            65.5354,
            65.5356,
            -0.0001,
            -1.0,
            f32::NAN,
            f32::INFINITY,
        ];
        let depth = DepthImage::from_vec(values.len(), 1, values.to_vec())
            .ok_or(PngError::NotPng { path: "?".into() })?;
        let no_return = depth_to_millimetres(&depth, UnrepresentableDepth::NoReturn)
            .map_err(|_| PngError::NotPng { path: "?".into() })?;
        assert_eq!(
            no_return.as_slice(),
            &[0, 0, 1, 1234, 1235, 65_535, 65_535, 0, 0, 0, 0, 0]
        );
        for (k, &d) in values.iter().enumerate() {
            let one = DepthImage::new(1, 1, d);
            match depth_to_millimetres(&one, UnrepresentableDepth::Refuse) {
                Ok(mm) => assert_eq!(mm.as_slice()[0], no_return.as_slice()[k], "{d}"),
                Err(bad) => {
                    assert!(k >= 7, "{d} refused");
                    assert_eq!((bad.x, bad.y), (0, 0));
                }
            }
        }
        Ok(())
    }

    #[test]
    fn images_beyond_the_budget_are_refused_before_decoding() -> Result<(), PngError> {
        assert!(within_png_budget(MAX_PNG_SIDE, 4_096, 4).is_ok());
        assert_eq!(
            within_png_budget(MAX_PNG_SIDE, MAX_PNG_SIDE, 2),
            Err(1 << 29)
        );
        assert!(within_png_budget(usize::MAX, usize::MAX, 3).is_err());
        let wide = Image::<u8>::new(MAX_PNG_SIDE + 1, 1, 0);
        let path = temp_path("wide.png");
        write_gray8(&path, &wide)?;
        let text = read_gray8(&path).map_err(message).expect_err("too wide");
        assert!(
            text.contains("wide.png") && text.contains("16385x1") && text.contains("budget"),
            "{text}"
        );
        let _ = fs::remove_file(path);
        Ok(())
    }

    #[test]
    fn out_of_range_depth_is_refused_with_the_pixel() {
        let depth = DepthImage::from_fn(3, 2, |x, y| if (x, y) == (2, 1) { f32::NAN } else { 1.0 });
        let err = write_depth_mm(temp_path("bad-depth.png"), &depth).map_err(message);
        let text = err.expect_err("NaN depth");
        assert!(
            text.contains("(2, 1)") && text.contains("bad-depth.png") && text.contains("set"),
            "{text}"
        );
        let far = DepthImage::new(1, 1, 70.0);
        assert!(matches!(
            write_depth_mm(temp_path("far.png"), &far),
            Err(PngError::DepthOutOfRange { .. })
        ));
    }

    #[test]
    fn bad_files_give_errors_that_name_the_file_and_the_fix() -> Result<(), PngError> {
        let folder = tempfile::tempdir().map_err(|source| PngError::Write {
            path: std::env::temp_dir(),
            source,
        })?;
        let missing = folder.path().join("does-not-exist.png");
        let text = read_rgb8(&missing)
            .map_err(message)
            .expect_err("missing file");
        assert!(
            text.contains("does-not-exist.png") && text.contains("check that the path"),
            "{text}"
        );

        let not_png = temp_path("not-a-png.png");
        fs::write(&not_png, b"P6\n2 2\n255\n").map_err(|source| PngError::Write {
            path: not_png.to_path_buf(),
            source,
        })?;
        assert!(matches!(read_rgb8(&not_png), Err(PngError::NotPng { .. })));

        let good = temp_path("good.png");
        write_rgb8(
            &good,
            &Image::from_fn(40, 30, |x, y| [(x * 6) as u8, (y * 8) as u8, (x ^ y) as u8]),
        )?;
        let bytes = fs::read(&good).map_err(|source| PngError::Read {
            path: good.to_path_buf(),
            source,
        })?;
        let truncated = temp_path("truncated.png");
        fs::write(&truncated, &bytes[..bytes.len() / 2]).map_err(|source| PngError::Write {
            path: truncated.to_path_buf(),
            source,
        })?;
        let error = read_rgb8(&truncated).expect_err("truncated");
        assert!(matches!(error, PngError::Truncated { .. }), "{error:?}");
        let text = message(error);
        assert!(
            text.contains("truncated.png") && text.contains("ends early"),
            "{text}"
        );

        let wrong_depth = read_gray16(&good)
            .map_err(message)
            .expect_err("RGB read as 16-bit grey");
        assert!(
            wrong_depth.contains("holds 8-bit RGB")
                && wrong_depth.contains("16-bit grey pixels are needed"),
            "{wrong_depth}"
        );
        let wrong_size = read_png_sized::<[u8; 3]>(&good, 640, 480)
            .map_err(message)
            .expect_err("size");
        assert!(
            wrong_size.contains("40x30") && wrong_size.contains("640x480"),
            "{wrong_size}"
        );

        let empty = write_rgb8(temp_path("empty.png"), &Image::new(0, 4, [0; 3]));
        assert!(matches!(empty, Err(PngError::EmptyImage { .. })));
        for p in [not_png, good, truncated] {
            let _ = fs::remove_file(p);
        }
        Ok(())
    }

    #[test]
    fn rgba_files_are_refused_with_a_conversion_hint() -> Result<(), PngError> {
        let path = temp_path("rgba.png");
        let mut bytes = Vec::new();
        let mut encoder = png::Encoder::new(&mut bytes, 1, 1);
        encoder.set_color(ColorType::Rgba);
        encoder.set_depth(BitDepth::Eight);
        let encode = |source| PngError::Encode {
            path: path.to_path_buf(),
            source,
        };
        let mut writer = encoder.write_header().map_err(encode)?;
        writer.write_image_data(&[1, 2, 3, 4]).map_err(encode)?;
        writer.finish().map_err(encode)?;
        fs::write(&path, &bytes).map_err(|source| PngError::Write {
            path: path.to_path_buf(),
            source,
        })?;
        let text = read_rgb8(&path).map_err(message).expect_err("RGBA");
        assert!(
            text.contains("8-bit RGBA") && text.contains("-alpha off"),
            "{text}"
        );
        let _ = fs::remove_file(path);
        Ok(())
    }
}
