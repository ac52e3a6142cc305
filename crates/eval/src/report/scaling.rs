//! The scaling part of the report: how cost and error grow with the work.
//!
//! - Against the body's degrees of freedom: every run that estimates an articulated state,
//!   placed at its scenario's DOF (results.json `scenarios`), one line per tracker: CPU per
//!   frame and the mean 3-D keypoint error (MPJPE, the one error every body has in the same
//!   unit). A tracker family tracks its own bodies, so most lines are short; the table beside
//!   the figures gives every point.
//! - Against each declared sweep's parameter: a scenario sweep (image size, occluder radius)
//!   draws one line per tracker, a tracker sweep (iterations, particles: the suite's own
//!   `[[variant]]`s) one line per scenario; each gets the main error with its 95 % CI band and
//!   the CPU per frame with the seeds' range as its band.
//!
//! Cost is the per-run median thread CPU time per frame in units of the run's calibration
//! frame (`xref_cpu_median`), which compares across machines; files without it fall back to
//! CPU milliseconds, then to wall-clock milliseconds, and the axis says which. Reference
//! baselines have no cost worth drawing (the oracle adds noise to the truth), so they appear
//! in the error figures only, dashed.
//!
//! This module reads results only; it computes nothing the scorer has not recorded.

use super::study::{Cell, slug};
use super::svg::{LineChart, Series};
use super::{Block, Table};
use crate::metrics::Metrics;
use crate::results::{ResultsFile, RunRecord, RunStatus, Sweep};
use crate::stats::{mean, median};
use std::collections::BTreeMap;

/// Which per-run cost figure the report draws.
#[derive(Clone, Copy, Debug)]
struct Cost {
    label: &'static str,
    get: fn(&Metrics) -> Option<f64>,
}

const COSTS: [Cost; 3] = [
    Cost {
        label: "CPU per frame (x reference frame)",
        get: |m| m.xref_cpu_median,
    },
    Cost {
        label: "CPU per frame (ms)",
        get: |m| m.ms_cpu_median,
    },
    Cost {
        label: "wall time per frame (ms)",
        get: |m| m.ms_per_frame_median,
    },
];

/// The first cost figure every ok non-reference run has (`None`: no run has any).
fn cost_of(results: &ResultsFile) -> Option<Cost> {
    let runs: Vec<&RunRecord> = ok_trackers(results).collect();
    COSTS
        .into_iter()
        .find(|c| !runs.is_empty() && runs.iter().all(|r| (c.get)(&r.metrics).is_some()))
}

fn ok_trackers(results: &ResultsFile) -> impl Iterator<Item = &RunRecord> {
    results
        .runs
        .iter()
        .filter(|r| r.status == RunStatus::Ok && !r.protocol.reference)
}

/// Median, min and max over the ok seeds of (scenario, tracker).
fn seed_cost(results: &ResultsFile, cost: Cost, scenario: &str, tracker: &str) -> Option<[f64; 3]> {
    let values: Vec<f64> = ok_trackers(results)
        .filter(|r| r.scenario == scenario && r.tracker == tracker)
        .filter_map(|r| (cost.get)(&r.metrics))
        .collect();
    crate::stats::median_and_range(&values)
}

/// Every scaling figure the results support.
pub(super) fn scaling_blocks(results: &ResultsFile, cells: &[Cell]) -> Vec<Block> {
    let cost = cost_of(results);
    let mut out = dof_blocks(results, cost);
    for sweep in &results.sweeps {
        out.extend(sweep_blocks(results, cells, cost, sweep));
    }
    if out.is_empty() {
        return out;
    }
    let mut head = vec![
        Block::Heading(2, "Scaling".into()),
        Block::Paragraph(match cost {
            Some(c) => format!(
                "How cost and error grow with the work. Cost: the median over seeds of each run's {}; bands span the seeds' range. Errors carry their 95% CI. Reference baselines appear in the error figures only (dashed).",
                c.label
            ),
            None => "How error grows with the work (no run recorded a per-frame time, so there are no cost figures).".into(),
        }),
    ];
    head.append(&mut out);
    head
}

/// A chart, or a note saying why it is left out (fewer than 2 distinct x values).
fn figure(file: String, chart: LineChart) -> Block {
    if chart.distinct_x() < 2 {
        return Block::Paragraph(format!(
            "Left out: `{}` would have fewer than 2 distinct {} values.",
            chart.title, chart.x_label
        ));
    }
    Block::Figure {
        file,
        svg: chart.to_svg(),
        csv: chart.to_csv(),
    }
}

/// One point of a tracker on a body size: cost and MPJPE, over the scenarios of that DOF.
#[derive(Clone, Debug, Default)]
struct DofPoint {
    scenarios: Vec<String>,
    cost: Vec<f64>,
    error_mm: Vec<f64>,
}

/// Cost and MPJPE against the body's DOF, one line per tracker.
fn dof_blocks(results: &ResultsFile, cost: Option<Cost>) -> Vec<Block> {
    let dof: BTreeMap<&str, (usize, &str)> = results
        .scenarios
        .iter()
        .map(|s| (s.name.as_str(), (s.dof, s.model.as_str())))
        .collect();
    // tracker -> dof -> point, from every ok run that scores an articulated state
    let mut lines: BTreeMap<(bool, &str), BTreeMap<usize, DofPoint>> = BTreeMap::new();
    let mut models: BTreeMap<usize, Vec<&str>> = BTreeMap::new();
    for run in results.runs.iter().filter(|r| r.status == RunStatus::Ok) {
        let (Some(&(d, model)), Some(error)) = (
            dof.get(run.scenario.as_str()),
            run.metrics.keypoint_err_mm_mean,
        ) else {
            continue;
        };
        let names = models.entry(d).or_default();
        if !names.contains(&model) {
            names.push(model);
        }
        let point = lines
            .entry((run.protocol.reference, run.tracker.as_str()))
            .or_default()
            .entry(d)
            .or_default();
        if !point.scenarios.contains(&run.scenario) {
            point.scenarios.push(run.scenario.clone());
        }
        point.error_mm.push(error);
        if let Some(c) = cost.and_then(|c| (c.get)(&run.metrics)) {
            point.cost.push(c);
        }
    }
    if models.len() < 2 {
        return Vec::new();
    }
    let series = |value: fn(&DofPoint) -> Option<f64>, references: bool| -> Vec<Series> {
        lines
            .iter()
            .filter(|((reference, _), _)| references || !*reference)
            .map(|((reference, tracker), points)| Series {
                name: tracker.to_string(),
                points: points
                    .iter()
                    .map(|(d, p)| (*d as f64, value(p).unwrap_or(f64::NAN)))
                    .collect(),
                dashed: *reference,
                band: Vec::new(),
            })
            .filter(|s| s.points.iter().any(|(_, y)| y.is_finite()))
            .collect()
    };
    let bodies = models
        .iter()
        .map(|(d, names)| format!("{} ({d})", names.join(", ")))
        .collect::<Vec<_>>()
        .join(", ");
    let mut out = vec![
        Block::Heading(3, "Against the body's degrees of freedom".into()),
        Block::Paragraph(format!(
            "Bodies (DOF of the state, a free base counting 6): {bodies}. Each point is a tracker's median cost and mean MPJPE over its runs on the scenarios of that body; each family tracks its own bodies, so most lines are short."
        )),
    ];
    if let Some(c) = cost {
        out.push(figure(
            "figures/scaling_dof_cost.svg".into(),
            LineChart {
                title: format!("{} vs DOF", c.label),
                x_label: "degrees of freedom".into(),
                y_label: c.label.into(),
                series: series(|p| median(&p.cost), false),
                y_from_zero: true,
                markers: true,
            },
        ));
    }
    out.push(figure(
        "figures/scaling_dof_error.svg".into(),
        LineChart {
            title: "3-D keypoint error (MPJPE) vs DOF".into(),
            x_label: "degrees of freedom".into(),
            y_label: "MPJPE (mm)".into(),
            series: series(|p| mean(&p.error_mm), true),
            y_from_zero: true,
            markers: true,
        },
    ));
    let mut rows = Vec::new();
    for ((reference, tracker), points) in &lines {
        for (d, p) in points {
            rows.push(vec![
                format!("{tracker}{}", if *reference { " (reference)" } else { "" }),
                d.to_string(),
                p.scenarios.join(" "),
                median(&p.cost).map_or_else(|| "–".into(), |v| format!("{v:.3}")),
                mean(&p.error_mm).map_or_else(|| "–".into(), |v| format!("{v:.1}")),
            ]);
        }
    }
    out.push(Block::Table(Table {
        name: "scaling_dof".into(),
        header: vec![
            "tracker".into(),
            "DOF".into(),
            "scenarios".into(),
            cost.map_or("cost", |c| c.label).into(),
            "MPJPE (mm)".into(),
        ],
        rows,
    }));
    out
}

/// One member point of a sweep: its x value, the line it belongs to, and the run it reads.
struct Member<'a> {
    x: f64,
    line: &'a str,
    scenario: &'a str,
    tracker: &'a str,
}

/// The members of `sweep` that ran: (value, line, scenario, tracker). A scenario sweep has a
/// line per tracker, a tracker sweep a line per scenario.
fn members<'a>(sweep: &'a Sweep, cells: &[Cell<'a>]) -> Vec<Member<'a>> {
    let mut out = Vec::new();
    for c in cells {
        if sweep.over_trackers() {
            let drawn =
                sweep.scenarios.is_empty() || sweep.scenarios.iter().any(|s| s == c.scenario);
            if let Some(i) = sweep.trackers.iter().position(|t| t == c.tracker)
                && drawn
            {
                out.push(Member {
                    x: sweep.values[i],
                    line: c.scenario,
                    scenario: c.scenario,
                    tracker: c.tracker,
                });
            }
        } else if let Some(i) = sweep.scenarios.iter().position(|s| s == c.scenario) {
            out.push(Member {
                x: sweep.values[i],
                line: c.tracker,
                scenario: c.scenario,
                tracker: c.tracker,
            });
        }
    }
    out.sort_by(|a, b| {
        (a.line, a.x)
            .partial_cmp(&(b.line, b.x))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out
}

/// A sweep's figures: the main error with CI bands and the cost with the seeds' range.
fn sweep_blocks(
    results: &ResultsFile,
    cells: &[Cell],
    cost: Option<Cost>,
    sweep: &Sweep,
) -> Vec<Block> {
    let members = members(sweep, cells);
    let cell = |m: &Member| {
        cells
            .iter()
            .find(|c| c.scenario == m.scenario && c.tracker == m.tracker)
    };
    let Some(main) = members.iter().find_map(&cell).map(|c| c.main) else {
        return Vec::new();
    };
    let mut lines: BTreeMap<&str, Vec<&Member>> = BTreeMap::new();
    for m in &members {
        lines.entry(m.line).or_default().push(m);
    }
    // a line of one member (a tracker that ran on one member scenario, a scenario that only
    // one member tracker ran) is a point, not a curve: left out, and said so
    let points_only: Vec<&str> = lines
        .iter()
        .filter(|(_, points)| points.len() < 2)
        .map(|(line, _)| *line)
        .collect();
    lines.retain(|_, points| points.len() >= 2);
    // a tracker line is named as everywhere in the report, a scenario line by the scenario
    let name = |line: &str| -> String {
        cells
            .iter()
            .find(|c| !sweep.over_trackers() && c.tracker == line)
            .map_or_else(|| line.to_string(), |c| c.name.clone())
    };
    let error_series: Vec<Series> = lines
        .iter()
        .filter_map(|(line, points)| {
            let cells: Vec<&Cell> = points.iter().filter_map(|m| cell(m)).collect();
            let first = cells.first()?;
            let ci = |c: &Cell, f: fn(&crate::inference::Interval) -> f64| {
                c.ci.as_ref().map_or(f64::NAN, f)
            };
            Some(Series {
                name: name(line),
                points: points
                    .iter()
                    .zip(&cells)
                    .map(|(m, c)| (m.x, ci(c, |i| i.estimate)))
                    .collect(),
                band: cells
                    .iter()
                    .map(|c| (ci(c, |i| i.lo), ci(c, |i| i.hi)))
                    .collect(),
                dashed: first.reference,
            })
        })
        .collect();
    let what = if sweep.over_trackers() {
        format!(
            "members {} (one line per scenario)",
            sweep.trackers.join(", ")
        )
    } else {
        format!(
            "members {} (one line per tracker)",
            sweep.scenarios.join(", ")
        )
    };
    let mut out = vec![
        Block::Heading(3, format!("{}: against {}", sweep.name, sweep.parameter)),
        Block::Paragraph(format!(
            "The {} sweep over {}: {what}, at {} = {}.",
            if sweep.over_trackers() {
                "tracker"
            } else {
                "scenario"
            },
            sweep.parameter,
            sweep.parameter,
            sweep
                .values
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )),
    ];
    if !points_only.is_empty() {
        out.push(Block::Paragraph(format!(
            "Left out, a single member each: {}.",
            points_only.join(", ")
        )));
    }
    out.push(figure(
        format!("figures/sweep_{}.svg", slug(&sweep.name)),
        LineChart {
            title: format!(
                "{}: {} vs {} (95% CI bands)",
                sweep.name, main.label, sweep.parameter
            ),
            x_label: sweep.parameter.clone(),
            y_label: format!("{} ({})", main.label, main.unit),
            series: error_series,
            y_from_zero: true,
            markers: true,
        },
    ));
    if let Some(c) = cost {
        let cost_series: Vec<Series> = lines
            .iter()
            .filter_map(|(line, points)| {
                let values: Vec<Option<[f64; 3]>> = points
                    .iter()
                    .map(|m| seed_cost(results, c, m.scenario, m.tracker))
                    .collect();
                values.iter().any(Option::is_some).then(|| Series {
                    name: name(line),
                    points: points
                        .iter()
                        .zip(&values)
                        .map(|(m, v)| (m.x, v.map_or(f64::NAN, |v| v[0])))
                        .collect(),
                    band: values
                        .iter()
                        .map(|v| v.map_or((f64::NAN, f64::NAN), |v| (v[1], v[2])))
                        .collect(),
                    dashed: false,
                })
            })
            .collect();
        out.push(figure(
            format!("figures/sweep_{}_cost.svg", slug(&sweep.name)),
            LineChart {
                title: format!("{}: {} vs {}", sweep.name, c.label, sweep.parameter),
                x_label: sweep.parameter.clone(),
                y_label: c.label.into(),
                series: cost_series,
                y_from_zero: true,
                markers: true,
            },
        ));
    }
    out
}
