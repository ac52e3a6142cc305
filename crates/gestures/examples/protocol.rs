//! Runs a protocol with the papers' set-up and prints the report:
//! `cargo run -p gestures --example protocol -- [cv|one-shot] [SEED] [OUT_DIR]`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let protocol = gestures::Protocol::from_id(args.first().map_or("cv", String::as_str))?;
    let mut config = gestures::ProtocolConfig::paper(protocol);
    if let Some(seed) = args.get(1) {
        config.seed = seed.parse()?;
    }
    // Development knobs (environment), for runs on a development seed only.
    let env = |k: &str| std::env::var(k).ok();
    if let Some(m) = env("METHODS") {
        config.methods = m
            .split(',')
            .map(gestures::Method::from_id)
            .collect::<Result<_, _>>()?;
    }
    if let Some(w) = env("WINDOWS") {
        config.windows = w
            .split(',')
            .filter(|x| !x.is_empty())
            .map(str::parse)
            .collect::<Result<_, _>>()?;
    }
    let c = &mut config.recognisers.condensation;
    if let Some(v) = env("SIG") {
        c.sigma_obs = v.parse()?;
    }
    if let Some(v) = env("N") {
        c.samples = v.parse()?;
    }
    if let Some(v) = env("STRIDE") {
        c.window_stride = v.parse()?;
    }
    if let Some(v) = env("FRAME_STRIDE") {
        c.frame_stride = v.parse()?;
    }
    if let Some(v) = env("W") {
        c.window = v.parse()?;
    }
    if let Some(v) = env("INPHASE") {
        c.reinit_in_phase = v == "1";
    }
    if let Some(v) = env("ALPHA_MAX") {
        c.alpha_range.1 = v.parse()?;
    }
    if let Some(v) = env("AMPLITUDE") {
        c.amplitude = serde_json::from_value(serde_json::Value::String(v))?;
    }
    if env("COMPLETED").as_deref() == Some("1") {
        c.decision = gestures::condensation::Decision::Completed;
    }
    let results = gestures::run_protocol(&config)?;
    if let Some(dir) = args.get(2) {
        gestures::results::write(&results, std::path::Path::new(dir))?;
    }
    print!("{}", gestures::results::markdown(&results));
    Ok(())
}
