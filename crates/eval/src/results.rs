//! The results files: results.json (one record per run) and the per-frame CSV, written one run
//! at a time and atomically, and read back so that an interrupted suite can be resumed.
//!
//! Layout of a results directory:
//! - `results.json`: `{"schema_version", "suite", "runs": [...]}` (see [`ResultsFile`] and
//!   RESULTS.md); rewritten after every run through a temporary file and a rename, so it is
//!   always complete and parseable, whatever moment the suite is interrupted at;
//! - `frames/<scenario>__<tracker>__<seed>.csv`: the per-frame records of one run, written
//!   (atomically) before the run is added to results.json;
//! - `frames.csv`: every run's per-frame records in one table, with scenario, tracker and seed
//!   columns, written by [`ResultsStore::finish`].
//!
//! Runs are kept sorted by (scenario, tracker, seed), so the files do not depend on the order
//! runs finished in (only timings differ between runs of the same suite).

use crate::error::EvalError;
use crate::metrics::Metrics;
use crate::provenance::{Fingerprint, Machine, Shard};
use crate::score::FrameRecord;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The schema version this build writes and reads.
pub const SCHEMA_VERSION: u32 = 2;

/// Whether a run completed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// Every frame was tracked and scored.
    Ok,
    /// The tracker panicked, returned an error, NaN, or diverged; `reason` says which.
    Failed,
}

/// How a run's numbers must be read: reports print these labels wherever the run appears.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Protocol {
    /// A reference baseline (oracle, frozen), not a published method.
    pub reference: bool,
    /// The paper the tracker implements, or `reference baseline`.
    pub paper: String,
    /// Labels such as `reference baseline`, `initialised from ground truth`,
    /// `fed by a simulated detector (not a CNN)`.
    pub labels: Vec<String>,
    /// The observation model of the Cramér-Rao floor of this run's sequence.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor_model: Option<String>,
    /// The tracker family (`digiteyes`, `reference_baselines`, ...; empty for estimates
    /// scored from outside artrack).
    pub family: String,
    /// What the tracker read (its variant's declared inputs).
    pub inputs: track_api::Inputs,
    /// The variant's parameters, as its family's typed parameters serialise them.
    pub parameters: serde_json::Value,
}

/// One run: a tracker on a scenario at a seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Scenario name.
    pub scenario: String,
    /// Tracker id.
    pub tracker: String,
    /// Seed of the scene's noise (and of the tracker's randomness).
    pub seed: u64,
    /// `ok` or `failed`.
    pub status: RunStatus,
    /// Why it failed (`null` for `ok`).
    pub reason: Option<String>,
    /// Frames tracked (for a failed run: frames completed before the failure).
    pub frames: usize,
    /// The scores (empty for a failed run).
    pub metrics: Metrics,
    /// How to read the run.
    #[serde(default)]
    pub protocol: Protocol,
}

impl RunRecord {
    /// The run's key.
    pub fn key(&self) -> RunKey {
        RunKey {
            scenario: self.scenario.clone(),
            tracker: self.tracker.clone(),
            seed: self.seed,
        }
    }
}

/// Identifies a run within a suite.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RunKey {
    /// Scenario name.
    pub scenario: String,
    /// Tracker id.
    pub tracker: String,
    /// Seed.
    pub seed: u64,
}

impl RunKey {
    /// `scenario / tracker / seed N`, for messages.
    pub fn label(&self) -> String {
        format!("{} / {} / seed {}", self.scenario, self.tracker, self.seed)
    }

    /// File name of the run's per-frame CSV (unsafe characters replaced by `_`).
    pub fn frames_file_name(&self) -> String {
        let clean = |s: &str| -> String {
            s.chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect()
        };
        format!(
            "{}__{}__{}.csv",
            clean(&self.scenario),
            clean(&self.tracker),
            self.seed
        )
    }
}

/// The content of results.json.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultsFile {
    /// [`SCHEMA_VERSION`] of the writer.
    pub schema_version: u32,
    /// The suite's name.
    pub suite: String,
    /// The machine and build of the (last) invocation that wrote the file; absent for
    /// estimates scored from outside artrack.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub machine: Option<Machine>,
    /// Hashes of the inputs that decide the scores.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fingerprint: Option<Fingerprint>,
    /// The slice of the planned runs this file holds (`--shard I/N`); absent for a whole suite.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Scenario families the suite declares as sweeps (the report draws each as one curve);
    /// absent when the suite declares none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sweeps: Vec<Sweep>,
    /// The paired comparisons a study file asks for (the report gives each its own table);
    /// absent when it asks for none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comparisons: Vec<ComparisonRequest>,
    /// What each scenario of the suite is (body, degrees of freedom, image sizes): the
    /// report's scaling curves read it; absent in files written before it existed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub scenarios: Vec<ScenarioSummary>,
    /// Every run, sorted by (scenario, tracker, seed).
    pub runs: Vec<RunRecord>,
}

/// A family of runs that differ in one parameter, as a suite declares it. A scenario sweep
/// (`trackers` empty): `scenarios[i]` is the member at `values[i]`, drawn one line per
/// tracker. A tracker sweep (an iterations or particles sweep): `trackers[i]` is the member
/// at `values[i]`, drawn one line per scenario, over `scenarios` (empty: every scenario a
/// member ran).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// The sweep's name (a heading and figure name in the report).
    pub name: String,
    /// The parameter that varies, with its unit (`occluder_radius_m`).
    pub parameter: String,
    /// The parameter's values, increasing.
    pub values: Vec<f64>,
    /// The member scenarios' names, one per value (a tracker sweep: the scenarios drawn).
    #[serde(default)]
    pub scenarios: Vec<String>,
    /// The member trackers' ids, one per value (empty for a scenario sweep).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub trackers: Vec<String>,
}

/// One scenario as the results describe it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSummary {
    /// Scenario name.
    pub name: String,
    /// Body model name.
    pub model: String,
    /// Degrees of freedom of the body's state (tangent dimension: a free base counts 6).
    pub dof: usize,
    /// Frames run.
    pub frames: usize,
    /// Each camera's image size, `[width, height]` in pixels, in scenario order.
    pub image_sizes: Vec<[u32; 2]>,
}

/// A paired comparison a study asks for (`[[comparison]]` of a suite file): tracker `a`
/// against tracker `b` on the frames they share, as `artrack compare-trackers` computes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComparisonRequest {
    /// Tracker A (id).
    pub a: String,
    /// Tracker B (id).
    pub b: String,
    /// Per-frame metric (a frames CSV column), or `main` (absent): each scenario's main error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metric: Option<String>,
    /// Only these scenarios (empty: every scenario both ran).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub scenarios: Vec<String>,
    /// Frames whose values differ by at most this count as ties (metric units).
    #[serde(default)]
    pub tie: f64,
}

impl ComparisonRequest {
    /// Why the request is unusable, as a fix to print (`None`: it is fine).
    pub fn problem(&self) -> Option<String> {
        if self.a.trim().is_empty() || self.b.trim().is_empty() || self.a == self.b {
            return Some("name two different trackers as `a` and `b`".into());
        }
        (!(self.tie.is_finite() && self.tie >= 0.0))
            .then(|| "give `tie` as a finite, non-negative difference".to_string())
    }
}

impl Sweep {
    /// Whether its members are trackers (an iterations or particles sweep), not scenarios.
    pub fn over_trackers(&self) -> bool {
        !self.trackers.is_empty()
    }

    /// The member scenarios of a scenario sweep (none for a tracker sweep).
    pub fn member_scenarios(&self) -> &[String] {
        if self.over_trackers() {
            &[]
        } else {
            &self.scenarios
        }
    }

    /// Why the declaration is unusable, as a fix to print (`None`: it is fine).
    pub fn problem(&self) -> Option<String> {
        if self.name.trim().is_empty() || self.parameter.trim().is_empty() {
            return Some("give the sweep a `name` and the swept `parameter`".into());
        }
        let (members, kind) = if self.over_trackers() {
            (&self.trackers, "tracker")
        } else {
            (&self.scenarios, "scenario")
        };
        if self.values.len() < 2 || self.values.len() != members.len() {
            return Some(format!(
                "give at least 2 `values` and one {kind} per value (found {} values, {} {kind}s)",
                self.values.len(),
                members.len()
            ));
        }
        if !self.values.iter().all(|v| v.is_finite())
            || self.values.windows(2).any(|w| w[0] >= w[1])
        {
            return Some("give finite, strictly increasing `values`".into());
        }
        let once = |list: &[String]| {
            let mut names = list.to_vec();
            names.sort();
            names.dedup();
            names.len() == list.len()
        };
        if !once(&self.trackers) {
            return Some("list each member tracker once".into());
        }
        (!once(&self.scenarios)).then(|| "list each scenario once".to_string())
    }
}

/// `into` with `new`'s records added, a record of the same name replaced; sorted by name.
pub fn merge_scenarios(into: &mut Vec<ScenarioSummary>, new: &[ScenarioSummary]) {
    for s in new {
        into.retain(|t| t.name != s.name);
        into.push(s.clone());
    }
    into.sort_by(|a, b| a.name.cmp(&b.name));
}

impl ResultsFile {
    /// An empty results file for `suite`.
    pub fn new(suite: impl Into<String>) -> Self {
        Self {
            schema_version: SCHEMA_VERSION,
            suite: suite.into(),
            machine: None,
            fingerprint: None,
            shard: None,
            sweeps: Vec::new(),
            comparisons: Vec::new(),
            scenarios: Vec::new(),
            runs: Vec::new(),
        }
    }

    /// The run with `key`.
    pub fn run(&self, key: &RunKey) -> Option<&RunRecord> {
        self.runs.iter().find(|r| r.key() == *key)
    }

    /// Adds or replaces a run, keeping the order.
    pub fn upsert(&mut self, run: RunRecord) {
        let key = run.key();
        match self.runs.binary_search_by(|r| r.key().cmp(&key)) {
            Ok(i) => self.runs[i] = run,
            Err(i) => self.runs.insert(i, run),
        }
    }
}

/// Reads and checks a results.json.
pub fn read_results(path: &Path) -> Result<ResultsFile, EvalError> {
    let text = crate::input::read_text(path, crate::input::MAX_JSON_BYTES)?;
    parse_results(&text, path)
}

/// Parses and checks results.json text (`path` names the file in errors).
pub fn parse_results(text: &str, path: &Path) -> Result<ResultsFile, EvalError> {
    #[derive(Deserialize)]
    struct Version {
        schema_version: u32,
    }
    let version: Version = crate::input::parse_json(text, path)?;
    if version.schema_version != SCHEMA_VERSION {
        return Err(EvalError::SchemaVersion {
            path: path.to_path_buf(),
            found: version.schema_version,
            supported: SCHEMA_VERSION,
        });
    }
    let mut file: ResultsFile = serde_json::from_str(text).map_err(|source| EvalError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    file.runs.sort_by_key(RunRecord::key);
    Ok(file)
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so
/// readers see either the old or the new content, never a partial one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), EvalError> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("results");
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| EvalError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| EvalError::io(path, e))
}

/// One run's records as CSV (header first; columns are [`FrameRecord`]'s fields in order,
/// missing values empty, booleans 0/1).
pub fn frames_csv(records: &[FrameRecord]) -> Result<String, EvalError> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for r in records {
        writer.serialize(r).map_err(csv_write_error)?;
    }
    if records.is_empty() {
        writer
            .write_record(frame_columns()?)
            .map_err(csv_write_error)?;
    }
    finish_writer(writer)
}

/// The per-frame CSV's column names (from [`FrameRecord`]'s serde field names).
pub fn frame_columns() -> Result<Vec<String>, EvalError> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer
        .serialize(FrameRecord::default())
        .map_err(csv_write_error)?;
    let text = finish_writer(writer)?;
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().map_err(csv_write_error)?;
    Ok(header.iter().map(str::to_string).collect())
}

fn finish_writer(writer: csv::Writer<Vec<u8>>) -> Result<String, EvalError> {
    let bytes = writer
        .into_inner()
        .map_err(|e| csv_write_error(e.into_error()))?;
    String::from_utf8(bytes).map_err(|e| EvalError::Internal(format!("CSV is not UTF-8: {e}")))
}

fn csv_write_error(e: impl std::fmt::Display) -> EvalError {
    EvalError::Internal(format!("writing CSV: {e}"))
}

/// Parses a CSV written by [`frames_csv`] (`path` names the file in errors, with the line and
/// the column of a bad cell).
pub fn parse_frames_csv(text: &str, path: &Path) -> Result<Vec<FrameRecord>, EvalError> {
    let err = |line: usize, message: String| EvalError::Csv {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let expected = frame_columns()?;
    let header = reader.headers().map_err(|e| err(1, e.to_string()))?.clone();
    if header.iter().ne(expected.iter().map(String::as_str)) {
        return Err(err(
            1,
            format!("unexpected header (expected `{}`)", expected.join(",")),
        ));
    }
    reader
        .deserialize::<FrameRecord>()
        .map(|row| {
            row.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line() as usize);
                let column = match e.kind() {
                    csv::ErrorKind::Deserialize { err, .. } => err
                        .field()
                        .and_then(|f| expected.get(f as usize))
                        .map(|c| format!("column {c}: "))
                        .unwrap_or_default(),
                    _ => String::new(),
                };
                err(line, format!("{column}{e}"))
            })
        })
        .collect()
}

/// A results directory being filled run by run.
#[derive(Debug)]
pub struct ResultsStore {
    dir: PathBuf,
    file: ResultsFile,
    frames: BTreeMap<RunKey, Vec<FrameRecord>>,
}

impl ResultsStore {
    /// Starts a fresh results directory for `suite` (creating it; per-run CSVs of an earlier
    /// suite in `frames/` are removed) and writes an empty results.json.
    pub fn create(dir: &Path, suite: &str) -> Result<Self, EvalError> {
        let frames_dir = dir.join("frames");
        std::fs::create_dir_all(&frames_dir).map_err(|e| EvalError::io(&frames_dir, e))?;
        for entry in std::fs::read_dir(&frames_dir).map_err(|e| EvalError::io(&frames_dir, e))? {
            let path = entry.map_err(|e| EvalError::io(&frames_dir, e))?.path();
            if path.extension().is_some_and(|x| x == "csv") {
                std::fs::remove_file(&path).map_err(|e| EvalError::io(&path, e))?;
            }
        }
        let store = Self {
            dir: dir.to_path_buf(),
            file: ResultsFile::new(suite),
            frames: BTreeMap::new(),
        };
        store.write_results()?;
        Ok(store)
    }

    /// Reopens a results directory of `suite` to complete it: the runs recorded there (and
    /// their per-frame CSVs) are kept. Starts fresh when there is no results.json yet.
    pub fn resume(dir: &Path, suite: &str) -> Result<Self, EvalError> {
        let path = dir.join("results.json");
        if !path.exists() {
            return Self::create(dir, suite);
        }
        let file = read_results(&path)?;
        if file.suite != suite {
            return Err(EvalError::SuiteMismatch {
                path,
                found: file.suite,
                expected: suite.to_string(),
            });
        }
        let mut frames = BTreeMap::new();
        for run in &file.runs {
            let key = run.key();
            let csv = dir.join("frames").join(key.frames_file_name());
            let records = match std::fs::read_to_string(&csv) {
                Ok(text) => parse_frames_csv(&text, &csv)?,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
                Err(e) => return Err(EvalError::io(&csv, e)),
            };
            frames.insert(key, records);
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            file,
            frames,
        })
    }

    /// Sets the file's header (the machine of this invocation, the suite's fingerprint, the
    /// shard) and rewrites results.json.
    pub fn set_header(
        &mut self,
        machine: Option<Machine>,
        fingerprint: Option<Fingerprint>,
        shard: Option<Shard>,
    ) -> Result<(), EvalError> {
        self.file.machine = machine;
        self.file.fingerprint = fingerprint;
        self.file.shard = shard;
        self.write_results()
    }

    /// Records the suite's sweeps and rewrites results.json.
    pub fn set_sweeps(&mut self, sweeps: Vec<Sweep>) -> Result<(), EvalError> {
        self.file.sweeps = sweeps;
        self.write_results()
    }

    /// Records what the scenarios `scenarios` are (replacing earlier records of the same
    /// names, keeping the others: a `--scenarios` selection or a shard describes only its own)
    /// and rewrites results.json.
    pub fn set_scenarios(&mut self, scenarios: &[ScenarioSummary]) -> Result<(), EvalError> {
        merge_scenarios(&mut self.file.scenarios, scenarios);
        self.write_results()
    }

    /// Records the comparisons the suite asks for and rewrites results.json.
    pub fn set_comparisons(
        &mut self,
        comparisons: Vec<ComparisonRequest>,
    ) -> Result<(), EvalError> {
        self.file.comparisons = comparisons;
        self.write_results()
    }

    /// Rewrites the normalised runtimes (`xref_*`) of the runs `keys` with the calibration
    /// figure `calibration_ms` (the final one of the invocation that ran them).
    pub fn normalise_runs(
        &mut self,
        keys: &[RunKey],
        calibration_ms: f64,
    ) -> Result<(), EvalError> {
        for run in self
            .file
            .runs
            .iter_mut()
            .filter(|r| keys.contains(&r.key()))
        {
            crate::runtime::normalise(&mut run.metrics, calibration_ms);
        }
        self.write_results()
    }

    /// The results directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Whether `key` is already recorded.
    pub fn contains(&self, key: &RunKey) -> bool {
        self.file.run(key).is_some()
    }

    /// Records one run: its per-frame CSV, then results.json (both atomically).
    pub fn record(&mut self, run: RunRecord, frames: Vec<FrameRecord>) -> Result<(), EvalError> {
        let key = run.key();
        let csv = self.dir.join("frames").join(key.frames_file_name());
        write_atomic(&csv, frames_csv(&frames)?.as_bytes())?;
        self.file.upsert(run);
        self.frames.insert(key, frames);
        self.write_results()
    }

    /// Writes the combined frames.csv; returns its path.
    pub fn finish(&self) -> Result<PathBuf, EvalError> {
        // The header is written by hand because the csv crate cannot derive one for a record
        // nested in a tuple; the rows are (scenario, tracker, seed, record), serialised once.
        let mut writer = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(Vec::new());
        let run_columns = ["scenario", "tracker", "seed"].map(str::to_string);
        let header = run_columns.into_iter().chain(frame_columns()?);
        writer.write_record(header).map_err(csv_write_error)?;
        for (key, records) in &self.frames {
            for r in records {
                let row = (&key.scenario, &key.tracker, key.seed, r);
                writer.serialize(row).map_err(csv_write_error)?;
            }
        }
        let out = finish_writer(writer)?;
        let path = self.dir.join("frames.csv");
        write_atomic(&path, out.as_bytes())?;
        Ok(path)
    }

    /// The results so far.
    pub fn results(&self) -> &ResultsFile {
        &self.file
    }

    /// The per-frame records of a recorded run.
    pub fn frames(&self, key: &RunKey) -> Option<&[FrameRecord]> {
        self.frames.get(key).map(Vec::as_slice)
    }

    /// Every run's per-frame records.
    pub fn all_frames(&self) -> &BTreeMap<RunKey, Vec<FrameRecord>> {
        &self.frames
    }

    fn write_results(&self) -> Result<(), EvalError> {
        let path = self.dir.join("results.json");
        let json = serde_json::to_string_pretty(&self.file).map_err(|source| EvalError::Json {
            path: path.clone(),
            source,
        })?;
        write_atomic(&path, json.as_bytes())
    }
}
