//! Loads and renders every scenario of a suite file in memory and prints the time each
//! takes: `cargo run --release -p scene --example render_suite -- [SUITE.toml] [THREADS]`
//! (default: scenarios/default-suite.toml, rayon's default thread count).

use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let suite = args.next().map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/default-suite.toml")
    });
    let threads = args.next().and_then(|t| t.parse().ok());
    let text = match std::fs::read_to_string(&suite) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("cannot read {}: {e}", suite.display());
            std::process::exit(1);
        }
    };
    let table: toml::Table = match toml::from_str(&text) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{}: {e}", suite.display());
            std::process::exit(1);
        }
    };
    let dir = suite.parent().map(PathBuf::from).unwrap_or_default();
    let paths: Vec<PathBuf> = table
        .get("scenario")
        .and_then(|s| s.as_array())
        .map(|a| {
            a.iter()
                .filter_map(|e| e.get("path").and_then(|p| p.as_str()))
                .map(|p| dir.join(p))
                .collect()
        })
        .unwrap_or_default();
    let settings = scene::RenderSettings {
        threads,
        ..scene::RenderSettings::default()
    };
    let start = Instant::now();
    let (mut views, mut pixels) = (0usize, 0usize);
    for path in &paths {
        let t0 = Instant::now();
        let scenario = match scene::Scenario::load(path) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
        let t1 = Instant::now();
        if let Err(e) = scene::render_sequence(&scenario, &settings) {
            eprintln!("{e}");
            std::process::exit(1);
        }
        let t2 = Instant::now();
        let n = scenario.frames() * scenario.cameras().len();
        let px: usize = scenario
            .cameras()
            .iter()
            .map(|c| (c.camera.size().0 * c.camera.size().1) as usize)
            .sum::<usize>()
            * scenario.frames();
        views += n;
        pixels += px;
        println!(
            "{:<32} load {:>6.0} ms  render {:>7.0} ms  ({n} views, {:.1} ms per view)",
            scenario.name(),
            (t1 - t0).as_secs_f64() * 1e3,
            (t2 - t1).as_secs_f64() * 1e3,
            (t2 - t1).as_secs_f64() * 1e3 / n as f64
        );
    }
    println!(
        "total {:.1} s for {} scenarios, {views} views, {:.1} Mpixel",
        start.elapsed().as_secs_f64(),
        paths.len(),
        pixels as f64 / 1e6
    );
}
