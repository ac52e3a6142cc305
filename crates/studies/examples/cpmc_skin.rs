//! Learns the CPMC skin model from the training subjects t1 and t2 (every activity, the
//! first 60 frames, every 4th frame) and writes crates/cpmc/data/skin_model.txt. The
//! learner refuses any scenario whose body is a test subject of the default or the CPMC
//! suite (harness::skin).
//!
//!   cargo run -p studies --example cpmc_skin
use std::path::PathBuf;

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scenarios = root.join("scenarios");
    let mut training: Vec<PathBuf> = Vec::new();
    for subject in ["t1", "t2"] {
        for activity in ["cup", "clap", "updown", "rotate"] {
            training.push(scenarios.join(format!("seated/seated_{subject}_{activity}.toml")));
        }
    }
    let suites = [
        scenarios.join("default-suite.toml"),
        scenarios.join("cpmc-suite.toml"),
    ];
    let counts = harness::skin::learn_skin_model(&training, &suites, 60, 4)
        .unwrap_or_else(|e| panic!("cpmc_skin: {e}"));
    let out = root.join("crates/cpmc/data/skin_model.txt");
    std::fs::write(&out, counts.to_text())
        .unwrap_or_else(|e| panic!("cpmc_skin: {}: {e}", out.display()));
    let skin: u64 = counts.skin.iter().sum();
    let non: u64 = counts.non_skin.iter().sum();
    println!(
        "wrote {} ({skin} skin and {non} non-skin pixels from {})",
        out.display(),
        counts.trained_on.join(", ")
    );
}
