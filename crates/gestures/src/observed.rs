//! Trajectories observed through a tracker: per-frame hand positions that may be missing,
//! turned into the recogniser's input.
//!
//! A tracker reports a hand in some frames and not in others (absent, lost, not yet
//! detected). The recogniser needs a position every frame, so a missing frame **holds the last
//! reported position** (zero velocity: the hand seems to stop), frames before the first report
//! take the first reported position, and a hand never reported stays at its armrest
//! ([`REST_RIGHT_M`] / [`REST_LEFT_M`], fixed landmarks of the user frame, not the recording's
//! truth) for the whole recording. Nothing is dropped: a recording whose hands the tracker
//! missed is classified like any other, and a wrong answer counts as a recognition error.
//!
//! The caller maps the tracker's positions into the user frame (metres, x to the user's right,
//! y up, z forward) first; a constant offset between what the tracker calls the hand centre
//! and the generated centroid does not matter, the features being velocities.

use crate::error::Result;
use crate::lexicon::{REST_LEFT_M, REST_RIGHT_M, Trajectory};
use crate::smoothing::{SavitzkyGolay, smooth_points_per_axis};
use serde::{Deserialize, Serialize};

/// How much of a recording the tracker missed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Gaps {
    /// Frames.
    pub frames: usize,
    /// Frames without a right-hand position.
    pub right_missing: usize,
    /// Frames without a left-hand position.
    pub left_missing: usize,
}

impl std::ops::Add for Gaps {
    type Output = Gaps;

    /// Sums two counts.
    fn add(self, other: Gaps) -> Gaps {
        Gaps {
            frames: self.frames + other.frames,
            right_missing: self.right_missing + other.right_missing,
            left_missing: self.left_missing + other.left_missing,
        }
    }
}

/// Positions with the gaps filled: hold the last, start with the first, else `fallback`.
pub fn fill_gaps(positions: &[Option<[f64; 3]>], fallback: [f64; 3]) -> Vec<[f64; 3]> {
    let mut last = positions
        .iter()
        .flatten()
        .next()
        .copied()
        .unwrap_or(fallback);
    positions
        .iter()
        .map(|p| {
            if let Some(p) = p {
                last = *p;
            }
            last
        })
        .collect()
}

/// The trajectory of both hands from per-frame reports (user frame, metres), and what was
/// missing. The two lists must have the same length; every reported value must be finite.
pub fn observed_trajectory(
    rate_hz: f64,
    right_m: &[Option<[f64; 3]>],
    left_m: &[Option<[f64; 3]>],
) -> Result<(Trajectory, Gaps)> {
    let missing = |p: &[Option<[f64; 3]>]| p.iter().filter(|p| p.is_none()).count();
    let gaps = Gaps {
        frames: right_m.len(),
        right_missing: missing(right_m),
        left_missing: missing(left_m),
    };
    let trajectory = Trajectory {
        rate_hz,
        right_m: fill_gaps(right_m, REST_RIGHT_M),
        left_m: fill_gaps(left_m, REST_LEFT_M),
    };
    trajectory.validate()?;
    Ok((trajectory, gaps))
}

/// `trajectory` with both hands' positions Savitzky–Golay smoothed per coordinate, `filters[a]`
/// on axis `a` (x right, y up, z forward; `None`: as it is): the tracker's frame-to-frame
/// jitter is close to white, velocities amplify it, and its depth (z) is noisier than its
/// image position.
pub fn smoothed(trajectory: &Trajectory, filters: [Option<&SavitzkyGolay>; 3]) -> Trajectory {
    Trajectory {
        rate_hz: trajectory.rate_hz,
        right_m: smooth_points_per_axis(filters, &trajectory.right_m),
        left_m: smooth_points_per_axis(filters, &trajectory.left_m),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_hold_the_last_position_and_start_with_the_first() {
        let a = [1.0, 2.0, 3.0];
        let b = [4.0, 5.0, 6.0];
        let filled = fill_gaps(&[None, Some(a), None, None, Some(b), None], [0.0; 3]);
        assert_eq!(filled, vec![a, a, a, a, b, b]);
        assert_eq!(fill_gaps(&[None, None], b), vec![b, b]);
    }

    #[test]
    fn a_hand_never_seen_rests_and_is_counted() {
        let a = [0.1, 0.2, 0.3];
        let (t, gaps) = observed_trajectory(30.0, &[Some(a), None], &[None, None]).expect("ok");
        assert_eq!(t.right_m, vec![a, a]);
        assert_eq!(t.left_m, vec![REST_LEFT_M, REST_LEFT_M]);
        assert_eq!(
            gaps,
            Gaps {
                frames: 2,
                right_missing: 1,
                left_missing: 2
            }
        );
        assert!(observed_trajectory(30.0, &[Some(a)], &[]).is_err());
        assert!(observed_trajectory(30.0, &[Some([f64::NAN; 3])], &[None]).is_err());
    }
}
