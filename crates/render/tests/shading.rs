//! Lambertian shading follows the cosine law, ambient adds, shadows darken what they cover.

use crate::common::{origin_camera, scene, slab};
use nalgebra::Vector3;
use render::colour::srgb8_to_linear;
use render::{Background, DirectionalLight, Lighting, RenderOptions, Renderer};

fn light(direction: Vector3<f64>, intensity: f32, shadows: bool) -> DirectionalLight {
    DirectionalLight {
        direction_world: direction,
        intensity,
        colour: [1.0; 3],
        shadows,
    }
}

/// Linear value of the red channel at the image centre.
fn centre_red(frame: &render::Frame) -> f32 {
    let (w, h) = frame.colour.size();
    srgb8_to_linear(frame.colour.at(w / 2, h / 2)[0])
}

#[test]
fn lambertian_intensity_follows_the_cosine_law() {
    let camera = origin_camera(64, 48, 60.0);
    // A wall facing the camera: its near face has normal -z (towards the camera).
    let scene = scene(vec![slab([0.0, 0.0, 1.1], [3.0, 3.0, 0.1], 1)]);
    let mut renderer = Renderer::new(64, 48);
    let albedo = 0.5;
    for angle_deg in [0.0f64, 20.0, 40.0, 60.0, 75.0] {
        let a = angle_deg.to_radians();
        // Light travelling into the wall (+z) tilted by `a` from its normal.
        let lighting = Lighting {
            lights: vec![light(Vector3::new(a.sin(), 0.0, a.cos()), 0.9, false)],
            ambient: 0.0,
        };
        let frame = renderer.render(&camera, &scene, &lighting, &RenderOptions::ALL);
        let expected = albedo * 0.9 * a.cos() as f32;
        // One 8-bit sRGB level is at most 1.3 % of a linear value above 0.1.
        let got = centre_red(frame);
        assert!(
            (got - expected).abs() <= 0.015 * expected + 0.002,
            "{angle_deg} deg: {got} vs {expected}"
        );
    }
    // Light from behind the wall leaves the ambient term only.
    let lighting = Lighting {
        lights: vec![light(Vector3::new(0.0, 0.0, -1.0), 0.9, false)],
        ambient: 0.3,
    };
    let frame = renderer.render(&camera, &scene, &lighting, &RenderOptions::ALL);
    assert!((centre_red(frame) - albedo * 0.3).abs() < 0.005);
}

#[test]
fn shadows_darken_the_occluded_side_and_only_when_asked() {
    let camera = origin_camera(96, 72, 60.0);
    // A receiving wall at z = 2 and a small block in front of it, lit along +z: the block's
    // shadow falls on the wall straight behind it, around the image centre.
    let mut wall = slab([0.0, 0.0, 2.1], [3.0, 3.0, 0.1], 1);
    wall.casts_shadows = false;
    let block = slab([0.15, 0.0, 1.5], [0.05, 0.05, 0.05], 2);
    let scene = scene(vec![wall, block]);
    // Light slightly oblique so that the shadow is offset from the block in the image.
    let lighting = Lighting {
        lights: vec![light(Vector3::new(-0.3, 0.0, 1.0), 1.0, true)],
        ambient: 0.1,
    };
    let mut renderer = Renderer::new(96, 72);
    let lit = renderer
        .render(&camera, &scene, &lighting, &RenderOptions::ALL)
        .clone();
    let no_shadow = RenderOptions {
        shadows: false,
        ..RenderOptions::ALL
    };
    let flat = renderer
        .render(&camera, &scene, &lighting, &no_shadow)
        .clone();
    // Shadow centre on the wall: the block centre moved along the light to z = 2.
    let t = (2.0 - 1.5) / 1.0;
    let shadow_world = nalgebra::Point3::new(0.15 - 0.3 * t, 0.0, 2.0);
    let px = camera.project(&shadow_world).expect("in front");
    let (sx, sy) = (px.x.round() as usize, px.y.round() as usize);
    assert_eq!(
        *lit.labels.at(sx, sy),
        1,
        "the shadow spot must be on the wall"
    );
    let shadowed = srgb8_to_linear(lit.colour.at(sx, sy)[0]);
    let unshadowed = srgb8_to_linear(flat.colour.at(sx, sy)[0]);
    let far = srgb8_to_linear(lit.colour.at(5, 5)[0]);
    assert!(shadowed < 0.5 * unshadowed, "{shadowed} vs {unshadowed}");
    assert!(
        (far - unshadowed).abs() < 0.01,
        "lit wall away from the shadow: {far}"
    );
    // In shadow only the ambient term remains.
    assert!((shadowed - 0.5 * 0.1).abs() < 0.01, "{shadowed}");
    // The block itself is lit on its light-facing side.
    let bp = camera
        .project(&nalgebra::Point3::new(0.15, 0.0, 1.45))
        .expect("in front");
    assert_eq!(
        *lit.labels.at(bp.x.round() as usize, bp.y.round() as usize),
        2
    );
}

#[test]
fn the_background_shows_where_nothing_is_hit() {
    let camera = origin_camera(32, 24, 60.0);
    let mut s = scene(Vec::new());
    s.background = Background::Colour([0.2, 0.4, 0.6]);
    let mut renderer = Renderer::new(32, 24);
    let frame = renderer.render(&camera, &s, &Lighting::default(), &RenderOptions::ALL);
    let expected = render::colour::encode_rgb([0.2, 0.4, 0.6]);
    assert!(frame.colour.as_slice().iter().all(|&c| c == expected));
    assert!(frame.depth.as_slice().iter().all(|&d| d == 0.0));
    assert!(frame.labels.as_slice().iter().all(|&l| l == 0));
}

#[test]
fn outputs_not_asked_for_are_left_alone() {
    let camera = origin_camera(32, 24, 60.0);
    let s = scene(vec![slab([0.0, 0.0, 1.1], [3.0, 3.0, 0.1], 7)]);
    let mut renderer = Renderer::new(32, 24);
    let depth_only = RenderOptions::DEPTH;
    let frame = renderer.render(&camera, &s, &Lighting::default(), &depth_only);
    assert_eq!(frame.colour.size(), (0, 0));
    assert_eq!(frame.labels.size(), (0, 0));
    let labels = renderer
        .render(&camera, &s, &Lighting::default(), &RenderOptions::ALL)
        .labels
        .clone();
    let moved = scene(vec![slab([0.0, 0.0, 1.1], [3.0, 3.0, 0.1], 9)]);
    let frame = renderer.render(&camera, &moved, &Lighting::default(), &depth_only);
    assert_eq!(
        frame.labels, labels,
        "labels must keep the previous frame's values"
    );
}

#[test]
fn cached_texture_albedo_never_changes_the_picture() {
    let r = render::reference::ReferenceScene::kuka(&crate::common::robots()).expect("loads");
    let scene = r.scene_at(&r.state).expect("valid");
    let fresh = |camera: &kinematics::Camera, scene: &render::SceneGeometry| {
        let (w, h) = camera.size();
        Renderer::new(w as usize, h as usize)
            .render(camera, scene, &r.lighting, &RenderOptions::ALL)
            .colour
            .clone()
    };
    let mut renderer = Renderer::new(640, 480);
    let first = renderer
        .render(&r.camera, &scene, &r.lighting, &RenderOptions::ALL)
        .colour
        .clone();
    let second = renderer
        .render(&r.camera, &scene, &r.lighting, &RenderOptions::ALL)
        .colour
        .clone();
    assert_eq!(first, second);
    // Move the textured table: the cache must not serve the old albedo.
    let mut moved = scene.clone();
    let table = moved
        .instances
        .iter_mut()
        .find(|i| i.surface.texture.is_some())
        .expect("a textured instance");
    table.world_from_mesh =
        kinematics::pose::translation(Vector3::new(0.013, -0.007, 0.0)) * table.world_from_mesh;
    let after_move = renderer
        .render(&r.camera, &moved, &r.lighting, &RenderOptions::ALL)
        .colour
        .clone();
    assert_eq!(after_move, fresh(&r.camera, &moved));
    assert_ne!(after_move, first);
    // Another image size reuses nothing either.
    let small = kinematics::Camera::new(
        "small",
        kinematics::Intrinsics::from_fov(320, 240, 60.0),
        kinematics::Projection::Pinhole,
        *r.camera.world_from_camera(),
    )
    .expect("valid");
    let small_frame = renderer
        .render(&small, &moved, &r.lighting, &RenderOptions::ALL)
        .colour
        .clone();
    assert_eq!(small_frame, fresh(&small, &moved));
    let back = renderer
        .render(&r.camera, &moved, &r.lighting, &RenderOptions::ALL)
        .colour
        .clone();
    assert_eq!(back, after_move);
}
