//! Loads every scenario named on the command line (or every `scenarios/*.toml`), which
//! validates, simulates and checks it, and prints a summary or the error (suite files and
//! hidden files are skipped).

use std::path::PathBuf;

fn main() {
    let mut paths: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    if paths.is_empty() {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        paths = std::fs::read_dir(&dir)
            .map(|rd| {
                rd.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|e| e == "toml"))
                    .filter(|p| {
                        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
                        !name.starts_with('.') && !name.ends_with("-suite.toml")
                    })
                    .collect()
            })
            .unwrap_or_default();
        paths.sort();
    }
    let mut failed = 0;
    for path in &paths {
        let start = std::time::Instant::now();
        match scene::Scenario::load(path) {
            Ok(s) => {
                let report = scene::check_plausibility(&s, s.sequence());
                println!(
                    "ok   {:<40} {} frames, {} camera(s), {} object(s), {:?}, {:.0} ms",
                    s.name(),
                    s.frames(),
                    s.cameras().len(),
                    s.objects().len(),
                    report.map(|r| (r.link_pairs, r.contact_queries)),
                    start.elapsed().as_secs_f64() * 1e3
                );
            }
            Err(e) => {
                failed += 1;
                println!("FAIL {}: {e}", path.display());
            }
        }
    }
    if failed > 0 {
        std::process::exit(1);
    }
}
