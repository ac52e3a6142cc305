//! Renders the reference KUKA scene, writes colour, depth, label and overlay PNGs to the folder
//! given as the first argument (default: the current folder), and prints per-frame timings.
//!
//! `cargo run --release -p render --example reference_scene -- /tmp/out`
//! (set RAYON_NUM_THREADS=1 for single-core figures).

use render::overlay::{Marker, Overlay};
use render::reference::ReferenceScene;
use render::{RenderOptions, Renderer};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let reference = ReferenceScene::kuka(&robots)?;
    let scene = reference.scene_at(&reference.state)?;
    let (w, h) = reference.camera.size();
    let mut renderer = Renderer::new(w as usize, h as usize);
    println!(
        "body triangles: {}, scene triangles: {}",
        reference.body.triangle_count(),
        scene
            .instances
            .iter()
            .map(|i| i.mesh.triangle_count())
            .sum::<usize>()
    );
    let options = RenderOptions {
        normals: false,
        ..RenderOptions::ALL
    };
    let frames = 200;
    let start = Instant::now();
    for _ in 0..frames {
        renderer.render(&reference.camera, &scene, &reference.lighting, &options);
    }
    let full = start.elapsed().as_secs_f64() / frames as f64;
    let time = |renderer: &mut Renderer, scene: &render::SceneGeometry, options: RenderOptions| {
        let start = Instant::now();
        for _ in 0..50 {
            renderer.render(&reference.camera, scene, &reference.lighting, &options);
        }
        start.elapsed().as_secs_f64() / 50.0 * 1e3
    };
    let mut flat = scene.clone();
    flat.background = render::Background::Colour([0.5; 3]);
    for inst in &mut flat.instances {
        inst.surface.texture = None;
    }
    let plain = RenderOptions {
        colour: true,
        shadows: false,
        normals: false,
        labels: true,
    };
    println!(
        "breakdown (ms): depth+labels {:.2}, colour no shadows untextured {:.2}, + shadows {:.2}, textured no shadows {:.2}",
        time(
            &mut renderer,
            &flat,
            RenderOptions {
                colour: false,
                ..plain
            }
        ),
        time(&mut renderer, &flat, plain),
        time(
            &mut renderer,
            &flat,
            RenderOptions {
                shadows: true,
                ..plain
            }
        ),
        time(&mut renderer, &scene, plain),
    );
    let mut body = Vec::new();
    reference.body_instances(&reference.state, &mut body)?;
    let start = Instant::now();
    for _ in 0..frames * 5 {
        renderer.render_depth(&reference.camera, &body);
    }
    let depth_only = start.elapsed().as_secs_f64() / (frames * 5) as f64;
    println!(
        "depth + colour + shadows + labels: {:.3} ms ({:.0} frames/s); body depth only: {:.3} ms ({:.0} frames/s)",
        full * 1e3,
        1.0 / full,
        depth_only * 1e3,
        1.0 / depth_only
    );

    let frame = renderer.render(
        &reference.camera,
        &scene,
        &reference.lighting,
        &RenderOptions::ALL,
    );
    Overlay::new(&frame.colour)?.save_png(out.join("colour.png"))?;
    let depth_vis = frame.depth.map(|&d| {
        let v = if d > 0.0 {
            (255.0 * (1.0 - (d - 0.5) / 2.0)).clamp(0.0, 255.0) as u8
        } else {
            0
        };
        [v, v, v]
    });
    Overlay::new(&depth_vis)?.save_png(out.join("depth.png"))?;
    let label_vis = frame.labels.map(|&l| {
        let h = (l as u32).wrapping_mul(2_654_435_761);
        if l == 0 {
            [0; 3]
        } else {
            [(h >> 24) as u8, (h >> 16) as u8, (h >> 8) as u8]
        }
    });
    Overlay::new(&label_vis)?.save_png(out.join("labels.png"))?;
    let normal_vis = frame
        .normals
        .map(|n| n.map(|c| ((c * 0.5 + 0.5) * 255.0) as u8));
    Overlay::new(&normal_vis)?.save_png(out.join("normals.png"))?;
    let mut overlay = Overlay::new(&frame.colour)?;
    overlay.draw_wireframe(&reference.camera, &body, [0, 255, 0], 0.5);
    overlay.draw_label_contour(
        &frame.labels,
        |l| render::scene::link_of_label(l).is_some(),
        [255, 0, 255],
    );
    let poses = reference.model.forward(&reference.state)?;
    let keypoints: Vec<_> = reference
        .model
        .keypoints()
        .iter()
        .map(|k| poses.point_in_world(k.link, &k.point_in_link))
        .collect();
    let views = render::keypoint_views(&reference.camera, &keypoints, &frame.depth, 0.01);
    let (seen, hidden): (Vec<&render::KeypointView>, Vec<_>) =
        views.iter().partition(|v| v.visible);
    overlay.draw_keypoints(
        &seen.iter().map(|v| v.pixel).collect::<Vec<_>>(),
        [0, 255, 255],
        Marker::Circle,
        8.0,
    );
    overlay.draw_keypoints(
        &hidden.iter().map(|v| v.pixel).collect::<Vec<_>>(),
        [255, 0, 0],
        Marker::Cross,
        8.0,
    );
    overlay.save_png(out.join("overlay.png"))?;
    println!(
        "wrote colour, depth, labels, normals and overlay PNGs to {}",
        out.display()
    );
    Ok(())
}
