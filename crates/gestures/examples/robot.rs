//! Runs the lab-task study (5 users x 5 runs x 3 modes) and prints the summary:
//! `cargo run -p gestures --example robot -- [SEED]`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut config = gestures::robot::StudyConfig::paper();
    if let Some(seed) = std::env::args().nth(1) {
        config.protocol.seed = seed.parse()?;
    }
    let results = gestures::robot::run_study(&config)?;
    print!("{}", gestures::robot::markdown(&results));
    Ok(())
}
