//! The 3D-mouse coupling analysis (Rehg & Kanade 1993, section 6.1, figures 8-9): how well
//! the mouse pole's controlled degrees of freedom stay decoupled over the four phases of the
//! paper's 500-frame sequence (0-150 finger raised and lowered, 150-200 thumb button, 200-350
//! base translation, 350-500 everything together; [`MousePhases`] scales them to the sequence
//! length), for the estimated and the true states side by side:
//!
//! * the spread of the base position while only the height moves (phase 1),
//! * the change of the height at each thumb press (phase 2; the paper's largest coupling),
//! * the spread of the height while only the base moves (phase 3),
//! * and per phase the RMS errors of height and base and the button agreement.
//!
//! It compares estimates with truth, so it lives here, not in the digiteyes crate (which
//! keeps the mapping from a hand state to a [`MouseState`], `digiteyes::MouseMapping`).

use digiteyes::MouseState;
use nalgebra::Vector2;
use std::fmt::Write as _;

/// Why the analysis could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MouseAnalysisError {
    /// Estimated and true mouse sequences differ in length.
    #[error(
        "3D mouse analysis: {estimated} estimated frames but {truth} true frames; pass one state per frame for both"
    )]
    MouseLengths {
        /// Estimated frames.
        estimated: usize,
        /// True frames.
        truth: usize,
    },
    /// The phase boundaries of a 3D-mouse sequence are not increasing times inside it.
    #[error(
        "3D mouse phases: boundaries {boundaries_s:?} s must be three increasing times between 0 and the sequence length {length_s:.2} s (e.g. 2.6,4.6,6.6 for scenarios/mouse_hand_3d_mouse.toml)"
    )]
    MousePhases {
        /// The boundaries given (s).
        boundaries_s: Vec<f64>,
        /// The sequence length (s).
        length_s: f64,
    },
}

/// The four phases of the paper's sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Frames 0-150: the finger is raised and lowered (height only).
    FingerRaise,
    /// Frames 150-200: the thumb button is actuated.
    ThumbButton,
    /// Frames 200-350: the base translates (base only).
    BaseTranslation,
    /// Frames 350-500: everything together.
    Combined,
}

impl Phase {
    /// All phases in order.
    pub const ALL: [Phase; 4] = [
        Phase::FingerRaise,
        Phase::ThumbButton,
        Phase::BaseTranslation,
        Phase::Combined,
    ];

    /// Name for reports.
    pub fn name(self) -> &'static str {
        match self {
            Phase::FingerRaise => "finger raise/lower",
            Phase::ThumbButton => "thumb button",
            Phase::BaseTranslation => "base translation",
            Phase::Combined => "all together",
        }
    }
}

/// Frame boundaries of the four phases: phase k covers `bounds[k]..bounds[k + 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MousePhases {
    /// Five increasing frame indices.
    pub bounds: [usize; 5],
}

impl MousePhases {
    /// The paper's boundaries 0, 150, 200, 350, 500 scaled to `frames` frames.
    pub fn paper(frames: usize) -> Self {
        let scale = |f: usize| (f * frames + 250) / 500;
        Self {
            bounds: [0, scale(150), scale(200), scale(350), frames],
        }
    }

    /// The boundaries between the four phases at `boundaries_s` seconds, for a sequence of
    /// `frames` frames at `frame_rate_hz` (frame `f` is at `f / frame_rate_hz` s; a phase starts
    /// at the first frame at or after its boundary). The shipped scenario
    /// `mouse_hand_3d_mouse.toml` has its boundaries at 2.6, 4.6 and 6.6 s.
    pub fn from_boundaries_s(
        boundaries_s: &[f64],
        frame_rate_hz: f64,
        frames: usize,
    ) -> Result<Self, MouseAnalysisError> {
        let length_s = frames as f64 / frame_rate_hz;
        let invalid = || MouseAnalysisError::MousePhases {
            boundaries_s: boundaries_s.to_vec(),
            length_s,
        };
        let &[a, b, c] = boundaries_s else {
            return Err(invalid());
        };
        let increasing = 0.0 < a && a < b && b < c && c < length_s;
        if !(increasing && frame_rate_hz > 0.0) {
            return Err(invalid());
        }
        let frame = |t_s: f64| ((t_s * frame_rate_hz - 1e-9).ceil() as usize).min(frames);
        Ok(Self {
            bounds: [0, frame(a), frame(b), frame(c), frames],
        })
    }

    /// Frames of `phase`.
    pub fn frames(&self, phase: Phase) -> std::ops::Range<usize> {
        let k = phase as usize;
        self.bounds[k]..self.bounds[k + 1]
    }
}

/// Spread of a quantity over a phase.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Spread {
    /// Root-mean-square deviation from the phase mean (m).
    pub rms_m: f64,
    /// Largest deviation from the phase mean (m).
    pub peak_m: f64,
}

/// One series (estimated or true) over one phase.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SeriesReport {
    /// Spread of the height.
    pub height: Spread,
    /// Spread of the base position (distances in the table plane).
    pub base: Spread,
    /// Thumb press onsets (released to pressed) in the phase.
    pub thumb_presses: usize,
    /// Fourth-finger press onsets in the phase.
    pub fourth_presses: usize,
}

/// Both series and their errors over one phase.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseReport {
    /// The phase.
    pub phase: Phase,
    /// Its frames.
    pub frames: std::ops::Range<usize>,
    /// The estimated series.
    pub estimated: SeriesReport,
    /// The true series.
    pub truth: SeriesReport,
    /// RMS height error (m).
    pub height_rmse_m: f64,
    /// RMS base position error (m).
    pub base_rmse_m: f64,
    /// Share of frames where both buttons agree with the truth.
    pub button_agreement: f64,
}

/// The height change at one true thumb press.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PressReport {
    /// First pressed frame.
    pub onset: usize,
    /// Mean estimated height while pressed minus before the press (m).
    pub estimated_change_m: f64,
    /// The same for the true height (m).
    pub true_change_m: f64,
}

/// The coupling analysis of a 3D-mouse sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct MouseReport {
    /// The phase boundaries used.
    pub phases: MousePhases,
    /// Per phase.
    pub per_phase: Vec<PhaseReport>,
    /// Per true thumb press in the thumb-button phase.
    pub presses: Vec<PressReport>,
}

/// Frames before a press onset that form the "before" height.
const PRESS_BASELINE_FRAMES: usize = 10;

impl MouseReport {
    /// The report of `phase`.
    pub fn phase(&self, phase: Phase) -> &PhaseReport {
        &self.per_phase[phase as usize]
    }

    /// Estimated base spread while only the height moves (phase 1, m RMS).
    pub fn base_coupling_m(&self) -> f64 {
        self.phase(Phase::FingerRaise).estimated.base.rms_m
    }

    /// Estimated height spread while only the base moves (phase 3, m RMS).
    pub fn height_coupling_m(&self) -> f64 {
        self.phase(Phase::BaseTranslation).estimated.height.rms_m
    }

    /// Largest estimated height change at a thumb press, in magnitude (m); `None` without
    /// presses.
    pub fn press_coupling_m(&self) -> Option<f64> {
        self.presses
            .iter()
            .map(|p| p.estimated_change_m.abs())
            .reduce(f64::max)
    }

    /// A Markdown summary (millimetres).
    pub fn to_markdown(&self) -> String {
        let mm = |m: f64| format!("{:.2}", m * 1e3);
        let mut s = String::from(
            "| phase | frames | base spread est / true (mm RMS) | height spread est / true (mm RMS) | height RMSE (mm) | base RMSE (mm) | buttons agree |\n|---|---|---|---|---|---|---|\n",
        );
        for p in &self.per_phase {
            let _ = writeln!(
                s,
                "| {} | {}-{} | {} / {} | {} / {} | {} | {} | {:.0} % |",
                p.phase.name(),
                p.frames.start,
                p.frames.end,
                mm(p.estimated.base.rms_m),
                mm(p.truth.base.rms_m),
                mm(p.estimated.height.rms_m),
                mm(p.truth.height.rms_m),
                mm(p.height_rmse_m),
                mm(p.base_rmse_m),
                100.0 * p.button_agreement
            );
        }
        for press in &self.presses {
            let _ = writeln!(
                s,
                "\nThumb press at frame {}: height change {} mm estimated, {} mm true.",
                press.onset,
                mm(press.estimated_change_m),
                mm(press.true_change_m)
            );
        }
        s
    }
}

/// Analyses per-frame estimated and true mouse states (same length) over `phases`.
pub fn analyse(
    estimated: &[MouseState],
    truth: &[MouseState],
    phases: &MousePhases,
) -> Result<MouseReport, MouseAnalysisError> {
    if estimated.len() != truth.len() {
        return Err(MouseAnalysisError::MouseLengths {
            estimated: estimated.len(),
            truth: truth.len(),
        });
    }
    let n = estimated.len();
    let clip = |r: std::ops::Range<usize>| r.start.min(n)..r.end.min(n);
    let per_phase = Phase::ALL
        .iter()
        .map(|&phase| {
            let frames = clip(phases.frames(phase));
            let (est, tru) = (&estimated[frames.clone()], &truth[frames.clone()]);
            PhaseReport {
                phase,
                estimated: series(est, estimated, frames.start),
                truth: series(tru, truth, frames.start),
                height_rmse_m: rms(est.iter().zip(tru).map(|(e, t)| e.height_m - t.height_m)),
                base_rmse_m: rms(est
                    .iter()
                    .zip(tru)
                    .map(|(e, t)| (Vector2::from(e.base_m) - Vector2::from(t.base_m)).norm())),
                button_agreement: if est.is_empty() {
                    0.0
                } else {
                    est.iter()
                        .zip(tru)
                        .filter(|(e, t)| {
                            e.thumb_pressed == t.thumb_pressed
                                && e.fourth_pressed == t.fourth_pressed
                        })
                        .count() as f64
                        / est.len() as f64
                },
                frames,
            }
        })
        .collect();
    let thumb_frames = clip(phases.frames(Phase::ThumbButton));
    let presses = onsets(truth, thumb_frames.clone(), |m| m.thumb_pressed)
        .filter(|&onset| onset > 0)
        .map(|onset| {
            let before = onset.saturating_sub(PRESS_BASELINE_FRAMES)..onset;
            let released = (onset..thumb_frames.end).find(|&f| !truth[f].thumb_pressed);
            let during = onset..released.unwrap_or(thumb_frames.end);
            let change = |s: &[MouseState]| {
                mean(s[during.clone()].iter().map(|m| m.height_m))
                    - mean(s[before.clone()].iter().map(|m| m.height_m))
            };
            PressReport {
                onset,
                estimated_change_m: change(estimated),
                true_change_m: change(truth),
            }
        })
        .collect();
    Ok(MouseReport {
        phases: *phases,
        per_phase,
        presses,
    })
}

fn series(phase: &[MouseState], all: &[MouseState], start: usize) -> SeriesReport {
    let range = start..start + phase.len();
    SeriesReport {
        height: spread(phase.iter().map(|m| Vector2::new(m.height_m, 0.0))),
        base: spread(phase.iter().map(|m| Vector2::from(m.base_m))),
        thumb_presses: onsets(all, range.clone(), |m| m.thumb_pressed).count(),
        fourth_presses: onsets(all, range, |m| m.fourth_pressed).count(),
    }
}

/// Frames in `range` where `pressed` turns true (a press already held at the range start
/// counts only if it began at that frame).
fn onsets<'a>(
    all: &'a [MouseState],
    range: std::ops::Range<usize>,
    pressed: impl Fn(&MouseState) -> bool + 'a,
) -> impl Iterator<Item = usize> + 'a {
    range.filter(move |&f| pressed(&all[f]) && (f == 0 || !pressed(&all[f - 1])))
}

fn spread(values: impl Iterator<Item = Vector2<f64>> + Clone) -> Spread {
    let n = values.clone().count();
    if n == 0 {
        return Spread::default();
    }
    let mean = values.clone().fold(Vector2::zeros(), |a, v| a + v) / n as f64;
    let distances = values.map(|v| (v - mean).norm());
    Spread {
        rms_m: rms(distances.clone()),
        peak_m: distances.fold(0.0, f64::max),
    }
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { sum / n as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_scale_and_coupling_is_measured() {
        let phases = MousePhases::paper(100);
        assert_eq!(phases.bounds, [0, 30, 40, 70, 100]);
        assert_eq!(MousePhases::paper(500).bounds, [0, 150, 200, 350, 500]);
        let scenario = MousePhases::from_boundaries_s(&[2.6, 4.6, 6.6], 30.0, 270);
        assert_eq!(scenario.expect("phases").bounds, [0, 78, 138, 198, 270]);
        for bad in [
            &[2.6, 2.0, 6.6][..],
            &[2.6, 4.6],
            &[2.6, 4.6, 9.5],
            &[0.0, 1.0, 2.0],
        ] {
            assert!(
                MousePhases::from_boundaries_s(bad, 30.0, 270).is_err(),
                "{bad:?}"
            );
        }
        let still = MouseState {
            base_m: [0.0, 0.0],
            height_m: 0.02,
            thumb_rad: 0.0,
            fourth_rad: 0.0,
            thumb_pressed: false,
            fourth_pressed: false,
        };
        let truth: Vec<MouseState> = (0..100)
            .map(|f| MouseState {
                thumb_pressed: (32..36).contains(&f),
                ..still
            })
            .collect();
        // The estimate drops 3 mm while the thumb is pressed and wobbles the base in phase 1.
        let estimated: Vec<MouseState> = truth
            .iter()
            .enumerate()
            .map(|(f, t)| MouseState {
                height_m: if t.thumb_pressed { 0.017 } else { 0.02 },
                base_m: if f < 30 && f % 2 == 0 {
                    [0.001, 0.0]
                } else {
                    [0.0, 0.0]
                },
                ..*t
            })
            .collect();
        let report = analyse(&estimated, &truth, &phases).expect("report");
        assert_eq!(report.presses.len(), 1);
        assert_eq!(report.presses[0].onset, 32);
        assert!((report.presses[0].estimated_change_m + 0.003).abs() < 1e-12);
        assert!(report.presses[0].true_change_m.abs() < 1e-12);
        assert!((report.press_coupling_m().expect("press") - 0.003).abs() < 1e-12);
        assert!((report.base_coupling_m() - 0.0005).abs() < 1e-12);
        assert!(report.height_coupling_m().abs() < 1e-12);
        assert_eq!(report.phase(Phase::ThumbButton).truth.thumb_presses, 1);
        assert!(report.to_markdown().contains("thumb button"));
        assert!(analyse(&estimated[..5], &truth, &phases).is_err());
    }
}
