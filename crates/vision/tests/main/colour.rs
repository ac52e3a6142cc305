//! CPMC-style colour pipeline: RGB -> HSV -> skin mask -> connected components -> histograms
//! compared with the Bhattacharyya distance.

use std::f32::consts::TAU;

use vision::components::{Connectivity, label_mask};
use vision::convert::{hsv_of, rgb_to_hsv};
use vision::histogram::{Histogram, HsvBins, Region};
use vision::{Mask, Rect};

use crate::support::{SKIN, colour_scene};

#[test]
fn the_skin_blob_is_found_and_its_histogram_matches_the_reference() {
    let (centre, radius) = ([95.0, 60.0], 18.0);
    let frame = colour_scene((160, 120), centre, radius);
    let hsv = rgb_to_hsv(&frame);
    // Skin: orange hue, moderate saturation.
    let skin = Mask::from_fn(160, 120, |x, y| {
        let p = hsv.at(x, y);
        p.hue_rad < TAU / 12.0 && (0.2..0.6).contains(&p.saturation) && p.value > 0.5
    });
    let components = label_mask(&skin, Connectivity::Eight);
    let hand = components.largest().expect("a skin blob");
    assert_eq!(
        components.len(),
        1,
        "the red distractor and the background are not skin"
    );
    let expected_area = std::f64::consts::PI * 18.0 * 18.0;
    assert!(
        (hand.area as f64 - expected_area).abs() < 0.05 * expected_area,
        "area {}",
        hand.area
    );
    assert!(
        (hand.centroid[0] - 95.0).abs() < 0.1 && (hand.centroid[1] - 60.0).abs() < 0.1,
        "{:?}",
        hand.centroid
    );
    assert_eq!(hand.bbox, Rect::new(77, 42, 37, 37));

    // Reference model: the histogram of a pure skin patch; compare regions with it.
    let bins = HsvBins::new(12, 6, 4);
    let mut reference = Histogram::new(bins);
    reference.add(hsv_of(SKIN), 1.0);
    let hand_histogram =
        Histogram::of_region(&hsv, Region::Mask(&components.mask_of(hand.label)), bins);
    let hand_box = Histogram::of_region(&hsv, Region::Rect(hand.bbox), bins);
    let background = Histogram::of_region(&hsv, Region::Rect(Rect::new(120, 90, 30, 25)), bins);
    let distractor = Histogram::of_region(&hsv, Region::Rect(Rect::new(10, 10, 20, 20)), bins);
    let d = |h: &Histogram| reference.bhattacharyya_distance(h);
    assert_eq!(d(&hand_histogram), 0.0);
    assert!(d(&hand_box) < 0.5, "box around the hand: {}", d(&hand_box));
    assert_eq!(d(&background), 1.0);
    assert_eq!(d(&distractor), 1.0);
    // A particle's likelihood exp(-lambda D^2) ranks the hand first.
    let likelihood = |h: &Histogram| (-20.0 * d(h).powi(2)).exp();
    assert!(likelihood(&hand_box) > 100.0 * likelihood(&background));
}
