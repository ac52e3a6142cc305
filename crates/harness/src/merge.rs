//! `artrack merge DIR...`: joins the results directories of `artrack run --shard I/N` (one per
//! shard, run on any machines) into one results.json, frames.csv, report.md and report.html,
//! the same as an unsharded run's apart from the timings and the machine record.
//!
//! Refuses shards of different suites or fingerprints (naming the parts that changed), a
//! shard given twice, a directory that is not a shard, and missing shards (naming them).
//! Each shard's runs keep the normalised runtimes of their own machine's calibration.
//!
//! This room reads shard directories and writes only the output directory.

use crate::error::HarnessError;
use eval::{ResultsFile, ResultsStore, Shard, build_report, load_overlays, write_report};
use std::path::{Path, PathBuf};

/// What a merge did.
#[derive(Clone, Debug)]
pub struct MergeOutcome {
    /// The merged results.
    pub results: ResultsFile,
    /// Shards joined.
    pub shards: usize,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// One shard directory, read.
struct ShardDir {
    dir: PathBuf,
    store: ResultsStore,
    shard: Shard,
}

fn invalid(dir: &Path, message: String) -> HarnessError {
    HarnessError::Merge {
        path: dir.join("results.json"),
        message,
    }
}

/// Reads a shard's results directory.
fn read_shard(dir: &Path) -> Result<ShardDir, HarnessError> {
    let path = dir.join("results.json");
    if !path.is_file() {
        return Err(invalid(
            dir,
            "not found: give the --out directory of an `artrack run --shard I/N`".to_string(),
        ));
    }
    let suite = eval::read_results(&path)?.suite;
    let store = ResultsStore::resume(dir, &suite)?;
    let shard = store.results().shard.ok_or_else(|| {
        invalid(
            dir,
            "holds a whole suite, not a shard (it was run without --shard)".to_string(),
        )
    })?;
    Ok(ShardDir {
        dir: dir.to_path_buf(),
        store,
        shard,
    })
}

/// Checks that the shards are of one suite and fingerprint and that each of `0..N` is there
/// exactly once.
fn check_shards(shards: &[ShardDir]) -> Result<(), HarnessError> {
    let Some(first) = shards.first() else {
        return Err(HarnessError::Merge {
            path: PathBuf::from("."),
            message: "no shard directory given".to_string(),
        });
    };
    let head = first.store.results();
    for s in &shards[1..] {
        let r = s.store.results();
        if r.suite != head.suite {
            return Err(invalid(
                &s.dir,
                format!(
                    "is of suite `{}`, {} of `{}`",
                    r.suite,
                    first.dir.display(),
                    head.suite
                ),
            ));
        }
        let changes = match (&head.fingerprint, &r.fingerprint) {
            (Some(a), Some(b)) => a.differences(b),
            (None, None) => Vec::new(),
            _ => vec!["one shard has no fingerprint".to_string()],
        };
        if !changes.is_empty() {
            return Err(invalid(
                &s.dir,
                format!(
                    "has another suite fingerprint than {} ({}): rerun every shard from the same inputs",
                    first.dir.display(),
                    changes.join(", ")
                ),
            ));
        }
        if s.shard.count != first.shard.count {
            return Err(invalid(
                &s.dir,
                format!(
                    "is shard {} but {} is shard {}: every shard must be of the same N",
                    s.shard,
                    first.dir.display(),
                    first.shard
                ),
            ));
        }
    }
    let count = first.shard.count;
    for index in 0..count {
        let holders: Vec<&ShardDir> = shards.iter().filter(|s| s.shard.index == index).collect();
        if holders.len() > 1 {
            return Err(invalid(
                &holders[1].dir,
                format!(
                    "shard {index}/{count} is given twice (also {})",
                    holders[0].dir.display()
                ),
            ));
        }
    }
    let missing: Vec<String> = (0..count)
        .filter(|i| !shards.iter().any(|s| s.shard.index == *i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(HarnessError::Merge {
            path: first.dir.join("results.json"),
            message: format!(
                "shard(s) {} missing: run `artrack run --shard I/{count}` for each and name every directory",
                missing.join(", ")
            ),
        });
    }
    Ok(())
}

/// Joins the shard directories `dirs` into `out`.
pub fn merge_shards(dirs: &[PathBuf], out: &Path) -> Result<MergeOutcome, HarnessError> {
    let mut shards = dirs
        .iter()
        .map(|d| read_shard(d))
        .collect::<Result<Vec<_>, _>>()?;
    check_shards(&shards)?;
    shards.sort_by_key(|s| s.shard.index);
    let head = shards[0].store.results().clone();
    let mut store = ResultsStore::create(out, &head.suite)?;
    let mut overlays = Vec::new();
    let mut notes = vec![format!("Merged from {} shards:", shards.len())];
    for s in &shards {
        for run in &s.store.results().runs {
            let frames = s
                .store
                .frames(&run.key())
                .map(<[_]>::to_vec)
                .unwrap_or_default();
            store.record(run.clone(), frames)?;
        }
        store.set_scenarios(&s.store.results().scenarios)?;
        overlays.extend(load_overlays(&s.dir)?);
        notes.push(shard_note(s));
    }
    overlays.sort_by(|a, b| (&a.scenario, &a.tracker).cmp(&(&b.scenario, &b.tracker)));
    store.set_header(head.machine.clone(), head.fingerprint.clone(), None)?;
    store.set_sweeps(head.sweeps.clone())?;
    store.set_comparisons(head.comparisons.clone())?;
    let mut files = vec![store.finish()?];
    let report = build_report(&eval::ReportInput {
        results: store.results(),
        frames: store.all_frames(),
        overlays: &overlays,
        notes: &notes,
    });
    files.extend(write_report(out, &report)?);
    Ok(MergeOutcome {
        results: store.results().clone(),
        shards: shards.len(),
        files,
    })
}

/// `shard 0/2 (DIR): 24 runs on HOST (CPU, N cores), calibration X ms`.
fn shard_note(s: &ShardDir) -> String {
    let r = s.store.results();
    let machine = r
        .machine
        .as_ref()
        .map_or("an unrecorded machine".to_string(), |m| {
            format!(
                "{}, calibration {:.3} ms",
                m.label(),
                m.calibration.ms_cpu_median
            )
        });
    format!(
        "shard {} ({}): {} runs on {machine}; its timings (and x ref figures) are that machine's",
        s.shard,
        s.dir.display(),
        r.runs.len()
    )
}
