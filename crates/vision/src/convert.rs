//! Colour conversions: sRGB <-> linear light, RGB -> grey, RGB <-> HSV.
//!
//! Conventions used by every tracker:
//!
//! * **Grey levels are `f32` in [0, 1]** (0 = black, 1 = white), so gradient magnitudes are in
//!   "grey units per pixel" and thresholds do not depend on the bit depth of the source.
//!   [`rgb_to_gray`] is Rec. 601 luma on the *gamma-encoded* sRGB values (what OpenCV and most
//!   published trackers compute), `Y' = 0.299 R' + 0.587 G' + 0.114 B'`. For physically linear
//!   intensity (shading), use [`rgb_to_linear_luminance`] instead (Rec. 709 weights on linear
//!   light).
//! * **Linear light is `f32` in [0, 1]** per channel, decoded with the exact sRGB transfer
//!   function (IEC 61966-2-1), not a 2.2 gamma.
//! * **HSV** is computed on the gamma-encoded values, as is customary for colour histograms:
//!   hue in radians in [0, 2 pi) (0 = red, 2 pi / 3 = green, 4 pi / 3 = blue), saturation and
//!   value in [0, 1]. Grey pixels (saturation 0) get hue 0.

use std::f32::consts::TAU;
use std::sync::LazyLock;

use crate::image::{GrayF32, Image, Rgb8};

/// Linear-light value of every 8-bit sRGB code, computed once.
static SRGB_TO_LINEAR: LazyLock<[f32; 256]> =
    LazyLock::new(|| std::array::from_fn(|code| srgb_decode(code as f32 / 255.0)));

/// Decodes one sRGB-encoded value in [0, 1] to linear light in [0, 1].
#[inline]
pub fn srgb_decode(encoded: f32) -> f32 {
    if encoded <= 0.040_45 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// Encodes one linear-light value in [0, 1] to sRGB in [0, 1] (input clamped to [0, 1]).
#[inline]
pub fn srgb_encode(linear: f32) -> f32 {
    let linear = linear.clamp(0.0, 1.0);
    if linear <= 0.003_130_8 {
        linear * 12.92
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// The decoding table, for whole-image loops: taken once per image, not through the lazy
/// initialisation check for every channel (which kept the luminance loop of a 640 x 480 frame
/// at a fifth of the shading-flow tracker's time; measured: that tracker's CPU per frame
/// 16.6-17.2 ms before, 13.6-14.0 ms after, the same results).
#[inline]
fn linear_table() -> &'static [f32; 256] {
    &SRGB_TO_LINEAR
}

/// Linear light of an 8-bit sRGB code (table look-up).
#[inline]
pub fn srgb8_to_linear(code: u8) -> f32 {
    SRGB_TO_LINEAR[code as usize]
}

/// The 8-bit sRGB code nearest to a linear-light value (clamped to [0, 1]).
#[inline]
pub fn linear_to_srgb8(linear: f32) -> u8 {
    to_u8(srgb_encode(linear))
}

/// Decodes a whole sRGB image to linear light, per channel.
pub fn rgb_to_linear(rgb: &Rgb8) -> Image<[f32; 3]> {
    let lut = linear_table();
    rgb.map(|p| p.map(|c| lut[usize::from(c)]))
}

/// Encodes a linear-light image as 8-bit sRGB (values clamped to [0, 1]).
pub fn linear_to_rgb(linear: &Image<[f32; 3]>) -> Rgb8 {
    linear.map(|p| p.map(linear_to_srgb8))
}

/// Rec. 601 luma weights (R, G, B) on gamma-encoded values.
const LUMA_601: [f32; 3] = [0.299, 0.587, 0.114];
/// Rec. 709 / sRGB luminance weights (R, G, B) on linear values.
const LUMINANCE_709: [f32; 3] = [0.2126, 0.7152, 0.0722];

/// Grey level in [0, 1] of one sRGB pixel: Rec. 601 luma of the encoded values.
#[inline]
pub fn gray_of(rgb: [u8; 3]) -> f32 {
    dot(LUMA_601, rgb.map(f32::from)) / 255.0
}

/// Grey image in [0, 1] (Rec. 601 luma of the encoded values); see the module docs.
pub fn rgb_to_gray(rgb: &Rgb8) -> GrayF32 {
    rgb.map(|&p| gray_of(p))
}

/// Like [`rgb_to_gray`], writing into `gray` (resized as needed) to reuse its allocation.
pub fn rgb_to_gray_into(rgb: &Rgb8, gray: &mut GrayF32) {
    rgb.map_into(gray, |&p| gray_of(p));
}

/// Relative luminance in [0, 1] (Rec. 709 weights on linear light) of every pixel.
pub fn rgb_to_linear_luminance(rgb: &Rgb8) -> GrayF32 {
    let lut = linear_table();
    rgb.map(|p| dot(LUMINANCE_709, p.map(|c| lut[usize::from(c)])))
}

/// A colour in hue / saturation / value form; see the module docs for the ranges.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Hsv {
    /// Hue in radians, [0, 2 pi); 0 for grey pixels.
    pub hue_rad: f32,
    /// Saturation in [0, 1]: (max - min) / max of the encoded channels, 0 for black.
    pub saturation: f32,
    /// Value in [0, 1]: the largest encoded channel.
    pub value: f32,
}

/// HSV of one sRGB pixel (on the encoded values).
pub fn hsv_of(rgb: [u8; 3]) -> Hsv {
    let [r, g, b] = rgb.map(|c| f32::from(c) / 255.0);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let chroma = max - min;
    let saturation = if max > 0.0 { chroma / max } else { 0.0 };
    if chroma <= 0.0 {
        return Hsv {
            hue_rad: 0.0,
            saturation,
            value: max,
        };
    }
    // Hue in sixths of a turn, [-1, 5), following the usual hexcone construction.
    let sextant = if max == r {
        (g - b) / chroma
    } else if max == g {
        (b - r) / chroma + 2.0
    } else {
        (r - g) / chroma + 4.0
    };
    let mut hue_rad = sextant * (TAU / 6.0);
    if hue_rad < 0.0 {
        hue_rad += TAU;
    }
    // Rounding can land exactly on 2 pi; keep the half-open range.
    if hue_rad >= TAU {
        hue_rad = 0.0;
    }
    Hsv {
        hue_rad,
        saturation,
        value: max,
    }
}

/// The sRGB pixel of an HSV colour (inverse of [`hsv_of`] up to 8-bit rounding).
pub fn rgb_of(hsv: Hsv) -> [u8; 3] {
    let value = hsv.value.clamp(0.0, 1.0);
    let chroma = value * hsv.saturation.clamp(0.0, 1.0);
    let sextant = hsv.hue_rad.rem_euclid(TAU) / (TAU / 6.0);
    let second = chroma * (1.0 - ((sextant % 2.0) - 1.0).abs());
    let (r, g, b) = match sextant as u32 {
        0 => (chroma, second, 0.0),
        1 => (second, chroma, 0.0),
        2 => (0.0, chroma, second),
        3 => (0.0, second, chroma),
        4 => (second, 0.0, chroma),
        _ => (chroma, 0.0, second),
    };
    let min = value - chroma;
    [r, g, b].map(|c| to_u8(c + min))
}

/// HSV image of an sRGB image.
pub fn rgb_to_hsv(rgb: &Rgb8) -> Image<Hsv> {
    rgb.map(|&p| hsv_of(p))
}

/// Like [`rgb_to_hsv`], writing into `hsv` (resized as needed) to reuse its allocation.
pub fn rgb_to_hsv_into(rgb: &Rgb8, hsv: &mut Image<Hsv>) {
    rgb.map_into(hsv, |&p| hsv_of(p));
}

#[inline]
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Nearest 8-bit code of a value in [0, 1] (clamped).
#[inline]
fn to_u8(unit: f32) -> u8 {
    (unit.clamp(0.0, 1.0) * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn srgb_transfer_matches_reference_points() {
        assert_eq!(srgb8_to_linear(0), 0.0);
        assert!((srgb8_to_linear(255) - 1.0).abs() < 1e-6);
        // sRGB 50% grey (code 188) is about 50% linear light; code 128 is about 21.6%.
        assert!((srgb8_to_linear(188) - 0.5029).abs() < 1e-3);
        assert!((srgb8_to_linear(128) - 0.2159).abs() < 1e-3);
    }

    #[test]
    fn every_srgb_code_round_trips_through_linear() {
        for code in 0..=255u8 {
            assert_eq!(linear_to_srgb8(srgb8_to_linear(code)), code);
        }
    }

    #[test]
    fn gray_spans_zero_to_one() {
        assert_eq!(gray_of([0, 0, 0]), 0.0);
        assert!((gray_of([255, 255, 255]) - 1.0).abs() < 1e-6);
        assert!(gray_of([0, 255, 0]) > gray_of([255, 0, 0]));
        assert!(gray_of([255, 0, 0]) > gray_of([0, 0, 255]));
        let img = Rgb8::new(3, 2, [255, 255, 255]);
        let mut gray = GrayF32::new(1, 1, 0.0);
        rgb_to_gray_into(&img, &mut gray);
        assert_eq!(gray, rgb_to_gray(&img));
        assert_eq!(gray.size(), (3, 2));
    }

    #[test]
    fn hsv_of_primaries() {
        let close = |a: Hsv, b: Hsv| {
            (a.hue_rad - b.hue_rad).abs() < 1e-5
                && (a.saturation - b.saturation).abs() < 1e-6
                && (a.value - b.value).abs() < 1e-6
        };
        let hsv = |h: f32, s, v| Hsv {
            hue_rad: h,
            saturation: s,
            value: v,
        };
        assert!(close(hsv_of([255, 0, 0]), hsv(0.0, 1.0, 1.0)));
        assert!(close(hsv_of([0, 255, 0]), hsv(TAU / 3.0, 1.0, 1.0)));
        assert!(close(hsv_of([0, 0, 255]), hsv(2.0 * TAU / 3.0, 1.0, 1.0)));
        assert!(close(hsv_of([255, 0, 255]), hsv(5.0 * TAU / 6.0, 1.0, 1.0)));
        assert!(close(hsv_of([0, 0, 0]), hsv(0.0, 0.0, 0.0)));
        assert!(close(hsv_of([51, 51, 51]), hsv(0.0, 0.0, 0.2)));
    }

    proptest! {
        #[test]
        fn hsv_round_trips_and_stays_in_range(r: u8, g: u8, b: u8) {
            let hsv = hsv_of([r, g, b]);
            prop_assert!((0.0..TAU).contains(&hsv.hue_rad));
            prop_assert!((0.0..=1.0).contains(&hsv.saturation));
            prop_assert!((0.0..=1.0).contains(&hsv.value));
            let back = rgb_of(hsv);
            for (c, d) in [r, g, b].into_iter().zip(back) {
                prop_assert!(c.abs_diff(d) <= 1, "{:?} -> {:?} -> {:?}", [r, g, b], hsv, back);
            }
        }
    }
}
