//! `artrack gestures`: the CPMC papers' gesture-recognition protocols on hand trajectories
//! (`gestures::run_protocol`): CONDENSATION and the four baselines, results.json and report.md.

use anyhow::{Context, Result};
use clap::Args;
use gestures::{Method, Protocol, ProtocolConfig, Source};
use std::path::PathBuf;
use std::process::ExitCode;

/// `artrack gestures`.
#[derive(Args)]
pub struct GesturesArgs {
    /// `cv` (10-fold cross-validation by subject, 8 gestures), `one-shot` (one example per
    /// gesture, 10 gestures) or `robot` (the lab task in the three control modes, 5 users x 5
    /// runs, gestures recognised by CONDENSATION).
    #[arg(long, default_value = "cv")]
    protocol: String,
    /// Where the hand trajectories come from: `truth` (a tracker source needs the lexicon
    /// rendered as seated-user sequences, which does not exist yet).
    #[arg(long, default_value = "truth")]
    source: String,
    /// Results directory (results.json and report.md).
    #[arg(long, default_value = "results/latest/gestures")]
    out: PathBuf,
    /// Seed of the recordings, the filters and the bootstrap.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Subjects (the last two have reduced range and tremor).
    #[arg(long, default_value_t = 10)]
    subjects: usize,
    /// Repetitions of each gesture per subject.
    #[arg(long, default_value_t = 10)]
    repetitions: usize,
    /// Folds (cross-validation: at most the subjects).
    #[arg(long, default_value_t = 10)]
    folds: usize,
    /// Methods, comma separated (default: all): condensation, basic_motion, motion_pca,
    /// dtw_nn, hmm.
    #[arg(long, value_delimiter = ',')]
    methods: Option<Vec<String>>,
    /// CONDENSATION window sizes of the sweep, comma separated (default for cv: 10 to 24;
    /// `none` for no sweep).
    #[arg(long, value_delimiter = ',')]
    windows: Option<Vec<String>>,
}

pub fn run(args: GesturesArgs) -> Result<ExitCode> {
    if args.protocol == "robot" {
        return robot(&args);
    }
    if !["cv", "one-shot"].contains(&args.protocol.as_str()) {
        anyhow::bail!(
            "unknown protocol `{}`; known: cv, one-shot, robot",
            args.protocol
        );
    }
    let mut config = ProtocolConfig::paper(Protocol::from_id(&args.protocol)?);
    config.source = Source::from_id(&args.source)?;
    config.seed = args.seed;
    config.subjects = args.subjects;
    config.impaired_subjects = 2.min(args.subjects);
    config.repetitions = args.repetitions;
    config.folds = args.folds;
    if let Some(methods) = &args.methods {
        config.methods = methods
            .iter()
            .map(|m| Method::from_id(m))
            .collect::<Result<_, _>>()?;
    }
    if let Some(windows) = &args.windows {
        config.windows = match windows.as_slice() {
            [none] if none == "none" => Vec::new(),
            list => list
                .iter()
                .map(|w| {
                    w.parse()
                        .with_context(|| format!("--windows: `{w}` is not a frame count"))
                })
                .collect::<Result<_>>()?,
        };
    }
    let results = gestures::run_protocol(&config).context("gesture protocol")?;
    gestures::results::write(&results, &args.out)?;
    outln!("| method | accuracy % | 95 % CI | ms / gesture |");
    outln!("|---|---|---|---|");
    for m in &results.methods {
        outln!(
            "| {} | {:.1} | {:.1} - {:.1} | {:.3} |",
            m.method,
            100.0 * m.accuracy,
            100.0 * m.accuracy_ci95[0],
            100.0 * m.accuracy_ci95[1],
            m.ms_per_gesture
        );
    }
    outln!(
        "wrote {} and {}",
        args.out.join("results.json").display(),
        args.out.join("report.md").display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `artrack gestures --protocol robot`: completion time of the lab task per control mode.
fn robot(args: &GesturesArgs) -> Result<ExitCode> {
    gestures::Source::from_id(&args.source)?;
    let mut config = gestures::robot::StudyConfig::paper();
    config.protocol.seed = args.seed;
    config.protocol.subjects = args.subjects;
    config.protocol.impaired_subjects = 2.min(args.subjects);
    config.protocol.repetitions = args.repetitions;
    let results = gestures::robot::run_study(&config).context("robot lab task")?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let json = args.out.join("robot.json");
    std::fs::write(&json, serde_json::to_string_pretty(&results)? + "\n")
        .with_context(|| format!("writing {}", json.display()))?;
    let md = args.out.join("robot.md");
    let text = gestures::robot::markdown(&results);
    std::fs::write(&md, &text).with_context(|| format!("writing {}", md.display()))?;
    outln!("{text}");
    outln!("wrote {} and {}", json.display(), md.display());
    Ok(ExitCode::SUCCESS)
}
