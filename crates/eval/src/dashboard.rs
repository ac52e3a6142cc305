//! Scores as JSON for benchmark dashboards (github-action-benchmark's "custom" tools).
//!
//! Two files, one per direction, each a JSON array of `{"name", "unit", "value"}`:
//! - `benchmark-smaller.json` for the tool `customSmallerIsBetter` (errors, times, losses);
//! - `benchmark-bigger.json` for the tool `customBiggerIsBetter` (AUC, accuracies, MOTA, fps).
//!
//! Every scalar metric of every `ok` run with a direction in the catalogue is exported, named
//! `<scenario>/<tracker>/seed<seed>/<metric>`. Failed runs are left out (the comparison, not
//! the dashboard, reports failures).

use crate::error::EvalError;
use crate::metrics::{Direction, metric_spec};
use crate::results::{ResultsFile, RunStatus, write_atomic};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One dashboard value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DashboardEntry {
    /// `<scenario>/<tracker>/seed<seed>/<metric>`.
    pub name: String,
    /// The metric's unit.
    pub unit: String,
    /// The value.
    pub value: f64,
}

/// The entries of each direction.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dashboard {
    /// For `customSmallerIsBetter`.
    pub smaller_is_better: Vec<DashboardEntry>,
    /// For `customBiggerIsBetter`.
    pub bigger_is_better: Vec<DashboardEntry>,
}

/// The dashboard entries of `results`.
pub fn dashboard(results: &ResultsFile) -> Dashboard {
    let mut out = Dashboard::default();
    for run in results.runs.iter().filter(|r| r.status == RunStatus::Ok) {
        for (metric, value) in run.metrics.scalars() {
            let Some(spec) = metric_spec(&metric) else {
                continue;
            };
            let entry = DashboardEntry {
                name: format!(
                    "{}/{}/seed{}/{}",
                    run.scenario, run.tracker, run.seed, metric
                ),
                unit: spec.unit.to_string(),
                value,
            };
            match spec.direction {
                Direction::SmallerIsBetter => out.smaller_is_better.push(entry),
                Direction::BiggerIsBetter => out.bigger_is_better.push(entry),
                Direction::Neither => {}
            }
        }
    }
    out
}

/// Writes `benchmark-smaller.json` and `benchmark-bigger.json` into `dir`; returns their paths.
pub fn write_dashboard(dir: &Path, results: &ResultsFile) -> Result<[PathBuf; 2], EvalError> {
    let d = dashboard(results);
    let write = |name: &str, entries: &[DashboardEntry]| -> Result<PathBuf, EvalError> {
        let path = dir.join(name);
        let json = serde_json::to_string_pretty(entries).map_err(|source| EvalError::Json {
            path: path.clone(),
            source,
        })?;
        write_atomic(&path, json.as_bytes())?;
        Ok(path)
    };
    Ok([
        write("benchmark-smaller.json", &d.smaller_is_better)?,
        write("benchmark-bigger.json", &d.bigger_is_better)?,
    ])
}
