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
//! [timing]                        # every timing metric (wall, CPU, normalised)
//! relative = 1.0                  # machine-dependent: only a doubling is a regression
//!
//! same_machine_calibration = 0.25 # (top level) see "Timings" below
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
//!
//! Timings: when both files carry a `machine` record of the same computer (host, CPU model,
//! cores) whose calibration figures agree within `same_machine_calibration` (a share), the
//! wall-clock and CPU timings are judged in milliseconds and the normalised ones are skipped;
//! otherwise only the normalised timings (`xref_*`, CPU time in units of each run's own
//! calibration workload) are judged, and the comparison says why. Files without a machine
//! record (older schema, scored from outside) are judged in milliseconds. When the two files'
//! suite fingerprints differ the comparison says which parts changed.

use crate::error::EvalError;
use crate::metrics::{Direction, Timing, metric_spec};
use crate::provenance::Machine;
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
    /// How far (share) the calibration figures of two runs on the same computer may differ
    /// for their timings to be judged in milliseconds.
    #[serde(default = "default_same_machine_calibration")]
    pub same_machine_calibration: f64,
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

fn default_same_machine_calibration() -> f64 {
    0.25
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
            same_machine_calibration: default_same_machine_calibration(),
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
        if !(t.same_machine_calibration.is_finite() && t.same_machine_calibration >= 0.0) {
            return Err(EvalError::Toml {
                path: path.to_path_buf(),
                message: "`same_machine_calibration` must be a finite number >= 0".to_string(),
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
        let level = if spec.is_some_and(|s| s.timing.is_some()) {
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

impl MetricChange {
    /// Whether the metric is a timing.
    pub fn is_timing(&self) -> bool {
        metric_spec(&self.metric).is_some_and(|s| s.timing.is_some())
    }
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

/// The units timings are judged in.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum TimingBasis {
    /// Wall-clock and CPU milliseconds (the same machine, or no machine records).
    #[default]
    Milliseconds,
    /// CPU time in units of each run's calibration workload.
    Normalised,
}

impl TimingBasis {
    /// Whether metrics of `clock` are judged on this basis.
    fn judges(&self, clock: Timing) -> bool {
        match self {
            TimingBasis::Milliseconds => clock != Timing::Normalised,
            TimingBasis::Normalised => clock == Timing::Normalised,
        }
    }
}

/// The basis for two files' machine records, with the sentence that explains it.
pub fn timing_basis(
    baseline: Option<&Machine>,
    current: Option<&Machine>,
    same_machine_calibration: f64,
) -> (TimingBasis, String) {
    let (Some(b), Some(c)) = (baseline, current) else {
        return (
            TimingBasis::Milliseconds,
            "timings judged in milliseconds: a file has no machine record".to_string(),
        );
    };
    let (cb, cc) = (b.calibration.ms_cpu_median, c.calibration.ms_cpu_median);
    if !(cb > 0.0 && cc > 0.0) {
        return (
            TimingBasis::Milliseconds,
            "timings judged in milliseconds: a machine record has no calibration".to_string(),
        );
    }
    let calibration = format!("calibration {cb:.3} ms -> {cc:.3} ms");
    if !b.same_computer(c) {
        return (
            TimingBasis::Normalised,
            format!(
                "timings judged in units of each run's calibration (x reference): the machines \
                 differ ({} -> {}; {calibration})",
                b.label(),
                c.label()
            ),
        );
    }
    if (cc / cb - 1.0).abs() > same_machine_calibration {
        return (
            TimingBasis::Normalised,
            format!(
                "timings judged in units of each run's calibration (x reference): same \
                 machine, but its speed moved ({calibration}, beyond {:.0} %)",
                same_machine_calibration * 100.0
            ),
        );
    }
    (
        TimingBasis::Milliseconds,
        format!(
            "timings judged in milliseconds: the same machine ({}; {calibration})",
            c.label()
        ),
    )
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
    /// The units timings were judged in.
    pub timing_basis: TimingBasis,
    /// What the reader must know first: the timing basis and why, fingerprint differences.
    pub notes: Vec<String>,
}

impl Comparison {
    /// Whether anything regressed beyond tolerance.
    pub fn regressed(&self) -> bool {
        self.metrics
            .iter()
            .any(|m| m.verdict == Verdict::Regression)
            || self.runs.iter().any(|r| self.is_regression(r))
    }

    /// Whether anything but a timing regressed beyond tolerance (accuracy, failed, missing
    /// or incomparable runs).
    pub fn regressed_beyond_timing(&self) -> bool {
        self.metrics
            .iter()
            .any(|m| m.verdict == Verdict::Regression && !m.is_timing())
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
    let (timing_basis, basis_note) = timing_basis(
        baseline.machine.as_ref(),
        results.machine.as_ref(),
        tolerances.same_machine_calibration,
    );
    let mut out = Comparison {
        allow_missing_runs: tolerances.allow_missing_runs,
        timing_basis,
        notes: vec![basis_note],
        ..Default::default()
    };
    out.notes.extend(fingerprint_note(baseline, results));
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
            let clock = metric_spec(&metric).and_then(|s| s.timing);
            if clock.is_some_and(|c| !out.timing_basis.judges(c)) {
                continue;
            }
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

/// What the fingerprints say, when both files have one and they differ.
fn fingerprint_note(baseline: &ResultsFile, results: &ResultsFile) -> Option<String> {
    let (b, r) = (
        baseline.fingerprint.as_ref()?,
        results.fingerprint.as_ref()?,
    );
    let changes = b.differences(r);
    (!changes.is_empty()).then(|| {
        format!(
            "the suite fingerprints differ ({} -> {}): {}; accuracy changes may come from the \
             inputs, not the code",
            b.hash,
            r.hash,
            changes.join(", ")
        )
    })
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
        for note in &self.notes {
            writeln!(f, "note: {note}")?;
        }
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
