//! The 3D-mouse application (section 6.1): the reduced hand on a table drives a "mouse pole".
//!
//! [`MouseMapping`] turns a `mouse_hand` state into a [`MouseState`]: the pole's base is the
//! palm position on the table (the planar base's x and y), its height is the first finger's tip
//! above the table (the table-plane z of keypoint `index_tip` minus the tip's radius: the lowest
//! point of the tip; with the table at world z = 0 this is the world z), and the thumb and
//! fourth finger abductions are buttons, pressed beyond a threshold from their rest angle. The
//! paper's "simple scaling and coordinate change" is the identity here (metres in, metres out).
//!
//! [`analyse`] measures how well the controlled degrees of freedom stay decoupled over the
//! four phases of the paper's 500-frame sequence (figures 8-9: 0-150 finger raised and lowered,
//! 150-200 thumb button, 200-350 base translation, 350-500 everything together; [`MousePhases`]
//! scales them to the sequence length), for the estimated and the true states side by side:
//!
//! * the spread of the base position while only the height moves (phase 1),
//! * the change of the height at each thumb press (phase 2; the paper's largest coupling),
//! * the spread of the height while only the base moves (phase 3),
//! * and per phase the RMS errors of height and base and the button agreement.

use crate::error::DigitEyesError;
use kinematics::{LinkId, Model, Pose, ShapeKind, StateError};
use nalgebra::{Point3, Vector2};
use std::fmt::Write as _;

/// Names and thresholds of the mapping.
#[derive(Clone, Debug, PartialEq)]
pub struct MouseConfig {
    /// The keypoint at the first finger's tip centre.
    pub tip_keypoint: String,
    /// The thumb's abduction joint (a button).
    pub thumb_joint: String,
    /// The fourth finger's abduction joint (a button).
    pub fourth_joint: String,
    /// Thumb angle at rest (rad).
    pub thumb_rest_rad: f64,
    /// Fourth-finger angle at rest (rad).
    pub fourth_rest_rad: f64,
    /// A button is pressed when its angle is more than this from rest (rad).
    pub button_threshold_rad: f64,
}

impl Default for MouseConfig {
    /// `mouse_hand.dh.toml`'s names, rest at 0 and a 15 degree threshold (our choice: the
    /// paper gives no value).
    fn default() -> Self {
        Self {
            tip_keypoint: "index_tip".into(),
            thumb_joint: "thumb_abd".into(),
            fourth_joint: "little_abd".into(),
            thumb_rest_rad: 0.0,
            fourth_rest_rad: 0.0,
            button_threshold_rad: 15f64.to_radians(),
        }
    }
}

/// The 3-D cursor the hand controls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MouseState {
    /// Pole base on the table (table-plane x, y; m).
    pub base_m: [f64; 2],
    /// Pole height: the tip's lowest point above the table (m).
    pub height_m: f64,
    /// Thumb abduction (rad).
    pub thumb_rad: f64,
    /// Fourth-finger abduction (rad).
    pub fourth_rad: f64,
    /// Thumb button.
    pub thumb_pressed: bool,
    /// Fourth-finger button.
    pub fourth_pressed: bool,
}

/// The mapping from a mouse-hand state to a [`MouseState`], resolved against a model.
#[derive(Clone, Debug, PartialEq)]
pub struct MouseMapping {
    config: MouseConfig,
    tip_link: LinkId,
    tip_in_link: Point3<f64>,
    tip_radius_m: f64,
    thumb: usize,
    fourth: usize,
    table_from_world: Pose,
}

impl MouseMapping {
    /// Resolves `config`'s names in `model` (a planar-base hand such as `mouse_hand`).
    pub fn new(model: &Model, config: MouseConfig) -> Result<Self, DigitEyesError> {
        let missing = |kind, name: &str, fix: &str| DigitEyesError::MouseModel {
            model: model.name().to_string(),
            kind,
            name: name.to_string(),
            fix: fix.to_string(),
        };
        let keypoint = model
            .keypoints()
            .iter()
            .find(|k| k.name == config.tip_keypoint)
            .ok_or_else(|| {
                missing(
                    "keypoint",
                    &config.tip_keypoint,
                    "name the first finger's tip keypoint in MouseConfig::tip_keypoint",
                )
            })?;
        let tip_radius_m =
            tip_radius(model, keypoint.link, &keypoint.point_in_link).ok_or_else(|| {
                missing(
                    "tip shape at keypoint",
                    &config.tip_keypoint,
                    "give the tip link a hemisphere (or capped cylinder) centred on the keypoint",
                )
            })?;
        let param = |name: &str| {
            model
                .layout()
                .index_of(name)
                .ok_or_else(|| missing("joint", name, "name the button joints in MouseConfig"))
        };
        Ok(Self {
            tip_link: keypoint.link,
            tip_in_link: keypoint.point_in_link,
            tip_radius_m,
            thumb: param(&config.thumb_joint)?,
            fourth: param(&config.fourth_joint)?,
            table_from_world: model.world_from_base().inverse(),
            config,
        })
    }

    /// The tip radius used for the height (m).
    pub fn tip_radius_m(&self) -> f64 {
        self.tip_radius_m
    }

    /// The mouse state at raw state `q` of `model` (the model this mapping was built for).
    pub fn map(&self, model: &Model, q: &[f64]) -> Result<MouseState, StateError> {
        let poses = model.forward(q)?;
        let tip = self.table_from_world * poses.point_in_world(self.tip_link, &self.tip_in_link);
        let (thumb, fourth) = (q[self.thumb], q[self.fourth]);
        let threshold = self.config.button_threshold_rad;
        Ok(MouseState {
            base_m: [q[0], q[1]],
            height_m: tip.z - self.tip_radius_m,
            thumb_rad: thumb,
            fourth_rad: fourth,
            thumb_pressed: (thumb - self.config.thumb_rest_rad).abs() > threshold,
            fourth_pressed: (fourth - self.config.fourth_rest_rad).abs() > threshold,
        })
    }
}

/// Radius of the round tip shape on `link` whose centre is nearest to `point` (within 1 mm).
fn tip_radius(model: &Model, link: LinkId, point: &Point3<f64>) -> Option<f64> {
    model
        .link(link)
        .visuals
        .iter()
        .filter_map(|s| {
            let (radius, centre_z) = match s.kind {
                ShapeKind::Hemisphere { radius } | ShapeKind::Sphere { radius } => (radius, 0.0),
                ShapeKind::CappedCylinder { radius, length } => (radius, length / 2.0),
                _ => return None,
            };
            let centre = s.link_from_shape * Point3::new(0.0, 0.0, centre_z);
            Some(((centre - point).norm(), radius))
        })
        .filter(|(d, _)| *d < 1e-3)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, r)| r)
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
    ) -> Result<Self, DigitEyesError> {
        let length_s = frames as f64 / frame_rate_hz;
        let invalid = || DigitEyesError::MousePhases {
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
) -> Result<MouseReport, DigitEyesError> {
    if estimated.len() != truth.len() {
        return Err(DigitEyesError::MouseLengths {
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

    fn model() -> Model {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../robots/mouse_hand.dh.toml");
        kinematics::load_model(path).expect("mouse_hand")
    }

    #[test]
    fn flat_hand_tip_rests_on_the_table_and_lifting_raises_it() {
        let m = model();
        let mapping = MouseMapping::new(&m, MouseConfig::default()).expect("mapping");
        assert!((mapping.tip_radius_m() - 0.009).abs() < 1e-12);
        let mut q = m.layout().neutral();
        q[0] = 0.1;
        q[1] = -0.05;
        let flat = mapping.map(&m, &q).expect("state");
        assert_eq!(flat.base_m, [0.1, -0.05]);
        // The MCP axis is 10 mm above the table and the finger lies flat: the tip's lowest
        // point is 10 - 9 = 1 mm above the table.
        assert!((flat.height_m - 0.001).abs() < 1e-9, "{}", flat.height_m);
        assert!(!flat.thumb_pressed && !flat.fourth_pressed);
        let mcp = m.layout().index_of("index_mcp").expect("mcp");
        q[mcp] = 30f64.to_radians();
        let lifted = mapping.map(&m, &q).expect("state");
        let reach = 0.045 + 0.025 + 0.024;
        assert!(
            (lifted.height_m - (0.001 + reach * 0.5)).abs() < 1e-9,
            "{}",
            lifted.height_m
        );
        let thumb = m.layout().index_of("thumb_abd").expect("thumb");
        q[thumb] = 20f64.to_radians();
        assert!(mapping.map(&m, &q).expect("state").thumb_pressed);
    }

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
