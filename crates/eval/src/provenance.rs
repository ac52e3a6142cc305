//! Where and from what a results file was made: the `machine` record (the computer, the build,
//! the thread count and a calibration figure measured in the same run) and the suite
//! `fingerprint` (hashes of every input that decides the scores). Schema only: the harness
//! measures the machine and hashes the inputs; `compare`, `--resume` and `merge` read these.
//!
//! This room may not read the system or the suite's files; it holds the values and the rules
//! that compare them.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The machine and build a suite ran on.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Machine {
    /// Host name (`/proc/sys/kernel/hostname`; empty where unreadable).
    pub host: String,
    /// CPU model (`model name` of /proc/cpuinfo).
    pub cpu_model: String,
    /// Logical cores the process may use.
    pub logical_cores: usize,
    /// The CPU clock (MHz) /proc/cpuinfo reports, where readable.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clock_mhz: Option<f64>,
    /// Operating system, architecture and kernel.
    pub os: String,
    /// `rustc --version` of the build.
    pub rustc: String,
    /// artrack's version.
    pub artrack_version: String,
    /// The git commit artrack was built from (absent when built outside a git checkout).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub artrack_commit: Option<String>,
    /// Worker threads of the run.
    pub threads: usize,
    /// The calibration workload measured in the same run.
    pub calibration: Calibration,
}

/// A fixed workload of artrack's own, timed in the run it calibrates: runtimes divided by its
/// CPU time (`xref_*` metrics) can be compared between machines.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Calibration {
    /// What the workload is.
    pub workload: String,
    /// Median thread CPU time of one workload (ms): the unit of the `xref_*` metrics.
    pub ms_cpu_median: f64,
    /// Smallest sample (ms).
    pub ms_cpu_min: f64,
    /// Largest sample (ms).
    pub ms_cpu_max: f64,
    /// Median wall-clock time of one workload (ms).
    pub ms_wall_median: f64,
    /// Samples taken (before the runs and between them, on the workers).
    pub samples: usize,
}

impl Machine {
    /// Whether `other` is the same computer: same host, CPU model and core count.
    pub fn same_computer(&self, other: &Machine) -> bool {
        !self.host.is_empty()
            && self.host == other.host
            && self.cpu_model == other.cpu_model
            && self.logical_cores == other.logical_cores
    }

    /// `host (CPU model, N cores)`, for messages.
    pub fn label(&self) -> String {
        let host = if self.host.is_empty() {
            "unnamed host"
        } else {
            &self.host
        };
        format!("{host} ({}, {} cores)", self.cpu_model, self.logical_cores)
    }
}

/// The hashes of what decides a suite's scores: the suite file, each scenario file, the
/// detector and scoring settings, each tracker's parameters and artrack's version.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fingerprint {
    /// Hash of every part (hex).
    pub hash: String,
    /// Each part's hash (hex), by name (`suite`, `scenario:NAME`, `detector`, `scoring`,
    /// `tracker:ID`, `artrack_version`).
    pub parts: BTreeMap<String, String>,
}

impl Fingerprint {
    /// The fingerprint of these parts' contents (each hashed, then the list of hashes).
    pub fn of<'a>(parts: impl IntoIterator<Item = (String, &'a [u8])>) -> Self {
        let parts: BTreeMap<String, String> = parts
            .into_iter()
            .map(|(name, bytes)| (name, hex(fnv1a(bytes))))
            .collect();
        let joined: String = parts
            .iter()
            .map(|(name, hash)| format!("{name}={hash}\n"))
            .collect();
        Self {
            hash: hex(fnv1a(joined.as_bytes())),
            parts,
        }
    }

    /// What differs from `other`, one line per part (`scenario:x changed`, `tracker:y only in
    /// ...`); empty when the hashes agree.
    pub fn differences(&self, other: &Fingerprint) -> Vec<String> {
        if self.hash == other.hash {
            return Vec::new();
        }
        let mut out = Vec::new();
        for (name, hash) in &self.parts {
            match other.parts.get(name) {
                Some(h) if h == hash => {}
                Some(_) => out.push(format!("{name} changed")),
                None => out.push(format!("{name} is gone")),
            }
        }
        for name in other.parts.keys() {
            if !self.parts.contains_key(name) {
                out.push(format!("{name} is new"));
            }
        }
        if out.is_empty() {
            out.push("the combined hash differs".to_string());
        }
        out
    }
}

/// 64-bit FNV-1a: a change detector for inputs, not a cryptographic hash.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fn hex(h: u64) -> String {
    format!("{h:016x}")
}

/// Which slice of a suite's planned runs a results directory holds (`artrack run --shard I/N`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This slice, from 0.
    pub index: usize,
    /// Slices in all.
    pub count: usize,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_name_the_parts() {
        let a = Fingerprint::of([
            ("suite".to_string(), &b"x"[..]),
            ("scenario:a".to_string(), &b"1"[..]),
        ]);
        let b = Fingerprint::of([
            ("suite".to_string(), &b"x"[..]),
            ("scenario:a".to_string(), &b"2"[..]),
            ("tracker:t".to_string(), &b""[..]),
        ]);
        assert!(a.differences(&a.clone()).is_empty());
        assert_eq!(
            a.differences(&b),
            vec![
                "scenario:a changed".to_string(),
                "tracker:t is new".to_string()
            ]
        );
    }
}
