//! Prints the ground-truth state (degrees for angles) at a few frames of a scenario, without
//! the plausibility check: `states SCENARIO.toml [FRAME...]`.
fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: states SCENARIO.toml [FRAME...]");
        std::process::exit(2);
    };
    let frames: Vec<usize> = args.filter_map(|a| a.parse().ok()).collect();
    match scene::Scenario::parse_unchecked(std::path::Path::new(&path)) {
        Ok((scenario, sequence)) => {
            let layout = scenario.model().layout();
            for truth in sequence
                .frames
                .iter()
                .filter(|f| frames.is_empty() || frames.contains(&f.frame))
            {
                let values: Vec<String> = layout
                    .params()
                    .iter()
                    .zip(&truth.state)
                    .map(|(p, v)| {
                        if p.kind.is_angle() {
                            format!("{}={:.1}", p.name, v.to_degrees())
                        } else {
                            format!("{}={:.4}", p.name, v)
                        }
                    })
                    .collect();
                println!("frame {}: {}", truth.frame, values.join(" "));
            }
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
