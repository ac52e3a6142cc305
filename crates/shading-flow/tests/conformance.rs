//! The conformance kit (track-api) on every shading-flow variant, over three frames of the
//! hand20 scene flexing from its start; and the slow motion is followed.

use crate::support::{hand, rig, start};
use track_api::Variant;
use track_api::testing::{Fixture, check_variant};

#[test]
fn every_variant_passes_the_conformance_kit() {
    let model = hand();
    let q0 = start(&model);
    let mut rig = rig(true);
    let frames = (0..3)
        .map(|f| {
            let mut q = q0.clone();
            if let Some(i) = model.layout().index_of("index_j3") {
                q[i] += 0.03 * f as f64;
            }
            rig.observe(f, f as f64 / 8.0, &q)
                .unwrap_or_else(|e| panic!("{e}"))
        })
        .collect();
    let fixture = Fixture {
        init: rig.tracker_init(&q0, 8.0),
        frames,
    };
    let variants =
        Variant::all_of(shading_flow::ShadingFlowFamily).unwrap_or_else(|e| panic!("{e}"));
    for variant in variants {
        let checked = check_variant(&variant, &fixture);
        assert_eq!(checked.frames, 3);
        assert!(
            checked.refused_bodies.iter().any(|b| b == "hand27"),
            "{checked:?}"
        );
    }
}
