//! Model edges of hypothesis renders: they lie on the silhouette, and edges followed rigidly
//! with their links after a small motion agree with the edges of a fresh render.

use crate::fixtures::scene;
use coarse_to_fine::edges::{EdgeExtraction, ModelEdges};
use coarse_to_fine::hypothesis::HypothesisRenderer;

const RULES: EdgeExtraction = EdgeExtraction {
    occluding_contours: false,
    depth_step_m: 0.02,
    label_edges: false,
    stride: 1,
};

fn edges_at(q: &[f64]) -> ModelEdges {
    let s = scene();
    let model = &s.model;
    let poses = model.forward(q).unwrap_or_else(|e| panic!("{e}"));
    let mut hypothesis = HypothesisRenderer::new(model);
    let rect = hypothesis
        .bounds(&s.view.camera, &poses, 2)
        .unwrap_or_else(|| panic!("the body is in view"));
    let region =
        HypothesisRenderer::region(&s.view.camera, rect, 1).unwrap_or_else(|| panic!("region"));
    let (depth, labels) = hypothesis.render(model, &poses, &region);
    let mut edges = ModelEdges::new();
    edges.extract(depth, labels, &region, &poses, &RULES);
    edges
}

#[test]
fn model_edges_sit_on_the_rendered_silhouette() {
    let s = scene();
    let edges = edges_at(&s.reference.state);
    assert!(
        edges.pixels().len() > 300,
        "{} edge pixels",
        edges.pixels().len()
    );
    // the observed (noise-free) render of the same state shows the same surface there (the
    // body alone is rendered for the hypothesis; nothing stands in front of the robot)
    let depth = s.view.depth().expect("depth");
    let poses = s
        .model
        .forward(&s.reference.state)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut same_surface = 0;
    for e in edges.pixels() {
        let (x, y) = (e.pixel[0].round() as i64, e.pixel[1].round() as i64);
        let z = depth.get(x, y).copied().map_or(0.0, f64::from);
        same_surface += usize::from((z - e.point_camera.z).abs() < 2e-3);
        // its stored link point is where forward kinematics puts it
        let world = s.view.camera.world_from_camera() * e.point_camera;
        let again = poses.point_in_world(kinematics::LinkId(e.link), &e.point_in_link);
        assert!((world - again).norm() < 1e-9);
        assert!((0.0..=0.5 + 1e-9).contains(&e.contour_offset_px));
    }
    assert_eq!(
        same_surface,
        edges.pixels().len(),
        "model edges where the scene render shows another surface"
    );
}

#[test]
fn followed_edges_agree_with_a_fresh_render_after_a_small_motion() {
    let s = scene();
    let mut moved_state = s.reference.state.clone();
    for (i, q) in moved_state.iter_mut().enumerate().take(7) {
        *q += if i % 2 == 0 { 0.004 } else { -0.004 };
    }
    let mut followed = edges_at(&s.reference.state);
    let poses = s
        .model
        .forward(&moved_state)
        .unwrap_or_else(|e| panic!("{e}"));
    let moved_px = followed.follow(&s.view.camera, &poses);
    assert!(
        moved_px > 0.3 && moved_px < 5.0,
        "largest motion {moved_px} px"
    );
    let fresh = edges_at(&moved_state);
    // followed pixels of the arm and palm lie on the fresh silhouette of their link, up to the
    // pixel grid (a few change visibility: a finger now covers them, say)
    let mut distances: Vec<f64> = followed
        .pixels()
        .iter()
        .filter(|p| p.link <= 8)
        .map(|f| {
            fresh
                .pixels()
                .iter()
                .filter(|p| p.link == f.link)
                .map(|p| (p.pixel[0] - f.pixel[0]).hypot(p.pixel[1] - f.pixel[1]))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    assert!(distances.len() > 300);
    distances.sort_by(f64::total_cmp);
    let at = |p: f64| distances[((distances.len() - 1) as f64 * p) as usize];
    assert!(
        at(0.5) < 0.75 && at(0.95) < 1.5 && at(1.0) < 3.0,
        "median {}, p95 {}, max {}",
        at(0.5),
        at(0.95),
        at(1.0)
    );
    // without motion nothing moves
    let mut still = edges_at(&s.reference.state);
    let poses = s
        .model
        .forward(&s.reference.state)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(still.follow(&s.view.camera, &poses) < 1e-9);
}

#[test]
fn the_render_region_contains_every_body_pixel() {
    let s = scene();
    let model = &s.model;
    let camera = &s.view.camera;
    let mut hypothesis = HypothesisRenderer::new(model);
    let (w, h) = camera.size();
    let full = vision::Rect::new(0, 0, w as usize, h as usize);
    let whole = HypothesisRenderer::region(camera, full, 1).unwrap_or_else(|| panic!("region"));
    for (i, offset) in [0.0, 0.3, -0.4].into_iter().enumerate() {
        let mut q = s.reference.state.clone();
        q[i] += offset;
        let poses = model.forward(&q).unwrap_or_else(|e| panic!("{e}"));
        let rect = hypothesis
            .bounds(camera, &poses, 0)
            .unwrap_or_else(|| panic!("in view"));
        assert!(
            rect.width * rect.height < full.width * full.height / 2,
            "{rect:?} is not a region of interest"
        );
        let (depth, _) = hypothesis.render(model, &poses, &whole);
        for y in 0..depth.height() {
            for x in 0..depth.width() {
                if *depth.at(x, y) > 0.0 {
                    let inside = (rect.x..rect.x + rect.width).contains(&x)
                        && (rect.y..rect.y + rect.height).contains(&y);
                    assert!(inside, "body pixel ({x}, {y}) outside {rect:?}");
                }
            }
        }
    }
}
