//! Linear-light to 8-bit sRGB conversion for the hot shading loop.
//!
//! Decoding reuses `vision::convert`'s exact table. Encoding goes through a 16,384-entry table
//! indexed by the rounded linear value: within one 8-bit level of the exact sRGB curve (the
//! largest error, at the darkest codes where the curve is steepest, is 0.2 levels before
//! rounding), and free of `powf` per pixel.

use std::sync::LazyLock;

pub use vision::convert::srgb8_to_linear;

const ENCODE_STEPS: usize = 16_384;

static LINEAR_TO_SRGB8: LazyLock<Vec<u8>> = LazyLock::new(|| {
    (0..ENCODE_STEPS)
        .map(|i| vision::convert::linear_to_srgb8(i as f32 / (ENCODE_STEPS - 1) as f32))
        .collect()
});

/// The 8-bit sRGB code of a linear value (clamped to [0, 1]; NaN gives 0).
#[inline]
pub fn linear_to_srgb8(linear: f32) -> u8 {
    LINEAR_TO_SRGB8[table_index(linear)]
}

/// The index of the encoding table entry nearest to `linear` clamped to [0, 1] (NaN gives 0).
/// The clamps are selects and the cast goes through `i32` (the value is in range), which
/// compile to a few instructions where `f32::clamp` and a float to `usize` cast need more.
#[inline(always)]
fn table_index(linear: f32) -> usize {
    let v = if linear > 0.0 { linear } else { 0.0 };
    let v = if v < 1.0 { v } else { 1.0 };
    (v * (ENCODE_STEPS - 1) as f32 + 0.5) as i32 as usize
}

/// A linear-RGB colour as 8-bit sRGB.
#[inline(always)]
pub fn encode_rgb(linear: [f32; 3]) -> [u8; 3] {
    let table = &**LINEAR_TO_SRGB8;
    linear.map(|v| table.get(table_index(v)).copied().unwrap_or(u8::MAX))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_encoding_is_within_one_level_of_the_curve() {
        for i in 0..=10_000 {
            let v = i as f32 / 10_000.0;
            let exact = vision::convert::linear_to_srgb8(v) as i32;
            assert!((linear_to_srgb8(v) as i32 - exact).abs() <= 1, "at {v}");
        }
        assert_eq!(linear_to_srgb8(-1.0), 0);
        assert_eq!(linear_to_srgb8(2.0), 255);
        assert_eq!(linear_to_srgb8(f32::NAN), 0);
        for code in 0..=255u8 {
            assert_eq!(linear_to_srgb8(srgb8_to_linear(code)), code);
        }
    }
}
