//! The suite runner: plans runs, renders each (scenario, seed) once, runs every tracker on it
//! in parallel, records each run as soon as it finishes, and writes the report.
//!
//! Scheduling: runs are grouped by scenario and, inside, by seed. `--threads` lanes (threads
//! of our own) each take the next scenario group and process it on a local rayon pool of
//! `--threads` workers, so at most that many groups are open at a time. A group reads its
//! seeds' sequences as [`FrameStream`]s in lockstep, one window of [`WINDOW_FRAMES`] frames at
//! a time: the scene source renders each window's clean images once for all seeds and adds
//! each seed's sensor noise; every run of every seed tracks the window (in parallel) before the
//! next is rendered, and the window is then dropped, so memory holds a few windows, not whole
//! sequences, whatever their length and the number of seeds. The oracle, which needs no
//! images, is made from the complete truth after the last window. Nothing is locked while
//! rendering or tracking (a rayon worker that waits may take up other work, and a lock held
//! across that could deadlock); the results store is locked only to record a finished run.
//!
//! Determinism: every random draw (sensor noise, detector, oracle, tracker seeds) comes from a
//! stream named after the scenario, seed and frame, and results are stored sorted, so the
//! files are the same at any thread count except for the timings.
//!
//! Failures: a tracker that panics (caught with `catch_unwind`), returns an error, returns a
//! non-finite or wrongly sized estimate, or diverges (its palm farther than
//! `runner.divergence_m` from the truth) is recorded as a failed run with the reason and the
//! frame; the other runs go on.

use crate::baselines::oracle_estimates;
use crate::error::HarnessError;
use crate::fingerprint::suite_fingerprint;
use crate::machine::{Calibrator, SAMPLES_BEFORE_RUNS, describe_machine, robots_dir};
use crate::overlay::{OverlayBase, OverlayEstimate, draw_overlays};
use crate::registry::{Entry, EntryKind, Registry};
use crate::sequence::{FrameStream, OverlayFrame, RenderedSequence, SequenceHeader};
use crate::suite::Suite;
use crate::tracked::{Failure, Timings, TrackerRun, panic_message};
use eval::results::RunStatus;
use eval::{Fingerprint, Machine, Shard};
use eval::{ReportInput, ResultsFile, ResultsStore, RunKey, RunRecord, build_report, write_report};
use eval::{Scorer, SequenceTruth};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use track_api::Estimate;

/// Frames rendered at a time per (scenario, seed) when [`RunOptions::window_frames`] does not
/// say: a window of the largest scenes (two 640 x 480 views, depth, colour and grey) is about
/// 50 MB, and a window long enough keeps both cores busy rendering.
pub const WINDOW_FRAMES: usize = 8;

/// What `artrack run` asks for (command-line options over the suite file's values).
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// The suite file.
    pub suite: PathBuf,
    /// Only these trackers (ids).
    pub trackers: Option<Vec<String>>,
    /// Only these scenarios (names).
    pub scenarios: Option<Vec<String>>,
    /// Frames per scenario (overrides the suite).
    pub frames: Option<usize>,
    /// Seeds per scenario (overrides the suite).
    pub seeds: Option<u64>,
    /// Worker threads (default: every core).
    pub threads: Option<usize>,
    /// Results directory.
    pub out: PathBuf,
    /// Keep the runs already recorded in `out` that finished ok over the frame count planned
    /// now, and run the others (missing, failed, or scored over another `frames`).
    pub resume: bool,
    /// Told of every tracked frame and finished run (the CLI draws its bar from it).
    pub progress: Option<Progress>,
    /// Run only this slice of the planned (scenario, seed) groups (`--shard I/N`).
    pub shard: Option<Shard>,
    /// Frames rendered and tracked at a time per (scenario, seed) (default
    /// [`WINDOW_FRAMES`]). Memory, not results: every window size gives the same results.
    pub window_frames: Option<usize>,
}

/// How far a suite has come, as [`Progress`] callbacks are told.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProgressUpdate {
    /// Frames tracked (by every run together).
    pub frames_done: u64,
    /// Frames to track.
    pub frames_total: u64,
    /// Runs finished.
    pub runs_done: usize,
    /// Runs to do.
    pub runs_total: usize,
}

/// A progress callback: libraries report progress through it, only front ends draw bars.
/// Called from worker threads; keep it cheap.
#[derive(Clone)]
pub struct Progress(std::sync::Arc<dyn Fn(ProgressUpdate) + Send + Sync>);

impl Progress {
    /// A callback.
    pub fn new(f: impl Fn(ProgressUpdate) + Send + Sync + 'static) -> Self {
        Self(std::sync::Arc::new(f))
    }
}

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Progress(..)")
    }
}

impl PartialEq for Progress {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Counts tracked frames and finished runs and tells the callback.
pub(crate) struct ProgressCounter {
    callback: Option<Progress>,
    frames_done: std::sync::atomic::AtomicU64,
    frames_total: u64,
    runs_done: std::sync::atomic::AtomicUsize,
    runs_total: usize,
}

impl ProgressCounter {
    pub(crate) fn new(callback: Option<Progress>, frames_total: u64, runs_total: usize) -> Self {
        Self {
            callback,
            frames_done: Default::default(),
            frames_total,
            runs_done: Default::default(),
            runs_total,
        }
    }

    /// `frames` more frames tracked.
    pub(crate) fn frames(&self, frames: u64) {
        use std::sync::atomic::Ordering::Relaxed;
        let done = self.frames_done.fetch_add(frames, Relaxed) + frames;
        self.tell(done, self.runs_done.load(Relaxed));
    }

    /// One more run finished.
    fn run_finished(&self) {
        use std::sync::atomic::Ordering::Relaxed;
        let runs = self.runs_done.fetch_add(1, Relaxed) + 1;
        self.tell(self.frames_done.load(Relaxed), runs);
    }

    fn tell(&self, frames_done: u64, runs_done: usize) {
        if let Some(Progress(f)) = &self.callback {
            f(ProgressUpdate {
                frames_done,
                frames_total: self.frames_total,
                runs_done,
                runs_total: self.runs_total,
            });
        }
    }
}

impl RunOptions {
    /// Options for `suite` writing to `out`, everything else from the suite file.
    pub fn new(suite: impl Into<PathBuf>, out: impl Into<PathBuf>) -> Self {
        Self {
            suite: suite.into(),
            trackers: None,
            scenarios: None,
            frames: None,
            seeds: None,
            threads: None,
            out: out.into(),
            resume: false,
            progress: None,
            shard: None,
            window_frames: None,
        }
    }
}

/// A scenario as the runner sees it before rendering.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioInfo {
    /// Name (unique in the suite).
    pub name: String,
    /// Body model name (trackers declare the bodies they support by it).
    pub model: String,
    /// Frames that will be rendered.
    pub frames: usize,
    /// The scenario's own seed: a suite with `seeds = n` runs seeds `base_seed .. base_seed + n`
    /// (so seed `base_seed` is the dataset `artrack generate` writes by default).
    pub base_seed: u64,
    /// Trackers the suite restricts this scenario to.
    pub trackers: Option<Vec<String>>,
    /// Degrees of freedom of the body's state (tangent dimension).
    pub dof: usize,
    /// Each camera's image size `[width, height]`, in scenario order.
    pub image_sizes: Vec<[u32; 2]>,
}

impl ScenarioInfo {
    /// What results.json records of it.
    pub fn summary(&self) -> eval::ScenarioSummary {
        eval::ScenarioSummary {
            name: self.name.clone(),
            model: self.model.clone(),
            dof: self.dof,
            frames: self.frames,
            image_sizes: self.image_sizes.clone(),
        }
    }
}

/// Something that renders sequences: the scene crate in [`crate::scenes::SceneSource`], or a
/// synthetic source in tests.
pub trait SequenceSource: Sync {
    /// The scenarios, in suite order.
    fn scenarios(&self) -> &[ScenarioInfo];

    /// Renders scenario `index` at `seed`, every frame in memory.
    fn render(&self, index: usize, seed: u64) -> Result<RenderedSequence, HarnessError>;

    /// Scenario `index` at `seed` as a stream of frames. By default
    /// [`SequenceSource::render`] read from memory; sources that can render (or read) a frame
    /// at a time override it so that memory stays flat in the sequence length.
    fn open(&self, index: usize, seed: u64) -> Result<Box<dyn FrameStream + '_>, HarnessError> {
        Ok(self.render(index, seed)?.into_stream())
    }

    /// Scenario `index` at each of `seeds`, one stream per seed, what the suite runner reads
    /// (in lockstep: every stream's next window before any stream's window after it). Sources
    /// override it to share what the seeds have in common (the scene source renders each
    /// window's clean images once and adds each seed's sensor noise). By default one
    /// [`SequenceSource::open`] per seed.
    fn open_seeds(
        &self,
        index: usize,
        seeds: &[u64],
    ) -> Result<Vec<Box<dyn FrameStream + '_>>, HarnessError> {
        seeds.iter().map(|&seed| self.open(index, seed)).collect()
    }

    /// What decides each scenario's sequences, by scenario name, for the suite fingerprint
    /// (the scene source: each scenario file's bytes). By default the scenario's description
    /// without its frame count.
    fn scenario_inputs(&self) -> Vec<(String, Vec<u8>)> {
        self.scenarios()
            .iter()
            .map(|s| {
                let text = format!("{} {} {} {:?}", s.name, s.model, s.base_seed, s.trackers);
                (s.name.clone(), text.into_bytes())
            })
            .collect()
    }
}

/// What a suite run did.
#[derive(Clone, Debug)]
pub struct SuiteOutcome {
    /// The results (every run in the directory, resumed ones included).
    pub results: ResultsFile,
    /// The results directory.
    pub out: PathBuf,
    /// Runs executed now.
    pub runs_executed: usize,
    /// Runs kept from an earlier, interrupted invocation.
    pub runs_resumed: usize,
    /// Runs recorded as failed (among all).
    pub runs_failed: usize,
    /// Wall time of this invocation (s).
    pub elapsed_s: f64,
    /// Files written (report, figures, CSV).
    pub files: Vec<PathBuf>,
}

/// One planned run.
#[derive(Clone, Debug)]
struct PlannedRun<'r> {
    entry: &'r Entry,
    key: RunKey,
}

/// The runs of one (scenario, seed).
#[derive(Clone, Debug)]
struct SequenceJob<'r> {
    scenario: usize,
    seed: u64,
    /// The first seed of its scenario (overlays are drawn from it).
    first_seed: bool,
    runs: Vec<PlannedRun<'r>>,
}

/// Runs `suite` with an explicit registry and sequence source (the library entry point tests
/// and other front ends use).
pub fn run_suite_with(
    suite: &Suite,
    registry: &Registry,
    source: &dyn SequenceSource,
    options: &RunOptions,
) -> Result<SuiteOutcome, HarnessError> {
    let started = Instant::now();
    let trackers = selected_trackers(suite, registry, options)?;
    check_scenarios(suite, registry, source.scenarios())?;
    check_shard(options.shard)?;
    let seeds = options.seeds.unwrap_or(suite.seeds).max(1);
    // the whole suite's, whatever --trackers and --scenarios select
    let fingerprint = suite_fingerprint(
        suite,
        &entries_named(registry, suite.trackers.as_ref()),
        source,
    );
    let mut store = open_store(suite, options, &fingerprint)?;
    store.set_sweeps(suite.sweeps.clone())?;
    store.set_comparisons(suite.comparisons.clone())?;
    let summaries: Vec<eval::ScenarioSummary> = source
        .scenarios()
        .iter()
        .map(ScenarioInfo::summary)
        .collect();
    store.set_scenarios(&summaries)?;
    let (jobs, resumed) = plan(source.scenarios(), &trackers, seeds, &store, options.shard);
    let threads = options
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let mut machine = describe_machine(threads);
    store.set_header(
        Some(machine.clone()),
        Some(fingerprint.clone()),
        options.shard,
    )?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| HarnessError::ThreadPool {
            threads,
            message: e.to_string(),
        })?;
    let total_runs: usize = jobs.iter().map(|j| j.runs.len()).sum();
    let total_frames: usize = jobs
        .iter()
        .map(|j| j.runs.len() * source.scenarios()[j.scenario].frames)
        .sum();
    let progress = ProgressCounter::new(options.progress.clone(), total_frames as u64, total_runs);
    let (calibrator, calibration_note) = start_calibration(suite, &pool);
    let shared = Shared {
        calibrator,
        store: Mutex::new(store),
        error: Mutex::new(None),
        overlays: Mutex::new(OverlayCollector::default()),
        progress,
        divergence_m: suite.runner.divergence_m,
        overlays_wanted: suite.overlays,
        out: options.out.clone(),
        interaction_px: suite.scoring.interaction_px,
        window_frames: options.window_frames.unwrap_or(WINDOW_FRAMES).max(1),
    };
    run_groups(&by_scenario(&jobs), threads, &pool, source, &shared);
    if let Some(e) = shared.error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let mut store = shared.store.into_inner().unwrap_or_else(|p| p.into_inner());
    if let Some(calibrator) = &shared.calibrator {
        machine.calibration = calibrator.calibration();
        let executed: Vec<RunKey> = jobs
            .iter()
            .flat_map(|j| j.runs.iter().map(|r| r.key.clone()))
            .collect();
        store.normalise_runs(&executed, machine.calibration.ms_cpu_median)?;
    }
    store.set_header(Some(machine.clone()), Some(fingerprint), options.shard)?;
    let mut files = vec![store.finish()?];
    // Overlays are illustrations: failing to draw them must not cost the report.
    let (overlays, overlay_note) = match shared
        .overlays
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
        .draw()
    {
        Ok(overlays) => (overlays, None),
        Err(e) => (
            Vec::new(),
            Some(format!("Overlay images were not drawn: {e}")),
        ),
    };
    if options.shard.is_some() {
        // `artrack merge` puts a shard's overlays in the merged report
        files.push(eval::save_overlays(&options.out, &overlays)?);
    }
    let elapsed_s = started.elapsed().as_secs_f64();
    let mut notes = vec![
        format!(
            "{total_runs} run(s) executed in {elapsed_s:.1} s wall time on {threads} worker thread(s); {resumed} run(s) kept from an earlier invocation (--resume)"
        ),
        timing_note(&machine),
    ];
    notes.extend(calibration_note);
    notes.extend(overlay_note);
    let report = build_report(&ReportInput {
        results: store.results(),
        frames: store.all_frames(),
        overlays: &overlays,
        notes: &notes,
    });
    files.extend(write_report(&options.out, &report)?);
    let results = store.results().clone();
    Ok(SuiteOutcome {
        runs_failed: results
            .runs
            .iter()
            .filter(|r| r.status == RunStatus::Failed)
            .count(),
        results,
        out: options.out.clone(),
        runs_executed: total_runs,
        runs_resumed: resumed,
        elapsed_s,
        files,
    })
}

/// Opens the results directory: fresh, or (`--resume`) the one there if its fingerprint is
/// this suite's.
fn open_store(
    suite: &Suite,
    options: &RunOptions,
    fingerprint: &Fingerprint,
) -> Result<ResultsStore, HarnessError> {
    if !options.resume {
        return Ok(ResultsStore::create(&options.out, &suite.name)?);
    }
    let store = ResultsStore::resume(&options.out, &suite.name)?;
    let recorded = store.results();
    if let Some(before) = recorded.fingerprint.as_ref() {
        let changes = before.differences(fingerprint);
        if !changes.is_empty() && !recorded.runs.is_empty() {
            return Err(HarnessError::FingerprintMismatch {
                path: options.out.join("results.json"),
                changes,
            });
        }
    }
    if recorded.shard != options.shard && !recorded.runs.is_empty() {
        let name =
            |s: Option<Shard>| s.map_or("the whole suite".to_string(), |s| format!("shard {s}"));
        return Err(HarnessError::ShardMismatch {
            path: options.out.join("results.json"),
            found: name(recorded.shard),
            expected: name(options.shard),
        });
    }
    Ok(store)
}

/// Refuses a shard index outside its count.
fn check_shard(shard: Option<Shard>) -> Result<(), HarnessError> {
    match shard {
        Some(s) if s.count == 0 || s.index >= s.count => Err(HarnessError::InvalidShard {
            value: format!("{}/{}", s.index, s.count),
        }),
        _ => Ok(()),
    }
}

/// The calibrator (with its first samples taken on a worker of `pool`), or why there is none.
fn start_calibration(
    suite: &Suite,
    pool: &rayon::ThreadPool,
) -> (Option<Calibrator>, Option<String>) {
    let Some(dir) = robots_dir(&suite.path) else {
        return (
            None,
            Some("No calibration: robots/kuka_lwr4_sdh2.urdf was not found beside the suite; runtimes are not normalised.".to_string()),
        );
    };
    match Calibrator::new(&dir) {
        Ok(c) => {
            pool.install(|| (0..SAMPLES_BEFORE_RUNS).for_each(|_| c.sample()));
            (Some(c), None)
        }
        Err(e) => (
            None,
            Some(format!(
                "No calibration ({e}); runtimes are not normalised."
            )),
        ),
    }
}

/// How the report's timings must be read.
fn timing_note(machine: &Machine) -> String {
    let c = &machine.calibration;
    let calibration = if c.samples > 0 {
        format!(
            "; x ref = CPU time over the calibration workload ({}), {:.3} ms median CPU (min {:.3}, max {:.3}, {} samples, taken before and between the runs)",
            c.workload, c.ms_cpu_median, c.ms_cpu_min, c.ms_cpu_max, c.samples
        )
    } else {
        String::new()
    };
    format!(
        "Timings: wall-clock and thread CPU time of each tracker's per-frame call, on {} ({} threads; {}){calibration}. Runs shared the cores: wall times grow with --threads, CPU times much less.",
        machine.label(),
        machine.threads,
        machine.os
    )
}

/// The registry entries to run, in registry order.
fn selected_trackers<'r>(
    suite: &Suite,
    registry: &'r Registry,
    options: &RunOptions,
) -> Result<Vec<&'r Entry>, HarnessError> {
    let wanted = options.trackers.as_ref().or(suite.trackers.as_ref());
    for name in wanted.into_iter().flatten() {
        if registry.get(name).is_none() {
            return Err(HarnessError::UnknownTracker {
                name: name.clone(),
                known: registry.ids(),
            });
        }
    }
    for (i, sweep) in suite.sweeps.iter().enumerate() {
        if let Some(id) = sweep.trackers.iter().find(|id| registry.get(id).is_none()) {
            return Err(HarnessError::SuiteInvalid {
                path: suite.path.clone(),
                field: format!("sweep[{i}].trackers"),
                value: id.clone(),
                fix: format!(
                    "use registered tracker ids or the suite's [[variant]] ids: {}",
                    registry.ids()
                ),
            });
        }
    }
    for (i, c) in suite.comparisons.iter().enumerate() {
        for id in [&c.a, &c.b] {
            if registry.get(id).is_none() {
                return Err(HarnessError::SuiteInvalid {
                    path: suite.path.clone(),
                    field: format!("comparison[{i}]"),
                    value: id.clone(),
                    fix: format!("use registered tracker ids: {}", registry.ids()),
                });
            }
        }
    }
    Ok(entries_named(registry, wanted))
}

/// The registry entries named in `wanted` (every entry for `None`), in registry order.
fn entries_named<'r>(registry: &'r Registry, wanted: Option<&Vec<String>>) -> Vec<&'r Entry> {
    registry
        .entries()
        .iter()
        .filter(|e| wanted.is_none_or(|w| w.iter().any(|id| id == e.id())))
        .collect()
}

/// Refuses what would silently change the benchmark: two scenarios of the same name (their
/// runs would overwrite each other's results) and unknown ids in a scenario's tracker list
/// (a typo would run nothing for it).
fn check_scenarios(
    suite: &Suite,
    registry: &Registry,
    scenarios: &[ScenarioInfo],
) -> Result<(), HarnessError> {
    let invalid = |field: String, value: &str, fix: String| HarnessError::SuiteInvalid {
        path: suite.path.clone(),
        field,
        value: value.to_string(),
        fix,
    };
    for (i, scenario) in scenarios.iter().enumerate() {
        if scenarios[..i].iter().any(|s| s.name == scenario.name) {
            return Err(invalid(
                "scenario.name".to_string(),
                &scenario.name,
                "list each scenario once; give copies with other settings their own `name`"
                    .to_string(),
            ));
        }
        for id in scenario.trackers.iter().flatten() {
            if registry.get(id).is_none() {
                return Err(invalid(
                    format!("trackers of scenario `{}`", scenario.name),
                    id,
                    format!("use registered tracker ids: {}", registry.ids()),
                ));
            }
        }
    }
    Ok(())
}

/// Whether a recorded run stands on `--resume`: it finished ok over the `frames` planned now
/// (a failed run is retried, and a run of an earlier `--frames` would not be comparable).
fn keeps(store: &ResultsStore, key: &RunKey, frames: usize) -> bool {
    store
        .results()
        .run(key)
        .is_some_and(|r| r.status == RunStatus::Ok && r.frames == frames)
}

/// Every (scenario, seed) with the runs it still needs; also how many runs are kept. With a
/// shard `I/N`, only the groups whose position in (scenario, seed) order is `I` modulo `N`
/// (whether or not they still have runs to do, so the slices do not depend on `--resume`).
fn plan<'r>(
    scenarios: &[ScenarioInfo],
    trackers: &[&'r Entry],
    seeds: u64,
    store: &ResultsStore,
    shard: Option<Shard>,
) -> (Vec<SequenceJob<'r>>, usize) {
    let mut jobs = Vec::new();
    let mut resumed = 0;
    let mut position = 0usize;
    for (index, scenario) in scenarios.iter().enumerate() {
        for k in 0..seeds {
            let seed = scenario.base_seed.wrapping_add(k);
            position += 1;
            if shard.is_some_and(|s| (position - 1) % s.count != s.index) {
                continue;
            }
            let mut runs = Vec::new();
            for &entry in trackers {
                let allowed = scenario
                    .trackers
                    .as_ref()
                    .is_none_or(|t| t.iter().any(|id| id == entry.id()));
                if !allowed || !entry.runs_on(&scenario.name, &scenario.model) {
                    continue;
                }
                let key = RunKey {
                    scenario: scenario.name.clone(),
                    tracker: entry.id().to_string(),
                    seed,
                };
                if keeps(store, &key, scenario.frames) {
                    resumed += 1;
                } else {
                    runs.push(PlannedRun { entry, key });
                }
            }
            if !runs.is_empty() {
                jobs.push(SequenceJob {
                    scenario: index,
                    seed,
                    first_seed: k == 0,
                    runs,
                });
            }
        }
    }
    (jobs, resumed)
}

/// State shared by the workers.
struct Shared {
    calibrator: Option<Calibrator>,
    store: Mutex<ResultsStore>,
    error: Mutex<Option<HarnessError>>,
    overlays: Mutex<OverlayCollector>,
    progress: ProgressCounter,
    divergence_m: f64,
    overlays_wanted: bool,
    /// The output folder (MOTChallenge files go to its `mot/`).
    out: std::path::PathBuf,
    /// The interaction threshold of interactions.csv (px).
    interaction_px: f64,
    /// Frames rendered and tracked at a time per sequence.
    window_frames: usize,
}

impl Shared {
    fn failed_already(&self) -> bool {
        self.error.lock().map(|e| e.is_some()).unwrap_or(true)
    }

    fn fail(&self, error: HarnessError) {
        if let Ok(mut slot) = self.error.lock() {
            slot.get_or_insert(error);
        }
    }

    /// Keeps the overlay frame of a sequence.
    fn add_overlay_base(&self, sequence: &Finished) {
        let base = sequence
            .overlay
            .as_ref()
            .and_then(|o| OverlayBase::of(o, &sequence.header, sequence.truth()));
        if let (Ok(mut o), Some(base)) = (self.overlays.lock(), base) {
            o.bases.insert(sequence.header.scenario.clone(), base);
        }
    }

    /// Keeps a run's estimate at the overlay frame.
    fn add_overlay_estimate(&self, sequence: &Finished, entry: &Entry, output: &RunOutput) {
        let (Some(state), Ok(mut o)) = (output.overlay_state.clone(), self.overlays.lock()) else {
            return;
        };
        o.estimates.push(OverlayEstimate {
            scenario: sequence.header.scenario.clone(),
            tracker: eval::report::display_name(&output.record),
            reference: entry.card.reference,
            state,
        });
    }

    /// gt.txt and interactions.csv of a multi-target sequence ([`crate::mot`]).
    fn write_mot_truth(&self, sequence: &Finished) {
        let truth: Vec<_> = sequence
            .truth()
            .frames
            .iter()
            .map(|f| f.targets.clone())
            .collect();
        if truth.iter().all(Vec::is_empty) {
            return;
        }
        let h = &sequence.header;
        let dir = crate::mot::sequence_dir(&self.out, &h.scenario, h.seed);
        let written = crate::mot::write_atomic(&dir.join("gt.txt"), &crate::mot::gt_text(&truth))
            .and_then(|()| {
                let text = crate::mot::interactions_text(&truth, self.interaction_px);
                crate::mot::write_atomic(&dir.join("interactions.csv"), &text)
            });
        if let Err(e) = written {
            self.fail(e);
        }
    }

    /// One tracker's MOTChallenge file, for runs that report targets.
    fn write_mot_run(&self, sequence: &Finished, tracker: &str, estimates: &[Estimate]) {
        if estimates.iter().all(|e| e.targets.is_empty()) {
            return;
        }
        let h = &sequence.header;
        let dir = crate::mot::sequence_dir(&self.out, &h.scenario, h.seed);
        let path = dir.join(format!("{tracker}.txt"));
        if let Err(e) = crate::mot::write_atomic(&path, &crate::mot::tracker_text(estimates)) {
            self.fail(e);
        }
    }

    fn record(&self, run: RunRecord, frames: Vec<eval::FrameRecord>) {
        let result = match self.store.lock() {
            Ok(mut store) => store.record(run, frames).map_err(HarnessError::from),
            Err(_) => return,
        };
        if let Err(e) = result {
            self.fail(e);
        }
        self.progress.run_finished();
    }
}

/// A (scenario, seed) whose frames have all been tracked: what scoring still needs.
struct Finished {
    header: SequenceHeader,
    scorer: Arc<Scorer>,
    overlay: Option<OverlayFrame>,
}

impl Finished {
    fn truth(&self) -> &SequenceTruth {
        self.scorer.truth()
    }
}

/// Runs the groups on `lanes` threads of our own, each taking the next group and running it
/// on the pool (rendering and tracking in parallel there). A rayon worker waiting inside a
/// group may take up another group's work, and would open any number of groups if groups were
/// rayon tasks themselves; with lanes, at most `lanes` groups are open at a time, which bounds
/// memory (a group holds one window of frames per seed).
fn run_groups(
    groups: &[Vec<&SequenceJob>],
    lanes: usize,
    pool: &rayon::ThreadPool,
    source: &dyn SequenceSource,
    shared: &Shared,
) {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let lane = || {
        while let Some(group) = groups.get(next.fetch_add(1, std::sync::atomic::Ordering::Relaxed))
        {
            pool.install(|| run_group(group, source, shared));
        }
    };
    std::thread::scope(|scope| {
        for _ in 0..lanes.min(groups.len()) {
            scope.spawn(lane);
        }
    });
}

/// The planned (scenario, seed) jobs grouped by scenario (the seeds of a scenario share their
/// clean renders), in plan order.
fn by_scenario<'j, 'r>(jobs: &'j [SequenceJob<'r>]) -> Vec<Vec<&'j SequenceJob<'r>>> {
    let mut groups: Vec<Vec<&SequenceJob>> = Vec::new();
    for job in jobs {
        match groups.last_mut() {
            Some(group) if group[0].scenario == job.scenario => group.push(job),
            _ => groups.push(vec![job]),
        }
    }
    groups
}

/// The tracker runs of one (scenario, seed) job, in the order of its planned runs (`None`
/// for the oracle, made after the last frame).
fn tracker_runs<'r>(
    job: &SequenceJob<'r>,
    header: &SequenceHeader,
    divergence_m: f64,
) -> Vec<Option<TrackerRun<'r>>> {
    job.runs
        .iter()
        .map(|run| match &run.entry.kind {
            EntryKind::Tracker(variant) => {
                Some(TrackerRun::new(variant, run.key.seed, header, divergence_m))
            }
            EntryKind::Oracle { .. } => None,
        })
        .collect()
}

/// Renders the seeds of one scenario a window at a time (the clean images once, each seed's
/// sensor noise on top), advances every tracker run of every seed over the window (in
/// parallel) before rendering the next, then scores and records every run.
fn run_group(group: &[&SequenceJob], source: &dyn SequenceSource, shared: &Shared) {
    if shared.failed_already() || group.is_empty() {
        return;
    }
    let seeds: Vec<u64> = group.iter().map(|job| job.seed).collect();
    let mut tracked: Vec<Vec<Option<TrackerRun>>> = Vec::new();
    let streamed = source
        .open_seeds(group[0].scenario, &seeds)
        .and_then(|streams| {
            if let Some(c) = &shared.calibrator {
                // one sample per group, on a worker, under the load the runs see
                c.sample();
            }
            tracked = group
                .iter()
                .zip(&streams)
                .map(|(job, stream)| tracker_runs(job, stream.header(), shared.divergence_m))
                .collect();
            stream_frames(streams, &mut tracked, shared)
        });
    let sequences = match streamed {
        Ok(s) => s,
        Err(e) => {
            // a scene that cannot be rendered fails its runs, not the suite
            let reason = format!("the scene could not be rendered: {e}");
            for run in group.iter().flat_map(|job| &job.runs) {
                let record = failed_record(&run.key, run.entry, None, 0, reason.clone());
                shared.record(record, Vec::new());
            }
            return;
        }
    };
    let mut runs = Vec::new();
    for ((job, sequence), tracker_runs) in group.iter().zip(&sequences).zip(tracked) {
        shared.write_mot_truth(sequence);
        let overlay = shared.overlays_wanted && job.first_seed;
        if overlay {
            shared.add_overlay_base(sequence);
        }
        runs.extend(
            job.runs
                .iter()
                .zip(tracker_runs)
                .map(|(run, tracker_run)| (sequence, overlay, run, tracker_run)),
        );
    }
    runs.into_par_iter()
        .with_max_len(1)
        .for_each(|(sequence, overlay, run, tracker_run)| {
            if shared.failed_already() {
                return;
            }
            let output = run_one(sequence, run, tracker_run, shared);
            if overlay {
                shared.add_overlay_estimate(sequence, run.entry, &output);
            }
            shared.record(output.record, output.frames);
        });
}

/// Reads the streams (one per seed) window by window in lockstep, advancing every tracker run
/// over its seed's window before the next is rendered (so only one window of images per seed
/// is held), and keeps each seed's overlay frame.
fn stream_frames(
    mut streams: Vec<Box<dyn FrameStream + '_>>,
    runs: &mut [Vec<Option<TrackerRun>>],
    shared: &Shared,
) -> Result<Vec<Finished>, HarnessError> {
    let headers: Vec<SequenceHeader> = streams.iter().map(|s| s.header().clone()).collect();
    let mut overlays: Vec<Option<OverlayFrame>> = vec![None; streams.len()];
    let mut done = 0;
    loop {
        let windows = streams
            .iter_mut()
            .map(|s| s.next_frames(shared.window_frames))
            .collect::<Result<Vec<_>, _>>()?;
        let frames = windows.iter().map(Vec::len).max().unwrap_or(0);
        if frames == 0 {
            break;
        }
        for ((header, window), overlay) in headers.iter().zip(&windows).zip(&mut overlays) {
            if let Some(f) = header
                .overlay_frame
                .filter(|f| (done..done + window.len()).contains(f))
            {
                *overlay = OverlayFrame::of(f, &window[f - done]);
            }
        }
        let work: Vec<_> = runs
            .iter_mut()
            .zip(&streams)
            .zip(headers.iter().zip(&windows))
            .flat_map(|((seed_runs, stream), (header, window))| {
                seed_runs
                    .iter_mut()
                    .flatten()
                    .map(move |run| (run, header, stream.truth(), window))
            })
            .collect();
        work.into_par_iter()
            .with_max_len(1)
            .for_each(|(run, header, truth, window)| {
                run.advance(header, truth, window, &shared.progress)
            });
        done += frames;
    }
    streams
        .into_iter()
        .zip(headers)
        .zip(overlays)
        .map(|((stream, header), overlay)| {
            Ok(Finished {
                header,
                scorer: stream.finish()?,
                overlay,
            })
        })
        .collect()
}

/// A finished run.
struct RunOutput {
    record: RunRecord,
    frames: Vec<eval::FrameRecord>,
    overlay_state: Option<Vec<f64>>,
}

/// Scores one run of a finished sequence: the tracker's (already advanced over every frame)
/// or the oracle's (made now from the complete truth).
fn run_one(
    sequence: &Finished,
    run: &PlannedRun,
    tracker_run: Option<TrackerRun>,
    shared: &Shared,
) -> RunOutput {
    let entry = run.entry;
    let seed = run.key.seed;
    let n = sequence.header.frames as u64;
    let detector = sequence.header.detector_label.as_deref();
    let tracked = match (&entry.kind, tracker_run) {
        (EntryKind::Oracle { pixel_sigma_px }, _) => {
            let (estimates, wall_ms) = oracle_estimates(
                sequence.truth(),
                &sequence.header.scenario,
                seed,
                *pixel_sigma_px,
            );
            shared.progress.frames(n);
            Ok((estimates, Timings::wall_only(wall_ms)))
        }
        (EntryKind::Tracker(_), Some(tracker_run)) => tracker_run.finish(),
        (EntryKind::Tracker(_), None) => Err(Failure {
            frames_done: 0,
            reason: "was never started (a harness defect: no run was planned for it)".to_string(),
        }),
    };
    let floor_model = Some(sequence.truth().noise.describe());
    let (estimates, times) = match tracked {
        Ok(t) => t,
        Err(f) => {
            shared
                .progress
                .frames(n.saturating_sub(f.frames_done as u64));
            return RunOutput {
                record: failed_record(&run.key, entry, detector, f.frames_done, f.reason),
                frames: Vec::new(),
                overlay_state: None,
            };
        }
    };
    shared.write_mot_run(sequence, &run.key.tracker, &estimates);
    let protocol = entry.protocol(detector, floor_model);
    // A scorer panic fails this run only, like a tracker's.
    let scored = match catch_unwind(AssertUnwindSafe(|| {
        sequence.scorer.score(&estimates, Some(times.frame_times()))
    })) {
        Ok(Ok(score)) => Ok(score),
        Ok(Err(e)) => Err(format!("its estimates could not be scored: {e}")),
        Err(p) => Err(format!("the scorer panicked: {}", panic_message(&*p))),
    };
    match scored {
        Ok(score) => RunOutput {
            overlay_state: sequence
                .overlay
                .as_ref()
                .and_then(|o| estimates.get(o.frame))
                .and_then(|e| e.state.clone()),
            record: RunRecord {
                scenario: run.key.scenario.clone(),
                tracker: run.key.tracker.clone(),
                seed,
                status: RunStatus::Ok,
                reason: None,
                frames: estimates.len(),
                metrics: normalised(
                    score.metrics,
                    shared
                        .calibrator
                        .as_ref()
                        .map(|c| c.calibration().ms_cpu_median),
                ),
                protocol,
            },
            frames: score.frames,
        },
        Err(reason) => RunOutput {
            record: failed_record(&run.key, entry, detector, estimates.len(), reason),
            frames: Vec::new(),
            overlay_state: None,
        },
    }
}

fn failed_record(
    key: &RunKey,
    entry: &Entry,
    detector: Option<&str>,
    frames: usize,
    reason: String,
) -> RunRecord {
    RunRecord {
        scenario: key.scenario.clone(),
        tracker: key.tracker.clone(),
        seed: key.seed,
        status: RunStatus::Failed,
        reason: Some(reason),
        frames,
        metrics: Default::default(),
        protocol: entry.protocol(detector, None),
    }
}

/// A run's metrics with the normalised CPU times of the calibration so far (rewritten with
/// the final calibration when the suite ends).
fn normalised(mut metrics: eval::Metrics, calibration_ms: Option<f64>) -> eval::Metrics {
    if let Some(c) = calibration_ms {
        eval::runtime::normalise(&mut metrics, c);
    }
    metrics
}

/// Overlay material gathered while the runs go.
#[derive(Default)]
struct OverlayCollector {
    bases: BTreeMap<String, OverlayBase>,
    estimates: Vec<OverlayEstimate>,
}

impl OverlayCollector {
    fn draw(mut self) -> Result<Vec<eval::Overlay>, HarnessError> {
        self.estimates
            .sort_by(|a, b| (&a.scenario, &a.tracker).cmp(&(&b.scenario, &b.tracker)));
        draw_overlays(&self.bases, &self.estimates)
    }
}
