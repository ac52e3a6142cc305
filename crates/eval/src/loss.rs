//! Track loss and re-acquisition.
//!
//! A frame is *lost* when the tracker produced no usable estimate there or when its main error
//! exceeds the loss threshold (see [`crate::score::ScoreConfig::loss_threshold_cm`]); what the
//! tracker itself believes (its `lost` flag) is reported separately. A *loss* is a maximal run
//! of lost frames; its re-acquisition time is the run's length, counted for runs that end
//! before the sequence does (a run still open at the end was never re-acquired).

use crate::stats::mean;

/// Loss statistics of one run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LossSummary {
    /// Frames lost.
    pub lost_frames: usize,
    /// Separate losses (maximal runs of lost frames).
    pub losses: usize,
    /// Losses that ended before the sequence did.
    pub reacquired: usize,
    /// Mean length (frames) of the losses that ended.
    pub reacquire_frames_mean: Option<f64>,
}

/// Loss statistics of a per-frame `lost` sequence.
pub fn loss_summary(lost: &[bool]) -> LossSummary {
    let mut closed_runs = Vec::new();
    let mut losses = 0;
    let mut current = 0usize;
    for &is_lost in lost {
        if is_lost {
            if current == 0 {
                losses += 1;
            }
            current += 1;
        } else if current > 0 {
            closed_runs.push(current as f64);
            current = 0;
        }
    }
    LossSummary {
        lost_frames: lost.iter().filter(|l| **l).count(),
        losses,
        reacquired: closed_runs.len(),
        reacquire_frames_mean: mean(&closed_runs),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_are_counted_and_open_runs_are_not_reacquired() {
        let lost = [false, true, true, false, true, false, false, true, true];
        let s = loss_summary(&lost);
        assert_eq!(s.lost_frames, 5);
        assert_eq!(s.losses, 3);
        assert_eq!(s.reacquired, 2);
        assert_eq!(s.reacquire_frames_mean, Some(1.5));
        assert_eq!(loss_summary(&[false; 4]), LossSummary::default());
    }
}
