//! The conformance kit (track-api) on every registered coarse-to-fine variant, over three
//! frames of the noise-free reference scene with perfect detections.

use crate::fixtures::{observation, scene, single_bin_distributions, tracker_init};
use crate::protocol::registered;
use track_api::testing::{Fixture, check_variant};

#[test]
fn every_variant_passes_the_conformance_kit() {
    let s = scene();
    let joints = single_bin_distributions(&s.model, &s.reference.state);
    let frames = (0..3)
        .map(|f| observation(f, &s.view, s.keypoints.clone(), Some(joints.clone())))
        .collect();
    let fixture = Fixture {
        init: tracker_init(&s.model, &s.view, 11),
        frames,
    };
    for variant in registered() {
        let checked = check_variant(&variant, &fixture);
        assert_eq!(checked.frames, 3);
        assert!(
            checked.refused_bodies.iter().any(|b| b == "hand27"),
            "{checked:?}"
        );
        assert_eq!(
            checked.lost, 0,
            "{}: the perfect fixture is never lost",
            checked.id
        );
    }
}
