//! The lambda search of [S] section 4.5 (the notes' section 4, "Neighbourhood search"): from
//! random starts, move λ1..λ6 to the best of their 12 neighbours `p ×/÷ step` along one axis,
//! scored by an objective the caller supplies (`artrack tune cpmc`: tracking accuracy on the
//! training subjects). The search is pure and deterministic: the same seed and the same
//! scores give the same path, so a log of scored points replays it (resume).
//!
//! Choices ([C]; the papers give neither δ nor the iteration cap):
//! - starts are log-uniform in [`RANGES`] (the notes' ranges);
//! - neighbours multiply or divide one λ by `step` (1.5), clamped to its range;
//! - [R] an iteration moves to the best neighbour only when it beats the current point;
//!   when none does, the step shrinks to its square root once, and the start ends when the
//!   point is unchanged for two consecutive iterations (the papers' stop) or after
//!   `max_iterations`;
//! - the best point over every start is the result (ties: the earlier).

use seeded::Stream;

/// The notes' log-uniform start ranges of λ1..λ6 ([`crate::Lambdas`] units).
pub const RANGES: [(f64, f64); 6] = [
    (1.0, 300.0),
    (10.0, 20000.0),
    (1e-4, 0.05),
    (100.0, 1e5),
    (0.05, 10.0),
    (1e-4, 0.1),
];

/// How the search runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchConfig {
    /// Random starts.
    pub starts: usize,
    /// Iterations per start at most.
    pub max_iterations: usize,
    /// Multiplicative step of a neighbour.
    pub step: f64,
    /// Seed of the starts.
    pub seed: u64,
}

impl Default for SearchConfig {
    fn default() -> Self {
        Self {
            starts: 5,
            max_iterations: 20,
            step: 1.5,
            seed: 1,
        }
    }
}

/// One scored point of the search.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    /// Start index (0-based).
    pub start: usize,
    /// Iteration of the start (0 = the start point).
    pub iteration: usize,
    /// λ1..λ6.
    pub lambdas: [f64; 6],
    /// The objective (higher is better).
    pub score: f64,
}

/// The search's result.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchOutcome {
    /// The best point of every start, in order.
    pub per_start: Vec<Evaluation>,
    /// The best point overall.
    pub best: Evaluation,
    /// Objective evaluations asked for (a resumed search asks for the logged ones again).
    pub evaluations: usize,
}

/// λ1..λ6 as one point of the search.
pub type Point = [f64; 6];

/// Scores a batch of points, in the batch's order.
pub type Objective<'o, E> = dyn FnMut(&[Point]) -> Result<Vec<f64>, E> + 'o;

/// A log-uniform random start.
pub fn random_start(rng: &mut Stream) -> [f64; 6] {
    RANGES.map(|(lo, hi)| (lo.ln() + rng.uniform() * (hi.ln() - lo.ln())).exp())
}

/// The 12 neighbours of `p`: each λ multiplied, then divided, by `step`, clamped to
/// [`RANGES`]; a neighbour equal to `p` (clamped at a bound) is left out.
pub fn neighbours(p: &[f64; 6], step: f64) -> Vec<[f64; 6]> {
    let mut out = Vec::with_capacity(12);
    for (k, (lo, hi)) in RANGES.into_iter().enumerate() {
        for factor in [step, 1.0 / step] {
            let mut q = *p;
            q[k] = (p[k] * factor).clamp(lo, hi);
            if q[k] != p[k] {
                out.push(q);
            }
        }
    }
    out
}

/// Runs the search. `objective` scores a batch of points (so that the caller may score them
/// in parallel; the order of the returned scores is the batch's); `on_scored` sees every
/// scored point in search order (the log).
pub fn search<E>(
    config: &SearchConfig,
    objective: &mut Objective<'_, E>,
    on_scored: &mut dyn FnMut(&Evaluation),
) -> Result<SearchOutcome, E> {
    let mut rng = Stream::new(config.seed, "cpmc/tune");
    let mut per_start = Vec::with_capacity(config.starts);
    let mut evaluations = 0;
    for start in 0..config.starts {
        let p0 = random_start(&mut rng);
        let score0 = objective(&[p0])?[0];
        evaluations += 1;
        let mut current = Evaluation {
            start,
            iteration: 0,
            lambdas: p0,
            score: score0,
        };
        on_scored(&current);
        let (mut step, mut unchanged) = (config.step, 0);
        for iteration in 1..=config.max_iterations {
            let batch = neighbours(&current.lambdas, step);
            let scores = objective(&batch)?;
            evaluations += batch.len();
            let mut best: Option<Evaluation> = None;
            for (lambdas, score) in batch.into_iter().zip(scores) {
                let e = Evaluation {
                    start,
                    iteration,
                    lambdas,
                    score,
                };
                on_scored(&e);
                if best.as_ref().is_none_or(|b| e.score > b.score) {
                    best = Some(e);
                }
            }
            match best {
                Some(b) if b.score > current.score => {
                    current = b;
                    unchanged = 0;
                }
                _ => {
                    unchanged += 1;
                    if unchanged >= 2 {
                        break;
                    }
                    step = step.sqrt();
                }
            }
        }
        per_start.push(current);
    }
    let best = per_start
        .iter()
        .fold(None::<&Evaluation>, |b, e| match b {
            Some(b) if b.score >= e.score => Some(b),
            _ => Some(e),
        })
        .cloned()
        .unwrap_or(Evaluation {
            start: 0,
            iteration: 0,
            lambdas: crate::Lambdas::default().as_array(),
            score: f64::NEG_INFINITY,
        });
    Ok(SearchOutcome {
        per_start,
        best,
        evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth objective with its maximum at `peak` (in log space).
    fn bowl(peak: [f64; 6]) -> impl FnMut(&[[f64; 6]]) -> Result<Vec<f64>, ()> {
        move |batch| {
            Ok(batch
                .iter()
                .map(|p| {
                    -p.iter()
                        .zip(&peak)
                        .map(|(a, b)| (a.ln() - b.ln()).powi(2))
                        .sum::<f64>()
                })
                .collect())
        }
    }

    #[test]
    fn neighbours_step_one_axis_and_stay_in_range() {
        let p = [20.0, 400.0, 0.005, 2500.0, 1.0, 0.01];
        let n = neighbours(&p, 1.5);
        assert_eq!(n.len(), 12);
        for (i, q) in n.iter().enumerate() {
            let changed: Vec<usize> = (0..6).filter(|&k| q[k] != p[k]).collect();
            assert_eq!(changed, vec![i / 2]);
            let want = if i % 2 == 0 { 1.5 } else { 1.0 / 1.5 };
            assert!((q[i / 2] / p[i / 2] - want).abs() < 1e-12);
        }
        let at_top = [300.0, 400.0, 0.005, 2500.0, 1.0, 0.01];
        assert_eq!(neighbours(&at_top, 1.5).len(), 11, "clamped up: left out");
    }

    #[test]
    fn starts_are_log_uniform_in_range_and_seeded() {
        let mut a = Stream::new(3, "x");
        let mut b = Stream::new(3, "x");
        for _ in 0..50 {
            let p = random_start(&mut a);
            assert_eq!(p, random_start(&mut b));
            for (v, (lo, hi)) in p.iter().zip(RANGES) {
                assert!(*v >= lo && *v <= hi, "{v} outside {lo}..{hi}");
            }
        }
    }

    #[test]
    fn the_search_climbs_to_an_interior_peak() {
        let peak = [30.0, 900.0, 0.003, 5000.0, 0.8, 0.004];
        let config = SearchConfig {
            starts: 2,
            max_iterations: 60,
            ..SearchConfig::default()
        };
        let mut logged = Vec::new();
        let out = search(&config, &mut bowl(peak), &mut |e| logged.push(e.clone()))
            .unwrap_or_else(|()| panic!("the bowl never fails"));
        assert_eq!(out.per_start.len(), 2);
        assert_eq!(logged.len(), out.evaluations);
        // the steps are x1.5 then x1.22: every coordinate ends within a factor 1.12 of the peak
        for (v, p) in out.best.lambdas.iter().zip(peak) {
            assert!(
                (v / p).ln().abs() <= 1.2247f64.ln() / 2.0 + 1e-9,
                "{v} vs {p}"
            );
        }
        assert!(out.per_start.iter().all(|e| e.score <= out.best.score));
        // a start ends no worse than it began
        for e in &out.per_start {
            let began = logged
                .iter()
                .find(|l| l.start == e.start && l.iteration == 0)
                .map_or(f64::INFINITY, |l| l.score);
            assert!(e.score >= began, "start {} fell from {began}", e.start);
        }
    }

    #[test]
    fn the_same_seed_and_scores_replay_the_same_path() {
        let peak = [5.0, 100.0, 0.01, 300.0, 2.0, 0.05];
        let config = SearchConfig {
            starts: 3,
            max_iterations: 5,
            seed: 9,
            ..SearchConfig::default()
        };
        let mut first = Vec::new();
        let mut second = Vec::new();
        let a = search(&config, &mut bowl(peak), &mut |e| first.push(e.clone()));
        let b = search(&config, &mut bowl(peak), &mut |e| second.push(e.clone()));
        assert_eq!(first, second);
        assert_eq!(a, b);
        let other = search(
            &SearchConfig { seed: 10, ..config },
            &mut bowl(peak),
            &mut |_| {},
        );
        assert_ne!(
            a.map(|o| o.per_start[0].lambdas),
            other.map(|o| o.per_start[0].lambdas)
        );
    }

    #[test]
    fn an_objective_error_stops_the_search() {
        let mut calls = 0;
        let mut failing = |batch: &[[f64; 6]]| {
            calls += 1;
            if calls > 2 {
                Err("disk full")
            } else {
                Ok(vec![0.0; batch.len()])
            }
        };
        let out = search(&SearchConfig::default(), &mut failing, &mut |_| {});
        assert_eq!(out, Err("disk full"));
    }
}
