//! Every cpmc variant passes the conformance kit on the rendered seated user, and finds the
//! face and both hands there.

use crate::fixtures::{init, seated};
use track_api::Variant;
use track_api::testing::{Fixture, check_variant};

fn variants() -> Vec<Variant> {
    Variant::all_of(cpmc::CpmcFamily).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn ids_are_fixed() {
    let ids: Vec<String> = variants().iter().map(|v| v.id().to_string()).collect();
    assert_eq!(ids, ["cpmc", "spf", "mcmc_pf", "mean_shift"]);
}

#[test]
fn every_variant_conforms() {
    let fixture = Fixture {
        init: init(7),
        frames: seated().frames.clone(),
    };
    for variant in variants() {
        let checked = check_variant(&variant, &fixture);
        assert!(
            checked.refused_bodies.iter().any(|b| b == "hand27"),
            "{checked:?}"
        );
    }
}

#[test]
fn finds_the_face_and_both_hands_and_keeps_them() {
    for variant in variants() {
        let mut tracker = variant.build();
        tracker.init(&init(3)).unwrap_or_else(|e| panic!("{e}"));
        for frame in &seated().frames {
            let e = tracker.track(frame).unwrap_or_else(|e| panic!("{e}"));
            let mut labels: Vec<&str> = e.targets.iter().map(|t| t.label.as_str()).collect();
            labels.sort_unstable();
            assert_eq!(
                labels,
                ["face", "left_hand", "right_hand"],
                "{}: frame {}",
                variant.id(),
                frame.frame
            );
            let face = &e.targets.iter().find(|t| t.label == "face");
            let right = &e.targets.iter().find(|t| t.label == "right_hand");
            let (Some(face), Some(right)) = (face, right) else {
                panic!("labels checked above");
            };
            assert!(
                face.centre_px[1] < right.centre_px[1],
                "the face is above the hands"
            );
            assert!(
                right.centre_px[0] < face.centre_px[0],
                "the right hand is on the image's left"
            );
        }
    }
}
