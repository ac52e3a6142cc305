//! Renders a scenario and writes contact sheets of its colour frames (every camera, a few
//! frames) as PNG, with timings: `cargo run --release -p scene --example preview -- FILE [OUT]`.

use std::path::PathBuf;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: preview SCENARIO.toml [OUT_DIR]");
        std::process::exit(2);
    };
    let out = PathBuf::from(args.next().unwrap_or_else(|| "/tmp/preview".into()));
    let start = std::time::Instant::now();
    let scenario = match scene::Scenario::load(&path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let loaded = start.elapsed();
    let rendered = match scene::render_sequence(&scenario, &scene::RenderSettings::default()) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let render_time = start.elapsed() - loaded;
    let n = rendered.frames.len();
    println!(
        "{}: load {:.0} ms, render {:.0} ms ({:.1} ms per view)",
        scenario.name(),
        loaded.as_secs_f64() * 1e3,
        render_time.as_secs_f64() * 1e3,
        render_time.as_secs_f64() * 1e3 / (n * scenario.cameras().len()) as f64
    );
    if std::fs::create_dir_all(&out).is_err() {
        eprintln!("cannot create {}", out.display());
        std::process::exit(1);
    }
    let picks: Vec<usize> = (0..6).map(|i| i * (n - 1) / 5).collect();
    for (c, cam) in scenario.cameras().iter().enumerate() {
        let (w, h) = (cam.camera.size().0 as usize, cam.camera.size().1 as usize);
        let sheet = vision::Rgb8::from_fn(w * 3, h * 2, |x, y| {
            let k = picks[(y / h) * 3 + x / w];
            *rendered.frames[k].views[c].colour.at(x % w, y % h)
        });
        let file = out.join(format!("{}_{}.png", scenario.name(), cam.camera.name()));
        if let Err(e) = vision::io::write_rgb8(&file, &sheet) {
            eprintln!("{e}");
        }
        for &k in &picks {
            let t = &rendered.truth.frames[k].cameras[c];
            println!(
                "  {} frame {k}: body visible {} / unoccluded {} px, occlusion {:?}, keypoints visible {}/{}",
                cam.camera.name(),
                t.body.visible_px,
                t.body.unoccluded_px,
                t.body
                    .occlusion_ratio()
                    .map(|r| (r * 100.0).round() / 100.0),
                t.keypoints.iter().filter(|k| k.visible).count(),
                t.keypoints.len()
            );
        }
    }
}
