//! The gesture lexicon and its synthetic performers.
//!
//! Eight gestures ([G] Fig. 6: down, up, right, left, counter-clockwise circle, clockwise
//! circle, S, Z) and the two-gesture extension ([G] Fig. 7: circles in the horizontal plane),
//! generated as **bimanual 3-D hand-centroid trajectories** of seated users: both hands rest on
//! the armrests, the right hand lifts to the gesture space, draws the shape and returns to its
//! armrest; the left hand stays on its armrest (the notes' choice [C]: "right moves, left
//! rests"), with tremor and a small sympathetic echo of the right hand's motion.
//!
//! Every subject has a [`SubjectProfile`] (speed, amplitude, timing of each sub-trajectory,
//! tremor, plane tilt and aspect, how far circles close); every repetition perturbs it again.
//! Two subjects of the default set have reduced range, slower strokes and stronger tremor
//! (the papers' two users with cervical spinal-cord injuries). All randomness comes from
//! `seeded` streams named by subject, gesture and repetition, so a sample is the same bytes
//! whichever thread makes it and whatever else is generated.
//!
//! Frame: the **user frame**, metres, x to the user's right, y up, z forward (towards the
//! camera). A tracker's camera-frame centroids are mapped into it before recognition. This room
//! knows nothing of scenes, cameras or trackers.

use crate::error::{GestureError, Result, check_count, check_range};
use seeded::Stream;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// One gesture of the (extended) lexicon.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Gesture {
    /// (a) downward stroke.
    Down,
    /// (b) upward stroke.
    Up,
    /// (c) rightward stroke (to the user's right).
    Right,
    /// (d) leftward stroke.
    Left,
    /// (e) counter-clockwise circle in the frontal plane, as the user sees it.
    CounterClockwise,
    /// (f) clockwise circle in the frontal plane.
    Clockwise,
    /// (g) S.
    S,
    /// (h) Z.
    Z,
    /// Extension (a): clockwise circle in the horizontal plane, seen from above.
    HorizontalClockwise,
    /// Extension (b): counter-clockwise circle in the horizontal plane, seen from above.
    HorizontalCounterClockwise,
}

/// The papers' eight-gesture lexicon, in [G]'s order (Fig. 6).
pub const LEXICON: [Gesture; 8] = [
    Gesture::Down,
    Gesture::Up,
    Gesture::Right,
    Gesture::Left,
    Gesture::CounterClockwise,
    Gesture::Clockwise,
    Gesture::S,
    Gesture::Z,
];

/// The lexicon with [G]'s two-gesture extension (Fig. 7), as used for one-shot learning.
pub const EXTENDED_LEXICON: [Gesture; 10] = [
    Gesture::Down,
    Gesture::Up,
    Gesture::Right,
    Gesture::Left,
    Gesture::CounterClockwise,
    Gesture::Clockwise,
    Gesture::S,
    Gesture::Z,
    Gesture::HorizontalClockwise,
    Gesture::HorizontalCounterClockwise,
];

impl Gesture {
    /// Stable id used in JSON and on the command line.
    pub fn id(self) -> &'static str {
        match self {
            Gesture::Down => "down",
            Gesture::Up => "up",
            Gesture::Right => "right",
            Gesture::Left => "left",
            Gesture::CounterClockwise => "ccw",
            Gesture::Clockwise => "cw",
            Gesture::S => "s",
            Gesture::Z => "z",
            Gesture::HorizontalClockwise => "h_cw",
            Gesture::HorizontalCounterClockwise => "h_ccw",
        }
    }

    /// The gesture with id `id`.
    pub fn from_id(id: &str) -> Result<Self> {
        EXTENDED_LEXICON
            .iter()
            .copied()
            .find(|g| g.id() == id)
            .ok_or_else(|| GestureError::Unknown {
                kind: "gesture",
                name: id.to_owned(),
                known: EXTENDED_LEXICON.map(Gesture::id).join(", "),
            })
    }

    /// The shape as strokes in shape coordinates (unit size; a is the plane's first axis,
    /// b its second), each with its nominal duration in seconds.
    fn strokes(self) -> Vec<Stroke> {
        let line = |from: [f64; 2], to: [f64; 2], duration_s: f64| Stroke {
            curve: Curve::Line { from, to },
            duration_s,
        };
        let arc =
            |centre: [f64; 2], radius: f64, from_rad: f64, sweep_rad: f64, duration_s| Stroke {
                curve: Curve::Arc {
                    centre,
                    radius,
                    from_rad,
                    sweep_rad,
                },
                duration_s,
            };
        match self {
            Gesture::Down => vec![line([0.0, 0.5], [0.0, -0.5], 0.6)],
            Gesture::Up => vec![line([0.0, -0.5], [0.0, 0.5], 0.6)],
            Gesture::Right => vec![line([-0.5, 0.0], [0.5, 0.0], 0.6)],
            Gesture::Left => vec![line([0.5, 0.0], [-0.5, 0.0], 0.6)],
            // Circles start at the top; counter-clockwise first moves to the user's left.
            Gesture::CounterClockwise | Gesture::HorizontalCounterClockwise => {
                vec![arc([0.0, 0.0], 0.5, FRAC_PI_2, TAU, 1.3)]
            }
            Gesture::Clockwise | Gesture::HorizontalClockwise => {
                vec![arc([0.0, 0.0], 0.5, FRAC_PI_2, -TAU, 1.3)]
            }
            // S: the upper bowl counter-clockwise from its upper right, then the lower bowl
            // clockwise; its start shares the counter-clockwise circle's sub-trajectory, the
            // confusion [G] reports.
            Gesture::S => vec![
                arc([0.0, 0.25], 0.25, PI / 6.0, 4.0 * PI / 3.0, 0.7),
                arc([0.0, -0.25], 0.25, FRAC_PI_2, -(4.0 * PI / 3.0), 0.7),
            ],
            Gesture::Z => vec![
                line([-0.5, 0.5], [0.5, 0.5], 0.45),
                line([0.5, 0.5], [-0.5, -0.5], 0.55),
                line([-0.5, -0.5], [0.5, -0.5], 0.45),
            ],
        }
    }

    /// True for the gestures drawn in the horizontal plane.
    fn horizontal(self) -> bool {
        matches!(
            self,
            Gesture::HorizontalClockwise | Gesture::HorizontalCounterClockwise
        )
    }
}

/// A planar curve of a stroke, in shape coordinates.
#[derive(Clone, Copy, Debug)]
enum Curve {
    Line {
        from: [f64; 2],
        to: [f64; 2],
    },
    Arc {
        centre: [f64; 2],
        radius: f64,
        from_rad: f64,
        sweep_rad: f64,
    },
}

impl Curve {
    /// The point at progress `u` in [0, 1]; `closure` scales an arc's sweep (how far the
    /// performer closes it).
    fn at(self, u: f64, closure: f64) -> [f64; 2] {
        match self {
            Curve::Line { from, to } => [
                from[0] + u * (to[0] - from[0]),
                from[1] + u * (to[1] - from[1]),
            ],
            Curve::Arc {
                centre,
                radius,
                from_rad,
                sweep_rad,
            } => {
                let angle = from_rad + u * sweep_rad * closure;
                [
                    centre[0] + radius * angle.cos(),
                    centre[1] + radius * angle.sin(),
                ]
            }
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Stroke {
    curve: Curve,
    duration_s: f64,
}

/// Minimum-jerk progress profile (Flash & Hogan): 0 at 0, 1 at 1, zero velocity and
/// acceleration at both ends.
fn minimum_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)
}

/// Both hands' centroids over time, in the user frame (metres), sampled at `rate_hz`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Frames per second.
    pub rate_hz: f64,
    /// Right-hand centroid per frame.
    pub right_m: Vec<[f64; 3]>,
    /// Left-hand centroid per frame.
    pub left_m: Vec<[f64; 3]>,
}

impl Trajectory {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.right_m.len()
    }

    /// True when there is no frame.
    pub fn is_empty(&self) -> bool {
        self.right_m.is_empty()
    }

    /// Checks the two hands have the same length, the rate is positive and every value is
    /// finite.
    pub fn validate(&self) -> Result<()> {
        check_range(
            "trajectory rate_hz",
            self.rate_hz,
            1.0,
            1e4,
            "1 to 10000 Hz",
        )?;
        if self.right_m.len() != self.left_m.len() {
            return Err(GestureError::OutOfRange {
                what: "left-hand frame count",
                value: self.left_m.len().to_string(),
                expected: "the right hand's frame count",
            });
        }
        let bad =
            |frames: &[[f64; 3]]| frames.iter().position(|p| p.iter().any(|v| !v.is_finite()));
        if let Some(frame) = bad(&self.right_m).or(bad(&self.left_m)) {
            return Err(GestureError::NonFinite {
                what: "trajectory",
                frame,
            });
        }
        Ok(())
    }

    /// Frames `start..end` as a new trajectory.
    pub fn slice(&self, start: usize, end: usize) -> Trajectory {
        let end = end.min(self.len());
        let start = start.min(end);
        Trajectory {
            rate_hz: self.rate_hz,
            right_m: self.right_m[start..end].to_vec(),
            left_m: self.left_m[start..end].to_vec(),
        }
    }

    /// Appends `other` (same rate assumed) to this trajectory.
    pub fn extend(&mut self, other: &Trajectory) {
        self.right_m.extend_from_slice(&other.right_m);
        self.left_m.extend_from_slice(&other.left_m);
    }
}

/// One recorded performance: a gesture by a subject, with rest before and after.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// What was performed.
    pub gesture: Gesture,
    /// Subject index.
    pub subject: usize,
    /// Repetition index.
    pub repetition: usize,
    /// Rest, gesture, rest.
    pub trajectory: Trajectory,
    /// Frames `start..end` where the right hand moves (ground truth for spotting).
    pub motion_frames: (usize, usize),
}

/// How one subject performs: drawn once per subject from its named stream.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubjectProfile {
    /// Subject index.
    pub subject: usize,
    /// Reduced range, slower strokes and stronger tremor (upper-extremity impairment).
    pub impaired: bool,
    /// Multiplies every stroke's speed.
    pub speed: f64,
    /// Size of the shapes (m).
    pub amplitude_m: f64,
    /// Height / width of the shapes.
    pub aspect: f64,
    /// In-plane rotation of the shapes (rad).
    pub roll_rad: f64,
    /// Tilt of the gesture plane about the horizontal axis (rad).
    pub tilt_rad: f64,
    /// How far arcs are swept (1 = fully closed circles).
    pub closure: f64,
    /// Duration factor of the lift, of up to three shape strokes and of the return.
    pub timing: [f64; 5],
    /// Tremor amplitude per axis (m).
    pub tremor_m: f64,
    /// Tremor frequency (Hz).
    pub tremor_hz: f64,
    /// Fraction of the right hand's motion the left hand echoes.
    pub sympathy: f64,
    /// Where the shapes are centred relative to the right armrest (m).
    pub lift_m: [f64; 3],
}

/// What the synthetic data set holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LexiconConfig {
    /// Number of subjects (>= 1).
    pub subjects: usize,
    /// Repetitions of each gesture per subject (>= 1).
    pub repetitions: usize,
    /// Subjects with reduced range and tremor (the last ones of the set).
    pub impaired_subjects: usize,
    /// Which gestures.
    pub gestures: Vec<Gesture>,
    /// Frames per second (Kinect: 30).
    pub rate_hz: f64,
    /// Root seed of every stream.
    pub seed: u64,
}

impl Default for LexiconConfig {
    fn default() -> Self {
        Self {
            subjects: 10,
            repetitions: 10,
            impaired_subjects: 2,
            gestures: EXTENDED_LEXICON.to_vec(),
            rate_hz: 30.0,
            seed: 1,
        }
    }
}

/// Largest data set accepted (subjects x repetitions x gestures), against absurd sizes.
pub const MAX_SAMPLES: usize = 200_000;

impl LexiconConfig {
    /// Checks the sizes are sensible.
    pub fn validate(&self) -> Result<()> {
        check_count("subjects", self.subjects, 1, 1000, "1 to 1000")?;
        check_count("repetitions", self.repetitions, 1, 1000, "1 to 1000")?;
        check_count(
            "impaired_subjects",
            self.impaired_subjects,
            0,
            self.subjects,
            "at most the number of subjects",
        )?;
        if self.gestures.is_empty() {
            return Err(GestureError::Empty {
                what: "gesture list",
                needed: "name at least one gesture",
            });
        }
        check_range("rate_hz", self.rate_hz, 10.0, 1000.0, "10 to 1000 Hz")?;
        let total = self.subjects * self.repetitions * self.gestures.len();
        check_count("samples", total, 1, MAX_SAMPLES, "at most 200000 samples")
    }

    /// The profile of subject `subject`.
    pub fn profile(&self, subject: usize) -> SubjectProfile {
        let impaired = subject >= self.subjects - self.impaired_subjects;
        let mut s = Stream::new(self.seed, &format!("gestures/subject/{subject}"));
        let mut timing = [0.0; 5];
        for t in &mut timing {
            *t = (0.18 * s.normal()).exp();
        }
        let (speed, amplitude_m, tremor_m) = if impaired {
            (
                s.uniform_in(0.55, 0.75),
                s.uniform_in(0.09, 0.13),
                s.uniform_in(0.0010, 0.0018),
            )
        } else {
            (
                s.uniform_in(0.8, 1.3),
                s.uniform_in(0.2, 0.32),
                s.uniform_in(0.0003, 0.0008),
            )
        };
        SubjectProfile {
            subject,
            impaired,
            speed,
            amplitude_m,
            aspect: s.uniform_in(0.8, 1.2),
            roll_rad: s.gaussian(0.0, 0.1),
            tilt_rad: s.gaussian(0.0, 0.15),
            closure: if impaired {
                s.uniform_in(0.8, 0.95)
            } else {
                s.uniform_in(0.92, 1.03)
            },
            timing,
            tremor_m,
            tremor_hz: s.uniform_in(4.0, 7.0),
            sympathy: s.uniform_in(0.0, 0.12),
            lift_m: [
                s.uniform_in(-0.03, 0.05),
                s.uniform_in(0.18, 0.28) * if impaired { 0.6 } else { 1.0 },
                s.uniform_in(0.05, 0.15),
            ],
        }
    }
}

/// Right and left armrest positions in the user frame (m).
pub const REST_RIGHT_M: [f64; 3] = [0.25, -0.25, 0.25];
/// Left armrest.
pub const REST_LEFT_M: [f64; 3] = [-0.25, -0.25, 0.25];

/// One repetition's perturbation of its subject's profile.
struct Performance {
    profile: SubjectProfile,
    rest_before: usize,
    rest_after: usize,
    tremor_phase: [f64; 6],
}

fn perform(profile: &SubjectProfile, s: &mut Stream) -> Performance {
    let mut p = profile.clone();
    let spread = if p.impaired { 1.5 } else { 1.0 };
    p.speed *= (0.08 * spread * s.normal()).exp();
    p.amplitude_m *= (0.08 * spread * s.normal()).exp();
    p.aspect *= (0.05 * spread * s.normal()).exp();
    p.roll_rad += 0.04 * spread * s.normal();
    p.closure = (p.closure + 0.03 * spread * s.normal()).clamp(0.7, 1.1);
    for t in &mut p.timing {
        *t *= (0.1 * spread * s.normal()).exp();
    }
    for l in &mut p.lift_m {
        *l += 0.01 * s.normal();
    }
    let rest_before = 12 + s.index(13);
    let rest_after = 12 + s.index(13);
    let mut tremor_phase = [0.0; 6];
    for phase in &mut tremor_phase {
        *phase = s.uniform_in(0.0, TAU);
    }
    Performance {
        profile: p,
        rest_before,
        rest_after,
        tremor_phase,
    }
}

/// Maps shape coordinates to a 3-D offset from the gesture centre.
fn shape_to_user(gesture: Gesture, p: &SubjectProfile, ab: [f64; 2]) -> [f64; 3] {
    let (sr, cr) = p.roll_rad.sin_cos();
    let a = p.amplitude_m * (cr * ab[0] - sr * ab[1]);
    let b = p.amplitude_m * p.aspect * (sr * ab[0] + cr * ab[1]);
    let (st, ct) = p.tilt_rad.sin_cos();
    if gesture.horizontal() {
        // b forward, tilted up a little.
        [a, st * b, ct * b]
    } else {
        // b up, tilted forward a little.
        [a, ct * b, st * b]
    }
}

/// A piece of the right hand's path: from the previous point along a curve, or a straight
/// 3-D segment (lift and return).
enum Piece {
    Shape(Stroke),
    Segment([f64; 3], [f64; 3]),
}

/// The right hand's noise-free path as (piece, duration) list.
fn right_hand_pieces(gesture: Gesture, p: &SubjectProfile) -> Vec<(Piece, f64)> {
    let strokes = gesture.strokes();
    let centre = add(REST_RIGHT_M, p.lift_m);
    let point = |stroke: &Stroke, u: f64| {
        add(
            centre,
            shape_to_user(gesture, p, stroke.curve.at(u, p.closure)),
        )
    };
    let start = point(&strokes[0], 0.0);
    let end = point(&strokes[strokes.len() - 1], 1.0);
    let mut pieces = vec![(Piece::Segment(REST_RIGHT_M, start), 0.55 * p.timing[0])];
    for (k, stroke) in strokes.iter().enumerate() {
        pieces.push((Piece::Shape(*stroke), stroke.duration_s * p.timing[1 + k]));
    }
    pieces.push((Piece::Segment(end, REST_RIGHT_M), 0.55 * p.timing[4]));
    for piece in &mut pieces {
        piece.1 /= p.speed;
    }
    pieces
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// Generates one sample (deterministic in the config's seed, subject, gesture, repetition).
pub fn generate_sample(
    config: &LexiconConfig,
    gesture: Gesture,
    subject: usize,
    repetition: usize,
) -> Result<Sample> {
    config.validate()?;
    check_count(
        "subject",
        subject,
        0,
        config.subjects - 1,
        "an index below the number of subjects",
    )?;
    let profile = config.profile(subject);
    let mut s = Stream::new(
        config.seed,
        &format!("gestures/sample/{subject}/{}/{repetition}", gesture.id()),
    );
    let perf = perform(&profile, &mut s);
    let p = &perf.profile;
    let centre = add(REST_RIGHT_M, p.lift_m);
    let dt = 1.0 / config.rate_hz;
    let mut right = vec![REST_RIGHT_M; perf.rest_before];
    for (piece, duration_s) in right_hand_pieces(gesture, p) {
        let frames = ((duration_s * config.rate_hz).round() as usize).max(2);
        for f in 1..=frames {
            let u = minimum_jerk(f as f64 / frames as f64);
            right.push(match &piece {
                Piece::Shape(stroke) => add(
                    centre,
                    shape_to_user(gesture, p, stroke.curve.at(u, p.closure)),
                ),
                Piece::Segment(a, b) => [0, 1, 2].map(|i| a[i] + u * (b[i] - a[i])),
            });
        }
    }
    let motion_frames = (perf.rest_before, right.len());
    right.extend(std::iter::repeat_n(REST_RIGHT_M, perf.rest_after));
    let left: Vec<[f64; 3]> = right
        .iter()
        .map(|r| {
            // Mirror the right hand's displacement in x, scaled by the sympathy factor.
            let d = [
                -(r[0] - REST_RIGHT_M[0]),
                r[1] - REST_RIGHT_M[1],
                r[2] - REST_RIGHT_M[2],
            ];
            [0, 1, 2].map(|i| REST_LEFT_M[i] + p.sympathy * d[i])
        })
        .collect();
    let mut trajectory = Trajectory {
        rate_hz: config.rate_hz,
        right_m: right,
        left_m: left,
    };
    add_tremor(&mut trajectory, &perf, dt, &mut s);
    Ok(Sample {
        gesture,
        subject,
        repetition,
        trajectory,
        motion_frames,
    })
}

/// Physiological tremor: a sinusoid per axis at the subject's frequency with a random phase
/// and a little white jitter, on both hands, at rest and in motion.
fn add_tremor(t: &mut Trajectory, perf: &Performance, dt: f64, s: &mut Stream) {
    let p = &perf.profile;
    let omega = TAU * p.tremor_hz;
    for (f, (r, l)) in t.right_m.iter_mut().zip(t.left_m.iter_mut()).enumerate() {
        let time = f as f64 * dt;
        for axis in 0..3 {
            r[axis] += p.tremor_m * (omega * time + perf.tremor_phase[axis]).sin()
                + 0.2 * p.tremor_m * s.normal();
            l[axis] += p.tremor_m * (omega * time + perf.tremor_phase[3 + axis]).sin()
                + 0.2 * p.tremor_m * s.normal();
        }
    }
}

/// The whole data set: every subject x gesture x repetition, in that order.
pub fn generate(config: &LexiconConfig) -> Result<Vec<Sample>> {
    config.validate()?;
    let mut samples =
        Vec::with_capacity(config.subjects * config.repetitions * config.gestures.len());
    for subject in 0..config.subjects {
        for &gesture in &config.gestures {
            for repetition in 0..config.repetitions {
                samples.push(generate_sample(config, gesture, subject, repetition)?);
            }
        }
    }
    Ok(samples)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip() {
        for g in EXTENDED_LEXICON {
            assert_eq!(Gesture::from_id(g.id()).expect("id"), g);
        }
        assert!(Gesture::from_id("wave").is_err());
    }

    #[test]
    fn minimum_jerk_is_smooth_at_ends() {
        assert_eq!(minimum_jerk(0.0), 0.0);
        assert_eq!(minimum_jerk(1.0), 1.0);
        let h = 1e-4;
        assert!(minimum_jerk(h) < 1e-9);
        assert!((1.0 - minimum_jerk(1.0 - h)) < 1e-9);
    }

    #[test]
    fn sample_starts_and_ends_at_rest_and_moves_between() {
        let config = LexiconConfig::default();
        let s = generate_sample(&config, Gesture::Clockwise, 3, 2).expect("sample");
        s.trajectory.validate().expect("valid");
        let first = s.trajectory.right_m[0];
        let last = *s.trajectory.right_m.last().expect("frames");
        for axis in 0..3 {
            assert!((first[axis] - REST_RIGHT_M[axis]).abs() < 0.01);
            assert!((last[axis] - REST_RIGHT_M[axis]).abs() < 0.01);
        }
        let (a, b) = s.motion_frames;
        assert!(b > a + 30, "{a}..{b}");
        let peak_height = s.trajectory.right_m[a..b]
            .iter()
            .map(|p| p[1])
            .fold(f64::MIN, f64::max);
        assert!(peak_height > REST_RIGHT_M[1] + 0.2);
    }

    #[test]
    fn impaired_subjects_have_smaller_range_and_more_tremor() {
        let config = LexiconConfig::default();
        let able = config.profile(0);
        let impaired = config.profile(9);
        assert!(!able.impaired && impaired.impaired);
        assert!(impaired.amplitude_m < able.amplitude_m);
        assert!(impaired.tremor_m > 2.0 * able.tremor_m);
    }

    #[test]
    fn bad_sizes_are_refused() {
        let mut config = LexiconConfig {
            subjects: 0,
            ..LexiconConfig::default()
        };
        assert!(generate(&config).is_err());
        config.subjects = 1000;
        config.repetitions = 1000;
        assert!(matches!(
            generate(&config),
            Err(GestureError::OutOfRange { .. })
        ));
        config = LexiconConfig::default();
        assert!(generate_sample(&config, Gesture::Up, 10, 0).is_err());
    }
}
