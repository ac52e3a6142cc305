//! Comparison of a results file against a committed baseline, with per-metric tolerances.
//!
//! For every run present in both files, every scalar metric with a known direction (the
//! catalogue in [`crate::metrics`], or a `direction` in the tolerances file) is classified as
//! better, unchanged, worse within tolerance, or a regression: worse by more than
//! `max(absolute, relative * |baseline|)`. A run that was `ok` and now fails, a directed
//! metric that disappeared, and (unless `allow_missing_runs`) a baseline run missing from the
//! results are regressions too. Metrics without a direction (frames scored, the floor itself)
//! are only reported when they change.
//!
//! Tolerances file (TOML), every table optional:
//! ```toml
//! allow_missing_runs = false      # a baseline run absent from the results is a regression
//!
//! [default]                       # every metric not listed below
//! absolute = 0.0
//! relative = 0.05                 # 5% of the baseline value
//!
//! [timing]                        # ms_per_frame_median, ms_per_frame_p95, fps
//! relative = 1.0                  # machine-dependent: only a doubling is a regression
//!
//! [metrics.palm_err_cm_mean]      # per metric; unset fields fall back to the tables above
//! absolute = 0.1
//! relative = 0.05
//!
//! [metrics.my_new_score]
//! direction = "bigger_is_better"  # or "smaller_is_better"; needed for unknown metrics
//!
//! [metrics.ms_per_frame_p95]
//! ignore = true                   # never compared
//! ```

use crate::error::EvalError;
use crate::metrics::{Direction, metric_spec};
use crate::results::{ResultsFile, RunKey, RunStatus};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

/// Tolerance of one metric (or the defaults): unset fields fall back to the next level.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// Allowed worsening in the metric's unit.
    pub absolute: Option<f64>,
    /// Allowed worsening as a share of the baseline's magnitude.
    pub relative: Option<f64>,
    /// Which way is better (overrides the catalogue).
    pub direction: Option<Direction>,
    /// Leave the metric out of the comparison.
    pub ignore: Option<bool>,
}

/// The tolerances file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Whether a baseline run missing from the results is acceptable.
    #[serde(default)]
    pub allow_missing_runs: bool,
    /// Defaults for every metric.
    #[serde(default = "default_tolerance")]
    pub default: Tolerance,
    /// Defaults for timing metrics.
    #[serde(default = "timing_tolerance")]
    pub timing: Tolerance,
    /// Per-metric tolerances.
    #[serde(default)]
    pub metrics: BTreeMap<String, Tolerance>,
}

fn default_tolerance() -> Tolerance {
    Tolerance {
        absolute: Some(0.0),
        relative: Some(0.05),
        ..Default::default()
    }
}

fn timing_tolerance() -> Tolerance {
    Tolerance {
        absolute: Some(0.0),
        relative: Some(1.0),
        ..Default::default()
    }
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            allow_missing_runs: false,
            default: default_tolerance(),
            timing: timing_tolerance(),
            metrics: BTreeMap::new(),
        }
    }
}

/// A metric's resolved tolerance.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Resolved {
    absolute: f64,
    relative: f64,
    direction: Direction,
}

impl Tolerances {
    /// Reads a tolerances file.
    pub fn load(path: &Path) -> Result<Self, EvalError> {
        let text = std::fs::read_to_string(path).map_err(|e| EvalError::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses tolerances TOML (`path` names the file in errors).
    pub fn parse(text: &str, path: &Path) -> Result<Self, EvalError> {
        let t: Tolerances = toml::from_str(text).map_err(|e| EvalError::Toml {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        // a name outside the catalogue is a custom metric only when it says which way is better
        let custom = |k: &str, v: &Tolerance| metric_spec(k).is_none() && v.direction.is_none();
        if let Some(unknown) = t.metrics.iter().find(|(k, v)| custom(k, v)).map(|(k, _)| k) {
            return Err(EvalError::Toml {
                path: path.to_path_buf(),
                message: format!(
                    "[metrics.{unknown}]: not a metric results.json carries; name one of \
                     crates/eval/RESULTS.md's metrics (e.g. palm_err_cm_mean), or give \
                     `direction` to declare a custom metric"
                ),
            });
        }
        for (name, tol) in std::iter::once(("[default]", &t.default))
            .chain(std::iter::once(("[timing]", &t.timing)))
            .chain(t.metrics.iter().map(|(k, v)| (k.as_str(), v)))
        {
            for (field, v) in [("absolute", tol.absolute), ("relative", tol.relative)] {
                if v.is_some_and(|v| !(v.is_finite() && v >= 0.0)) {
                    return Err(EvalError::Toml {
                        path: path.to_path_buf(),
                        message: format!("{name}: `{field}` must be a finite number >= 0"),
                    });
                }
            }
        }
        Ok(t)
    }

    /// The tolerance of `metric`, `None` when it is ignored or has no direction.
    fn resolve(&self, metric: &str) -> Option<Resolved> {
        let spec = metric_spec(metric);
        let own = self.metrics.get(metric);
        if own.and_then(|t| t.ignore).unwrap_or(false) {
            return None;
        }
        let level = if spec.is_some_and(|s| s.timing) {
            &self.timing
        } else {
            &self.default
        };
        let pick = |f: fn(&Tolerance) -> Option<f64>| {
            own.and_then(f)
                .or(f(level))
                .or(f(&self.default))
                .unwrap_or(0.0)
        };
        let direction = own
            .and_then(|t| t.direction)
            .or(spec.map(|s| s.direction))?;
        Some(Resolved {
            absolute: pick(|t| t.absolute),
            relative: pick(|t| t.relative),
            direction,
        })
    }
}

/// How a metric moved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Improved.
    Better,
    /// The same value.
    Unchanged,
    /// Worse, but within tolerance.
    WorseWithinTolerance,
    /// Worse beyond tolerance, or gone.
    Regression,
    /// Changed, and the metric has no better side.
    Changed,
}

/// One metric of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricChange {
    /// The run.
    pub run: RunKey,
    /// Metric name.
    pub metric: String,
    /// Baseline value.
    pub baseline: f64,
    /// Current value (`None`: no longer reported).
    pub current: Option<f64>,
    /// Allowed worsening.
    pub allowed: f64,
    /// The verdict.
    pub verdict: Verdict,
}

/// A change of a whole run.
#[derive(Clone, Debug, PartialEq)]
pub enum RunChange {
    /// Ran fine in the baseline, fails now.
    NowFails {
        /// The run.
        run: RunKey,
        /// Why.
        reason: String,
    },
    /// Failed in the baseline, runs now.
    Fixed(RunKey),
    /// In the baseline, not in the results.
    Missing(RunKey),
    /// In the results, not in the baseline.
    New(RunKey),
    /// Scored over another number of frames than in the baseline (a `--frames` run against a
    /// full baseline): its metrics are not compared, and the comparison fails.
    NotComparable {
        /// The run.
        run: RunKey,
        /// Frames scored in the baseline.
        baseline_frames: usize,
        /// Frames scored now.
        frames: usize,
    },
}

/// The outcome of a comparison.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Comparison {
    /// Every compared metric.
    pub metrics: Vec<MetricChange>,
    /// Run-level changes.
    pub runs: Vec<RunChange>,
    /// Whether missing runs are acceptable.
    pub allow_missing_runs: bool,
}

impl Comparison {
    /// Whether anything regressed beyond tolerance.
    pub fn regressed(&self) -> bool {
        self.metrics
            .iter()
            .any(|m| m.verdict == Verdict::Regression)
            || self.runs.iter().any(|r| self.is_regression(r))
    }

    fn is_regression(&self, change: &RunChange) -> bool {
        match change {
            RunChange::NowFails { .. } | RunChange::NotComparable { .. } => true,
            RunChange::Missing(_) => !self.allow_missing_runs,
            RunChange::Fixed(_) | RunChange::New(_) => false,
        }
    }

    /// Metrics with a given verdict.
    pub fn with_verdict(&self, verdict: Verdict) -> impl Iterator<Item = &MetricChange> {
        self.metrics.iter().filter(move |m| m.verdict == verdict)
    }
}

/// Compares `results` against `baseline`.
pub fn compare(
    baseline: &ResultsFile,
    results: &ResultsFile,
    tolerances: &Tolerances,
) -> Comparison {
    let mut out = Comparison {
        allow_missing_runs: tolerances.allow_missing_runs,
        ..Default::default()
    };
    for base in &baseline.runs {
        let key = base.key();
        let Some(current) = results.run(&key) else {
            out.runs.push(RunChange::Missing(key));
            continue;
        };
        match (base.status, current.status) {
            (RunStatus::Ok, RunStatus::Failed) => {
                out.runs.push(RunChange::NowFails {
                    run: key,
                    reason: current.reason.clone().unwrap_or_default(),
                });
                continue;
            }
            (RunStatus::Failed, RunStatus::Ok) => out.runs.push(RunChange::Fixed(key.clone())),
            (RunStatus::Failed, RunStatus::Failed) => continue,
            (RunStatus::Ok, RunStatus::Ok) => {}
        }
        if base.frames != current.frames {
            out.runs.push(RunChange::NotComparable {
                run: key,
                baseline_frames: base.frames,
                frames: current.frames,
            });
            continue;
        }
        let now: BTreeMap<String, f64> = current.metrics.scalars().into_iter().collect();
        for (metric, before) in base.metrics.scalars() {
            let Some(tol) = tolerances.resolve(&metric) else {
                continue;
            };
            let after = now.get(&metric).copied();
            out.metrics
                .push(judge(key.clone(), metric, before, after, tol));
        }
    }
    for run in &results.runs {
        if baseline.run(&run.key()).is_none() {
            out.runs.push(RunChange::New(run.key()));
        }
    }
    out
}

fn judge(
    run: RunKey,
    metric: String,
    baseline: f64,
    current: Option<f64>,
    tol: Resolved,
) -> MetricChange {
    let allowed = tol.absolute.max(tol.relative * baseline.abs());
    let verdict = match current {
        None if tol.direction == Direction::Neither => Verdict::Changed,
        None => Verdict::Regression,
        Some(c) if (c - baseline).abs() <= 1e-12 * baseline.abs().max(1.0) => Verdict::Unchanged,
        Some(_) if tol.direction == Direction::Neither => Verdict::Changed,
        Some(c) => {
            let worsening = match tol.direction {
                Direction::SmallerIsBetter => c - baseline,
                _ => baseline - c,
            };
            if worsening < 0.0 {
                Verdict::Better
            } else if worsening <= allowed {
                Verdict::WorseWithinTolerance
            } else {
                Verdict::Regression
            }
        }
    };
    MetricChange {
        run,
        metric,
        baseline,
        current,
        allowed,
        verdict,
    }
}

fn fmt_value(v: Option<f64>) -> String {
    v.map_or_else(|| "gone".to_string(), |v| format!("{v:.4}"))
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sections = [
            (Verdict::Regression, "REGRESSIONS (beyond tolerance)"),
            (Verdict::WorseWithinTolerance, "worse, within tolerance"),
            (Verdict::Better, "better"),
            (Verdict::Changed, "changed (no better side)"),
        ];
        for (verdict, title) in sections {
            let rows: Vec<&MetricChange> = self.with_verdict(verdict).collect();
            if rows.is_empty() {
                continue;
            }
            writeln!(f, "{title}: {}", rows.len())?;
            for m in rows {
                writeln!(
                    f,
                    "  {:<45} {:<30} {:>12} -> {:>12}  (allowed {:.4})",
                    m.run.label(),
                    m.metric,
                    fmt_value(Some(m.baseline)),
                    fmt_value(m.current),
                    m.allowed
                )?;
            }
        }
        for change in &self.runs {
            let mark = if self.is_regression(change) {
                "REGRESSION: "
            } else {
                ""
            };
            match change {
                RunChange::NowFails { run, reason } => {
                    writeln!(f, "{mark}{} now fails: {reason}", run.label())?
                }
                RunChange::Fixed(run) => writeln!(f, "{} no longer fails", run.label())?,
                RunChange::Missing(run) => writeln!(
                    f,
                    "{mark}{} is in the baseline but not in the results",
                    run.label()
                )?,
                RunChange::New(run) => writeln!(f, "{} is new (not in the baseline)", run.label())?,
                RunChange::NotComparable {
                    run,
                    baseline_frames,
                    frames,
                } => writeln!(
                    f,
                    "{mark}{} is not comparable: {frames} frames scored against {baseline_frames} \
                     in the baseline; rerun without --frames (or with the baseline's count)",
                    run.label()
                )?,
            }
        }
        let unchanged = self.with_verdict(Verdict::Unchanged).count();
        writeln!(
            f,
            "{} metric(s) compared, {unchanged} unchanged; {}",
            self.metrics.len(),
            if self.regressed() {
                "REGRESSION"
            } else {
                "no regression"
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerances_parse_and_resolve() {
        let text = r#"
            [default]
            relative = 0.1
            [metrics.palm_err_cm_mean]
            absolute = 0.5
            [metrics.ms_per_frame_p95]
            ignore = true
            [metrics.custom]
            direction = "bigger_is_better"
        "#;
        let t = Tolerances::parse(text, Path::new("t.toml")).unwrap_or_default();
        let palm = t.resolve("palm_err_cm_mean");
        assert_eq!(
            palm,
            Some(Resolved {
                absolute: 0.5,
                relative: 0.1,
                direction: Direction::SmallerIsBetter
            })
        );
        assert_eq!(t.resolve("ms_per_frame_p95"), None);
        assert_eq!(
            t.resolve("ms_per_frame_median").map(|r| r.relative),
            Some(1.0)
        );
        assert_eq!(
            t.resolve("custom").map(|r| r.direction),
            Some(Direction::BiggerIsBetter)
        );
        assert_eq!(t.resolve("unknown_metric"), None);
    }

    #[test]
    fn bad_tolerances_are_refused_with_the_field() {
        let e = Tolerances::parse("[default]\nrelative = -1\n", Path::new("t.toml"));
        assert!(
            matches!(e, Err(EvalError::Toml { ref message, .. }) if message.contains("relative"))
        );
        let e = Tolerances::parse("[defaults]\n", Path::new("t.toml"));
        assert!(e.is_err());
    }
}
