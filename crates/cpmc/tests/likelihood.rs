//! The likelihood histograms: the background bin, the face exclusion and the grid walk.

use cpmc::frame::{Exclusion, Frame, SkinGate, bhattacharyya};
use cpmc::skin::{SkinCounts, SkinModel};
use proptest::prelude::*;
use vision::histogram::HsvBins;
use vision::{DepthImage, Rgb8};

const SKIN: [u8; 3] = [220, 160, 130];
const BLUE: [u8; 3] = [40, 60, 160];

fn model() -> SkinModel {
    let mut counts = SkinCounts::default();
    for _ in 0..50 {
        counts.add(SKIN, true);
        counts.add(BLUE, false);
    }
    SkinModel::from_counts(&counts)
}

/// A 60 x 40 frame at 1 m, blue, with a 16 x 16 skin square at columns 20..36, rows 12..28.
fn square() -> (Rgb8, DepthImage) {
    let mut colour = Rgb8::new(60, 40, BLUE);
    for v in 12..28 {
        for u in 20..36 {
            *colour.at_mut(u, v) = SKIN;
        }
    }
    (colour, DepthImage::new(60, 40, 1.0))
}

#[test]
fn the_background_bin_makes_the_likelihood_peak_on_the_target() {
    let model = model();
    let gate = SkinGate {
        model: &model,
        threshold: 1.0,
    };
    let (colour, depth) = square();
    let distance = |background_bin: bool, shift: f64| {
        let frame = Frame::new(&colour, &depth, 1, 0.4, 2.0, Some(gate))
            .with_histograms(HsvBins::new(8, 8, 1), background_bin);
        let (mut reference, mut h) = (Vec::new(), Vec::new());
        // a box 4 px wider than the square on each side, then the same box moved right
        let on = [16.0, 8.0, 39.0, 31.0];
        frame.histogram_and_depth(&on, Some(1.0), 0.15, None, &mut reference);
        let moved = [on[0] + shift, on[1], on[2] + shift, on[3]];
        frame.histogram_and_depth(&moved, Some(1.0), 0.15, None, &mut h);
        assert_eq!(h.len(), frame.histogram_len());
        bhattacharyya(&reference, &h)
    };
    assert!(distance(true, 0.0) < 1e-6);
    // a 24 x 24 box: 256 of 576 pixels skin on the square, 192 when moved 8 px right;
    // BC = (sqrt(256 * 192) + sqrt(320 * 384)) / 576 = 0.99347,
    // D = sqrt(1 - 0.99347) = 0.0808
    let d8 = distance(true, 8.0);
    assert!((d8 - 0.0808).abs() < 1e-3, "{d8}");
    assert!(distance(true, 12.0) > d8, "the farther off, the worse");
    // without it only the skin pixels count, and any box that holds some scores 0
    assert!(distance(false, 8.0) < 1e-6);
    assert!(distance(false, 12.0) < 1e-6);
}

#[test]
fn an_exclusion_leaves_out_what_is_not_in_front_of_it() {
    let model = model();
    let gate = SkinGate {
        model: &model,
        threshold: 1.0,
    };
    let (colour, mut depth) = square();
    let frame = Frame::new(&colour, &depth, 1, 0.4, 2.0, Some(gate));
    let b = [0.0, 0.0, 59.0, 39.0];
    let mut h = Vec::new();
    let all = frame.histogram_and_depth(&b, None, 0.15, None, &mut h).0;
    assert_eq!(all, 256);
    // the left half of the square excluded (at the face's depth)
    let exclude = Exclusion {
        bbox: [0.0, 0.0, 27.5, 39.0],
        nearer_than_m: 0.9,
    };
    let kept = frame
        .histogram_and_depth(&b, None, 0.15, Some(&exclude), &mut h)
        .0;
    assert_eq!(kept, 128);
    // pixels nearer than the exclusion's depth (a hand in front of the face) are kept
    for v in 12..28 {
        for u in 20..28 {
            *depth.at_mut(u, v) = 0.7;
        }
    }
    let frame = Frame::new(&colour, &depth, 1, 0.4, 2.0, Some(gate));
    let (kept, z) = frame.histogram_and_depth(&b, None, 0.5, Some(&exclude), &mut h);
    assert_eq!(kept, 256);
    let z = z.unwrap_or(f64::NAN);
    assert!((z - 0.85).abs() < 1e-6, "{z}");
    assert!(exclude.excludes(5.0, 5.0, None), "no depth: excluded");
    assert!(!exclude.excludes(40.0, 5.0, Some(1.0)), "outside the box");
}

proptest! {
    /// The histogram walks exactly the grid pixels of the box (clipped to the image).
    #[test]
    fn histograms_count_the_grid_pixels_of_the_box(
        stride in 1usize..5,
        u0 in -20.0f64..70.0,
        v0 in -20.0f64..50.0,
        w in 0.0f64..50.0,
        h in 0.0f64..50.0,
    ) {
        let colour = Rgb8::new(60, 40, SKIN);
        let depth = DepthImage::new(60, 40, 1.0);
        let frame = Frame::new(&colour, &depth, stride, 0.4, 2.0, None);
        let b = [u0, v0, u0 + w, v0 + h];
        let mut out = Vec::new();
        let (n, _) = frame.histogram_and_depth(&b, None, 0.15, None, &mut out);
        prop_assert_eq!(n, frame.grid_pixels(&b).count());
    }
}
