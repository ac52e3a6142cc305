//! Scores of a protocol: confusion matrices, accuracy, per-gesture recall, one-vs-rest
//! (FPR, TPR) points for the window-size curve ([S] Fig. 14), and a seeded percentile
//! bootstrap of the accuracy.

use crate::error::{GestureError, Result};
use crate::lexicon::Gesture;
use seeded::Stream;
use std::collections::BTreeMap;

/// One classified test gesture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// What was performed.
    pub truth: Gesture,
    /// What the recogniser said.
    pub predicted: Gesture,
}

/// Counts of (true gesture, predicted gesture).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Confusion {
    /// Row and column order.
    pub gestures: Vec<Gesture>,
    /// `counts[truth][predicted]`.
    pub counts: Vec<Vec<usize>>,
}

impl Confusion {
    /// Tallies outcomes; a gesture outside `gestures` is an error.
    pub fn new(gestures: &[Gesture], outcomes: &[Outcome]) -> Result<Self> {
        let index = |g: Gesture| {
            gestures
                .iter()
                .position(|&x| x == g)
                .ok_or_else(|| GestureError::Unknown {
                    kind: "gesture in outcomes",
                    name: g.id().to_owned(),
                    known: gestures
                        .iter()
                        .map(|g| g.id())
                        .collect::<Vec<_>>()
                        .join(", "),
                })
        };
        let mut counts = vec![vec![0; gestures.len()]; gestures.len()];
        for o in outcomes {
            counts[index(o.truth)?][index(o.predicted)?] += 1;
        }
        Ok(Self {
            gestures: gestures.to_vec(),
            counts,
        })
    }

    /// Number of outcomes.
    pub fn total(&self) -> usize {
        self.counts.iter().flatten().sum()
    }

    /// Share of outcomes on the diagonal (0 when there are none).
    pub fn accuracy(&self) -> f64 {
        let diagonal: usize = (0..self.gestures.len()).map(|i| self.counts[i][i]).sum();
        diagonal as f64 / self.total().max(1) as f64
    }

    /// Recall of each gesture (share of its performances recognised as it).
    pub fn recall(&self) -> BTreeMap<String, f64> {
        self.gestures
            .iter()
            .enumerate()
            .map(|(i, g)| {
                let row: usize = self.counts[i].iter().sum();
                (
                    g.id().to_owned(),
                    self.counts[i][i] as f64 / row.max(1) as f64,
                )
            })
            .collect()
    }

    /// One-vs-rest (false-positive rate, true-positive rate) of gesture row `i`.
    pub fn roc_point(&self, i: usize) -> (f64, f64) {
        let positives: usize = self.counts[i].iter().sum();
        let negatives = self.total() - positives;
        let true_pos = self.counts[i][i];
        let false_pos: usize = (0..self.gestures.len())
            .filter(|&r| r != i)
            .map(|r| self.counts[r][i])
            .sum();
        (
            false_pos as f64 / negatives.max(1) as f64,
            true_pos as f64 / positives.max(1) as f64,
        )
    }
}

/// Percentile bootstrap 95 % interval of the share of `true` in `correct`, from `resamples`
/// resamples drawn from the stream `name` under `seed`.
pub fn bootstrap_accuracy_ci(
    correct: &[bool],
    resamples: usize,
    seed: u64,
    name: &str,
) -> Result<[f64; 2]> {
    if correct.is_empty() {
        return Err(GestureError::Empty {
            what: "outcomes to bootstrap",
            needed: "classify at least one test gesture",
        });
    }
    crate::error::check_count(
        "bootstrap resamples",
        resamples,
        10,
        1_000_000,
        "10 to 1000000",
    )?;
    let mut rng = Stream::new(seed, name);
    let n = correct.len();
    let mut means: Vec<f64> = (0..resamples)
        .map(|_| (0..n).filter(|_| correct[rng.index(n)]).count() as f64 / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let at = |q: f64| means[((q * (resamples - 1) as f64).round() as usize).min(resamples - 1)];
    Ok([at(0.025), at(0.975)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confusion_accuracy_recall_and_roc() {
        let g = [Gesture::Up, Gesture::Down];
        let o = |t, p| Outcome {
            truth: t,
            predicted: p,
        };
        let outcomes = [
            o(Gesture::Up, Gesture::Up),
            o(Gesture::Up, Gesture::Down),
            o(Gesture::Down, Gesture::Down),
            o(Gesture::Down, Gesture::Down),
        ];
        let c = Confusion::new(&g, &outcomes).expect("confusion");
        assert_eq!(c.counts, vec![vec![1, 1], vec![0, 2]]);
        assert!((c.accuracy() - 0.75).abs() < 1e-12);
        assert!((c.recall()["up"] - 0.5).abs() < 1e-12);
        assert_eq!(c.roc_point(0), (0.0, 0.5));
        assert_eq!(c.roc_point(1), (0.5, 1.0));
        assert!(Confusion::new(&g[..1], &outcomes).is_err());
    }

    #[test]
    fn bootstrap_interval_brackets_the_accuracy_and_is_seeded() {
        let correct: Vec<bool> = (0..200).map(|i| i % 10 != 0).collect();
        let ci = bootstrap_accuracy_ci(&correct, 2000, 5, "ci").expect("ci");
        assert!(ci[0] < 0.9 && 0.9 < ci[1], "{ci:?}");
        // Binomial sd at p = 0.9, n = 200 is 0.021: the interval spans about +-2 sd.
        assert!((ci[1] - ci[0] - 4.0 * 0.0212).abs() < 0.02, "{ci:?}");
        assert_eq!(
            ci,
            bootstrap_accuracy_ci(&correct, 2000, 5, "ci").expect("again")
        );
        assert!(bootstrap_accuracy_ci(&[], 100, 5, "ci").is_err());
    }
}
