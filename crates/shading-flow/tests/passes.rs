//! Iterating a frame until the forces balance (`dynamics.passes`): started with the palm 5 mm
//! to the side of the rendered hand, more passes per frame bring it back further.

use crate::support::{hand, rig, start};
use shading_flow::{Cues, Params, ShadingFlowTracker, ShadingUse};
use track_api::Tracker;

/// Palm position error (m) after `frames` frames of the still hand, tracked with edges only
/// from a start 5 mm off along world x, with `passes` passes per frame.
fn palm_error_after(passes: usize, frames: usize) -> f64 {
    let model = hand();
    let truth = start(&model);
    let mut rig = rig(true);
    let mut off = truth.clone();
    off[0] += 0.005;
    let mut params = Params {
        cues: Cues {
            edges: true,
            flow: false,
            shading: ShadingUse::Off,
        },
        ..Params::default()
    };
    params.dynamics.passes = passes;
    params.dynamics.settle_px = 0.0;
    let mut tracker = ShadingFlowTracker::new(params);
    tracker
        .init(&rig.tracker_init(&off, 8.0))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut q = off;
    for f in 0..frames {
        let observation = rig
            .observe(f, f as f64 / 8.0, &truth)
            .unwrap_or_else(|e| panic!("{e}"));
        let estimate = tracker
            .track(&observation)
            .unwrap_or_else(|e| panic!("{e}"));
        q = estimate.state.unwrap_or_else(|| panic!("no state"));
    }
    (0..3)
        .map(|i| (q[i] - truth[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn more_passes_per_frame_correct_a_palm_offset_further() {
    let one = palm_error_after(1, 3);
    let four = palm_error_after(4, 3);
    assert!(four < 0.0025, "four passes: {four} m from a 5 mm start");
    assert!(four < one, "four passes {four} m, one pass {one} m");
}
