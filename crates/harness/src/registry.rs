//! The tracker registry: the reference baselines of this crate plus every published-method
//! variant of the trackers crate (`trackers::registry()`, the integration point).
//!
//! An [`Entry`] is either the oracle (which reads ground truth and therefore is not a
//! `Tracker`) or a [`Variant`]. Both carry a [`VariantCard`]; the labels reports print come
//! from it ([`Entry::protocol`]): reference baselines, trackers initialised from ground truth,
//! what each reads (its declared [`Inputs`]), and the detector that fed the ones that read
//! detections. The runner hands each run exactly the inputs its card declares
//! (`Observation::restricted_to`), so a label and what a tracker could read always agree.

use crate::baselines::{FrozenFamily, oracle_card};
use crate::error::HarnessError;
use eval::Protocol;
use track_api::{Inputs, Variant, VariantCard};

/// How an entry produces estimates.
#[derive(Clone, Debug)]
pub enum EntryKind {
    /// The oracle reference baseline (reads ground truth; not a `Tracker`).
    Oracle {
        /// Pixel noise of multi-target centres (the detector's sigma).
        pixel_sigma_px: f64,
    },
    /// A tracker variant; every run builds a fresh tracker.
    Tracker(Variant),
}

/// Why [`Registry::add_patched`] refused a patch.
#[derive(Clone, Debug, PartialEq)]
pub enum PatchError {
    /// No entry of that id; the registered ids, for the message.
    Unknown(String),
    /// The entry is the oracle, which has no parameters.
    NotATracker,
    /// The family refused the patched parameters: its message.
    Invalid(String),
}

impl std::fmt::Display for PatchError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unknown(ids) => write!(f, "not a registered tracker (registered: {ids})"),
            Self::NotATracker => write!(f, "the oracle is not a tracker and has no parameters"),
            Self::Invalid(why) => write!(f, "{why}"),
        }
    }
}

impl std::error::Error for PatchError {}

/// One registered tracker or baseline.
#[derive(Clone, Debug)]
pub struct Entry {
    /// Its card (for a tracker, the variant's own).
    pub card: VariantCard,
    /// How it runs.
    pub kind: EntryKind,
    /// Only on these scenarios (a suite's `[[variant]]` with `scenarios`); `None`: wherever
    /// its body fits.
    pub only_scenarios: Option<Vec<String>>,
}

impl Entry {
    /// A tracker variant's entry.
    pub fn tracker(variant: Variant) -> Self {
        Self {
            card: variant.card().clone(),
            kind: EntryKind::Tracker(variant),
            only_scenarios: None,
        }
    }

    /// Whether it runs on scenario `name` of body `model_name`.
    pub fn runs_on(&self, name: &str, model_name: &str) -> bool {
        self.supports(model_name)
            && self
                .only_scenarios
                .as_ref()
                .is_none_or(|only| only.iter().any(|s| s == name))
    }

    /// Its id.
    pub fn id(&self) -> &str {
        &self.card.id
    }

    /// Whether it can run on a body model called `model_name`.
    pub fn supports(&self, model_name: &str) -> bool {
        self.card.supports(model_name)
    }

    /// What it reads.
    pub fn inputs(&self) -> Inputs {
        self.card.inputs
    }

    /// How reports must label its runs; `detector` names the detector of the sequence.
    pub fn protocol(&self, detector: Option<&str>, floor_model: Option<String>) -> Protocol {
        let card = &self.card;
        let mut labels = Vec::new();
        if card.reference {
            labels.push("reference baseline".to_string());
        }
        match self.kind {
            EntryKind::Oracle { .. } => {
                labels.push("reads ground truth (not a tracker)".to_string())
            }
            EntryKind::Tracker(_) => {
                labels.push(card.init.label().to_string());
                labels.push(format!("reads {}", card.inputs.label()));
            }
        }
        if let (true, Some(d)) = (card.inputs.reads_detector(), detector) {
            labels.push(format!("fed by a {d}"));
        }
        Protocol {
            reference: card.reference,
            paper: card.paper.clone(),
            labels,
            floor_model,
            family: card.family.clone(),
            inputs: card.inputs,
            parameters: card.parameters.clone(),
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
    pub fn baselines(pixel_sigma_px: f64) -> Result<Self, HarnessError> {
        let mut entries = vec![Entry {
            card: oracle_card(pixel_sigma_px)?,
            kind: EntryKind::Oracle { pixel_sigma_px },
            only_scenarios: None,
        }];
        entries.extend(
            Variant::all_of(FrozenFamily)?
                .into_iter()
                .map(Entry::tracker),
        );
        Ok(Self { entries })
    }

    /// The baselines and every variant of `trackers::registry()`.
    pub fn standard(pixel_sigma_px: f64) -> Result<Self, HarnessError> {
        let mut registry = Self::baselines(pixel_sigma_px)?;
        for variant in trackers::registry()? {
            registry.add(variant);
        }
        Ok(registry)
    }

    /// The standard registry with the default detector's pixel noise (as a scenario run
    /// outside a suite has it, [`crate::track_scenario`]).
    pub fn standard_default() -> Result<Self, HarnessError> {
        Self::standard(
            detector::SimulatedDetectorParams::default()
                .keypoints
                .pixel_sigma_px,
        )
    }

    /// The standard registry plus the variants `suite` defines (`[[variant]]`).
    pub fn for_suite(suite: &crate::Suite) -> Result<Self, HarnessError> {
        let mut registry = Self::standard(suite.detector.keypoints.pixel_sigma_px)?;
        registry.add_suite_variants(suite)?;
        Ok(registry)
    }

    /// Registers the variants `suite` defines, each a registered tracker variant with some
    /// parameters changed and validated by its family; a bad one names `variant[i]`.
    pub fn add_suite_variants(&mut self, suite: &crate::Suite) -> Result<(), HarnessError> {
        for (i, (v, patch)) in suite.variant_patches()?.into_iter().enumerate() {
            let (id, of) = (v.id.clone(), v.of.clone());
            let invalid = |field: &str, value: String, fix: String| HarnessError::SuiteInvalid {
                path: suite.path.clone(),
                field: format!("variant[{i}].{field}"),
                value,
                fix,
            };
            if self.get(&id).is_some() {
                return Err(invalid(
                    "id",
                    id,
                    "a tracker of that id is registered already; choose a new id".into(),
                ));
            }
            self.add_patched(&id, &of, &patch).map_err(|e| match e {
                PatchError::NotATracker => invalid(
                    "of",
                    of.clone(),
                    "the oracle is not a tracker and has no parameters; start from a tracker variant".into(),
                ),
                PatchError::Unknown(ids) => invalid(
                    "of",
                    of.clone(),
                    format!("start from a registered tracker: {ids}"),
                ),
                PatchError::Invalid(why) => invalid("params", patch.to_string(), why),
            })?;
            if let Some(entry) = self.entries.last_mut() {
                entry.only_scenarios = v.scenarios.clone();
                entry.card.summary = format!("`{of}` with {patch} (a variant of this suite)");
            }
        }
        Ok(())
    }

    /// Registers `id` (replacing an entry of that id): the tracker variant `of` with the
    /// parameters of `patch` (JSON, merged into `of`'s; [`Variant::with_parameters`]). The
    /// suite's `[[variant]]` tables and `artrack gestures --params` both come here, each
    /// naming its own input in the error.
    pub fn add_patched(
        &mut self,
        id: &str,
        of: &str,
        patch: &serde_json::Value,
    ) -> Result<(), PatchError> {
        let base = match self.get(of).map(|e| &e.kind) {
            Some(EntryKind::Tracker(variant)) => variant,
            Some(EntryKind::Oracle { .. }) => return Err(PatchError::NotATracker),
            None => return Err(PatchError::Unknown(self.ids())),
        };
        let variant = base
            .with_parameters(id, patch)
            .map_err(|e| PatchError::Invalid(e.to_string()))?;
        self.add(variant);
        Ok(())
    }

    /// Adds a tracker variant (replacing one with the same id).
    pub fn add(&mut self, variant: Variant) {
        self.entries.retain(|e| e.id() != variant.id());
        self.entries.push(Entry::tracker(variant));
    }

    /// Every entry, baselines first.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The entry with `id`.
    pub fn get(&self, id: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.id() == id)
    }

    /// Every id, comma-separated (for messages).
    pub fn ids(&self) -> String {
        self.entries
            .iter()
            .map(Entry::id)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baselines_are_labelled_as_references() {
        let r = Registry::baselines(1.5).unwrap_or_default();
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
                && p.labels.iter().any(|l| l == "reads nothing")
                && !p.labels.iter().any(|l| l.contains("detector"))
        }));
        assert!(r.get("frozen").is_some_and(|e| e.supports("any_body")));
    }

    #[test]
    fn a_patch_registers_a_variant_or_says_why_not() {
        let mut r = Registry::standard(1.5).unwrap_or_default();
        let patch = serde_json::json!({ "particles": 25 });
        assert_eq!(r.add_patched("c25", "cpmc", &patch), Ok(()));
        assert!(r.get("c25").is_some() && r.get("cpmc").is_some());
        assert_eq!(
            r.add_patched("o", "oracle", &patch),
            Err(PatchError::NotATracker)
        );
        assert!(matches!(
            r.add_patched("x", "nope", &patch),
            Err(PatchError::Unknown(ids)) if ids.contains("cpmc")
        ));
        let bad = serde_json::json!({ "particles": 0 });
        assert!(matches!(
            r.add_patched("c0", "cpmc", &bad),
            Err(PatchError::Invalid(why)) if why.contains("particles")
        ));
        assert!(r.get("c0").is_none() && r.get("x").is_none() && r.get("o").is_none());
    }

    #[test]
    fn detector_labels_follow_the_declared_inputs() {
        let r = Registry::standard(1.5).unwrap_or_default();
        for e in r.entries() {
            let p = e.protocol(Some("simulated detector"), None);
            let fed = p.labels.iter().any(|l| l == "fed by a simulated detector");
            assert_eq!(fed, e.inputs().reads_detector(), "{}", e.id());
            assert_eq!(p.inputs, e.inputs());
        }
        assert!(
            r.get("coarse_to_fine")
                .is_some_and(|e| e.inputs().reads_detector())
        );
        assert!(
            r.get("digiteyes")
                .is_some_and(|e| e.inputs() == Inputs::GREY)
        );
    }
}
