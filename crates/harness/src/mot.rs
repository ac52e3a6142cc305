//! MOTChallenge text files of multi-target runs (issue 11), so that TrackEval and
//! py-motmetrics can score our runs: per (scenario, seed) a folder
//! `<out>/mot/<scenario>_seed<seed>/` beside frames.csv holding
//!
//! - `gt.txt`: `frame,id,bb_left,bb_top,bb_width,bb_height,conf,class,visibility` (MOT16
//!   ground truth: frames from 1, `conf` 1 = consider, class 1, visibility 1) for every
//!   present target;
//! - `<tracker>.txt`: `frame,id,bb_left,bb_top,bb_width,bb_height,conf,x,y,z` for every
//!   reported target (`conf` the estimate's confidence, x y z = -1: the world position is not
//!   part of the format's image-plane scoring);
//! - `interactions.csv`: `a,b,first_frame,last_frame` (frames from 0), the interaction events
//!   of [`eval::interactions`].
//!
//! Ids are fixed per label: face 1, left hand 2, right hand 3. Files are written whole under
//! a temporary name and renamed, so a reader never sees half a file.

use crate::error::HarnessError;
use eval::TargetTruth;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use track_api::{Estimate, Target};

/// The MOT id of a label (0 for an unknown one).
pub fn mot_id(label: &str) -> usize {
    Target::from_label(label).map_or(0, |t| match t {
        Target::Face => 1,
        Target::LeftHand => 2,
        Target::RightHand => 3,
    })
}

fn bbox_fields(b: &[f64; 4]) -> String {
    format!(
        "{:.2},{:.2},{:.2},{:.2}",
        b[0],
        b[1],
        b[2] - b[0],
        b[3] - b[1]
    )
}

/// gt.txt of a sequence's target truth (`truth[f]`: frame `f`).
pub fn gt_text(truth: &[Vec<TargetTruth>]) -> String {
    let mut out = String::new();
    for (f, frame) in truth.iter().enumerate() {
        for t in frame.iter().filter(|t| t.present) {
            let _ = writeln!(
                out,
                "{},{},{},1,1,1",
                f + 1,
                mot_id(&t.label),
                bbox_fields(&t.bbox_px)
            );
        }
    }
    out
}

/// A tracker's MOT file.
pub fn tracker_text(estimates: &[Estimate]) -> String {
    let mut out = String::new();
    for (f, e) in estimates.iter().enumerate() {
        for t in &e.targets {
            let _ = writeln!(
                out,
                "{},{},{},{:.4},-1,-1,-1",
                f + 1,
                mot_id(&t.label),
                bbox_fields(&t.bbox_px),
                e.confidence
            );
        }
    }
    out
}

/// interactions.csv of a sequence.
pub fn interactions_text(truth: &[Vec<TargetTruth>], interaction_px: f64) -> String {
    let mut out = String::from("a,b,first_frame,last_frame\n");
    for e in eval::interactions::interaction_events(truth, interaction_px) {
        let _ = writeln!(out, "{},{},{},{}", e.a, e.b, e.first, e.last);
    }
    out
}

/// The folder of one (scenario, seed).
pub fn sequence_dir(out: &Path, scenario: &str, seed: u64) -> PathBuf {
    out.join("mot").join(format!("{scenario}_seed{seed}"))
}

/// Writes `text` to `path` atomically (creating its folder).
pub fn write_atomic(path: &Path, text: &str) -> Result<(), HarnessError> {
    let io = |e| HarnessError::io(path, e);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;
    use track_api::TargetEstimate;

    #[test]
    fn mot_lines() {
        let truth = vec![
            vec![TargetTruth {
                label: "right_hand".into(),
                present: true,
                centre_px: [15.0, 25.0],
                bbox_px: [10.0, 20.0, 20.0, 30.0],
                position_m: None,
            }],
            vec![TargetTruth {
                label: "face".into(),
                present: false,
                centre_px: [0.0, 0.0],
                bbox_px: [0.0; 4],
                position_m: None,
            }],
        ];
        assert_eq!(gt_text(&truth), "1,3,10.00,20.00,10.00,10.00,1,1,1\n");
        let e = Estimate {
            targets: vec![TargetEstimate {
                label: "face".into(),
                centre_px: [1.0, 1.0],
                position_m: None,
                bbox_px: [0.5, 0.5, 1.5, 2.0],
            }],
            confidence: 0.5,
            ..Estimate::default()
        };
        assert_eq!(
            tracker_text(&[Estimate::default(), e]),
            "2,1,0.50,0.50,1.00,1.50,0.5000,-1,-1,-1\n"
        );
        assert_eq!(
            interactions_text(&truth, 50.0),
            "a,b,first_frame,last_frame\n"
        );
    }
}
