//! The plausibility check: penetrating motions are refused with the frame, the pair and the
//! depth; connected links (through shape-less dummy links) and allowed pairs are not checked;
//! joint limits hold at every frame.

use crate::common::scenario;
use scene::{Collider, ScenarioError};

fn hand(motion: &str, extra: &str) -> String {
    format!(
        r#"
name = "plausibility"
description = "hand20 motions for the plausibility check"
frames = 11
frame_rate_hz = 10.0

[body]
model = "hand20.dh.toml"
base = {{ xyz = [0, 0, 0.3] }}

{motion}

{extra}

[[light]]
direction = [0, 0, -1]

[[camera]]
name = "c"
resolution = [32, 24]
horizontal_fov = 50
look_at = {{ eye = [0, -0.5, 0.3], target = [0, 0, 0.3] }}
"#
    )
}

const SPREAD_INTO_EACH_OTHER: &str = r#"
[[motion.keyframe]]
t_s = 0.0

[[motion.keyframe]]
t_s = 1.0
state = { index_j1 = -8, middle_j1 = 8 }
"#;

#[test]
fn fingers_pressed_into_each_other_are_refused_with_frame_pair_and_depth() {
    let e = scenario(&hand(SPREAD_INTO_EACH_OTHER, "")).expect_err("refused");
    match &e {
        ScenarioError::Penetration(p) => {
            let scene::Penetration {
                frame,
                first,
                second,
                depth_mm,
                tolerance_mm,
                ..
            } = p.as_ref();
            let names = [first, second].map(|c| match c {
                Collider::Link { link, .. } => link.clone(),
                other => format!("{other}"),
            });
            assert!(names.iter().any(|n| n.starts_with("index_")), "{names:?}");
            assert!(names.iter().any(|n| n.starts_with("middle_")), "{names:?}");
            assert!(*depth_mm > *tolerance_mm, "{depth_mm} mm");
            assert!(*frame >= 1 && *frame <= 10, "frame {frame}");
        }
        other => panic!("expected a penetration, got {other}"),
    }
    let message = e.to_string();
    assert!(
        message.contains("inter-penetrate by") && message.contains("frame "),
        "{message}"
    );
}

#[test]
fn allowed_contacts_skip_a_pair() {
    let e = scenario(&hand(SPREAD_INTO_EACH_OTHER, "")).expect_err("refused");
    let ScenarioError::Penetration(p) = e else {
        panic!("expected a penetration");
    };
    let (Collider::Link { link: a, .. }, Collider::Link { link: b, .. }) = (&p.first, &p.second)
    else {
        panic!("expected a link-link penetration: {p}");
    };
    // Allow every index/middle pair that may touch; the motion then passes.
    let pairs: Vec<String> = ["index_link1", "index_link2", "index_link3"]
        .iter()
        .flat_map(|i| {
            ["middle_link1", "middle_link2", "middle_link3"]
                .iter()
                .map(move |m| format!("[\"{i}\", \"{m}\"]"))
        })
        .collect();
    let extra = format!(
        "[plausibility]\nallowed_contacts = [{}]\n",
        pairs.join(", ")
    );
    assert!(
        pairs
            .iter()
            .any(|pair| pair.contains(a.as_str()) && pair.contains(b.as_str())),
        "{a} {b}"
    );
    scenario(&hand(SPREAD_INTO_EACH_OTHER, &extra)).expect("allowed pairs are not checked");
}

#[test]
fn links_joined_through_shapeless_dummies_are_not_checked() {
    // At 90 degrees of flexion the first phalanx's cylinder swings into the palm box at the
    // knuckle: palm and phalanx are joined by the 2-DOF joint's dummy link, so it is fine.
    let motion = r#"
[[motion.keyframe]]
t_s = 0.0

[[motion.keyframe]]
t_s = 1.0
state = { index_j2 = 90, middle_j2 = 90, ring_j2 = 90, little_j2 = 90 }
"#;
    let s = scenario(&hand(motion, "")).expect("connected links may overlap at the joint");
    let report = scene::check_plausibility(&s, s.sequence()).expect("passes");
    assert!(
        report.link_pairs > 50 && report.contact_queries > 0,
        "{report:?}"
    );
}

#[test]
fn an_occluder_through_the_hand_is_refused() {
    let extra = r#"
[[object]]
name = "rod"
role = "occluder"
shape = { type = "cylinder", radius = 0.005, length = 0.3 }
motion = "path"

[[object.waypoint]]
t_s = 0.0
xyz = [0.2, 0.0, 0.3]

[[object.waypoint]]
t_s = 1.0
xyz = [0.0, 0.0, 0.3]
"#;
    let e = scenario(&hand("", extra)).expect_err("refused");
    let ScenarioError::Penetration(p) = &e else {
        panic!("expected a penetration, got {e}");
    };
    let scene::Penetration {
        frame,
        first,
        second,
        ..
    } = p.as_ref();
    assert!(
        matches!(second, Collider::Object { name } if name == "rod"),
        "{second}"
    );
    assert!(matches!(first, Collider::Link { .. }), "{first}");
    assert!(*frame > 0, "the rod starts clear of the hand");
}

#[test]
fn spline_overshoot_past_a_limit_is_refused_and_minimum_jerk_is_not() {
    let keys = r#"
[[motion.keyframe]]
t_s = 0.0
state = { index_j3 = 0 }

[[motion.keyframe]]
t_s = 0.3
state = { index_j3 = 0 }

[[motion.keyframe]]
t_s = 0.6
state = { index_j3 = 100 }
"#;
    let spline = format!("[motion]\ninterpolation = \"cubic_spline\"\n{keys}");
    let e = scenario(
        &hand(&spline, "")
            .replace("frames = 11", "frames = 21")
            .replace("frame_rate_hz = 10.0", "frame_rate_hz = 20.0"),
    )
    .expect_err("overshoots");
    match e {
        ScenarioError::JointLimit {
            param,
            value,
            lower,
            ..
        } => {
            assert_eq!(param, "index_j3");
            assert!(value < lower, "{value} {lower}");
        }
        other => panic!("expected a joint-limit error, got {other}"),
    }
    scenario(&hand(keys, "")).expect("minimum jerk stays between keyframes");
}
