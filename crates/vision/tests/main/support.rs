//! Synthetic scenes with analytically known geometry, anti-aliased so that sub-pixel
//! positions are meaningful.

use vision::{GrayF32, Rgb8};

/// Edge profile across a boundary: 0 far on the negative side, 1 far on the positive side,
/// 0.5 on the boundary; `softness_px` sets the width of the transition.
pub fn smooth_step(signed_distance_px: f32, softness_px: f32) -> f32 {
    0.5 * (1.0 + (signed_distance_px / softness_px).tanh())
}

/// A bright disc (value `inside`) on a uniform background (`outside`).
pub fn disc(
    size: (usize, usize),
    centre: [f32; 2],
    radius_px: f32,
    inside: f32,
    outside: f32,
) -> GrayF32 {
    GrayF32::from_fn(size.0, size.1, |x, y| {
        let r = (x as f32 - centre[0]).hypot(y as f32 - centre[1]);
        outside + (inside - outside) * smooth_step(radius_px - r, 0.8)
    })
}

/// A bright bar (a projected cylinder) of half-width `half_width_px` around the infinite line
/// through `centre` with direction angle `axis_rad`, on a uniform background.
pub fn bar(
    size: (usize, usize),
    centre: [f32; 2],
    axis_rad: f32,
    half_width_px: f32,
    inside: f32,
    outside: f32,
) -> GrayF32 {
    let normal = [-axis_rad.sin(), axis_rad.cos()];
    GrayF32::from_fn(size.0, size.1, |x, y| {
        let across = (x as f32 - centre[0]) * normal[0] + (y as f32 - centre[1]) * normal[1];
        outside + (inside - outside) * smooth_step(half_width_px - across.abs(), 0.8)
    })
}

/// A smooth, textured grey function (no straight edges), values in about [0.1, 0.9].
pub fn texture(x: f32, y: f32) -> f32 {
    let blob =
        |cx: f32, cy: f32, s: f32| (-((x - cx).powi(2) + (y - cy).powi(2)) / (2.0 * s * s)).exp();
    0.5 + 0.2 * (0.21 * x).sin() * (0.17 * y).cos() + 0.25 * blob(50.0, 40.0, 9.0)
        - 0.2 * blob(110.0, 75.0, 12.0)
}

/// Skin colour used by the colour scene (sRGB).
pub const SKIN: [u8; 3] = [222, 170, 138];

/// A colour frame: bluish textured background, a skin-coloured disc (the "hand") and a
/// saturated red square (a distractor).
pub fn colour_scene(size: (usize, usize), hand_centre: [f32; 2], hand_radius_px: f32) -> Rgb8 {
    Rgb8::from_fn(size.0, size.1, |x, y| {
        let (xf, yf) = (x as f32, y as f32);
        let grey = (60.0 + 40.0 * texture(xf, yf)) as u8;
        let background = [grey, grey, grey.saturating_add(50)];
        if (xf - hand_centre[0]).hypot(yf - hand_centre[1]) <= hand_radius_px {
            SKIN
        } else if (10..30).contains(&x) && (10..30).contains(&y) {
            [200, 20, 30]
        } else {
            background
        }
    })
}
