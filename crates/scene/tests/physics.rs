//! Object motion: dropped objects fall and settle on the table or floor, deterministically;
//! path objects pass through their waypoints; static objects stay put.

use crate::common::scenario;

fn drop_scene(objects: &str, extra: &str) -> String {
    format!(
        r#"
name = "drop"
description = "objects dropped next to a hand"
frames = 40
frame_rate_hz = 10.0
{extra}

[body]
model = "hand20.dh.toml"
base = {{ xyz = [0, 0, 0.6] }}

[table]
top_z = 0.0
size = [1.0, 1.0]

[floor]
z = -0.75

[[light]]
direction = [0, 0, -1]

[[camera]]
name = "c"
resolution = [32, 24]
horizontal_fov = 50
look_at = {{ eye = [1, 0, 1], target = [0, 0, 0] }}
{objects}
"#
    )
}

const BOX: &str = r#"
[[object]]
name = "box"
role = "distractor"
shape = { type = "box", size = [0.10, 0.06, 0.04] }
pose = { xyz = [0.2, 0.1, 0.30], rpy = [0, 0, 30] }
motion = "dropped"
"#;

const BALL: &str = r#"
[[object]]
name = "ball"
role = "occluder"
shape = { type = "sphere", radius = 0.03 }
pose = { xyz = [0.6, 0.0, 0.5] }
motion = "dropped"
restitution = 0.0
friction = 1.0
"#;

#[test]
fn a_dropped_box_settles_on_the_table() {
    let s = scenario(&drop_scene(BOX, "")).expect("valid scenario");
    let frames = &s.sequence().frames;
    let last = &frames[frames.len() - 1].world_from_object[0];
    let before = &frames[frames.len() - 2].world_from_object[0];
    let z = last.translation.z;
    assert!(
        (z - 0.02).abs() < 2e-3,
        "resting height {z} m, expected 0.02 m"
    );
    let moved = (last.translation.vector - before.translation.vector).norm();
    assert!(moved < 1e-4, "still moving {moved} m per frame at the end");
    let up = last.rotation * nalgebra::Vector3::z();
    assert!(up.z > 0.999, "the box should land flat: up = {up:?}");
    let first = &frames[0].world_from_object[0];
    // rapier works in f32: the release pose comes back rounded to f32
    assert!(
        (first.translation.z - 0.30).abs() < 1e-6,
        "frame 0 is the release pose"
    );
}

#[test]
fn a_ball_dropped_beside_the_table_reaches_the_floor() {
    let s = scenario(&drop_scene(BALL, "")).expect("valid scenario");
    let last = s
        .sequence()
        .frames
        .last()
        .expect("frames")
        .world_from_object[0];
    assert!(
        (last.translation.z - (-0.75 + 0.03)).abs() < 2e-3,
        "ball at z = {}",
        last.translation.z
    );
}

#[test]
fn physics_is_deterministic() {
    let text = drop_scene(&format!("{BOX}{BALL}"), "");
    let a = scenario(&text).expect("valid scenario");
    let b = scenario(&text).expect("valid scenario");
    for (fa, fb) in a.sequence().frames.iter().zip(&b.sequence().frames) {
        for (pa, pb) in fa.world_from_object.iter().zip(&fb.world_from_object) {
            assert_eq!(
                pa.to_homogeneous(),
                pb.to_homogeneous(),
                "frame {}",
                fa.frame
            );
        }
    }
    // the seed changes sensor noise only, never the physics
    let c = a.with_seed(99);
    assert_eq!(c.sequence().frames, a.sequence().frames.to_vec());
}

#[test]
fn pre_roll_lets_drops_settle_before_frame_zero() {
    let s =
        scenario(&drop_scene(BOX, "").replace("[floor]", "[physics]\npre_roll_s = 3.0\n\n[floor]"))
            .expect("valid scenario");
    let first = &s.sequence().frames[0].world_from_object[0];
    assert!(
        (first.translation.z - 0.02).abs() < 2e-3,
        "frame 0 at z = {}",
        first.translation.z
    );
}

#[test]
fn path_objects_pass_through_their_waypoints_and_statics_stay() {
    let objects = r#"
[[object]]
name = "slider"
role = "occluder"
shape = { type = "box", size = [0.02, 0.05, 0.05] }
motion = "path"

[[object.waypoint]]
t_s = 0.0
xyz = [0.3, -0.3, 0.2]

[[object.waypoint]]
t_s = 2.0
xyz = [0.3, 0.3, 0.2]
angle = 90
axis = [0, 0, 1]

[[object]]
name = "post"
role = "occluder"
shape = { type = "cylinder", radius = 0.02, length = 0.2 }
pose = { xyz = [-0.3, 0, 0.1] }
"#;
    let s = scenario(&drop_scene(objects, "")).expect("valid scenario");
    let frames = &s.sequence().frames;
    let at = |k: usize| frames[k].world_from_object[0];
    assert!((at(0).translation.vector - nalgebra::Vector3::new(0.3, -0.3, 0.2)).norm() < 1e-12);
    assert!((at(20).translation.vector - nalgebra::Vector3::new(0.3, 0.3, 0.2)).norm() < 1e-12);
    let turned = at(20).rotation * nalgebra::Vector3::x();
    assert!(
        (turned - nalgebra::Vector3::y()).norm() < 1e-9,
        "{turned:?}"
    );
    assert!(
        (at(10).translation.y).abs() < 1e-9,
        "half way at half time (symmetric profile)"
    );
    assert!(
        frames
            .iter()
            .all(|f| f.world_from_object[1] == frames[0].world_from_object[1])
    );
}

#[test]
fn a_dropped_object_that_falls_out_of_the_world_is_an_error() {
    // Nothing under x = 5: the table is 1 m wide and the floor is a 100 m slab, so put the
    // object beyond the floor's edge.
    let far = BALL.replace("[0.6, 0.0, 0.5]", "[60.0, 0.0, 0.5]");
    let e = scenario(&drop_scene(&far, "").replace("frames = 40", "frames = 80"))
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("object \"ball\" left the scene"), "{e}");
}
