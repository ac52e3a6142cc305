//! The conformance kit (track-api) on every registered DigitEyes variant, over three frames of
//! the two-camera hand rig moving from its start.

use crate::robustness::registered;
use crate::support::model;
use digiteyes::synthetic::{hand27_rig, hand27_start};
use kinematics::Projection;
use std::sync::Arc;
use track_api::testing::{Fixture, check_variant};

#[test]
fn every_variant_passes_the_conformance_kit() {
    let hand = model("hand27.dh.toml");
    let mut rig = hand27_rig(Arc::clone(&hand), Projection::Pinhole).expect("rig");
    let start = hand27_start(&hand);
    let frames = (0..3)
        .map(|f| {
            let mut q = start.clone();
            // flex the last joint a little per frame
            let last = q.len() - 1;
            q[last] += 0.02 * f as f64;
            rig.observe(f, f as f64 / 15.0, &q).expect("render")
        })
        .collect();
    let fixture = Fixture {
        init: rig.tracker_init(&start, 15.0),
        frames,
    };
    for variant in registered() {
        let checked = check_variant(&variant, &fixture);
        assert_eq!(checked.frames, 3);
        assert!(
            checked.refused_bodies.iter().any(|b| b == "kuka_lwr4_sdh2"),
            "{checked:?}"
        );
        assert_eq!(
            checked.lost, 0,
            "{}: the rig's slow motion is tracked",
            checked.id
        );
    }
}
