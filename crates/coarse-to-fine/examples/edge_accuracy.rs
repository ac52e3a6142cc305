//! Measures the edge pipeline on the renderer's reference KUKA scene rendered at the true
//! state (so every edge task should be zero): how well model edge normals agree with the
//! observed Canny normals, the per-link bias of the edge tasks (`|mean d_v|`) with and without
//! occluding contours and at render scales 1 and 2, and the cost of each step. These are the
//! figures quoted in `edges` and `params` docs.
//!
//! `RAYON_NUM_THREADS=1 cargo run --release -p coarse-to-fine --example edge_accuracy`

use coarse_to_fine::edges::{EdgeAssociation, EdgeExtraction, ModelEdges, ObservedEdges};
use coarse_to_fine::hypothesis::{HypothesisRenderer, Region};
use coarse_to_fine::p2l::LineOfSight;
use kinematics::{Model, Poses};
use nalgebra::Vector3;
use render::reference::ReferenceScene;
use render::{RenderOptions, Renderer};
use std::path::PathBuf;
use std::time::Instant;
use vision::canny::line_angle_between;

/// Median and 90th percentile of `values` (degrees), sorted in place.
fn quantiles(values: &mut [f32]) -> (f32, f32) {
    values.sort_by(f32::total_cmp);
    let at = |p: f64| {
        values
            .get(((values.len().max(1) - 1) as f64 * p) as usize)
            .copied()
            .unwrap_or(f32::NAN)
    };
    (at(0.5), at(0.9))
}

/// Mean time of `runs` calls of `f` (ms).
fn time_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    for _ in 0..runs {
        f();
    }
    start.elapsed().as_secs_f64() * 1e3 / runs as f64
}

/// The image normal `(n_x / f_x, n_y / f_y)` of the rendered surface normal at region pixel
/// (x, y), where the surface is seen at a grazing angle (cosine with the ray below 0.5).
fn rendered_normal(frame: &render::Frame, region: &Region, x: usize, y: usize) -> Option<f32> {
    let n = frame.normals.get(x as i64, y as i64)?;
    let k = region.camera.intrinsics();
    let (_, ray) = region.camera.ray_in_camera(x as f64, y as f64);
    let n = Vector3::new(f64::from(n[0]), f64::from(n[1]), f64::from(n[2]));
    (n.dot(&ray.normalize()).abs() < 0.5).then(|| (n.y / k.fy).atan2(n.x / k.fx) as f32)
}

fn report(
    model: &Model,
    poses: &Poses,
    camera: &kinematics::Camera,
    observed: &ObservedEdges,
    scale: usize,
    occluding_contours: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut hypothesis = HypothesisRenderer::new(model);
    let rect = hypothesis
        .bounds(camera, poses, 2)
        .ok_or("the body is not in view")?;
    let region = HypothesisRenderer::region(camera, rect, scale).ok_or("bad region")?;
    let render_ms = time_ms(20, || {
        hypothesis.render(model, poses, &region);
    });
    let (depth, labels) = {
        let (d, l) = hypothesis.render(model, poses, &region);
        (d.clone(), l.clone())
    };
    let rules = EdgeExtraction {
        occluding_contours,
        depth_step_m: 0.02,
        label_edges: false,
        stride: 1,
    };
    let mut edges = ModelEdges::new();
    let extract_ms = time_ms(20, || {
        edges.extract(&depth, &labels, &region, poses, &rules)
    });
    // the same region rendered with normals, for the rendered-normal formula
    let mut instances = Vec::new();
    render::BodyMeshes::new(model, &render::Tessellation::default()).instances(
        model,
        poses,
        &mut instances,
    );
    let scene = render::SceneGeometry {
        instances,
        background: render::Background::default(),
    };
    let lighting = render::Lighting {
        lights: Vec::new(),
        ambient: 0.0,
    };
    let options = RenderOptions {
        colour: false,
        shadows: false,
        normals: true,
        labels: true,
    };
    let mut renderer = Renderer::new(1, 1);
    let with_normals = renderer
        .render(&region.camera, &scene, &lighting, &options)
        .clone();

    let association = EdgeAssociation {
        normal_tolerance_rad: 8f32.to_radians(),
    };
    let mut fitted = Vec::new();
    let mut formula = Vec::new();
    let links = model.links().len();
    let mut sums = vec![(0usize, 0usize, Vector3::zeros()); links];
    for e in edges.pixels() {
        sums[e.link].0 += 1;
        let (x, y) = (e.pixel[0].round() as i64, e.pixel[1].round() as i64);
        let near = observed
            .nearest(x, y)
            .filter(|o| (o.position[0] - e.pixel[0]).hypot(o.position[1] - e.pixel[1]) < 2.0);
        if let Some(o) = near {
            fitted.push(line_angle_between(o.normal_rad, e.normal_rad).to_degrees());
            let s = scale as f64;
            let rx = ((e.pixel[0] - rect.x as f64 - (s - 1.0) / 2.0) / s).round() as usize;
            let ry = ((e.pixel[1] - rect.y as f64 - (s - 1.0) / 2.0) / s).round() as usize;
            if let Some(n) = rendered_normal(&with_normals, &region, rx, ry) {
                formula.push(line_angle_between(o.normal_rad, n).to_degrees());
            }
        }
        if let Some([u, v]) = association.pair(observed, e) {
            let line = LineOfSight::of_pixel(camera, u, v, None);
            let task = line.task(&(camera.world_from_camera() * e.point_camera));
            sums[e.link].1 += 1;
            sums[e.link].2 += task.d_v;
        }
    }
    let (fm, f90) = quantiles(&mut fitted);
    let (rm, r90) = quantiles(&mut formula);
    println!(
        "scale {scale}, occluding contours {occluding_contours}: region {}x{}, render {render_ms:.2} ms, extraction {extract_ms:.2} ms, {} model edge pixels",
        region.camera.size().0,
        region.camera.size().1,
        edges.pixels().len()
    );
    println!(
        "  normal agreement with Canny (pairs within 2 px): line fit median {fm:.1} / p90 {f90:.1} deg; rendered-normal formula median {rm:.1} / p90 {r90:.1} deg ({} grazing pixels)",
        formula.len()
    );
    for (link, (n, paired, sum)) in sums.iter().enumerate() {
        if *paired > 0 {
            println!(
                "  {:22} {n:4} edge pixels, {paired:4} paired, bias |mean d_v| {:.2} mm",
                model.links()[link].name,
                sum.norm() / *paired as f64 * 1e3
            );
        }
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let reference = ReferenceScene::kuka(&robots)?;
    let colour = reference.render_at(&reference.state)?.colour;
    let (w, h) = reference.camera.size();
    let model = &reference.model;
    let poses = model.forward(&reference.state)?;
    let camera = &reference.camera;
    let hypothesis = HypothesisRenderer::new(model);
    let rect = hypothesis
        .bounds(camera, &poses, 24)
        .ok_or("the body is not in view")?;
    let mut observed = ObservedEdges::new(Default::default());
    let roi_ms = time_ms(10, || observed.detect(&colour, rect));
    let full_ms = time_ms(10, || {
        observed.detect(&colour, vision::Rect::new(0, 0, w as usize, h as usize))
    });
    observed.detect(&colour, rect);
    println!(
        "observed Canny + distance transform: {roi_ms:.2} ms over the {}x{} body region, {full_ms:.2} ms over the full image; {} edge pixels in the region",
        rect.width,
        rect.height,
        observed.len()
    );
    for (scale, occluding) in [(1, false), (1, true), (2, false)] {
        report(model, &poses, camera, &observed, scale, occluding)?;
    }
    Ok(())
}
