//! Paired comparison of two trackers over the frames they share (`artrack compare-trackers`)
//! and the matrix of all pairs of trackers that share scenes (the report).
//!
//! Two runs are paired when they have the same scenario and seed: the harness renders a
//! scenario's sequence once per seed and hands the same frames to every tracker. Within a
//! pair, frames are paired by index and kept when both trackers have a value of the metric.
//! Every scenario gets its own [`PairedComparison`] (frames of all its seeds pooled, blocks
//! of the bootstrap within each seed); scenarios are not pooled with each other, since their
//! metrics are in different units and scales.

use crate::inference::bootstrap::Bootstrap;
use crate::inference::paired::{PairedComparison, PairedSettings, paired_comparison};
use crate::results::{ResultsFile, RunKey, RunStatus};
use crate::score::FrameRecord;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

/// A per-frame metric: CSV column name, unit, direction.
#[derive(Clone, Copy, Debug)]
pub struct FrameMetric {
    /// Column name in frames/*.csv.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Lower values are better.
    pub lower_is_better: bool,
    /// The value of a frame.
    pub get: fn(&FrameRecord) -> Option<f64>,
}

/// Every per-frame metric a comparison can use.
pub const FRAME_METRICS: &[FrameMetric] = &[
    FrameMetric {
        name: "palm_err_cm",
        unit: "cm",
        lower_is_better: true,
        get: |f| f.palm_err_cm,
    },
    FrameMetric {
        name: "keypoint_err_mm",
        unit: "mm",
        lower_is_better: true,
        get: |f| f.keypoint_err_mm,
    },
    FrameMetric {
        name: "ote_px",
        unit: "px",
        lower_is_better: true,
        get: |f| f.ote_px,
    },
    FrameMetric {
        name: "joint_err_deg",
        unit: "deg",
        lower_is_better: true,
        get: |f| f.joint_err_deg,
    },
    FrameMetric {
        name: "forearm_err_cm",
        unit: "cm",
        lower_is_better: true,
        get: |f| f.forearm_err_cm,
    },
    FrameMetric {
        name: "reproj_err_px",
        unit: "px",
        lower_is_better: true,
        get: |f| f.reproj_err_px,
    },
    FrameMetric {
        name: "base_translation_err_mm",
        unit: "mm",
        lower_is_better: true,
        get: |f| f.base_translation_err_mm,
    },
    FrameMetric {
        name: "base_rotation_err_deg",
        unit: "deg",
        lower_is_better: true,
        get: |f| f.base_rotation_err_deg,
    },
    FrameMetric {
        name: "overlap",
        unit: "IoU",
        lower_is_better: false,
        get: |f| f.overlap,
    },
    FrameMetric {
        name: "ms_cpu",
        unit: "ms",
        lower_is_better: true,
        get: |f| f.ms_cpu,
    },
    FrameMetric {
        name: "ms",
        unit: "ms",
        lower_is_better: true,
        get: |f| f.ms,
    },
];

/// The metric named `name`.
pub fn frame_metric(name: &str) -> Option<&'static FrameMetric> {
    FRAME_METRICS.iter().find(|m| m.name == name)
}

/// The main error of a run's frames: the first of palm, keypoint, object tracking error that
/// any frame has (the per-frame twin of [`crate::Metrics::main_error`]).
pub fn main_frame_metric(frames: &[FrameRecord]) -> Option<&'static FrameMetric> {
    FRAME_METRICS[..3]
        .iter()
        .find(|m| frames.iter().any(|f| (m.get)(f).is_some()))
}

/// What went wrong, with the fix.
#[derive(Debug, thiserror::Error)]
pub enum PairwiseError {
    /// The tracker has no run in the results.
    #[error("tracker `{tracker}` has no run in this results folder; trackers here: {known}")]
    UnknownTracker {
        /// The name given.
        tracker: String,
        /// Trackers present.
        known: String,
    },
    /// Not a per-frame metric.
    #[error("`{metric}` is not a per-frame metric; use one of: main, {known}")]
    UnknownMetric {
        /// The name given.
        metric: String,
        /// Metrics known.
        known: String,
    },
    /// A requested scenario has no run pair of both trackers.
    #[error(
        "scenario `{scenario}` has no seed at which both {a} and {b} ran ok; scenarios they share: {shared}"
    )]
    NotShared {
        /// The scenario.
        scenario: String,
        /// Tracker A.
        a: String,
        /// Tracker B.
        b: String,
        /// The scenarios they share.
        shared: String,
    },
}

/// One scenario's comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioComparison {
    /// Scenario.
    pub scenario: String,
    /// Metric compared.
    pub metric: String,
    /// Its unit.
    pub unit: String,
    /// Whether lower is better.
    pub lower_is_better: bool,
    /// Seeds paired.
    pub seeds: Vec<u64>,
    /// The statistics (`None`: the trackers share no frame with a value).
    pub result: Option<PairedComparison>,
}

/// Every scenario's comparison of A against B.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackerComparison {
    /// Tracker A.
    pub a: String,
    /// Tracker B.
    pub b: String,
    /// What the confidence interval is and how frames are treated.
    pub method: String,
    /// One entry per shared scenario.
    pub scenarios: Vec<ScenarioComparison>,
}

/// What to compare.
#[derive(Clone, Debug)]
pub struct PairwiseRequest<'a> {
    /// Tracker A.
    pub a: &'a str,
    /// Tracker B.
    pub b: &'a str,
    /// Scenarios (empty: every scenario they share).
    pub scenarios: &'a [String],
    /// Metric name, or `main` / `None` for each scenario's main error.
    pub metric: Option<&'a str>,
    /// Frames whose values differ by at most this are ties (metric units).
    pub tie_tolerance: f64,
    /// Bootstrap settings.
    pub bootstrap: Bootstrap,
}

impl crate::results::ComparisonRequest {
    /// The request as [`compare_trackers`] takes it (default bootstrap; `main` when no metric
    /// is named).
    pub fn pairwise(&self) -> PairwiseRequest<'_> {
        PairwiseRequest {
            a: &self.a,
            b: &self.b,
            scenarios: &self.scenarios,
            metric: Some(self.metric.as_deref().unwrap_or("main")),
            tie_tolerance: self.tie,
            bootstrap: Bootstrap::default(),
        }
    }
}

/// Seeds at which both trackers ran `scenario` ok.
fn shared_seeds(results: &ResultsFile, scenario: &str, a: &str, b: &str) -> Vec<u64> {
    let ok_seeds = |tracker: &str| -> BTreeSet<u64> {
        results
            .runs
            .iter()
            .filter(|r| r.scenario == scenario && r.tracker == tracker && r.status == RunStatus::Ok)
            .map(|r| r.seed)
            .collect()
    };
    ok_seeds(a).intersection(&ok_seeds(b)).copied().collect()
}

/// Scenarios with at least one shared ok seed of `a` and `b`.
pub fn shared_scenarios(results: &ResultsFile, a: &str, b: &str) -> Vec<String> {
    let scenarios: BTreeSet<&str> = results.runs.iter().map(|r| r.scenario.as_str()).collect();
    scenarios
        .into_iter()
        .filter(|s| !shared_seeds(results, s, a, b).is_empty())
        .map(str::to_string)
        .collect()
}

fn frames_of<'f>(
    frames: &'f BTreeMap<RunKey, Vec<FrameRecord>>,
    scenario: &str,
    tracker: &str,
    seed: u64,
) -> &'f [FrameRecord] {
    let key = RunKey {
        scenario: scenario.to_string(),
        tracker: tracker.to_string(),
        seed,
    };
    frames.get(&key).map_or(&[], Vec::as_slice)
}

/// Compares A with B on every requested scenario.
pub fn compare_trackers(
    results: &ResultsFile,
    frames: &BTreeMap<RunKey, Vec<FrameRecord>>,
    request: &PairwiseRequest,
) -> Result<TrackerComparison, PairwiseError> {
    let trackers: BTreeSet<&str> = results.runs.iter().map(|r| r.tracker.as_str()).collect();
    for t in [request.a, request.b] {
        if !trackers.contains(t) {
            return Err(PairwiseError::UnknownTracker {
                tracker: t.to_string(),
                known: trackers.iter().copied().collect::<Vec<_>>().join(", "),
            });
        }
    }
    let fixed = match request.metric {
        None | Some("main") => None,
        Some(name) => Some(frame_metric(name).ok_or_else(|| {
            PairwiseError::UnknownMetric {
                metric: name.to_string(),
                known: FRAME_METRICS
                    .iter()
                    .map(|m| m.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            }
        })?),
    };
    let shared = shared_scenarios(results, request.a, request.b);
    let chosen: Vec<String> = if request.scenarios.is_empty() {
        shared.clone()
    } else {
        request.scenarios.to_vec()
    };
    let mut scenarios = Vec::new();
    for scenario in &chosen {
        let seeds = shared_seeds(results, scenario, request.a, request.b);
        if seeds.is_empty() {
            return Err(PairwiseError::NotShared {
                scenario: scenario.clone(),
                a: request.a.to_string(),
                b: request.b.to_string(),
                shared: shared.join(", "),
            });
        }
        scenarios.push(compare_scenario(frames, request, scenario, seeds, fixed));
    }
    Ok(TrackerComparison {
        a: request.a.to_string(),
        b: request.b.to_string(),
        method: format!(
            "A - B per frame, frames paired by scenario, seed and index; mean difference with a \
             {:.0} % moving-block bootstrap CI ({} resamples, blocks of round(n^(1/3)) frames \
             within each seed); Wilcoxon signed-rank two-sided (exact up to 50 non-zero \
             differences, else normal with tie and continuity correction; frames are \
             autocorrelated, so p is optimistic); rank-biserial r = (W+ - W-)/(W+ + W-); \
             Cohen's d_z; win/tie/loss of A (tie: |A - B| <= {})",
            request.bootstrap.level * 100.0,
            request.bootstrap.resamples,
            request.tie_tolerance
        ),
        scenarios,
    })
}

fn compare_scenario(
    frames: &BTreeMap<RunKey, Vec<FrameRecord>>,
    request: &PairwiseRequest,
    scenario: &str,
    seeds: Vec<u64>,
    fixed: Option<&'static FrameMetric>,
) -> ScenarioComparison {
    let first = frames_of(frames, scenario, request.a, seeds[0]);
    let metric = fixed
        .or_else(|| main_frame_metric(first))
        .unwrap_or(&FRAME_METRICS[0]);
    let runs: Vec<Vec<(f64, f64)>> = seeds
        .iter()
        .map(|&seed| {
            let a = frames_of(frames, scenario, request.a, seed);
            let b = frames_of(frames, scenario, request.b, seed);
            a.iter()
                .zip(b)
                .filter(|(fa, fb)| fa.frame == fb.frame)
                .filter_map(|(fa, fb)| Some(((metric.get)(fa)?, (metric.get)(fb)?)))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect()
        })
        .collect();
    let settings = PairedSettings {
        lower_is_better: metric.lower_is_better,
        tie_tolerance: request.tie_tolerance,
        bootstrap: request.bootstrap,
    };
    let name = format!(
        "pairwise/{scenario}/{}/{}/{}",
        request.a, request.b, metric.name
    );
    ScenarioComparison {
        scenario: scenario.to_string(),
        metric: metric.name.to_string(),
        unit: metric.unit.to_string(),
        lower_is_better: metric.lower_is_better,
        seeds,
        result: paired_comparison(&runs, &settings, &name),
    }
}

/// The verdict of one comparison at the 5 % level: `A` better, `B` better or no difference
/// (the CI of the mean difference covers 0 or the Wilcoxon p is at least 0.05).
pub fn verdict(c: &ScenarioComparison) -> &'static str {
    let Some(r) = &c.result else {
        return "no frames";
    };
    let significant = r.wilcoxon.p_value < 0.05 && !r.mean_difference.contains(0.0);
    match (
        significant,
        (r.mean_difference.estimate < 0.0) == c.lower_is_better,
    ) {
        (false, _) => "no clear difference",
        (true, true) => "A better",
        (true, false) => "B better",
    }
}

impl fmt::Display for TrackerComparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "A = {}, B = {}", self.a, self.b)?;
        writeln!(
            f,
            "{:<34} {:<16} {:>5} {:>10} {:>10} {:>26} {:>10} {:>7} {:>6} {:>14}  verdict",
            "scenario",
            "metric",
            "n",
            "mean A",
            "mean B",
            "A - B [95% CI]",
            "Wilcoxon p",
            "r_rb",
            "d_z",
            "win/tie/loss"
        )?;
        for c in &self.scenarios {
            let Some(r) = &c.result else {
                writeln!(
                    f,
                    "{:<34} {:<16} no frames with a value for both",
                    c.scenario, c.metric
                )?;
                continue;
            };
            writeln!(
                f,
                "{:<34} {:<16} {:>5} {:>10.3} {:>10.3} {:>26} {:>10.2e} {:>7.2} {:>6} {:>14}  {}",
                c.scenario,
                format!("{} ({})", c.metric, c.unit),
                r.n,
                r.mean_a,
                r.mean_b,
                r.mean_difference.label(3),
                r.wilcoxon.p_value,
                r.rank_biserial,
                r.cohen_dz
                    .map_or_else(|| "–".to_string(), |d| format!("{d:.2}")),
                format!("{}/{}/{}", r.record.wins, r.record.ties, r.record.losses),
                verdict(c)
            )?;
        }
        write!(f, "method: {}", self.method)
    }
}
