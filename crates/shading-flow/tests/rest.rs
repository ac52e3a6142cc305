//! Stability at the truth: a tracker started at the true pose of a still hand, shown the same
//! rendered frame again and again, must stay there (results/shading-flow.md, finding 3: the
//! edge pairs of the first versions moved the flexion joints by about a degree per frame).

use crate::support::{hand, rig, start};
use shading_flow::{Cues, Params, ShadingFlowTracker, ShadingUse};
use track_api::Tracker;

/// The start pose with the fingers flexed as in the scenarios' second keyframe.
fn flexed() -> Vec<f64> {
    let model = hand();
    let mut q = start(&model);
    for (name, deg) in [
        ("index_j2", 35.0),
        ("index_j3", 30.0),
        ("middle_j2", 30.0),
        ("middle_j3", 30.0),
        ("ring_j2", 25.0),
        ("ring_j3", 25.0),
        ("little_j2", 20.0),
        ("little_j3", 20.0),
        ("thumb_j3", 15.0),
    ] {
        let i = model
            .layout()
            .index_of(name)
            .unwrap_or_else(|| panic!("{name}"));
        q[i] = f64::to_radians(deg);
    }
    q
}

/// Mean absolute joint-angle change (deg) after `frames` frames of the same still hand at
/// `truth`, tracked with edges only from the truth.
pub fn drift_deg(params: Params, truth: &[f64], frames: usize) -> f64 {
    let model = hand();
    let mut rig = rig(true);
    let mut tracker = ShadingFlowTracker::new(params);
    tracker
        .init(&rig.tracker_init(truth, 8.0))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut q = truth.to_vec();
    for f in 0..frames {
        let observation = rig
            .observe(f, f as f64 / 8.0, truth)
            .unwrap_or_else(|e| panic!("{e}"));
        q = tracker
            .track(&observation)
            .unwrap_or_else(|e| panic!("{e}"))
            .state
            .unwrap_or_else(|| panic!("no state"));
    }
    let joints: Vec<f64> = model
        .layout()
        .params()
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(p.kind, kinematics::ParamKind::JointAngle(_)))
        .map(|(i, _)| (q[i] - truth[i]).abs().to_degrees())
        .collect();
    joints.iter().sum::<f64>() / joints.len() as f64
}

fn edges_only() -> Params {
    Params {
        cues: Cues {
            edges: true,
            flow: false,
            shading: ShadingUse::Off,
        },
        ..Params::default()
    }
}

#[test]
fn the_edges_hold_a_still_hand_at_its_true_pose() {
    let truth = flexed();
    let now = drift_deg(edges_only(), &truth, 4);
    // the first version's pairing: every contour sample pairs, no dead zone beyond the pixel
    let mut before = edges_only();
    before.edges.dead_zone_px = 0.5;
    before.edges.occlusion_contours = true;
    let then = drift_deg(before, &truth, 4);
    eprintln!("drift after 4 frames at rest: {now:.3} deg (first pairing {then:.3} deg)");
    assert!(
        now < 0.5 * then,
        "drift {now} deg, first pairing {then} deg"
    );
}

#[test]
fn joint_springs_reduce_the_drift_at_rest() {
    let truth = flexed();
    let mut free = edges_only();
    free.edges.dead_zone_px = 0.5;
    free.edges.occlusion_contours = true;
    free.dynamics.joint_stiffness = 0.0;
    let mut sprung = free;
    sprung.dynamics.joint_stiffness = 30.0;
    let (a, b) = (drift_deg(free, &truth, 4), drift_deg(sprung, &truth, 4));
    eprintln!("drift at rest: free joints {a:.3} deg, sprung {b:.3} deg");
    assert!(b < a, "sprung {b} deg, free {a} deg");
}
