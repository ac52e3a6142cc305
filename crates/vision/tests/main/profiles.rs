//! DigitEyes-style link measurement: slices perpendicular to a projected cylinder axis find
//! its two occluding edges at the right sub-pixel offsets.

use proptest::prelude::*;
use vision::profile::{EdgeSearch, PeakChoice, Polarity, Segment};

use crate::support::bar;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn slices_across_a_bar_find_both_edges(
        axis_rad in 0.0f32..std::f32::consts::PI,
        cx in 75.0f32..85.0, cy in 55.0f32..65.0,
        half_width in 4.0f32..9.0,
    ) {
        let image = bar((160, 120), [cx, cy], axis_rad, half_width, 0.75, 0.25);
        let direction = [axis_rad.cos(), axis_rad.sin()];
        let half_length = 14.0;
        let samples = 29; // 1 px spacing
        let mut search = EdgeSearch::new(samples);
        for t in [-20.0f32, -7.5, 0.0, 11.0, 20.0] {
            let centre = [cx + t * direction[0], cy + t * direction[1]];
            let slice = Segment::perpendicular(centre, direction, half_length).expect("unit axis");
            let middle = (samples / 2) as f32;
            // Along the slice normal the profile rises into the bar, then falls out of it.
            let rising = search.search(&image, &slice, Polarity::Rising, 0.05, PeakChoice::NearestTo(middle - half_width));
            let falling = search.search(&image, &slice, Polarity::Falling, 0.05, PeakChoice::NearestTo(middle + half_width));
            let (Ok(Some(rising)), Ok(Some(falling))) = (rising, falling) else {
                return Err(TestCaseError::fail(format!("edges missing at t = {t}")));
            };
            prop_assert!((rising.offset_from_centre_px + half_width).abs() < 0.15, "rising at {} for {}", rising.offset_from_centre_px, -half_width);
            prop_assert!((falling.offset_from_centre_px - half_width).abs() < 0.15, "falling at {} for {}", falling.offset_from_centre_px, half_width);
            prop_assert!(rising.gradient > 0.0 && falling.gradient < 0.0);
        }
    }
}

#[test]
fn slices_that_leave_the_image_are_refused() {
    let image = bar((60, 40), [30.0, 20.0], 0.0, 5.0, 0.75, 0.25);
    let slice = Segment::perpendicular([30.0, 3.0], [1.0, 0.0], 10.0).expect("unit axis");
    assert!(
        EdgeSearch::new(21)
            .search(
                &image,
                &slice,
                Polarity::Rising,
                0.05,
                PeakChoice::Strongest
            )
            .is_err()
    );
}
