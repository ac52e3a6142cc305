//! Development study: CONDENSATION's accuracy on tracked trajectories (the `trajectories.json`
//! that `artrack gestures --source TRACKER` writes) for several Savitzky–Golay windows applied to
//! the tracked positions before recognition (one for x and y, one for the depth axis z), with
//! the [G] (xyz) and [S] (xy) feature channels, without rendering again.
//!
//! `cargo run --release -p gestures --example tracked_smoothing -- TRAJECTORIES.json cv|one-shot SEED SUBJECTS REPETITIONS`
//!
//! The file must come from a run of the same protocol, seed and size. Its `truth` trajectories
//! are not read: only the labels, the motion spans and the `tracked` trajectories.

use gestures::observed::smoothed;
use gestures::protocol::{Protocol, ProtocolConfig, Source, run_protocol_on};
use gestures::{Channels, Gesture, Method, Sample, SavitzkyGolay, Trajectory};

#[derive(serde::Deserialize)]
struct Recording {
    subject: usize,
    gesture: Gesture,
    repetition: usize,
    motion_frames: (usize, usize),
    tracked: Trajectory,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, path, protocol, seed, subjects, repetitions] = args.as_slice() else {
        return Err(
            "usage: tracked_smoothing TRAJECTORIES.json cv|one-shot SEED SUBJECTS REPETITIONS"
                .into(),
        );
    };
    let recordings: Vec<Recording> = serde_json::from_slice(&std::fs::read(path)?)?;
    let mut config = ProtocolConfig::paper(Protocol::from_id(protocol)?);
    config.source = Source::from_id("tracked")?;
    config.seed = seed.parse()?;
    config.subjects = subjects.parse()?;
    config.impaired_subjects = 2.min(config.subjects);
    config.repetitions = repetitions.parse()?;
    config.windows.clear();
    config.methods = vec![Method::Condensation, Method::Hmm, Method::DtwNn];
    let windows = [
        (0usize, 0usize),
        (9, 9),
        (17, 17),
        (17, 31),
        (17, 45),
        (17, 61),
        (21, 21),
    ];
    for channels in Channels::ALL {
        config.channels = channels;
        for (window, depth_window) in windows {
            let filter = |w: usize| (w > 0).then(|| SavitzkyGolay::new(w, 2)).transpose();
            let (xy, z) = (filter(window)?, filter(depth_window)?);
            let samples: Vec<Sample> = recordings
                .iter()
                .map(|r| Sample {
                    gesture: r.gesture,
                    subject: r.subject,
                    repetition: r.repetition,
                    trajectory: smoothed(&r.tracked, [xy.as_ref(), xy.as_ref(), z.as_ref()]),
                    motion_frames: r.motion_frames,
                })
                .collect();
            let results = run_protocol_on(&config, &samples)?;
            let line: Vec<String> = results
                .methods
                .iter()
                .map(|m| format!("{} {:.1} %", m.method, 100.0 * m.accuracy))
                .collect();
            println!(
                "channels {}, Savitzky-Golay window {window:2} (x, y) / {depth_window:2} (z): {}",
                channels.id(),
                line.join(", ")
            );
        }
    }
    Ok(())
}
