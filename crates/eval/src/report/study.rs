//! The study part of the report, the part a reader wants first: the main error of every
//! tracker on every scenario with its confidence interval ([`Cell`]), the overview figure
//! (scenario groups as panels, references as bands), a leaderboard per group, the matrix of
//! pairwise comparisons per group, and every declared sweep as one curve with CI bands.
//!
//! A scenario's group is the sweep it belongs to, else its name up to the first `_`
//! (`hand20`, `hand27`, `kuka`, `mouse`), split further by the main error's unit so that a
//! panel has one axis.

use super::svg::{IntervalChart, IntervalPanel, IntervalPoint, csv_field, num};
use super::{Block, MainError, Table, display_name, grouped, main_error_of};
use crate::inference::{BlockScheme, Bootstrap, Interval};
use crate::pairwise::{PairwiseRequest, ScenarioComparison, compare_trackers, shared_scenarios};
use crate::results::RunKey;
use crate::results::{ResultsFile, RunRecord, RunStatus, Sweep};
use crate::score::FrameRecord;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

/// The main error of one tracker on one scenario, over its ok seeds.
#[derive(Clone, Debug)]
pub(super) struct Cell<'a> {
    pub scenario: &'a str,
    pub tracker: &'a str,
    pub name: String,
    pub reference: bool,
    pub main: &'static MainError,
    /// Mean with its 95 % CI (`None`: no ok run with a value).
    pub ci: Option<Interval>,
    /// How the CI was made (`seeds and blocks of frames`, `seeds`, `none`).
    pub basis: &'static str,
    pub ms_median: Option<f64>,
}

/// The main error's CI of the ok runs `runs`: the two-level bootstrap (seeds, then moving
/// blocks of frames within each drawn seed) when per-frame records exist, else the iid
/// bootstrap over the runs' means when there are at least 2, else none.
fn main_ci(
    frames: &BTreeMap<RunKey, Vec<FrameRecord>>,
    runs: &[&RunRecord],
    main: &MainError,
    name: &str,
) -> (Option<Interval>, &'static str) {
    let series: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| {
            frames
                .get(&r.key())
                .map(|f| {
                    f.iter()
                        .filter_map(main.frame)
                        .filter(|v| v.is_finite())
                        .collect()
                })
                .unwrap_or_default()
        })
        .filter(|s: &Vec<f64>| !s.is_empty())
        .collect();
    let bootstrap = Bootstrap::default();
    if let Some(shortest) = series.iter().map(Vec::len).min() {
        let slices: Vec<&[f64]> = series.iter().map(Vec::as_slice).collect();
        let ci = bootstrap.two_level_mean(&slices, BlockScheme::default_for(shortest), name);
        return (ci, "seeds and blocks of frames");
    }
    let means: Vec<f64> = runs
        .iter()
        .filter_map(|r| (main.mean)(&r.metrics))
        .collect();
    match means.len() {
        0 => (None, "none"),
        1 => (
            Some(Interval {
                estimate: means[0],
                lo: f64::NAN,
                hi: f64::NAN,
            }),
            "none",
        ),
        _ => (bootstrap.iid_mean(&means, name), "seeds"),
    }
}

/// Every (scenario, tracker) cell, in scenario then tracker order.
pub(super) fn cells<'a>(
    results: &'a ResultsFile,
    frames: &BTreeMap<RunKey, Vec<FrameRecord>>,
) -> Vec<Cell<'a>> {
    let mut out = Vec::new();
    for (scenario, trackers) in grouped(results) {
        let all: Vec<&RunRecord> = trackers.values().flatten().copied().collect();
        let main = main_error_of(&all);
        for (tracker, runs) in trackers {
            let ok: Vec<&RunRecord> = runs
                .iter()
                .copied()
                .filter(|r| r.status == RunStatus::Ok)
                .collect();
            let (ci, basis) = main_ci(frames, &ok, main, &format!("summary/{scenario}/{tracker}"));
            let ms: Vec<f64> = ok
                .iter()
                .filter_map(|r| r.metrics.ms_per_frame_median)
                .collect();
            out.push(Cell {
                scenario,
                tracker,
                name: display_name(runs[0]),
                reference: runs[0].protocol.reference,
                main,
                ci,
                basis,
                ms_median: crate::stats::median(&ms),
            });
        }
    }
    out
}

/// `1.23 [1.01, 1.45]`, or the mean alone without an interval.
pub(super) fn ci_label(ci: Option<&Interval>, decimals: usize) -> String {
    match ci {
        None => "–".into(),
        Some(i) if i.lo.is_finite() && i.hi.is_finite() => i.label(decimals),
        Some(i) => format!("{:.decimals$}", i.estimate),
    }
}

/// A scenario group: its label and its scenarios in order.
#[derive(Clone, Debug)]
pub(super) struct Group<'a> {
    pub label: String,
    pub slug: String,
    pub main: &'static MainError,
    pub scenarios: Vec<&'a str>,
}

pub(super) fn slug(text: &str) -> String {
    text.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// The scenario groups of `cells` (see the module documentation).
pub(super) fn groups<'a>(cells: &[Cell<'a>], sweeps: &[Sweep]) -> Vec<Group<'a>> {
    let mut out: BTreeMap<(String, &'static str), Group<'a>> = BTreeMap::new();
    for c in cells {
        let family = sweeps
            .iter()
            .find(|s| s.member_scenarios().iter().any(|m| m == c.scenario))
            .map_or_else(
                || {
                    c.scenario
                        .split('_')
                        .next()
                        .unwrap_or(c.scenario)
                        .to_string()
                },
                |s| s.name.clone(),
            );
        let group = out
            .entry((family.clone(), c.main.unit))
            .or_insert_with(|| Group {
                label: format!("{family}: {} ({})", c.main.label, c.main.unit),
                slug: slug(&format!("{family}_{}", c.main.unit)),
                main: c.main,
                scenarios: Vec::new(),
            });
        if !group.scenarios.contains(&c.scenario) {
            group.scenarios.push(c.scenario);
        }
    }
    out.into_values().collect()
}

/// The overview: one panel per group, one row per scenario, every tracker's main error with
/// its CI; reference baselines drawn as bands.
pub(super) fn overview_blocks(cells: &[Cell], groups: &[Group]) -> Vec<Block> {
    let trackers: BTreeMap<&str, (String, bool)> = cells
        .iter()
        .map(|c| (c.tracker, (c.name.clone(), c.reference)))
        .collect();
    let index: BTreeMap<&str, usize> = trackers.keys().enumerate().map(|(i, t)| (*t, i)).collect();
    let panels = groups
        .iter()
        .map(|g| IntervalPanel {
            title: g.label.clone(),
            value_label: format!("{} ({})", g.main.label, g.main.unit),
            rows: g.scenarios.iter().map(|s| s.to_string()).collect(),
            points: cells
                .iter()
                .filter_map(|c| {
                    let row = g.scenarios.iter().position(|s| *s == c.scenario)?;
                    let ci = c.ci.filter(|_| c.main.unit == g.main.unit)?;
                    Some(IntervalPoint {
                        row,
                        series: index[c.tracker],
                        estimate: ci.estimate,
                        lo: if ci.lo.is_finite() {
                            ci.lo
                        } else {
                            ci.estimate
                        },
                        hi: if ci.hi.is_finite() {
                            ci.hi
                        } else {
                            ci.estimate
                        },
                    })
                })
                .collect(),
        })
        .collect();
    let chart = IntervalChart {
        title: "Main error per tracker and scenario (mean, 95% CI)".into(),
        series: trackers.into_values().collect(),
        panels,
    };
    vec![
        Block::Heading(2, "Overview".into()),
        Block::Paragraph(
            "Main error of every tracker on every scenario: the mean over all frames of the seeds that ran ok, with a 95% two-level bootstrap interval (seeds drawn with replacement, then moving blocks of round(n^(1/3)) frames within each drawn seed; 2000 resamples, seeded, so the same bytes every time). Reference baselines (oracle, frozen) are the shaded bands: a tracker inside the oracle's band is as good as the keypoint detector's Cramér-Rao floor allows, one inside the frozen band does no better than not tracking. Panels with values spanning more than a factor 20 are on a log scale.".into(),
        ),
        Block::Figure {
            file: "figures/overview.svg".into(),
            svg: chart.to_svg(),
            csv: chart.to_csv(),
        },
    ]
}

/// Ranks of the non-reference trackers on one scenario by their estimate (1 = lowest error).
fn ranks<'c>(cells: &[&'c Cell<'c>]) -> BTreeMap<&'c str, usize> {
    let mut ranked: Vec<&&Cell> = cells
        .iter()
        .filter(|c| !c.reference && c.ci.is_some())
        .collect();
    ranked.sort_by(|a, b| {
        let e = |c: &Cell| c.ci.map_or(f64::INFINITY, |i| i.estimate);
        e(a).total_cmp(&e(b)).then(a.tracker.cmp(b.tracker))
    });
    ranked
        .iter()
        .enumerate()
        .map(|(i, c)| (c.tracker, i + 1))
        .collect()
}

/// A leaderboard table per group.
pub(super) fn leaderboard_blocks(cells: &[Cell], groups: &[Group]) -> Vec<Block> {
    let mut out = vec![
        Block::Heading(2, "Leaderboards".into()),
        Block::Paragraph(
            "Per scenario group: trackers ordered by their mean rank among the non-reference trackers over the group's scenarios (1 = lowest main error), then by the mean over those scenarios of their mean main error; `best on` counts the scenarios where the tracker ranked first. Compare mean errors only between trackers that ran the same scenarios. Reference baselines are listed last, unranked.".into(),
        ),
    ];
    for g in groups {
        let in_group: Vec<&Cell> = cells
            .iter()
            .filter(|c| g.scenarios.contains(&c.scenario) && c.main.unit == g.main.unit)
            .collect();
        let scenario_ranks: Vec<BTreeMap<&str, usize>> = g
            .scenarios
            .iter()
            .map(|s| {
                let here: Vec<&Cell> = in_group
                    .iter()
                    .copied()
                    .filter(|c| c.scenario == *s)
                    .collect();
                ranks(&here)
            })
            .collect();
        let trackers: BTreeSet<&str> = in_group.iter().map(|c| c.tracker).collect();
        let mut rows: Vec<(bool, f64, f64, Vec<String>)> = trackers
            .iter()
            .map(|t| {
                let mine: Vec<&&Cell> = in_group.iter().filter(|c| c.tracker == *t).collect();
                let reference = mine.iter().any(|c| c.reference);
                let estimates: Vec<f64> = mine
                    .iter()
                    .filter_map(|c| c.ci.map(|i| i.estimate))
                    .collect();
                let mean_error = crate::stats::mean(&estimates).unwrap_or(f64::NAN);
                let my_ranks: Vec<f64> = scenario_ranks
                    .iter()
                    .filter_map(|r| r.get(t).map(|k| *k as f64))
                    .collect();
                let mean_rank = crate::stats::mean(&my_ranks);
                let best = scenario_ranks
                    .iter()
                    .filter(|r| r.get(t) == Some(&1))
                    .count();
                let ms: Vec<f64> = mine.iter().filter_map(|c| c.ms_median).collect();
                let row = vec![
                    String::new(),
                    mine[0].name.clone(),
                    format!("{}/{}", estimates.len(), g.scenarios.len()),
                    super::cell(Some(mean_error).filter(|v| v.is_finite()), 3),
                    mean_rank.map_or_else(|| "–".into(), |r| format!("{r:.2}")),
                    if reference {
                        "–".into()
                    } else {
                        best.to_string()
                    },
                    super::cell(crate::stats::median(&ms), 2),
                ];
                (
                    reference,
                    mean_rank.unwrap_or(f64::INFINITY),
                    mean_error,
                    row,
                )
            })
            .collect();
        rows.sort_by(|a, b| {
            a.0.cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.total_cmp(&b.2))
        });
        let mut rank = 0;
        let rows: Vec<Vec<String>> = rows
            .into_iter()
            .map(|(reference, _, _, mut row)| {
                row[0] = if reference {
                    "ref".into()
                } else {
                    rank += 1;
                    rank.to_string()
                };
                row
            })
            .collect();
        out.push(Block::Heading(3, g.label.clone()));
        out.push(Block::Table(Table {
            name: format!("leaderboard_{}", g.slug),
            header: [
                "rank",
                "tracker",
                "scenarios",
                &format!("mean main error ({})", g.main.unit),
                "mean rank",
                "best on",
                "ms/frame",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }));
    }
    out
}

/// The pairwise matrices (one per group) and the detail CSV of every pair and scenario.
pub(super) fn pairwise_blocks(
    results: &ResultsFile,
    frames: &BTreeMap<RunKey, Vec<FrameRecord>>,
    groups: &[Group],
) -> Vec<Block> {
    let trackers: BTreeSet<&str> = results.runs.iter().map(|r| r.tracker.as_str()).collect();
    let trackers: Vec<&str> = trackers.into_iter().collect();
    let mut comparisons: BTreeMap<(&str, &str), Vec<ScenarioComparison>> = BTreeMap::new();
    for (i, a) in trackers.iter().enumerate() {
        for b in &trackers[i + 1..] {
            let shared = shared_scenarios(results, a, b);
            if shared.is_empty() {
                continue;
            }
            let request = PairwiseRequest {
                a,
                b,
                scenarios: &shared,
                metric: None,
                tie_tolerance: 0.0,
                bootstrap: Bootstrap::default(),
            };
            if let Ok(c) = compare_trackers(results, frames, &request) {
                comparisons.insert((a, b), c.scenarios);
            }
        }
    }
    if comparisons.is_empty() {
        return Vec::new();
    }
    let mut out = vec![
        Block::Heading(2, "Pairwise comparisons".into()),
        Block::Paragraph(
            "Row tracker A against column tracker B on the frames they share (same scenario, seed and frame), main error: `a/b/n` = scenarios where A is better / B is better / no clear difference, a difference being clear when the 95% moving-block bootstrap CI of the mean difference excludes 0 and the two-sided Wilcoxon signed-rank p is below 0.05 (frames are autocorrelated, so p alone would be optimistic). `artrack compare-trackers A B` prints the numbers of one pair; the detail CSV has every pair and scenario.".into(),
        ),
    ];
    let mut detail = String::from(
        "group,scenario,a,b,metric,unit,n,seeds,mean_a,mean_b,mean_difference,ci_lo,ci_hi,wilcoxon_p,rank_biserial,cohen_dz,wins,ties,losses,verdict\n",
    );
    for g in groups {
        let members: BTreeSet<&str> = results
            .runs
            .iter()
            .filter(|r| g.scenarios.contains(&r.scenario.as_str()))
            .map(|r| r.tracker.as_str())
            .collect();
        let members: Vec<&str> = members.into_iter().collect();
        let mut rows = Vec::new();
        for a in &members {
            let mut row = vec![(*a).to_string()];
            for b in &members {
                row.push(matrix_cell(&comparisons, g, a, b));
            }
            rows.push(row);
        }
        for ((a, b), scenarios) in &comparisons {
            for c in scenarios
                .iter()
                .filter(|c| g.scenarios.contains(&c.scenario.as_str()))
            {
                detail_row(&mut detail, &g.label, a, b, c);
            }
        }
        out.push(Block::Heading(3, g.label.clone()));
        out.push(Block::Table(Table {
            name: format!("pairwise_{}", g.slug),
            header: std::iter::once("A \\ B".to_string())
                .chain(members.iter().map(|m| m.to_string()))
                .collect(),
            rows,
        }));
    }
    out.push(Block::File {
        file: "tables/pairwise_detail.csv".into(),
        caption: "every pair and scenario: mean difference with CI, Wilcoxon p, effect sizes, win/tie/loss".into(),
        bytes: detail.into_bytes(),
    });
    out
}

fn matrix_cell(
    comparisons: &BTreeMap<(&str, &str), Vec<ScenarioComparison>>,
    group: &Group,
    a: &str,
    b: &str,
) -> String {
    if a == b {
        return "·".into();
    }
    let (key, flipped) = if a < b {
        ((a, b), false)
    } else {
        ((b, a), true)
    };
    let Some(scenarios) = comparisons.get(&key) else {
        return "–".into();
    };
    let (mut first, mut second, mut unclear) = (0, 0, 0);
    for c in scenarios
        .iter()
        .filter(|c| group.scenarios.contains(&c.scenario.as_str()))
    {
        match crate::pairwise::verdict(c) {
            "A better" => first += 1,
            "B better" => second += 1,
            _ => unclear += 1,
        }
    }
    if first + second + unclear == 0 {
        return "–".into();
    }
    if flipped {
        std::mem::swap(&mut first, &mut second);
    }
    format!("{first}/{second}/{unclear}")
}

fn detail_row(out: &mut String, group: &str, a: &str, b: &str, c: &ScenarioComparison) {
    let Some(r) = &c.result else {
        return;
    };
    let _ = writeln!(
        out,
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        csv_field(group),
        csv_field(&c.scenario),
        csv_field(a),
        csv_field(b),
        c.metric,
        c.unit,
        r.n,
        c.seeds.len(),
        num(r.mean_a),
        num(r.mean_b),
        num(r.mean_difference.estimate),
        num(r.mean_difference.lo),
        num(r.mean_difference.hi),
        num(r.wilcoxon.p_value),
        num(r.rank_biserial),
        r.cohen_dz.map_or_else(String::new, num),
        r.record.wins,
        r.record.ties,
        r.record.losses,
        crate::pairwise::verdict(c)
    );
}

/// One table per comparison the study file asks for (`[[comparison]]`), with the statistics
/// of `artrack compare-trackers`; a request the results cannot answer says why.
pub(super) fn requested_comparison_blocks(
    results: &ResultsFile,
    frames: &BTreeMap<RunKey, Vec<FrameRecord>>,
) -> Vec<Block> {
    if results.comparisons.is_empty() {
        return Vec::new();
    }
    let mut out = vec![Block::Heading(2, "Requested comparisons".into())];
    for (i, c) in results.comparisons.iter().enumerate() {
        let request = c.pairwise();
        out.push(Block::Heading(
            3,
            format!(
                "{} against {} ({})",
                c.a,
                c.b,
                request.metric.unwrap_or("main")
            ),
        ));
        match compare_trackers(results, frames, &request) {
            Ok(comparison) => {
                out.push(Block::Table(comparison_table(i, &comparison.scenarios)));
                out.push(Block::Paragraph(format!("Method: {}.", comparison.method)));
            }
            Err(e) => out.push(Block::Paragraph(format!("Not computed: {e}."))),
        }
    }
    out
}

/// The rows of one requested comparison.
fn comparison_table(index: usize, scenarios: &[ScenarioComparison]) -> Table {
    let header = [
        "scenario",
        "metric",
        "seeds",
        "n",
        "mean A",
        "mean B",
        "A - B [95% CI]",
        "Wilcoxon p",
        "r_rb",
        "d_z",
        "win/tie/loss",
        "verdict",
    ];
    let rows = scenarios
        .iter()
        .map(|c| {
            let mut row = vec![
                c.scenario.clone(),
                format!("{} ({})", c.metric, c.unit),
                c.seeds.len().to_string(),
            ];
            match &c.result {
                Some(r) => row.extend([
                    r.n.to_string(),
                    format!("{:.3}", r.mean_a),
                    format!("{:.3}", r.mean_b),
                    r.mean_difference.label(3),
                    format!("{:.2e}", r.wilcoxon.p_value),
                    format!("{:.2}", r.rank_biserial),
                    r.cohen_dz.map_or_else(|| "–".into(), |d| format!("{d:.2}")),
                    format!("{}/{}/{}", r.record.wins, r.record.ties, r.record.losses),
                ]),
                None => row.extend(std::iter::repeat_n("–".to_string(), 8)),
            }
            row.push(crate::pairwise::verdict(c).to_string());
            row
        })
        .collect();
    Table {
        name: format!("comparison_{}", index + 1),
        header: header.iter().map(|h| h.to_string()).collect(),
        rows,
    }
}
