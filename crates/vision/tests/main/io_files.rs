//! PNG files: a rendered frame survives the round trip, and damaged files give errors, never
//! panics.

use proptest::prelude::*;
use vision::io::{PngError, read_depth_mm, read_mask, read_rgb8, write_depth_mm, write_rgb8};
use vision::{DepthImage, Rgb8};

use crate::support::colour_scene;

/// A fresh file path in the system temporary folder, removed when dropped.
fn temp_path(name: &str) -> tempfile::TempPath {
    tempfile::Builder::new()
        .prefix(name)
        .suffix(".png")
        .tempfile()
        .unwrap_or_else(|e| panic!("temporary file: {e}"))
        .into_temp_path()
}

/// A small valid PNG, as bytes.
fn small_png_bytes(name: &str) -> Vec<u8> {
    let path = temp_path(name);
    let written = write_rgb8(&path, &colour_scene((24, 16), [12.0, 8.0], 5.0));
    assert!(written.is_ok(), "{written:?}");
    let bytes = std::fs::read(&path).unwrap_or_default();
    let _ = std::fs::remove_file(path);
    bytes
}

#[test]
fn a_colour_frame_and_a_depth_map_round_trip() -> Result<(), PngError> {
    let frame = colour_scene((160, 120), [95.0, 60.0], 18.0);
    let path = temp_path("frame.png");
    write_rgb8(&path, &frame)?;
    assert_eq!(read_rgb8(&path)?, frame);
    // The frame is not a depth map, and the error says so.
    let as_depth = read_depth_mm(&path).map_err(|e| e.to_string());
    assert!(as_depth.is_err_and(|e| e.contains("8-bit RGB") && e.contains("16-bit grey")));

    let depth = DepthImage::from_fn(64, 48, |x, y| {
        if x < 4 {
            0.0
        } else {
            0.4 + 0.01 * (x + y) as f32
        }
    });
    let depth_path = temp_path("depth.png");
    write_depth_mm(&depth_path, &depth)?;
    let back = read_depth_mm(&depth_path)?;
    for (a, b) in depth.as_slice().iter().zip(back.as_slice()) {
        assert!((a - b).abs() <= 0.0005 + 1e-6, "{a} vs {b}");
    }
    assert!(read_mask(&depth_path).is_err(), "16-bit grey is not a mask");
    let _ = std::fs::remove_file(path);
    let _ = std::fs::remove_file(depth_path);
    Ok(())
}

#[test]
fn every_truncation_is_an_error() {
    let bytes = small_png_bytes("whole.png");
    assert!(bytes.len() > 60);
    let path = temp_path("cut.png");
    for cut in 0..bytes.len() {
        assert!(std::fs::write(&path, &bytes[..cut]).is_ok());
        match read_rgb8(&path) {
            Err(PngError::NotPng { .. }) => assert!(cut < 8, "cut {cut}"),
            Err(PngError::Truncated { .. } | PngError::Corrupt { .. }) => {
                assert!(cut >= 8, "cut {cut}")
            }
            other => panic!("cut at {cut} of {}: {other:?}", bytes.len()),
        }
    }
    let _ = std::fs::remove_file(path);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn corrupted_bytes_never_panic(position in 8usize..10_000, value: u8) {
        let mut bytes = small_png_bytes(&format!("corrupt-src-{position}-{value}.png"));
        let position = position % bytes.len();
        bytes[position] = value;
        let path = temp_path(&format!("corrupt-{position}-{value}.png"));
        prop_assert!(std::fs::write(&path, &bytes).is_ok());
        // Either an error or, if the damage hit nothing checked, an image of the right size.
        if let Ok(image) = read_rgb8(&path) {
            let image: Rgb8 = image;
            prop_assert_eq!(image.size(), (24, 16));
        }
        let _ = std::fs::remove_file(path);
    }
}
