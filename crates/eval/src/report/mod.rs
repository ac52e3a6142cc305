//! report.md and report.html from a suite's results.
//!
//! Both documents are rendered from one list of [`Block`]s, so they say the same thing. They
//! open with the study view (`study`): the overview figure (every tracker's main error per
//! scenario with its 95% CI, scenario groups as panels, references as bands), a leaderboard per
//! scenario group, the matrix of pairwise comparisons (`crate::pairwise`), then the scaling
//! figures (`scaling`: cost and error against the body's DOF and against every declared
//! sweep's parameter, each sweep one curve with CI bands). Then the details: a summary table (one row per scenario
//! and tracker: main error with its CI over seeds and blocks of frames, then means over seeds
//! of its 95th percentile, PCK AUC, error under heavy occlusion, Cramér-Rao ratio, ms/frame),
//! a multi-target table where it applies, the failed runs with their reasons, plots per
//! scenario (main error over time with the Cramér-Rao floor, error vs occluded fraction, PCK
//! curves; a chart with fewer than 2 distinct x values is left out with a note), a runtime
//! chart, and the overlay images the harness passes in. Every figure's data is also written as
//! CSV beside its SVG, every table as CSV and as a LaTeX `booktabs` table under `tables/`.
//!
//! Every run is named with its protocol wherever it appears: reference baselines carry
//! "(reference)", trackers initialised from ground truth "(GT init)", trackers fed by a
//! simulated detector "(simulated detector)", and the legend section spells the labels out.
//!
//! report.html is self-contained (inline SVG, overlays as base64 PNG data URIs, inline CSS,
//! no script) so that it renders anywhere, including headless browsers; report.md links the
//! same figures written as files under `figures/` and `overlays/`.

mod scaling;
mod study;
pub mod svg;
mod tables;

use crate::error::EvalError;
use crate::metrics::Metrics;
use crate::results::{ResultsFile, RunKey, RunRecord, RunStatus, write_atomic};
use crate::score::FrameRecord;
use crate::stats::mean;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use svg::{Bar, BarChart, LineChart, Series, escape};

/// An image of estimates drawn over a frame, made by the harness.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Overlay {
    /// Scenario shown.
    pub scenario: String,
    /// Tracker whose estimate is drawn.
    pub tracker: String,
    /// Caption (frame, what is drawn).
    pub caption: String,
    /// PNG bytes (base64 in JSON).
    #[serde(with = "png_base64")]
    pub png: Vec<u8>,
}

/// The file a shard keeps its overlays in, so `artrack merge` can put them in the report.
pub const OVERLAYS_FILE: &str = "overlays.json";

/// Writes `overlays` to `dir/overlays.json`; returns its path.
pub fn save_overlays(dir: &Path, overlays: &[Overlay]) -> Result<PathBuf, EvalError> {
    let path = dir.join(OVERLAYS_FILE);
    let json = serde_json::to_string(overlays).map_err(|source| EvalError::Json {
        path: path.clone(),
        source,
    })?;
    write_atomic(&path, json.as_bytes())?;
    Ok(path)
}

/// Reads `dir/overlays.json` (no overlays when the file is absent).
pub fn load_overlays(dir: &Path) -> Result<Vec<Overlay>, EvalError> {
    let path = dir.join(OVERLAYS_FILE);
    match std::fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text).map_err(|source| EvalError::Json { path, source }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(EvalError::io(&path, e)),
    }
}

mod png_base64 {
    use base64::Engine as _;
    use base64::engine::general_purpose::STANDARD;

    pub fn serialize<S: serde::Serializer>(bytes: &[u8], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&STANDARD.encode(bytes))
    }

    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
        let text = <String as serde::Deserialize>::deserialize(d)?;
        STANDARD.decode(text).map_err(serde::de::Error::custom)
    }
}

/// What a report is made from.
#[derive(Clone, Copy, Debug)]
pub struct ReportInput<'a> {
    /// The suite's results.
    pub results: &'a ResultsFile,
    /// Per-frame records of each run.
    pub frames: &'a BTreeMap<RunKey, Vec<FrameRecord>>,
    /// Overlay images.
    pub overlays: &'a [Overlay],
    /// Lines about how the suite ran (machine, threads, wall time), printed at the top.
    pub notes: &'a [String],
}

/// A rendered report.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// report.md.
    pub markdown: String,
    /// report.html (self-contained).
    pub html: String,
    /// Files report.md links to: path relative to the report, bytes.
    pub files: Vec<(String, Vec<u8>)>,
}

/// A table: its file name (tables/NAME.csv and .tex), header and rows of cells.
#[derive(Clone, Debug, PartialEq)]
struct Table {
    name: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

/// The document model both renderers read.
#[derive(Clone, Debug, PartialEq)]
enum Block {
    Heading(usize, String),
    Paragraph(String),
    List(Vec<String>),
    Table(Table),
    /// A chart: its SVG file and the plotted data, written as CSV beside it.
    Figure {
        file: String,
        svg: String,
        csv: String,
    },
    /// A data file written beside the report and linked from it.
    File {
        file: String,
        caption: String,
        bytes: Vec<u8>,
    },
    Image {
        file: String,
        caption: String,
        png: Vec<u8>,
    },
}

/// Renders the report.
pub fn build_report(input: &ReportInput) -> Report {
    let blocks = blocks(input);
    let mut files = Vec::new();
    for b in &blocks {
        match b {
            Block::Figure { file, svg, csv } => {
                files.push((file.clone(), svg.as_bytes().to_vec()));
                files.push((data_file(file), csv.as_bytes().to_vec()));
            }
            Block::Table(t) => {
                let (csv, tex) = table_files(t);
                files.push((csv, tables::to_csv(t).into_bytes()));
                files.push((tex, tables::to_latex(t).into_bytes()));
            }
            Block::File { file, bytes, .. } => files.push((file.clone(), bytes.clone())),
            Block::Image { file, png, .. } => files.push((file.clone(), png.clone())),
            _ => {}
        }
    }
    Report {
        markdown: to_markdown(&blocks),
        html: to_html(&blocks, &input.results.suite),
        files,
    }
}

/// The CSV written beside a figure (`figures/x.svg` -> `figures/x.csv`).
fn data_file(figure: &str) -> String {
    format!("{}.csv", figure.strip_suffix(".svg").unwrap_or(figure))
}

/// The CSV and LaTeX files of a table.
fn table_files(t: &Table) -> (String, String) {
    (
        format!("tables/{}.csv", t.name),
        format!("tables/{}.tex", t.name),
    )
}

/// Writes report.md, report.html and the linked files into `dir`; returns the paths written.
pub fn write_report(dir: &Path, report: &Report) -> Result<Vec<PathBuf>, EvalError> {
    let mut written = Vec::new();
    for (relative, bytes) in &report.files {
        let path = dir.join(relative);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| EvalError::io(parent, e))?;
        }
        write_atomic(&path, bytes)?;
        written.push(path);
    }
    for (name, text) in [
        ("report.md", &report.markdown),
        ("report.html", &report.html),
    ] {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}

/// The run's name with its protocol tags, as every table and legend prints it.
pub fn display_name(run: &RunRecord) -> String {
    let mut tags = Vec::new();
    if run.protocol.reference {
        tags.push("reference");
    }
    for label in &run.protocol.labels {
        let l = label.to_lowercase();
        if l.contains("ground truth") && !run.protocol.reference {
            tags.push("GT init");
        }
        if l.contains("simulated detector") {
            tags.push("simulated detector");
        }
    }
    if tags.is_empty() {
        run.tracker.clone()
    } else {
        format!("{} ({})", run.tracker, tags.join(", "))
    }
}

/// Runs grouped by scenario then tracker (suite order: sorted), ok and failed alike.
fn grouped(results: &ResultsFile) -> BTreeMap<&str, BTreeMap<&str, Vec<&RunRecord>>> {
    let mut out: BTreeMap<&str, BTreeMap<&str, Vec<&RunRecord>>> = BTreeMap::new();
    for run in &results.runs {
        out.entry(run.scenario.as_str())
            .or_default()
            .entry(run.tracker.as_str())
            .or_default()
            .push(run);
    }
    out
}

/// Mean over the ok runs of a metric.
fn seed_mean(runs: &[&RunRecord], get: impl Fn(&Metrics) -> Option<f64>) -> Option<f64> {
    let values: Vec<f64> = runs
        .iter()
        .filter(|r| r.status == RunStatus::Ok)
        .filter_map(|r| get(&r.metrics))
        .collect();
    mean(&values)
}

fn cell(v: Option<f64>, decimals: usize) -> String {
    v.map_or_else(|| "–".to_string(), |v| format!("{v:.decimals$}"))
}

/// The main error of a family: metric name, its p95 twin, the per-frame column, unit.
#[derive(Debug)]
struct MainError {
    mean: fn(&Metrics) -> Option<f64>,
    p95: fn(&Metrics) -> Option<f64>,
    occluded: fn(&Metrics) -> Option<f64>,
    frame: fn(&FrameRecord) -> Option<f64>,
    bin: fn(&crate::occlusion::OcclusionBin) -> Option<f64>,
    label: &'static str,
    unit: &'static str,
}

const PALM: MainError = MainError {
    mean: |m| m.palm_err_cm_mean,
    p95: |m| m.palm_err_cm_p95,
    occluded: |m| m.palm_err_cm_occluded_mean,
    frame: |f| f.palm_err_cm,
    bin: |b| b.palm_err_cm_mean,
    label: "palm error",
    unit: "cm",
};
const KEYPOINT: MainError = MainError {
    mean: |m| m.keypoint_err_mm_mean,
    p95: |m| m.keypoint_err_mm_p95,
    occluded: |m| m.keypoint_err_mm_occluded_mean,
    frame: |f| f.keypoint_err_mm,
    bin: |b| b.keypoint_err_mm_mean,
    label: "keypoint error",
    unit: "mm",
};
const OTE: MainError = MainError {
    mean: |m| m.ote_px,
    p95: |_| None,
    occluded: |_| None,
    frame: |f| f.ote_px,
    bin: |b| b.ote_px,
    label: "object tracking error",
    unit: "px",
};

/// The family of a scenario's runs, by the first ok run's main error.
fn main_error_of(runs: &[&RunRecord]) -> &'static MainError {
    let first = runs.iter().find(|r| r.status == RunStatus::Ok);
    match first.and_then(|r| r.metrics.main_error()).map(|(n, _)| n) {
        Some("keypoint_err_mm_mean") => &KEYPOINT,
        Some("ote_px") => &OTE,
        _ => &PALM,
    }
}

fn blocks(input: &ReportInput) -> Vec<Block> {
    let results = input.results;
    let ok = results
        .runs
        .iter()
        .filter(|r| r.status == RunStatus::Ok)
        .count();
    let mut out = vec![
        Block::Heading(1, format!("artrack report: suite `{}`", results.suite)),
        Block::Paragraph(format!(
            "{} runs ({ok} ok, {} failed), results schema version {}.",
            results.runs.len(),
            results.runs.len() - ok,
            results.schema_version
        )),
    ];
    let cells = study::cells(results, input.frames);
    let groups = study::groups(&cells, &results.sweeps);
    out.extend(study::overview_blocks(&cells, &groups));
    out.extend(study::leaderboard_blocks(&cells, &groups));
    out.extend(study::pairwise_blocks(results, input.frames, &groups));
    out.extend(study::requested_comparison_blocks(results, input.frames));
    out.extend(scaling::scaling_blocks(results, &cells));
    if !input.notes.is_empty() {
        out.push(Block::Heading(2, "How the suite ran".into()));
        out.push(Block::List(input.notes.to_vec()));
    }
    out.extend(protocol_blocks(results));
    out.extend(summary_blocks(results, &cells));
    out.extend(multi_target_blocks(results));
    out.extend(failure_blocks(results));
    out.extend(plot_blocks(input));
    out.extend(runtime_blocks(results));
    out.extend(overlay_blocks(input.overlays));
    out
}

fn protocol_blocks(results: &ResultsFile) -> Vec<Block> {
    let mut seen = BTreeMap::new();
    for run in &results.runs {
        seen.entry(run.tracker.as_str()).or_insert(run);
    }
    let items = seen
        .values()
        .map(|run| {
            let labels = if run.protocol.labels.is_empty() {
                String::new()
            } else {
                format!(": {}", run.protocol.labels.join("; "))
            };
            let paper = if run.protocol.paper.is_empty() {
                String::new()
            } else {
                format!(" — {}", run.protocol.paper)
            };
            format!("**{}**{paper}{labels}", display_name(run))
        })
        .collect();
    let mut floor_models: Vec<String> = results
        .runs
        .iter()
        .filter_map(|r| {
            r.protocol
                .floor_model
                .as_ref()
                .map(|f| format!("{}: {f}", r.scenario))
        })
        .collect();
    floor_models.sort();
    floor_models.dedup();
    let mut out = vec![
        Block::Heading(2, "Trackers and protocols".into()),
        Block::Paragraph(
            "Reference baselines frame every plot: `oracle` is the ground truth plus noise drawn at the Cramér-Rao floor of the keypoint observation model (a reference, not a tracker: what an efficient estimator fed by that keypoint detector would score; a tracker using other cues, such as DigitEyes' edges on noise-free images, can do better), `frozen` holds the initial state (what not tracking at all scores). Trackers initialised from ground truth received the frame-0 state; trackers fed by a simulated detector received projections of the true keypoints with noise, not a learned detector's output.".into(),
        ),
        Block::List(items),
    ];
    if !floor_models.is_empty() {
        out.push(Block::Paragraph(
            "Cramér-Rao floor (per frame, palm position) from the observation model:".into(),
        ));
        out.push(Block::List(floor_models));
    }
    out.extend(parameter_blocks(&seen));
    out
}

/// One table of every tracker's parameters, as its family's typed parameters serialised them
/// into results.json (nothing kept by hand).
fn parameter_blocks(trackers: &BTreeMap<&str, &RunRecord>) -> Vec<Block> {
    let rows: Vec<Vec<String>> = trackers
        .values()
        .flat_map(|run| {
            let inputs = run.protocol.inputs.label();
            let family = run.protocol.family.clone();
            let head = [run.tracker.clone(), family, "reads".to_string(), inputs];
            let parameters = track_api::family::parameter_list(&run.protocol.parameters);
            std::iter::once(head.to_vec()).chain(
                parameters
                    .into_iter()
                    .map(|(name, value)| vec![run.tracker.clone(), String::new(), name, value]),
            )
        })
        .collect();
    if rows.is_empty() {
        return Vec::new();
    }
    vec![
        Block::Heading(3, "Parameters".into()),
        Block::Table(Table {
            name: "parameters".into(),
            header: ["tracker", "family", "parameter", "value"]
                .map(String::from)
                .to_vec(),
            rows,
        }),
    ]
}

fn summary_blocks(results: &ResultsFile, cells: &[study::Cell]) -> Vec<Block> {
    let mut rows = Vec::new();
    for (scenario, trackers) in grouped(results) {
        for (tracker, runs) in &trackers {
            let Some(c) = cells
                .iter()
                .find(|c| c.scenario == scenario && c.tracker == *tracker)
            else {
                continue;
            };
            let main = c.main;
            let ok: Vec<&RunRecord> = runs
                .iter()
                .copied()
                .filter(|r| r.status == RunStatus::Ok)
                .collect();
            rows.push(vec![
                scenario.to_string(),
                display_name(runs[0]),
                format!("{}/{}", ok.len(), runs.len()),
                format!("{} ({})", study::ci_label(c.ci.as_ref(), 2), main.unit),
                c.basis.to_string(),
                cell(seed_mean(runs, main.p95), 2),
                cell(seed_mean(runs, |m| m.pck_auc_50mm), 3),
                cell(seed_mean(runs, main.occluded), 2),
                cell(seed_mean(runs, |m| m.crlb_ratio), 2),
                cell(seed_mean(runs, |m| m.ms_per_frame_median), 2),
                cell(seed_mean(runs, |m| m.ms_per_frame_p95), 2),
            ]);
        }
    }
    vec![
        Block::Heading(2, "Summary".into()),
        Block::Paragraph(
            "Means over the seeds that ran (ok/all); the main error is the mean over all their frames with its 95% bootstrap CI (CI over: `seeds and blocks of frames` = two-level bootstrap, seeds drawn with replacement, then moving blocks of frames within each drawn seed; `seeds` = over the runs' means when no per-frame records were kept; `none` = one run without per-frame records). The other columns are means over seeds. Main error: palm position (cm) where the body has a palm, else the mean 3-D keypoint error (mm), else the object tracking error (px). Occluded: the main error over frames with at least 30% of the body hidden. CRLB ratio: palm RMSE over the Cramér-Rao floor of the keypoint observation model (1 = an efficient estimator with those observations; below 1 means the tracker uses information the keypoint model leaves out, such as edges).".into(),
        ),
        Block::Table(Table {
            name: "summary".into(),
            header: [
                "scenario",
                "tracker",
                "seeds ok",
                "main error [95% CI]",
                "CI over",
                "p95",
                "PCK AUC 0-50 mm",
                "occluded ≥30%",
                "CRLB ratio",
                "ms/frame",
                "ms p95",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }),
    ]
}

fn multi_target_blocks(results: &ResultsFile) -> Vec<Block> {
    let mut rows = Vec::new();
    for (scenario, trackers) in grouped(results) {
        for runs in trackers.values() {
            if seed_mean(runs, |m| m.mota).is_none() {
                continue;
            }
            rows.push(vec![
                scenario.to_string(),
                display_name(runs[0]),
                cell(seed_mean(runs, |m| m.ote_px), 1),
                cell(seed_mean(runs, |m| m.msor), 3),
                cell(seed_mean(runs, |m| m.accuracy), 3),
                cell(seed_mean(runs, |m| m.false_merge_ratio), 3),
                cell(seed_mean(runs, |m| m.false_labels.map(|v| v as f64)), 1),
                cell(seed_mean(runs, |m| m.mota), 3),
                cell(seed_mean(runs, |m| m.idf1), 3),
                cell(seed_mean(runs, |m| m.id_switches.map(|v| v as f64)), 1),
            ]);
        }
    }
    if rows.is_empty() {
        return Vec::new();
    }
    vec![
        Block::Heading(2, "Multi-target scores".into()),
        Block::Table(Table {
            name: "multi_target".into(),
            header: [
                "scenario",
                "tracker",
                "OTE (px)",
                "MSOR",
                "accuracy",
                "false-merge ratio",
                "false labels",
                "MOTA",
                "IDF1",
                "ID switches",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }),
    ]
    .into_iter()
    .chain(distance_profile_blocks(results))
    .collect()
}

/// [G] Figs. 8-9 as a table: per tracker, over every run with a hand-distance profile, the
/// share of frames with a false merge and of hands wrong, per bin of true hand distance.
fn distance_profile_blocks(results: &ResultsFile) -> Vec<Block> {
    let mut totals: BTreeMap<String, Vec<crate::interactions::DistanceBin>> = BTreeMap::new();
    for run in &results.runs {
        let profile = &run.metrics.hand_distance_profile;
        if profile.is_empty() {
            continue;
        }
        let sum = totals.entry(display_name(run)).or_insert_with(|| {
            profile
                .iter()
                .map(|b| crate::interactions::DistanceBin {
                    frames: 0,
                    false_merges: 0,
                    hand_errors: 0,
                    ..b.clone()
                })
                .collect()
        });
        for (s, b) in sum.iter_mut().zip(profile) {
            s.frames += b.frames;
            s.false_merges += b.false_merges;
            s.hand_errors += b.hand_errors;
        }
    }
    let Some(first) = totals.values().next() else {
        return Vec::new();
    };
    let bin_name = |b: &crate::interactions::DistanceBin| match b.to_px {
        Some(to) => format!("{:.0}-{to:.0} px", b.from_px),
        None => format!(">= {:.0} px", b.from_px),
    };
    let header = std::iter::once("tracker".to_string())
        .chain(first.iter().map(bin_name))
        .chain(std::iter::once("frames per bin".to_string()))
        .collect();
    let percent = |n: u64, of: u64| {
        if of == 0 {
            "-".to_string()
        } else {
            format!("{:.1}", 100.0 * n as f64 / of as f64)
        }
    };
    let rows = totals
        .iter()
        .map(|(tracker, bins)| {
            std::iter::once(tracker.clone())
                .chain(bins.iter().map(|b| {
                    format!(
                        "{} / {}",
                        percent(b.false_merges, b.frames),
                        percent(b.hand_errors, 2 * b.frames)
                    )
                }))
                .chain(std::iter::once(
                    bins.iter()
                        .map(|b| b.frames.to_string())
                        .collect::<Vec<_>>()
                        .join(", "),
                ))
                .collect()
        })
        .collect();
    vec![
        Block::Heading(
            3,
            "False merges and hand errors vs true hand distance".into(),
        ),
        Block::Paragraph(
            "As [G] Figs. 8-9, over every multi-target run: per bin of the distance between \
             the true hand centres, the percentage of frames with a false merge / of hands \
             wrong (false positives + misses of the tracking-accuracy rule)."
                .into(),
        ),
        Block::Table(Table {
            name: "hand_distance_profile".into(),
            header,
            rows,
        }),
    ]
}

fn failure_blocks(results: &ResultsFile) -> Vec<Block> {
    let rows: Vec<Vec<String>> = results
        .runs
        .iter()
        .filter(|r| r.status == RunStatus::Failed)
        .map(|r| {
            vec![
                r.scenario.clone(),
                display_name(r),
                r.seed.to_string(),
                r.frames.to_string(),
                r.reason.clone().unwrap_or_default(),
            ]
        })
        .collect();
    if rows.is_empty() {
        return Vec::new();
    }
    vec![
        Block::Heading(2, "Failed runs".into()),
        Block::Table(Table {
            name: "failed_runs".into(),
            header: ["scenario", "tracker", "seed", "frames done", "reason"]
                .map(String::from)
                .to_vec(),
            rows,
        }),
    ]
}

/// File name of a figure (unsafe characters replaced).
fn figure_file(scenario: &str, what: &str) -> String {
    let clean: String = scenario
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("figures/{clean}_{what}.svg")
}

/// A line chart as a figure, or (a chart with fewer than 2 distinct x values carries no curve)
/// nothing, its title added to `left_out`.
fn line_figure(file: String, chart: LineChart, left_out: &mut Vec<String>) -> Option<Block> {
    if chart.distinct_x() < 2 {
        left_out.push(chart.title);
        return None;
    }
    Some(Block::Figure {
        file,
        svg: chart.to_svg(),
        csv: chart.to_csv(),
    })
}

fn plot_blocks(input: &ReportInput) -> Vec<Block> {
    let mut out = vec![Block::Heading(2, "Plots".into())];
    let mut left_out = Vec::new();
    for (scenario, trackers) in grouped(input.results) {
        let all: Vec<&RunRecord> = trackers.values().flatten().copied().collect();
        let main = main_error_of(&all);
        out.push(Block::Heading(3, scenario.to_string()));
        let first_runs: Vec<&RunRecord> = trackers
            .values()
            .filter_map(|runs| runs.iter().copied().find(|r| r.status == RunStatus::Ok))
            .collect();
        out.extend(line_figure(
            figure_file(scenario, "error_over_time"),
            error_over_time(input, scenario, main, &first_runs),
            &mut left_out,
        ));
        out.extend(line_figure(
            figure_file(scenario, "error_vs_occlusion"),
            error_vs_occlusion(scenario, main, &trackers),
            &mut left_out,
        ));
        if all.iter().any(|r| !r.metrics.pck_curve.is_empty()) {
            out.extend(line_figure(
                figure_file(scenario, "pck"),
                pck_chart(scenario, &trackers),
                &mut left_out,
            ));
        }
    }
    if !left_out.is_empty() {
        out.push(Block::Paragraph(format!(
            "Left out, as a single point is no curve (every frame in one occlusion bin, or one frame): {}.",
            left_out.join("; ")
        )));
    }
    out
}

fn error_over_time(
    input: &ReportInput,
    scenario: &str,
    main: &MainError,
    runs: &[&RunRecord],
) -> LineChart {
    let mut series: Vec<Series> = runs
        .iter()
        .filter_map(|run| {
            let frames = input.frames.get(&run.key())?;
            Some(Series {
                name: display_name(run),
                points: frames
                    .iter()
                    .map(|f| (f.time_s, (main.frame)(f).unwrap_or(f64::NAN)))
                    .collect(),
                dashed: run.protocol.reference,
                band: Vec::new(),
            })
        })
        .collect();
    let floor = runs.iter().find_map(|run| {
        let frames = input.frames.get(&run.key())?;
        frames
            .iter()
            .any(|f| f.crlb_palm_cm.is_some())
            .then(|| Series {
                name: "Cramér-Rao floor".to_string(),
                points: frames
                    .iter()
                    .map(|f| (f.time_s, f.crlb_palm_cm.unwrap_or(f64::NAN)))
                    .collect(),
                dashed: true,
                band: Vec::new(),
            })
    });
    if main.unit == "cm" {
        series.extend(floor);
    }
    let seed = runs.first().map_or(0, |r| r.seed);
    LineChart {
        title: format!("{scenario}: {} over time (seed {seed})", main.label),
        x_label: "time (s)".into(),
        y_label: format!("{} ({})", main.label, main.unit),
        series,
        y_from_zero: true,
        markers: false,
    }
}

fn error_vs_occlusion(
    scenario: &str,
    main: &MainError,
    trackers: &BTreeMap<&str, Vec<&RunRecord>>,
) -> LineChart {
    let series = trackers
        .values()
        .filter_map(|runs| {
            let ok: Vec<&RunRecord> = runs
                .iter()
                .copied()
                .filter(|r| r.status == RunStatus::Ok)
                .collect();
            let first = ok.first()?;
            let points = first
                .metrics
                .error_by_occlusion
                .iter()
                .enumerate()
                .filter_map(|(i, bin)| {
                    let values: Vec<f64> = ok
                        .iter()
                        .filter_map(|r| r.metrics.error_by_occlusion.get(i).and_then(main.bin))
                        .collect();
                    Some((0.5 * (bin.occluded_from + bin.occluded_to), mean(&values)?))
                })
                .collect();
            Some(Series {
                name: display_name(first),
                points,
                dashed: first.protocol.reference,
                band: Vec::new(),
            })
        })
        .collect();
    LineChart {
        title: format!("{scenario}: {} vs occluded fraction", main.label),
        x_label: "occluded fraction of the body (bin centre)".into(),
        y_label: format!("{} ({})", main.label, main.unit),
        series,
        y_from_zero: true,
        markers: true,
    }
}

fn pck_chart(scenario: &str, trackers: &BTreeMap<&str, Vec<&RunRecord>>) -> LineChart {
    let series = trackers
        .values()
        .filter_map(|runs| {
            let ok: Vec<&RunRecord> = runs
                .iter()
                .copied()
                .filter(|r| r.status == RunStatus::Ok && !r.metrics.pck_curve.is_empty())
                .collect();
            let first = ok.first()?;
            let points = first
                .metrics
                .pck_curve
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let values: Vec<f64> = ok
                        .iter()
                        .filter_map(|r| r.metrics.pck_curve.get(i).map(|q| q.fraction))
                        .collect();
                    (p.threshold_mm, mean(&values).unwrap_or(f64::NAN) * 100.0)
                })
                .collect();
            Some(Series {
                name: display_name(first),
                points,
                dashed: first.protocol.reference,
                band: Vec::new(),
            })
        })
        .collect();
    LineChart {
        title: format!("{scenario}: PCK (mean over seeds)"),
        x_label: "threshold (mm)".into(),
        y_label: "keypoints within threshold (%)".into(),
        series,
        y_from_zero: true,
        markers: false,
    }
}

fn runtime_blocks(results: &ResultsFile) -> Vec<Block> {
    let mut per_tracker: BTreeMap<&str, Vec<&RunRecord>> = BTreeMap::new();
    for run in results.runs.iter().filter(|r| r.status == RunStatus::Ok) {
        per_tracker
            .entry(run.tracker.as_str())
            .or_default()
            .push(run);
    }
    let bars: Vec<Bar> = per_tracker
        .values()
        .filter_map(|runs| {
            let medians: Vec<f64> = runs
                .iter()
                .filter_map(|r| r.metrics.ms_per_frame_median)
                .collect();
            let p95s: Vec<f64> = runs
                .iter()
                .filter_map(|r| r.metrics.ms_per_frame_p95)
                .collect();
            Some(Bar {
                label: display_name(runs[0]),
                value: crate::stats::median(&medians)?,
                whisker: crate::stats::median(&p95s),
                reference: runs[0].protocol.reference,
            })
        })
        .collect();
    if bars.is_empty() {
        return Vec::new();
    }
    let chart = BarChart {
        title: "ms per frame".into(),
        value_label: "milliseconds per frame".into(),
        bars,
    };
    vec![
        Block::Heading(2, "Runtime".into()),
        Block::Paragraph(
            "Wall-clock time of each tracker's per-frame call, measured in this run on this machine: bar = median over runs of the per-run median, whisker = median of the per-run 95th percentiles.".into(),
        ),
        Block::Figure {
            file: "figures/runtime.svg".into(),
            svg: chart.to_svg(),
            csv: chart.to_csv(),
        },
    ]
}

fn overlay_blocks(overlays: &[Overlay]) -> Vec<Block> {
    if overlays.is_empty() {
        return Vec::new();
    }
    let mut out = vec![Block::Heading(2, "Overlays".into())];
    for (i, o) in overlays.iter().enumerate() {
        out.push(Block::Image {
            file: format!("overlays/{i:03}.png"),
            caption: format!("{} / {}: {}", o.scenario, o.tracker, o.caption),
            png: o.png.clone(),
        });
    }
    out
}

/// A Markdown table cell (pipes escaped).
fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

fn to_markdown(blocks: &[Block]) -> String {
    let mut md = String::new();
    for b in blocks {
        match b {
            Block::Heading(level, text) => {
                let _ = writeln!(md, "{} {text}\n", "#".repeat(*level));
            }
            Block::Paragraph(text) => {
                let _ = writeln!(md, "{text}\n");
            }
            Block::List(items) => {
                for i in items {
                    let _ = writeln!(md, "- {i}");
                }
                md.push('\n');
            }
            Block::Table(t) => {
                let head: Vec<String> = t.header.iter().map(|h| md_cell(h)).collect();
                let _ = writeln!(md, "| {} |", head.join(" | "));
                let _ = writeln!(md, "|{}", "---|".repeat(t.header.len()));
                for row in &t.rows {
                    let cells: Vec<String> = row.iter().map(|c| md_cell(c)).collect();
                    let _ = writeln!(md, "| {} |", cells.join(" | "));
                }
                let (csv, tex) = table_files(t);
                let _ = writeln!(md, "\nTable as [CSV]({csv}) and [LaTeX]({tex}).\n");
            }
            Block::Figure { file, .. } => {
                let csv = data_file(file);
                let _ = writeln!(md, "![{file}]({file})\n\nData: [{csv}]({csv})\n");
            }
            Block::File { file, caption, .. } => {
                let _ = writeln!(md, "Data: [{file}]({file}) ({caption})\n");
            }
            Block::Image { file, caption, .. } => {
                let _ = writeln!(md, "![{caption}]({file})\n\n*{caption}*\n");
            }
        }
    }
    md
}

/// Inline Markdown emphasis used in blocks (`**bold**`, `` `code` ``) as HTML, text escaped.
fn inline_html(text: &str) -> String {
    let mut out = String::new();
    let escaped = escape(text);
    let mut bold = false;
    let mut code = false;
    let mut rest = escaped.as_str();
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("**") {
            out.push_str(if bold { "</strong>" } else { "<strong>" });
            bold = !bold;
            rest = r;
        } else if let Some(r) = rest.strip_prefix('`') {
            out.push_str(if code { "</code>" } else { "<code>" });
            code = !code;
            rest = r;
        } else {
            let c = rest.chars().next().unwrap_or(' ');
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    if bold {
        out.push_str("</strong>");
    }
    if code {
        out.push_str("</code>");
    }
    out
}

const CSS: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}table{border-collapse:collapse;margin:1em 0;font-size:13px}th,td{border:1px solid #ccc;padding:3px 7px;text-align:right}th{background:#f2f2f2}td:nth-child(-n+2),th:nth-child(-n+2){text-align:left}figure{margin:1em 0}figcaption{font-size:12px;color:#555}code{background:#f4f4f4;padding:0 3px}";

fn to_html(blocks: &[Block], suite: &str) -> String {
    let mut html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>artrack report: {}</title><style>{CSS}</style></head><body>\n",
        escape(suite)
    );
    for b in blocks {
        match b {
            Block::Heading(level, text) => {
                let _ = writeln!(html, "<h{level}>{}</h{level}>", inline_html(text));
            }
            Block::Paragraph(text) => {
                let _ = writeln!(html, "<p>{}</p>", inline_html(text));
            }
            Block::List(items) => {
                html.push_str("<ul>");
                for i in items {
                    let _ = write!(html, "<li>{}</li>", inline_html(i));
                }
                html.push_str("</ul>\n");
            }
            Block::Table(t) => {
                html.push_str("<table><thead><tr>");
                for h in &t.header {
                    let _ = write!(html, "<th>{}</th>", escape(h));
                }
                html.push_str("</tr></thead><tbody>");
                for row in &t.rows {
                    html.push_str("<tr>");
                    for c in row {
                        let _ = write!(html, "<td>{}</td>", escape(c));
                    }
                    html.push_str("</tr>");
                }
                html.push_str("</tbody></table>\n");
                let (csv, tex) = table_files(t);
                let _ = writeln!(
                    html,
                    "<p class=\"files\">Table as <a href=\"{csv}\">CSV</a> and <a href=\"{tex}\">LaTeX</a>.</p>"
                );
            }
            Block::File { file, caption, .. } => {
                let _ = writeln!(
                    html,
                    "<p class=\"files\">Data: <a href=\"{f}\">{f}</a> ({})</p>",
                    escape(caption),
                    f = escape(file)
                );
            }
            Block::Figure { svg, file, .. } => {
                let _ = writeln!(
                    html,
                    "<figure>{svg}<figcaption>Data: <a href=\"{csv}\">{csv}</a></figcaption></figure>",
                    csv = escape(&data_file(file))
                );
            }
            Block::Image { caption, png, .. } => {
                let _ = writeln!(
                    html,
                    "<figure><img alt=\"{c}\" src=\"data:image/png;base64,{}\"><figcaption>{c}</figcaption></figure>",
                    base64(png),
                    c = escape(caption)
                );
            }
        }
    }
    html.push_str("</body></html>\n");
    html
}

/// Standard base64 (RFC 4648, with padding), for the data URIs of report.html.
pub fn base64(bytes: &[u8]) -> String {
    use base64::Engine as _;
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), expected);
        }
    }

    #[test]
    fn inline_markup_becomes_html_and_text_is_escaped() {
        assert_eq!(
            inline_html("**a** <b> `c`"),
            "<strong>a</strong> &lt;b&gt; <code>c</code>"
        );
    }
}
