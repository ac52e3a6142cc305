//! `artrack gestures`: the CPMC papers' gesture-recognition protocols on hand trajectories
//! (`gestures::run_protocol`): CONDENSATION and the four baselines, results.json and report.md.
//! With `--source TRACKER` the recordings are first rendered as seated-user sequences
//! ([`seated`]) and tracked ([`tracked`]); the protocols then run on the tracked trajectories
//! (`gestures::run_protocol_on`).

mod seated;
mod tracked;

use anyhow::{Context, Result, bail};
use clap::Args;
use gestures::{Method, Protocol, ProtocolConfig, Source};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Repetitions per gesture and subject rendered by default for a tracker source: 10 subjects
/// x 1 repetition x 8 gestures (cv) is 80 sequences, minutes on 2 cores (measured:
/// results/gestures.md). `--repetitions 10` is the papers' full size.
pub const TRACKED_REPETITIONS: usize = 1;

/// Savitzky-Golay window applied to tracked positions by default (frames; chosen on
/// development seed 7).
pub const TRACKED_SMOOTHING: usize = 17;

/// Savitzky-Golay window applied to the depth axis of tracked positions by default (frames;
/// chosen on development seed 7 among 17, 31, 45 and 61).
pub const TRACKED_DEPTH_SMOOTHING: usize = 45;

/// `artrack gestures`.
#[derive(Args)]
pub struct GesturesArgs {
    /// `cv` (10-fold cross-validation by subject, 8 gestures), `one-shot` (one example per
    /// gesture, 10 gestures) or `robot` (the lab task in the three control modes, 5 users x 5
    /// runs, gestures recognised by CONDENSATION).
    #[arg(long, default_value = "cv")]
    protocol: String,
    /// Where the hand trajectories come from: `truth` (the generated trajectories) or a
    /// registered tracker of the seated user (`cpmc`; also `spf`, `mcmc_pf`, `mean_shift`):
    /// every recording is rendered as a seated-user RGB-D sequence (bodies s1-s3, the impaired
    /// subjects s4; see --resolution) and tracked as `artrack run` does, and the protocol runs
    /// on the tracked hand positions. Slow: by default it renders 1 repetition per gesture
    /// and subject (--repetitions 10 for the papers' full size).
    #[arg(long, default_value = "truth")]
    source: String,
    /// Camera resolution of the rendered sequences (tracker sources), WIDTHxHEIGHT; the field
    /// of view is kept, so the intrinsics scale with it. Default 320x240: 3.4 times faster than
    /// the papers' 640x480 and as accurate end to end in our measurement (CONDENSATION 71.2 vs
    /// 68.8 % without smoothing, seed 1: results/gestures.md), although the tracker's pixel
    /// parameters were tuned at 640x480. The papers' full size is `--repetitions 10
    /// --resolution 640x480` (hours here).
    #[arg(long, default_value = "320x240")]
    resolution: String,
    /// A TOML file of parameters that differ from the source tracker's defaults, written as
    /// its card writes them (`artrack list --json`; nested tables for nested parameters, as a
    /// suite's `[[variant]] params`), validated by the tracker's family (tracker sources).
    #[arg(long)]
    params: Option<PathBuf>,
    /// Savitzky-Golay window (frames, order 2) applied to the tracked hand positions before
    /// recognition, training and test alike (tracker sources; 0: none). The default was chosen
    /// on development seed 7 (results/gestures.md).
    #[arg(long, default_value_t = TRACKED_SMOOTHING)]
    tracked_smoothing: usize,
    /// Savitzky-Golay window (frames, order 2) of the depth axis (z, towards the camera) of the
    /// tracked hand positions, in place of --tracked-smoothing's (tracker sources; 0: none):
    /// the tracked depth jitters more than the image position. The default was chosen on
    /// development seed 7 (results/gestures.md).
    #[arg(long, default_value_t = TRACKED_DEPTH_SMOOTHING)]
    tracked_depth_smoothing: usize,
    /// The seated-user scenes the rendered sequences are built from (tracker sources).
    #[arg(long, default_value = "scenarios/seated")]
    seated_scenes: PathBuf,
    /// Worker threads rendering and tracking recordings (tracker sources; each render also
    /// uses every core). The results do not depend on it.
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Results directory (results.json and report.md).
    #[arg(long, default_value = "results/latest/gestures")]
    out: PathBuf,
    /// Seed of the recordings, the filters and the bootstrap.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Subjects (the last two have reduced range and tremor).
    #[arg(long, default_value_t = 10)]
    subjects: usize,
    /// Repetitions of each gesture per subject (default: 10 on truth, 1 for a tracker source).
    #[arg(long)]
    repetitions: Option<usize>,
    /// Folds (cross-validation: at most the subjects).
    #[arg(long, default_value_t = 10)]
    folds: usize,
    /// Velocity channels of the features: `xyz` (both hands' horizontal, vertical and depth
    /// velocity, [G]) or `xy` (horizontal and vertical only, [S]).
    #[arg(long, default_value = "xyz")]
    channels: String,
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
    if Source::from_id(&args.source)? == Source::Truth
        && let Some(params) = &args.params
    {
        bail!(
            "--params {}: tracker parameters need a tracker source (--source cpmc, ...); the truth has none",
            params.display()
        );
    }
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
    config.repetitions = repetitions(&args, &config.source);
    config.folds = args.folds;
    config.channels = gestures::Channels::from_id(&args.channels)?;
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
    let results = match &config.source {
        Source::Truth => gestures::run_protocol(&config).context("gesture protocol")?,
        Source::Tracker(tracker) => tracked_protocol(&args, &config, tracker)?,
    };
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

/// The repetitions asked for, else the default of the source.
fn repetitions(args: &GesturesArgs, source: &Source) -> usize {
    args.repetitions.unwrap_or(match source {
        Source::Truth => 10,
        Source::Tracker(_) => TRACKED_REPETITIONS,
    })
}

/// `WIDTHxHEIGHT`.
fn parse_resolution(text: &str) -> Result<[u32; 2]> {
    let parsed = text
        .split_once('x')
        .and_then(|(w, h)| Some([w.parse().ok()?, h.parse().ok()?]));
    match parsed {
        Some([w, h]) if (32..=4096).contains(&w) && (24..=4096).contains(&h) => Ok([w, h]),
        _ => {
            bail!("--resolution `{text}`: give WIDTHxHEIGHT, 32 to 4096 pixels each, e.g. 640x480")
        }
    }
}

/// One recording of trajectories.json: the generated and the tracked trajectory side by side
/// (user frame, m), written after tracking for analysis.
#[derive(serde::Serialize)]
struct TrackedRecording<'a> {
    subject: usize,
    gesture: gestures::Gesture,
    repetition: usize,
    motion_frames: (usize, usize),
    truth: &'a gestures::Trajectory,
    tracked: &'a gestures::Trajectory,
}

/// Renders and tracks the configuration's recordings with `tracker`, writes what tracking
/// missed (tracking.json) and the truth and tracked trajectories (trajectories.json, before
/// smoothing), smooths the tracked positions (`--tracked-smoothing`), and runs the protocol on the tracked trajectories.
fn tracked_protocol(
    args: &GesturesArgs,
    config: &ProtocolConfig,
    tracker: &str,
) -> Result<gestures::ProtocolResults> {
    let resolution = parse_resolution(&args.resolution)?;
    let lexicon = config.lexicon_config();
    let samples = gestures::lexicon::generate(&lexicon).context("gesture recordings")?;
    let scenes = seated::SeatedScenes::load(&args.seated_scenes, resolution)?;
    let mut registry = harness::Registry::standard_default()?;
    check_tracker(&registry, tracker, scenes.model_name())?;
    let params = change_parameters(&mut registry, tracker, args.params.as_deref())?;
    let source = tracked::TrackedSource {
        tracker,
        registry: &registry,
        scenes: &scenes,
        resolution,
        scratch: args.out.join("scratch-scenarios"),
        threads: args.threads,
    };
    let (observed, mut summary) = source.observe(&lexicon, &samples)?;
    summary.tracked_smoothing = args.tracked_smoothing;
    summary.tracked_depth_smoothing = args.tracked_depth_smoothing;
    summary.params = params;
    write_json(&args.out.join("tracking.json"), &summary)?;
    let pairs: Vec<TrackedRecording> = samples
        .iter()
        .zip(&observed)
        .map(|(truth, tracked)| TrackedRecording {
            subject: truth.subject,
            gesture: truth.gesture,
            repetition: truth.repetition,
            motion_frames: truth.motion_frames,
            truth: &truth.trajectory,
            tracked: &tracked.trajectory,
        })
        .collect();
    write_json(&args.out.join("trajectories.json"), &pairs)?;
    let observed = smooth_tracked(
        observed,
        args.tracked_smoothing,
        args.tracked_depth_smoothing,
    )?;
    outln!(
        "{} recordings rendered at {}x{} and tracked by {} in {:.0} s ({:.2} ms per tracker call, median); hand estimate missing in {} (right) and {} (left) of {} frames; right hand never found in {} recordings; {} hand targets pulled into reach",
        summary.recordings,
        resolution[0],
        resolution[1],
        tracker,
        summary.wall_s,
        summary.tracker_ms_per_frame_median,
        summary.gaps.right_missing,
        summary.gaps.left_missing,
        summary.gaps.frames,
        summary.right_never_found,
        summary.targets_pulled_into_reach
    );
    gestures::run_protocol_on(config, &observed).context("gesture protocol on tracked trajectories")
}

/// The tracked recordings with their positions Savitzky-Golay smoothed, x and y with window
/// `window`, the depth axis z with `depth_window` (0: that axis as it is).
fn smooth_tracked(
    observed: Vec<gestures::Sample>,
    window: usize,
    depth_window: usize,
) -> Result<Vec<gestures::Sample>> {
    let filter = |w: usize, flag: &str| {
        (w > 0)
            .then(|| gestures::SavitzkyGolay::new(w, 2))
            .transpose()
            .with_context(|| format!("{flag} {w}"))
    };
    let xy = filter(window, "--tracked-smoothing")?;
    let z = filter(depth_window, "--tracked-depth-smoothing")?;
    if xy.is_none() && z.is_none() {
        return Ok(observed);
    }
    Ok(observed
        .into_iter()
        .map(|s| gestures::Sample {
            trajectory: gestures::observed::smoothed(
                &s.trajectory,
                [xy.as_ref(), xy.as_ref(), z.as_ref()],
            ),
            ..s
        })
        .collect())
}

/// Changes `tracker`'s parameters in `registry` by the TOML file `params` when given
/// (validated by its family); the change as JSON for tracking.json.
fn change_parameters(
    registry: &mut harness::Registry,
    tracker: &str,
    params: Option<&Path>,
) -> Result<Option<serde_json::Value>> {
    let Some(path) = params else {
        return Ok(None);
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--params: reading {}", path.display()))?;
    let table: toml::Table = toml::from_str(&text).with_context(|| {
        format!(
            "--params {}: not a TOML table of parameters (write them as `name = value` lines, as a suite's [[variant]] params)",
            path.display()
        )
    })?;
    let patch = serde_json::to_value(&table)
        .with_context(|| format!("--params {}: parameters as JSON", path.display()))?;
    registry
        .add_patched(tracker, tracker, &patch)
        .map_err(|e| match e {
            harness::PatchError::Invalid(_) => anyhow::Error::new(e).context(format!(
                "--params {}: not parameters of `{tracker}` (`artrack list --json` shows its parameters and their ranges)",
                path.display()
            )),
            _ => anyhow::anyhow!("--params: `{tracker}` is not a tracker with parameters ({e})"),
        })?;
    Ok(Some(patch))
}

/// Refuses a tracker `registry` does not know or that does not track the seated user, before
/// anything is rendered.
fn check_tracker(registry: &harness::Registry, tracker: &str, model_name: &str) -> Result<()> {
    let fit: Vec<&str> = registry
        .entries()
        .iter()
        .filter(|e| e.supports(model_name) && matches!(e.kind, harness::EntryKind::Tracker(_)))
        .map(|e| e.id())
        .filter(|id| *id != "frozen")
        .collect();
    if !fit.contains(&tracker) {
        bail!(
            "--source `{tracker}` is not a tracker of the seated user (model `{model_name}`); use truth or one of: {}",
            fit.join(", ")
        );
    }
    Ok(())
}

fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, serde_json::to_string_pretty(value)? + "\n")
        .with_context(|| format!("writing {}", path.display()))
}

/// `artrack gestures --protocol robot`: completion time of the lab task per control mode.
fn robot(args: &GesturesArgs) -> Result<ExitCode> {
    if gestures::Source::from_id(&args.source)? != Source::Truth {
        bail!(
            "--protocol robot runs on ground-truth trajectories only; drop --source {}",
            args.source
        );
    }
    let mut config = gestures::robot::StudyConfig::paper();
    config.protocol.seed = args.seed;
    config.protocol.subjects = args.subjects;
    config.protocol.impaired_subjects = 2.min(args.subjects);
    config.protocol.repetitions = repetitions(args, &Source::Truth);
    let results = gestures::robot::run_study(&config).context("robot lab task")?;
    let json = args.out.join("robot.json");
    write_json(&json, &results)?;
    let md = args.out.join("robot.md");
    let text = gestures::robot::markdown(&results);
    std::fs::write(&md, &text).with_context(|| format!("writing {}", md.display()))?;
    outln!("{text}");
    outln!("wrote {} and {}", json.display(), md.display());
    Ok(ExitCode::SUCCESS)
}
