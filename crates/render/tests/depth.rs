//! Depth is camera-frame z (not ray length), planes render at their depth, and every
//! foreground pixel back-projects onto the surface of the link its label names.

use crate::common::{origin_camera, slab};
use kinematics::{Camera, Model};
use nalgebra::{Point3, Rotation3, Vector3};
use proptest::prelude::*;
use render::mesh::{Tessellation, surface_tolerance_m};
use render::scene::link_of_label;
use render::{BodyMeshes, RenderOptions, Renderer};

#[test]
fn a_fronto_parallel_plane_renders_at_its_depth_everywhere() {
    let camera = origin_camera(160, 120, 70.0);
    // A wall whose near face is at z = 1.5 m, much larger than the field of view.
    let wall = slab([0.0, 0.0, 1.6], [5.0, 5.0, 0.1], 1);
    let mut renderer = Renderer::new(160, 120);
    let depth = renderer.render_depth(&camera, &[wall]);
    for &d in depth.as_slice() {
        assert!(
            (d - 1.5).abs() < 1e-5,
            "depth {d} instead of 1.5 (z-depth, not ray length)"
        );
    }
}

#[test]
fn an_oblique_plane_renders_at_the_z_of_its_ray_intersection() {
    let camera = origin_camera(160, 120, 70.0);
    // A slab turned 40 degrees about y, its near face through (0, 0, 1.2).
    let angle = 40f64.to_radians();
    let rotation = Rotation3::from_axis_angle(&Vector3::y_axis(), angle);
    let normal = rotation * Vector3::z();
    let half_z = 0.05;
    let centre = Point3::new(0.0, 0.0, 1.2) + normal * half_z;
    let mut wall = slab([0.0; 3], [4.0, 4.0, half_z], 1);
    wall.world_from_mesh = kinematics::pose::pose_from_parts(centre.coords, rotation);
    let mut renderer = Renderer::new(160, 120);
    let depth = renderer.render_depth(&camera, &[wall]).clone();
    let mut checked = 0;
    for y in 0..120 {
        for x in 0..160 {
            let (_, ray) = camera.ray_in_camera(x as f64, y as f64);
            // Near face: normal . p = normal . (0, 0, 1.2); p = z * ray.
            let z = normal.dot(&Vector3::new(0.0, 0.0, 1.2)) / normal.dot(&ray);
            let d = *depth.at(x, y) as f64;
            if z > 0.0 && z < 5.0 {
                assert!((d - z).abs() < 2e-5 * z, "pixel ({x}, {y}): {d} vs {z}");
                checked += 1;
            }
        }
    }
    assert!(checked > 15_000, "only {checked} pixels checked");
}

#[test]
fn nothing_behind_the_camera_and_nothing_missed_in_front() {
    let camera = origin_camera(64, 48, 60.0);
    let behind = slab([0.0, 0.0, -1.0], [2.0, 2.0, 0.1], 1);
    // A slab straddling the camera plane: clipped at the near plane, visible in front.
    let straddling = slab([0.0, 0.5, 0.0], [2.0, 0.05, 3.0], 2);
    let mut renderer = Renderer::new(64, 48);
    let depth = renderer.render_depth(&camera, &[behind]);
    assert!(depth.as_slice().iter().all(|&d| d == 0.0));
    let (depth, labels) = renderer.render_depth_labels(&camera, &[straddling]);
    let covered = labels.as_slice().iter().filter(|&&l| l == 2).count();
    assert!(covered > 0 && depth.as_slice().iter().all(|&d| (0.0..3.1).contains(&d)));
}

/// The shipped models the property test renders.
fn models() -> Vec<Model> {
    [
        "kuka_lwr4_sdh2.urdf",
        "hand20.dh.toml",
        "mouse_hand.dh.toml",
        "hand27.dh.toml",
    ]
    .iter()
    .map(|f| kinematics::load_model(crate::common::robots().join(f)).expect("shipped model"))
    .collect()
}

/// A camera looking at the model's link origins from a direction and distance set by `rng`.
fn camera_for(poses: &kinematics::Poses, rng: &mut seeded::Stream) -> Camera {
    let origins: Vec<Point3<f64>> = poses
        .all()
        .iter()
        .map(|p| Point3::from(p.translation.vector))
        .collect();
    let centre =
        Point3::from(origins.iter().map(|p| p.coords).sum::<Vector3<f64>>() / origins.len() as f64);
    let extent = origins
        .iter()
        .map(|p| (p - centre).norm())
        .fold(0.0, f64::max);
    let dir = Vector3::new(rng.normal(), rng.normal(), rng.normal() * 0.5).normalize();
    let distance = 2.0 * extent + 0.15 + rng.uniform_in(0.0, 0.3);
    crate::common::looking(200, 150, centre + dir * distance, centre)
}

/// Slack of the on-surface check beyond the tessellation bound, per metre of depth: f32
/// depth keys and vertices snapped to 1/256 pixel. Measured: 3000 cases x ~180 pixels
/// (`PROPTEST_CASES=3000 PROPTEST_RNG_SEED=77`) put all but 5 of 549 874 pixels under 14
/// micrometres per metre and the worst at 105 (kuka_lwr4_sdh2, 1.1 m). The earlier bound of
/// 20 failed a fresh clone's `cargo test --workspace` (random cases) and a search over random
/// seeds found the case kept in proptest-regressions/depth.txt (34 micrometres at 1.64 m). 200
/// keeps a factor of two over the worst seen and still fails a label or transform error of a
/// millimetre.
const DEPTH_SLACK_PER_M: f64 = 2e-4;

/// One of the shipped models at a random state, a camera that sees it, and its instances.
fn random_scene(
    model_index: usize,
    seed: u64,
    stream: &str,
) -> (Model, kinematics::Poses, Camera, Vec<render::Instance>) {
    let model = models().swap_remove(model_index);
    let mut rng = seeded::Stream::new(seed, stream);
    let q = model.layout().sample(&mut rng);
    let poses = model.forward(&q).expect("sampled state is valid");
    let camera = camera_for(&poses, &mut rng);
    let body = BodyMeshes::new(&model, &Tessellation::default());
    let mut instances = Vec::new();
    body.instances(&model, &poses, &mut instances);
    (model, poses, camera, instances)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// A cropped render is the whole-image render's window, bit for bit, and everything
    /// outside the window is background.
    #[test]
    fn a_cropped_render_is_the_window_of_the_full_render(model_index in 0usize..4, seed in any::<u64>()) {
        let (_, _, camera, instances) = random_scene(model_index, seed, "cropped-render");
        let mut renderer = Renderer::new(1, 1);
        let (depth, labels) = renderer.render_depth_labels(&camera, &instances);
        let (depth, labels) = (depth.clone(), labels.clone());
        let drawn = renderer.drawn_bounds();
        let ([x0, y0], cdepth, clabels) = renderer.render_depth_labels_cropped(&camera, &instances);
        let (cw, ch) = clabels.size();
        prop_assert_eq!(cdepth.size(), (cw, ch));
        let (w, h) = labels.size();
        for y in 0..h {
            for x in 0..w {
                let inside = (x0..x0 + cw).contains(&x) && (y0..y0 + ch).contains(&y);
                if inside {
                    let (cx, cy) = (x - x0, y - y0);
                    prop_assert_eq!(cdepth.at(cx, cy).to_bits(), depth.at(x, y).to_bits(), "depth at ({}, {})", x, y);
                    prop_assert_eq!(clabels.at(cx, cy), labels.at(x, y), "label at ({}, {})", x, y);
                } else {
                    prop_assert_eq!(*labels.at(x, y), 0, "drawn outside the window at ({}, {})", x, y);
                }
            }
        }
        prop_assert_eq!(renderer.drawn_bounds(), drawn);
    }

    /// Back-projected depth pixels labelled link i lie on one of link i's visual shapes,
    /// within the tessellation bound of `surface_tolerance_m` plus [`DEPTH_SLACK_PER_M`] per
    /// metre of depth.
    #[test]
    fn labelled_depth_pixels_lie_on_their_link(model_index in 0usize..4, seed in any::<u64>()) {
        let (model, poses, camera, instances) = random_scene(model_index, seed, "depth-on-surface");
        let model = &model;
        let quality = Tessellation::default();
        let mut renderer = Renderer::new(200, 150);
        let (depth, labels) = renderer.render_depth_labels(&camera, &instances);
        for y in (0..150).step_by(3) {
            for x in (0..200).step_by(3) {
                let z = f64::from(*depth.at(x, y));
                let label = *labels.at(x, y);
                prop_assert_eq!(z > 0.0, label != 0, "label and depth disagree at ({}, {})", x, y);
                let Some(link) = link_of_label(label) else { continue };
                let p_cam = camera.backproject(x as f64, y as f64, z);
                let p_world = camera.world_from_camera() * p_cam;
                let link_from_world = poses.all()[link].inverse();
                let p_link = link_from_world * p_world;
                let (distance, tolerance) = model.links()[link]
                    .visuals
                    .iter()
                    .map(|s| {
                        let p_shape = s.link_from_shape.inverse() * p_link;
                        (s.kind.signed_distance(&p_shape).abs(), surface_tolerance_m(&s.kind, &quality))
                    })
                    .fold((f64::INFINITY, 0.0), |best, c| if c.0 < best.0 { c } else { best });
                prop_assert!(
                    distance <= tolerance + DEPTH_SLACK_PER_M * z,
                    "{}: pixel ({}, {}) of link {} is {} m off its surface (tolerance {})",
                    model.name(), x, y, link, distance, tolerance
                );
            }
        }
    }
}

#[test]
fn every_shipped_model_is_seen_in_its_reference_views() {
    // Guards the property test against passing vacuously: its cameras do see the bodies.
    for model_index in 0..models().len() {
        let (model, _, camera, instances) = random_scene(model_index, 5, "coverage");
        let mut renderer = Renderer::new(200, 150);
        let (_, labels) = renderer.render_depth_labels(&camera, &instances);
        let foreground = labels.as_slice().iter().filter(|&&l| l != 0).count();
        assert!(
            foreground > 500,
            "{}: only {foreground} body pixels",
            model.name()
        );
    }
}

#[test]
fn full_render_and_hypothesis_path_give_the_same_depth() {
    let reference =
        render::reference::ReferenceScene::kuka(&crate::common::robots()).expect("loads");
    let mut body = Vec::new();
    reference
        .body_instances(&reference.state, &mut body)
        .expect("valid");
    let mut renderer = Renderer::new(640, 480);
    let fast = renderer.render_depth(&reference.camera, &body).clone();
    let scene = crate::common::scene(body);
    let full = renderer.render(
        &reference.camera,
        &scene,
        &reference.lighting,
        &RenderOptions::ALL,
    );
    assert_eq!(full.depth, fast);
}

#[test]
fn orthographic_cameras_render_z_depth_and_true_sizes() {
    // 200 px per metre, looking down +z from the origin.
    let k = kinematics::Intrinsics {
        fx: 200.0,
        fy: 200.0,
        cx: 63.5,
        cy: 47.5,
        width: 128,
        height: 96,
    };
    let camera = Camera::new(
        "ortho",
        k,
        kinematics::Projection::Orthographic,
        kinematics::Pose::identity(),
    )
    .expect("valid");
    let ball = crate::common::instance(
        &kinematics::ShapeKind::Sphere { radius: 0.1 },
        kinematics::pose::translation(Vector3::new(0.0, 0.0, 2.0)),
        3,
        [0.5; 3],
    );
    let mut renderer = Renderer::new(128, 96);
    let (depth, labels) = renderer.render_depth_labels(&camera, &[ball]);
    // The ball's nearest point is at z = 1.9 right at the principal point.
    let centre = f64::from(*depth.at(64, 48));
    assert!((centre - 1.9).abs() < 1e-3, "{centre}");
    // Silhouette: 0.1 m * 200 px/m = 20 px radius, area pi r^2 within the tessellation bound.
    let area = labels.as_slice().iter().filter(|&&l| l == 3).count() as f64;
    let expected = std::f64::consts::PI * 20.0 * 20.0;
    assert!((area / expected - 1.0).abs() < 0.03, "{area} vs {expected}");
    for y in 0..96 {
        for x in 0..128 {
            let z = f64::from(*depth.at(x, y));
            if z > 0.0 {
                let p = camera.backproject(x as f64, y as f64, z);
                let off = (p - Point3::new(0.0, 0.0, 2.0)).norm() - 0.1;
                assert!(off.abs() < 1e-3, "({x}, {y}) is {off} m off the ball");
            }
        }
    }
}
