//! The tracker registry: the reference baselines of this crate plus every published-method
//! tracker of the trackers crate (`trackers::registry()`, the integration point).
//!
//! An [`Entry`] is either the oracle (which reads ground truth and therefore is not a
//! `Tracker`) or a factory of `Tracker`s. The labels reports print come from here
//! ([`Entry::protocol`]): reference baselines, trackers initialised from ground truth, and
//! trackers fed by the simulated detector. A tracker declares that it reads detector output
//! by listing a parameter named `detector` in its `TrackerInfo::parameters` (for example
//! `("detector", "keypoints + joint distributions")`); the runner hands detector output only
//! to those trackers (the others get observations without it), so the report's "fed by a
//! detector" label and what a tracker can read always agree.

use crate::baselines::{Frozen, oracle_info};
use eval::Protocol;
use std::sync::Arc;
use track_api::{InitProtocol, Tracker, TrackerInfo};

/// Whether a tracker declares that it reads detector output (a parameter named `detector`).
pub fn reads_detector(info: &TrackerInfo) -> bool {
    info.parameters.iter().any(|(k, _)| k == "detector")
}

/// Makes a fresh tracker.
pub type MakeTracker = Arc<dyn Fn() -> Box<dyn Tracker> + Send + Sync>;

/// How an entry produces estimates.
#[derive(Clone)]
pub enum EntryKind {
    /// The oracle reference baseline (reads ground truth; not a `Tracker`).
    Oracle {
        /// Pixel noise of multi-target centres (the detector's sigma).
        pixel_sigma_px: f64,
    },
    /// A `Tracker` made fresh for every run.
    Tracker(MakeTracker),
}

impl std::fmt::Debug for EntryKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EntryKind::Oracle { pixel_sigma_px } => {
                write!(f, "Oracle {{ pixel_sigma_px: {pixel_sigma_px} }}")
            }
            EntryKind::Tracker(_) => write!(f, "Tracker(..)"),
        }
    }
}

/// One registered tracker or baseline.
#[derive(Clone, Debug)]
pub struct Entry {
    /// Its identity card.
    pub info: TrackerInfo,
    /// How it runs.
    pub kind: EntryKind,
}

impl Entry {
    /// Whether it can run on a body model called `model_name` (reference baselines run on
    /// every body).
    pub fn supports(&self, model_name: &str) -> bool {
        self.info.reference || self.info.supports(model_name)
    }

    /// Whether it reads the detector's output (a parameter named `detector`).
    pub fn uses_detector(&self) -> bool {
        reads_detector(&self.info)
    }

    /// How reports must label its runs; `detector` names the detector of the sequence.
    pub fn protocol(&self, detector: Option<&str>, floor_model: Option<String>) -> Protocol {
        let mut labels = Vec::new();
        if self.info.reference {
            labels.push("reference baseline".to_string());
        }
        match (&self.kind, self.info.init) {
            (EntryKind::Oracle { .. }, _) => {
                labels.push("reads ground truth (not a tracker)".to_string())
            }
            (_, InitProtocol::GroundTruthStart) => {
                labels.push(InitProtocol::GroundTruthStart.label().to_string())
            }
            (_, InitProtocol::SelfInitialised) => {
                labels.push(InitProtocol::SelfInitialised.label().to_string())
            }
        }
        if let (true, Some(d)) = (self.uses_detector(), detector) {
            labels.push(format!("fed by a {d}"));
        }
        Protocol {
            reference: self.info.reference,
            paper: self.info.paper.clone(),
            labels,
            floor_model,
        }
    }
}

/// The trackers a suite can run.
#[derive(Clone, Debug, Default)]
pub struct Registry {
    entries: Vec<Entry>,
}

impl Registry {
    /// The reference baselines only (oracle, frozen).
    pub fn baselines(pixel_sigma_px: f64) -> Self {
        let frozen: MakeTracker = Arc::new(|| Box::new(Frozen::default()) as Box<dyn Tracker>);
        Self {
            entries: vec![
                Entry {
                    info: oracle_info(pixel_sigma_px),
                    kind: EntryKind::Oracle { pixel_sigma_px },
                },
                Entry {
                    info: Frozen::info_card(),
                    kind: EntryKind::Tracker(frozen),
                },
            ],
        }
    }

    /// The baselines and every tracker of `trackers::registry()`.
    pub fn standard(pixel_sigma_px: f64) -> Self {
        let mut registry = Self::baselines(pixel_sigma_px);
        for factory in trackers::registry() {
            let factory = Arc::new(factory);
            let info = factory.info.clone();
            registry.add(info, Arc::new(move || factory.make()));
        }
        registry
    }

    /// Adds a tracker (replacing one with the same id).
    pub fn add(&mut self, info: TrackerInfo, make: MakeTracker) {
        self.entries.retain(|e| e.info.id != info.id);
        self.entries.push(Entry {
            info,
            kind: EntryKind::Tracker(make),
        });
    }

    /// Every entry, baselines first.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The entry with `id`.
    pub fn get(&self, id: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.info.id == id)
    }

    /// Every id, comma-separated (for messages).
    pub fn ids(&self) -> String {
        self.entries
            .iter()
            .map(|e| e.info.id.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baselines_are_labelled_as_references() {
        let r = Registry::baselines(1.5);
        let oracle = r.get("oracle").map(|e| e.protocol(None, None));
        assert!(oracle.is_some_and(|p| p.reference
            && p.labels.iter().any(|l| l == "reference baseline")
            && p.labels.iter().any(|l| l.contains("reads ground truth"))));
        let frozen = r
            .get("frozen")
            .map(|e| e.protocol(Some("simulated detector"), None));
        assert!(frozen.is_some_and(|p| {
            p.labels
                .iter()
                .any(|l| l == "initialised from ground truth")
                && !p.labels.iter().any(|l| l.contains("detector"))
        }));
        assert!(r.get("frozen").is_some_and(|e| e.supports("any_body")));
    }
}
