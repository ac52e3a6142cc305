//! RGB frames -> grey -> pyramids -> Lucas-Kanade recovers a known sub-pixel translation
//! despite 8-bit quantisation.

use vision::convert::{linear_to_srgb8, rgb_to_gray};
use vision::filter::Pyramid;
use vision::flow::{LkParams, track_points};
use vision::{Rgb8, flow::dense_flow};

use crate::support::texture;

fn frame(shift: [f32; 2]) -> Rgb8 {
    Rgb8::from_fn(160, 120, |x, y| {
        let v = texture(x as f32 - shift[0], y as f32 - shift[1]);
        [
            linear_to_srgb8(v),
            linear_to_srgb8(0.9 * v),
            linear_to_srgb8(0.7 * v),
        ]
    })
}

#[test]
fn lucas_kanade_on_quantised_colour_frames() {
    let shift = [2.3, -1.6];
    let prev = Pyramid::new(&rgb_to_gray(&frame([0.0, 0.0])), 3);
    let next = Pyramid::new(&rgb_to_gray(&frame(shift)), 3);
    let points: Vec<[f32; 2]> = (0..5)
        .flat_map(|i| (0..4).map(move |j| [30.0 + 25.0 * i as f32, 25.0 + 22.0 * j as f32]))
        .collect();
    let flows = track_points(&prev, &next, &points, &LkParams::default());
    let valid: Vec<_> = flows.iter().filter(|f| f.is_valid()).collect();
    assert!(
        valid.len() >= points.len() * 3 / 4,
        "{} of {} valid",
        valid.len(),
        points.len()
    );
    for f in valid {
        assert!(
            (f.flow[0] - shift[0]).abs() < 0.05 && (f.flow[1] - shift[1]).abs() < 0.05,
            "{f:?}"
        );
    }
}

#[test]
fn dense_flow_agrees_with_point_tracking() {
    let shift = [0.7, 0.4];
    let prev = Pyramid::new(&rgb_to_gray(&frame([0.0, 0.0])), 2);
    let next = Pyramid::new(&rgb_to_gray(&frame(shift)), 2);
    let mask = vision::Mask::from_fn(160, 120, |x, y| {
        (40..48).contains(&x) && (30..36).contains(&y)
    });
    let params = LkParams::default();
    let dense = dense_flow(&prev, &next, &mask, &params);
    for y in 30..36 {
        for x in 40..48 {
            let point = track_points(&prev, &next, &[[x as f32, y as f32]], &params)[0];
            assert_eq!(*dense.valid.at(x, y), point.is_valid());
            assert_eq!(*dense.flow.at(x, y), point.flow);
        }
    }
}
