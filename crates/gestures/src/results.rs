//! What a protocol run writes: `results.json` (the form: `{"protocol", "source",
//! "methods": [{"method", "accuracy", "accuracy_ci95", "recall", "ms_per_gesture", ...}]}`,
//! accuracy as a fraction) and `report.md` (the methods beside the papers' figures, the
//! confusion matrices and the window-size curve).
//!
//! The papers' figures are quoted for comparison only; nothing measured is written down here.

use crate::error::{GestureError, Result};
use crate::recogniser::RecogniserConfig;
use crate::spotting::Cut;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Scores of one method.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodResult {
    /// Method id.
    pub method: String,
    /// Share of test gestures recognised.
    pub accuracy: f64,
    /// Bootstrap 95 % interval of the accuracy.
    pub accuracy_ci95: [f64; 2],
    /// Recall per gesture id.
    pub recall: BTreeMap<String, f64>,
    /// Mean classification time per gesture (ms, one thread).
    pub ms_per_gesture: f64,
    /// Test gestures classified.
    pub tests: usize,
    /// `confusion[truth][predicted]` in the order of `gestures`.
    pub confusion: Vec<Vec<usize>>,
}

/// CONDENSATION at one window size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindowPoint {
    /// Window w (frames).
    pub window: usize,
    /// Accuracy.
    pub accuracy: f64,
    /// Bootstrap 95 % interval.
    pub accuracy_ci95: [f64; 2],
    /// One-vs-rest [FPR, TPR] per gesture id.
    pub roc: BTreeMap<String, [f64; 2]>,
}

/// How the test recordings were cut by the rest-position spotter.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SpottingSummary {
    /// One gesture found between two rests.
    pub spotted: usize,
    /// Several spans merged into one.
    pub merged: usize,
    /// No rest-bounded span: the whole recording was classified.
    pub whole: usize,
    /// Mean |start error| + |end error| against the true motion span (frames).
    pub mean_boundary_error_frames: f64,
}

impl SpottingSummary {
    pub(crate) fn add(&mut self, cut: Cut, boundary_error: usize) {
        match cut {
            Cut::Spotted => self.spotted += 1,
            Cut::Merged => self.merged += 1,
            Cut::Whole => self.whole += 1,
        }
        self.mean_boundary_error_frames += boundary_error as f64;
    }

    pub(crate) fn finish(mut self) -> Self {
        let n = self.spotted + self.merged + self.whole;
        self.mean_boundary_error_frames /= n.max(1) as f64;
        self
    }
}

/// Everything a protocol run reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProtocolResults {
    /// `cv` or `one-shot`.
    pub protocol: String,
    /// `truth` or a tracker id.
    pub source: String,
    /// One entry per method.
    pub methods: Vec<MethodResult>,
    /// CONDENSATION accuracy per window size.
    pub window_curve: Vec<WindowPoint>,
    /// Gesture ids in confusion-matrix order.
    pub gestures: Vec<String>,
    /// Root seed.
    pub seed: u64,
    /// Subjects.
    pub subjects: usize,
    /// Repetitions per gesture and subject.
    pub repetitions: usize,
    /// Subjects with reduced range and tremor.
    pub impaired_subjects: usize,
    /// Folds run.
    pub folds: usize,
    /// CONDENSATION's window in `methods`.
    pub window: usize,
    /// Spotting of the test recordings.
    pub spotting: SpottingSummary,
    /// Recogniser parameters.
    pub recognisers: RecogniserConfig,
    /// The velocity components the features kept.
    #[serde(default)]
    pub channels: crate::Channels,
}

/// The papers' figure for a method under a protocol (for the report's comparison column).
pub fn paper_figure(protocol: &str, method: &str) -> &'static str {
    match (protocol, method) {
        ("cv", "condensation") => "95.9 [G] / 97.5 [S]",
        ("cv", "basic_motion") => "54.6 [G]",
        ("cv", "motion_pca") => "66.0 [G]",
        ("cv", "dtw_nn") => "67.4 [G]",
        ("cv", "hmm") => "94.2 [G]",
        ("one-shot", "condensation") => "82.78 [G]",
        _ => "-",
    }
}

/// The `accuracy % | lo - hi` cells of a report row.
fn accuracy_cells(accuracy: f64, ci95: [f64; 2]) -> String {
    format!("{} | {} - {}", pct(accuracy), pct(ci95[0]), pct(ci95[1]))
}

fn pct(x: f64) -> String {
    format!("{:.1}", 100.0 * x)
}

fn confusion_table(out: &mut String, gestures: &[String], counts: &[Vec<usize>]) {
    let _ = writeln!(out, "| true \\ said | {} |", gestures.join(" | "));
    let _ = writeln!(out, "|---|{}", "---|".repeat(gestures.len()));
    for (g, row) in gestures.iter().zip(counts) {
        let cells: Vec<String> = row.iter().map(usize::to_string).collect();
        let _ = writeln!(out, "| {g} | {} |", cells.join(" | "));
    }
    out.push('\n');
}

/// The Markdown report.
pub fn markdown(r: &ProtocolResults) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Gesture recognition: protocol `{}`, source `{}`\n",
        r.protocol, r.source
    );
    let _ = writeln!(
        out,
        "{} subjects ({} with reduced range and tremor) x {} repetitions x {} gestures; \
         {} folds; seed {}; CONDENSATION window w = {}; velocity channels {}.\n",
        r.subjects,
        r.impaired_subjects,
        r.repetitions,
        r.gestures.len(),
        r.folds,
        r.seed,
        r.window,
        r.channels.id()
    );
    let _ = writeln!(
        out,
        "| method | accuracy % | 95 % CI | ms / gesture | tests | paper % |\n|---|---|---|---|---|---|"
    );
    for m in &r.methods {
        let _ = writeln!(
            out,
            "| {} | {} | {:.3} | {} | {} |",
            m.method,
            accuracy_cells(m.accuracy, m.accuracy_ci95),
            m.ms_per_gesture,
            m.tests,
            paper_figure(&r.protocol, &m.method)
        );
    }
    let s = &r.spotting;
    let _ = writeln!(
        out,
        "\nSpotting of the test recordings: {} spotted, {} merged, {} whole; mean boundary \
         error {:.1} frames.\n",
        s.spotted, s.merged, s.whole, s.mean_boundary_error_frames
    );
    let _ = writeln!(out, "## Recall per gesture (%)\n");
    let _ = writeln!(out, "| method | {} |", r.gestures.join(" | "));
    let _ = writeln!(out, "|---|{}", "---|".repeat(r.gestures.len()));
    for m in &r.methods {
        let cells: Vec<String> = r
            .gestures
            .iter()
            .map(|g| m.recall.get(g).map_or("-".to_owned(), |v| pct(*v)))
            .collect();
        let _ = writeln!(out, "| {} | {} |", m.method, cells.join(" | "));
    }
    out.push('\n');
    for m in &r.methods {
        let _ = writeln!(out, "## Confusion matrix: {}\n", m.method);
        confusion_table(&mut out, &r.gestures, &m.confusion);
    }
    if !r.window_curve.is_empty() {
        let _ = writeln!(
            out,
            "## CONDENSATION accuracy vs window size\n\n(per gesture: one-vs-rest FPR / TPR, \
             the points of the papers' ROC)\n"
        );
        let _ = writeln!(
            out,
            "| w | accuracy % | 95 % CI | {} |",
            r.gestures.join(" | ")
        );
        let _ = writeln!(out, "|---|---|---|{}", "---|".repeat(r.gestures.len()));
        for p in &r.window_curve {
            let cells: Vec<String> = r
                .gestures
                .iter()
                .map(|g| {
                    p.roc
                        .get(g)
                        .map_or("-".to_owned(), |v| format!("{:.3} / {:.3}", v[0], v[1]))
                })
                .collect();
            let _ = writeln!(
                out,
                "| {} | {} | {} |",
                p.window,
                accuracy_cells(p.accuracy, p.accuracy_ci95),
                cells.join(" | ")
            );
        }
    }
    out
}

/// Writes `results.json` and `report.md` into `dir` (created if missing).
pub fn write(r: &ProtocolResults, dir: &Path) -> Result<()> {
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| GestureError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let json = serde_json::to_string_pretty(r).map_err(|e| GestureError::Io {
        path: dir.join("results.json").display().to_string(),
        source: std::io::Error::other(e),
    })?;
    let json_path = dir.join("results.json");
    std::fs::write(&json_path, json + "\n").map_err(io(&json_path))?;
    let md_path = dir.join("report.md");
    std::fs::write(&md_path, markdown(r)).map_err(io(&md_path))
}
