//! Scores as JSON for benchmark dashboards (github-action-benchmark's "custom" tools).
//!
//! [`write_dashboard`] with a path such as `results/latest/dashboard.json` writes three files:
//! - `dashboard.json`: every entry, `{"name", "unit", "value", "direction"}` with direction
//!   `smaller_is_better` or `bigger_is_better`;
//! - `dashboard-smaller.json`: `{"name", "unit", "value"}` entries for the tool
//!   `customSmallerIsBetter` (errors, times, losses);
//! - `dashboard-bigger.json`: the same for `customBiggerIsBetter` (AUC, accuracies, MOTA, fps).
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

/// An entry of the combined file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DirectedEntry {
    /// The entry.
    #[serde(flatten)]
    pub entry: DashboardEntry,
    /// Which way is better.
    pub direction: Direction,
}

/// Writes the combined file at `path` and the two per-direction files beside it
/// (`<stem>-smaller.json`, `<stem>-bigger.json`); returns the three paths.
pub fn write_dashboard(path: &Path, results: &ResultsFile) -> Result<[PathBuf; 3], EvalError> {
    let d = dashboard(results);
    let write =
        |path: PathBuf, json: Result<String, serde_json::Error>| -> Result<PathBuf, EvalError> {
            let json = json.map_err(|source| EvalError::Json {
                path: path.clone(),
                source,
            })?;
            write_atomic(&path, json.as_bytes())?;
            Ok(path)
        };
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("dashboard");
    let sibling = |suffix: &str| path.with_file_name(format!("{stem}-{suffix}.json"));
    let combined: Vec<DirectedEntry> = d
        .smaller_is_better
        .iter()
        .map(|e| (e, Direction::SmallerIsBetter))
        .chain(
            d.bigger_is_better
                .iter()
                .map(|e| (e, Direction::BiggerIsBetter)),
        )
        .map(|(entry, direction)| DirectedEntry {
            entry: entry.clone(),
            direction,
        })
        .collect();
    Ok([
        write(path.to_path_buf(), serde_json::to_string_pretty(&combined))?,
        write(
            sibling("smaller"),
            serde_json::to_string_pretty(&d.smaller_is_better),
        )?,
        write(
            sibling("bigger"),
            serde_json::to_string_pretty(&d.bigger_is_better),
        )?,
    ])
}
