//! Times the stages of rendering one scenario view by view (release build for real figures):
//! `cargo run --release -p scene --example timing -- SCENARIO.toml`.

use render::{RenderOptions, Renderer};
use std::time::Instant;

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: timing SCENARIO.toml");
        std::process::exit(2);
    };
    let scenario = match scene::Scenario::load(&path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let assets = scene::SceneAssets::new(&scenario, &render::Tessellation::default());
    let frames = &scenario.sequence().frames;
    let mut renderer = Renderer::new(1, 1);
    let (mut full, mut body, mut depth_only, mut geometry) = (0.0, 0.0, 0.0, 0.0);
    let mut views = 0;
    for truth in frames {
        for spec in scenario.cameras() {
            let t0 = Instant::now();
            let g = assets.geometry(truth);
            let t1 = Instant::now();
            renderer.render(&spec.camera, &g, assets.lighting(), &RenderOptions::ALL);
            let t2 = Instant::now();
            let mut instances = Vec::new();
            assets.body_instances(truth, &mut instances);
            renderer.render_depth_labels(&spec.camera, &instances);
            let t3 = Instant::now();
            renderer.render_depth(&spec.camera, &g.instances);
            let t4 = Instant::now();
            geometry += (t1 - t0).as_secs_f64();
            full += (t2 - t1).as_secs_f64();
            body += (t3 - t2).as_secs_f64();
            depth_only += (t4 - t3).as_secs_f64();
            views += 1;
        }
    }
    let ms = |s: f64| s * 1e3 / views as f64;
    println!(
        "{}: {views} views; per view: geometry {:.2} ms, full render {:.2} ms, body-only depth+labels {:.2} ms, scene depth only {:.2} ms",
        scenario.name(),
        ms(geometry),
        ms(full),
        ms(body),
        ms(depth_only)
    );
    let spec = &scenario.cameras()[0];
    let g = assets.geometry(&frames[0]);
    let frame = renderer
        .render(&spec.camera, &g, assets.lighting(), &RenderOptions::ALL)
        .clone();
    let t = Instant::now();
    let mut colour = frame.colour.clone();
    render::apply_colour(
        &spec.colour,
        &mut colour,
        &mut seeded::Stream::new(1, "timing"),
    );
    let colour_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut depth = frame.depth.clone();
    render::apply_depth(
        &spec.depth,
        &mut depth,
        &frame.normals,
        &spec.camera,
        &mut seeded::Stream::new(1, "timing"),
    );
    println!(
        "sensor models per view: colour {:.2} ms, depth {:.2} ms",
        colour_s * 1e3,
        t.elapsed().as_secs_f64() * 1e3
    );
    let t = Instant::now();
    let settings = scene::RenderSettings {
        threads: Some(1),
        ..Default::default()
    };
    if let Err(e) = scene::render_sequence(&scenario, &settings) {
        eprintln!("{e}");
    }
    println!(
        "render_sequence at 1 thread: {:.1} ms per view",
        t.elapsed().as_secs_f64() * 1e3 / views as f64
    );
}
