//! Segmentation, visibility counts and keypoint visibility agree with the depth buffer.

use crate::common::slab;
use render::reference::ReferenceScene;
use render::scene::{link_label, link_of_label, object_label};
use render::stats::{keypoint_views, label_counts, visibility};
use render::{RenderOptions, Renderer};

fn reference() -> ReferenceScene {
    ReferenceScene::kuka(&crate::common::robots()).expect("reference scene loads")
}

#[test]
fn labels_cover_exactly_the_pixels_with_depth() {
    let r = reference();
    let scene = r.scene_at(&r.state).expect("valid state");
    let mut renderer = Renderer::new(640, 480);
    let frame = renderer.render(&r.camera, &scene, &r.lighting, &RenderOptions::ALL);
    for (d, l) in frame.depth.as_slice().iter().zip(frame.labels.as_slice()) {
        assert_eq!(*d > 0.0, *l != 0);
    }
    let counts = label_counts(&frame.labels);
    // Every object and most links are in view of the reference camera.
    for k in 0..3 {
        assert!(
            counts.get(&object_label(k)).copied().unwrap_or(0) > 100,
            "object {k}"
        );
    }
    let links_seen = counts
        .keys()
        .filter(|&&l| link_of_label(l).is_some())
        .count();
    assert!(links_seen >= 10, "only {links_seen} links in view");
    assert_eq!(counts.values().sum::<u32>(), 640 * 480);
}

#[test]
fn normals_are_unit_and_face_the_camera_where_there_is_depth() {
    let r = reference();
    let scene = r.scene_at(&r.state).expect("valid state");
    let mut renderer = Renderer::new(640, 480);
    let frame = renderer.render(&r.camera, &scene, &r.lighting, &RenderOptions::ALL);
    let mut facing = 0usize;
    let mut hits = 0usize;
    for y in 0..480 {
        for x in 0..640 {
            let n = frame.normals.at(x, y);
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if *frame.depth.at(x, y) > 0.0 {
                assert!((len - 1.0).abs() < 1e-4);
                let (_, ray) = r.camera.ray_in_camera(x as f64, y as f64);
                hits += 1;
                if f64::from(n[0]) * ray.x + f64::from(n[1]) * ray.y + f64::from(n[2]) * ray.z < 0.0
                {
                    facing += 1;
                }
            } else {
                assert_eq!(len, 0.0);
            }
        }
    }
    // Interpolated normals may tilt past 90 degrees only at silhouettes.
    assert!(
        facing as f64 > 0.995 * hits as f64,
        "{facing} of {hits} normals face the camera"
    );
}

#[test]
fn a_box_in_front_of_a_link_lowers_its_visible_pixel_count() {
    let r = reference();
    let mut body = Vec::new();
    r.body_instances(&r.state, &mut body).expect("valid state");
    let mut renderer = Renderer::new(640, 480);
    let (_, alone) = renderer.render_depth_labels(&r.camera, &body);
    let alone = alone.clone();
    // Link 3 (upper arm) centre, and a box halfway between it and the camera.
    let poses = r.model.forward(&r.state).expect("valid");
    let link = 3;
    let centre = poses.all()[link] * nalgebra::Point3::new(0.0, 0.0, 0.3);
    let eye = nalgebra::Point3::from(r.camera.world_from_camera().translation.vector);
    let mid = eye + (centre - eye) * 0.5;
    let mut with_box = body.clone();
    with_box.push(slab(
        [mid.x, mid.y, mid.z],
        [0.03, 0.03, 0.03],
        object_label(0),
    ));
    let (_, occluded) = renderer.render_depth_labels(&r.camera, &with_box);
    let vis = visibility(occluded, &alone);
    let link_vis = vis[&link_label(link)];
    assert!(
        link_vis.unoccluded > 500,
        "link barely visible: {link_vis:?}"
    );
    assert!(link_vis.visible < link_vis.unoccluded, "{link_vis:?}");
    assert!(link_vis.occlusion_ratio() > 0.05, "{link_vis:?}");
    // Links the box does not cover keep their counts.
    let base = vis[&link_label(0)];
    assert_eq!(base.visible, base.unoccluded);
    assert!(vis[&object_label(0)].visible > 0);
}

#[test]
fn keypoint_visibility_agrees_with_the_depth_buffer() {
    let r = reference();
    let poses = r.model.forward(&r.state).expect("valid");
    let points: Vec<_> = r
        .model
        .keypoints()
        .iter()
        .map(|k| poses.point_in_world(k.link, &k.point_in_link))
        .collect();
    let mut body = Vec::new();
    r.body_instances(&r.state, &mut body).expect("valid");
    let mut renderer = Renderer::new(640, 480);
    let depth = renderer.render_depth(&r.camera, &body).clone();
    let tolerance = 0.005;
    let views = keypoint_views(&r.camera, &points, &depth, tolerance);
    assert_eq!(views.len(), points.len());
    for v in &views {
        assert!(v.in_image);
        let d = f64::from(*depth.at(v.pixel[0].round() as usize, v.pixel[1].round() as usize));
        assert_eq!(
            v.visible,
            d <= 0.0 || d >= v.depth_m - tolerance,
            "{v:?} vs buffer {d}"
        );
    }
    assert!(views.iter().any(|v| v.visible) && views.iter().any(|v| !v.visible));
    // Hide a visible keypoint behind a small box on its line of sight.
    let target = views
        .iter()
        .position(|v| v.visible)
        .expect("some keypoint is visible");
    let eye = nalgebra::Point3::from(r.camera.world_from_camera().translation.vector);
    let mid = eye + (points[target] - eye) * 0.6;
    let mut hidden = body.clone();
    hidden.push(slab(
        [mid.x, mid.y, mid.z],
        [0.01, 0.01, 0.01],
        object_label(0),
    ));
    let depth = renderer.render_depth(&r.camera, &hidden).clone();
    let after = keypoint_views(&r.camera, &points, &depth, tolerance);
    assert!(!after[target].visible && after[target].in_image);
    // A point behind the camera is neither in the image nor visible.
    let behind = eye + (eye - points[target]);
    let v = keypoint_views(&r.camera, &[behind], &depth, tolerance)[0];
    assert!(!v.in_image && !v.visible);
}
