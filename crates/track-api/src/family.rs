//! One shape for every tracker family: a [`Family`] names its paper, the bodies it tracks,
//! its protocol and what it estimates, offers variants with typed, validated, serialisable
//! parameters, and builds trackers from them. [`Variant::of_family`] turns each offered variant
//! into the one type-erased [`Variant`] value that the registry, the harness and the CLI use;
//! its [`VariantCard`] (id, family, paper, inputs, estimates, parameters as serde values) is
//! what `artrack list --json`, results.json and the reports print, so no list of parameters
//! is kept by hand anywhere.
//!
//! Adding a family is one crate with one `impl Family` and one line in the `trackers`
//! registry.

use crate::capabilities::{Estimates, Inputs};
use crate::tracker::{InitProtocol, Tracker};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fmt::Debug;
use std::sync::Arc;

/// What a family is, independent of its variants' parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyCard {
    /// The family's name (`digiteyes`, `coarse_to_fine`, ...).
    pub name: &'static str,
    /// The paper it implements, as reports name it, or `reference baseline: ...`.
    pub paper: &'static str,
    /// Body models (model names, as in their files) it tracks; empty for any body.
    pub bodies: &'static [&'static str],
    /// How its trackers get their first state.
    pub init: InitProtocol,
    /// What its trackers estimate.
    pub estimates: Estimates,
    /// Whether it is a reference baseline (oracle, frozen) rather than a published method.
    pub reference: bool,
}

/// One variant a family offers: an id, a one-line summary and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct VariantSpec<P> {
    /// The tracker id reports use (lower case, digits and `_`).
    pub id: &'static str,
    /// What it changes, in one line.
    pub summary: &'static str,
    /// Its parameters.
    pub params: P,
}

/// A parameter a family refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("parameter `{field}` = {value}: {fix}")]
pub struct ParamError {
    /// The field, dotted for nested ones (`measure.search_window_px`).
    pub field: String,
    /// The refused value.
    pub value: String,
    /// How to fix it.
    pub fix: String,
}

impl ParamError {
    /// A refusal of `field` = `value` with the fix.
    pub fn new(field: impl Into<String>, value: impl ToString, fix: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            fix: fix.into(),
        }
    }

    /// `Err` unless `value` is finite and positive.
    pub fn positive(field: &str, value: f64) -> Result<(), ParamError> {
        Self::check(
            value.is_finite() && value > 0.0,
            field,
            value,
            "use a finite, positive value",
        )
    }

    /// `Err` unless `value` is finite and not negative.
    pub fn non_negative(field: &str, value: f64) -> Result<(), ParamError> {
        Self::check(
            value.is_finite() && value >= 0.0,
            field,
            value,
            "use a finite, non-negative value",
        )
    }

    /// `Err` unless `value` lies in `[lower, upper]` (NaN never does).
    pub fn within(field: &str, value: f64, lower: f64, upper: f64) -> Result<(), ParamError> {
        Self::check(
            (lower..=upper).contains(&value),
            field,
            value,
            &format!("use a value in [{lower}, {upper}]"),
        )
    }

    /// `Err` unless the count `value` is at least `min`.
    pub fn at_least(field: &str, value: usize, min: usize) -> Result<(), ParamError> {
        Self::check(value >= min, field, value, &format!("use at least {min}"))
    }

    /// `Err` unless `ok`.
    pub fn check(ok: bool, field: &str, value: impl ToString, fix: &str) -> Result<(), ParamError> {
        if ok {
            Ok(())
        } else {
            Err(ParamError::new(field, value, fix))
        }
    }
}

/// Why a variant could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum VariantError {
    /// Its parameters were refused.
    #[error("tracker variant `{variant}` ({family}): {source}")]
    Invalid {
        /// The family.
        family: String,
        /// The variant id.
        variant: String,
        /// What was refused.
        source: ParamError,
    },
    /// Parameters given as data did not fit the family's parameter type.
    #[error("tracker variant `{variant}` ({family}): parameters do not fit: {detail}")]
    Malformed {
        /// The family.
        family: String,
        /// The variant id.
        variant: String,
        /// The deserialiser's message (it names the field).
        detail: String,
    },
    /// The id is not usable in file names and tables.
    #[error("tracker id `{0}` must be non-empty lower-case ASCII letters, digits and `_`")]
    BadId(String),
}

/// A tracker family: one paper's method (or a reference baseline) and the variants of it
/// that the benchmark compares.
pub trait Family: Send + Sync + 'static {
    /// Every tunable of the family's trackers.
    type Params: Clone + Debug + Serialize + DeserializeOwned + Send + Sync + 'static;

    /// Name, paper, bodies, protocol, estimates.
    fn card(&self) -> FamilyCard;

    /// The variants it offers, in a stable order.
    fn variants(&self) -> Vec<VariantSpec<Self::Params>>;

    /// The inputs a tracker with `params` reads (the harness hands it exactly these).
    fn inputs(&self, params: &Self::Params) -> Inputs;

    /// Refuses an invalid parameter set, naming the field.
    fn validate(&self, params: &Self::Params) -> Result<(), ParamError>;

    /// A fresh, uninitialised tracker with (validated) `params`.
    fn build(&self, params: &Self::Params) -> Box<dyn Tracker>;
}

/// What reports, results.json and `artrack list --json` say about a variant.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct VariantCard {
    /// Unique id (`digiteyes`, `coarse_to_fine_kp`, ...).
    pub id: String,
    /// The family's name.
    pub family: String,
    /// The paper, or `reference baseline: ...`.
    pub paper: String,
    /// What this variant changes, in one line.
    pub summary: String,
    /// Body models it tracks; empty for any body.
    pub bodies: Vec<String>,
    /// How it gets its first state.
    pub init: InitProtocol,
    /// What it reads.
    pub inputs: Inputs,
    /// What it estimates.
    pub estimates: Estimates,
    /// A reference baseline (oracle, frozen), not a published method.
    pub reference: bool,
    /// Its parameters, as its family's parameter type serialises them.
    pub parameters: serde_json::Value,
}

impl VariantCard {
    /// Whether it tracks the model called `model_name`.
    pub fn supports(&self, model_name: &str) -> bool {
        self.bodies.is_empty() || self.bodies.iter().any(|b| b == model_name)
    }

    /// The parameters as `dotted.name = value` pairs ([`parameter_list`]).
    pub fn parameter_list(&self) -> Vec<(String, String)> {
        parameter_list(&self.parameters)
    }

    /// The bodies for messages (`any` when empty).
    pub fn bodies_label(&self) -> String {
        if self.bodies.is_empty() {
            "any".to_string()
        } else {
            self.bodies.join(", ")
        }
    }
}

/// Serialised parameters as `dotted.name = value` pairs, nested objects flattened with dots
/// (`measure.search_window_px`), strings unquoted, other values as JSON.
pub fn parameter_list(parameters: &serde_json::Value) -> Vec<(String, String)> {
    let mut out = Vec::new();
    if !parameters.is_null() {
        flatten("", parameters, &mut out);
    }
    out
}

fn flatten(prefix: &str, value: &serde_json::Value, out: &mut Vec<(String, String)>) {
    match value {
        serde_json::Value::Object(map) => {
            for (key, v) in map {
                let name = if prefix.is_empty() {
                    key.clone()
                } else {
                    format!("{prefix}.{key}")
                };
                flatten(&name, v, out);
            }
        }
        serde_json::Value::String(s) => out.push((prefix.to_string(), s.clone())),
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

type Build = dyn Fn() -> Box<dyn Tracker> + Send + Sync;
type Reparameterise =
    dyn Fn(&str, &serde_json::Value) -> Result<Variant, VariantError> + Send + Sync;

/// A registered tracker variant: its card and a builder of fresh trackers. Cheap to clone.
#[derive(Clone)]
pub struct Variant {
    card: Arc<VariantCard>,
    build: Arc<Build>,
    reparameterise: Arc<Reparameterise>,
}

impl Debug for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Variant").field("card", &self.card).finish()
    }
}

impl Variant {
    /// The variant `spec` of `family`, its parameters validated.
    pub fn of_family<F: Family>(
        family: &Arc<F>,
        spec: VariantSpec<F::Params>,
    ) -> Result<Self, VariantError> {
        Self::make(
            family,
            spec.id.to_string(),
            spec.summary.to_string(),
            spec.params,
        )
    }

    /// Every variant `family` offers, each validated.
    pub fn all_of<F: Family>(family: F) -> Result<Vec<Self>, VariantError> {
        let family = Arc::new(family);
        family
            .variants()
            .into_iter()
            .map(|spec| Self::of_family(&family, spec))
            .collect()
    }

    fn make<F: Family>(
        family: &Arc<F>,
        id: String,
        summary: String,
        params: F::Params,
    ) -> Result<Self, VariantError> {
        let card = family.card();
        let valid_id = !id.is_empty()
            && id
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
        if !valid_id {
            return Err(VariantError::BadId(id));
        }
        family
            .validate(&params)
            .map_err(|source| VariantError::Invalid {
                family: card.name.to_string(),
                variant: id.clone(),
                source,
            })?;
        let malformed = |detail: String| VariantError::Malformed {
            family: card.name.to_string(),
            variant: id.clone(),
            detail,
        };
        let parameters = serde_json::to_value(&params).map_err(|e| malformed(e.to_string()))?;
        let card = VariantCard {
            id: id.clone(),
            family: card.name.to_string(),
            paper: card.paper.to_string(),
            summary: summary.clone(),
            bodies: card.bodies.iter().map(|b| b.to_string()).collect(),
            init: card.init,
            inputs: family.inputs(&params),
            estimates: card.estimates,
            reference: card.reference,
            parameters,
        };
        let builder = Arc::clone(family);
        let params = Arc::new(params);
        let for_build = Arc::clone(&params);
        let again = Arc::clone(family);
        Ok(Self {
            build: Arc::new(move || builder.build(&for_build)),
            reparameterise: Arc::new(move |new_id, patch| {
                let mut value =
                    serde_json::to_value(&*params).map_err(|e| VariantError::Malformed {
                        family: again.card().name.to_string(),
                        variant: new_id.to_string(),
                        detail: e.to_string(),
                    })?;
                merge(&mut value, patch);
                let params: F::Params =
                    serde_json::from_value(value).map_err(|e| VariantError::Malformed {
                        family: again.card().name.to_string(),
                        variant: new_id.to_string(),
                        detail: e.to_string(),
                    })?;
                Self::make(&again, new_id.to_string(), summary.clone(), params)
            }),
            card: Arc::new(card),
        })
    }

    /// Its card.
    pub fn card(&self) -> &VariantCard {
        &self.card
    }

    /// Its id.
    pub fn id(&self) -> &str {
        &self.card.id
    }

    /// A fresh, uninitialised tracker.
    pub fn build(&self) -> Box<dyn Tracker> {
        (self.build)()
    }

    /// A new variant `id` of the same family: these parameters with the fields of `patch` (a
    /// JSON object, nested as the parameters serialise) replaced, validated like any other.
    pub fn with_parameters(
        &self,
        id: &str,
        patch: &serde_json::Value,
    ) -> Result<Variant, VariantError> {
        (self.reparameterise)(id, patch)
    }
}

/// Replaces the fields of `base` that `patch` names (recursively for objects).
fn merge(base: &mut serde_json::Value, patch: &serde_json::Value) {
    match (base, patch) {
        (serde_json::Value::Object(b), serde_json::Value::Object(p)) => {
            for (key, value) in p {
                match b.get_mut(key) {
                    Some(slot) => merge(slot, value),
                    None => {
                        b.insert(key.clone(), value.clone());
                    }
                }
            }
        }
        (slot, value) => *slot = value.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Estimate, Observation, TrackError, TrackerInit};

    #[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Params {
        gain: f64,
        inner: Inner,
    }

    #[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        steps: u32,
        mode: String,
    }

    struct Toy;
    struct ToyTracker(f64);

    impl Tracker for ToyTracker {
        fn init(&mut self, _: &TrackerInit) -> Result<(), TrackError> {
            Ok(())
        }
        fn track(&mut self, _: &Observation) -> Result<Estimate, TrackError> {
            Ok(Estimate {
                confidence: self.0,
                ..Estimate::default()
            })
        }
    }

    impl Family for Toy {
        type Params = Params;
        fn card(&self) -> FamilyCard {
            FamilyCard {
                name: "toy",
                paper: "none",
                bodies: &["hand27"],
                init: InitProtocol::SelfInitialised,
                estimates: Estimates::state(),
                reference: false,
            }
        }
        fn variants(&self) -> Vec<VariantSpec<Params>> {
            vec![VariantSpec {
                id: "toy",
                summary: "the toy",
                params: Params {
                    gain: 0.5,
                    inner: Inner {
                        steps: 3,
                        mode: "fast".into(),
                    },
                },
            }]
        }
        fn inputs(&self, params: &Params) -> Inputs {
            if params.inner.steps > 0 {
                Inputs::GREY
            } else {
                Inputs::empty()
            }
        }
        fn validate(&self, params: &Params) -> Result<(), ParamError> {
            ParamError::check(
                (0.0..=1.0).contains(&params.gain),
                "gain",
                params.gain,
                "use a gain in [0, 1]",
            )
        }
        fn build(&self, params: &Params) -> Box<dyn Tracker> {
            Box::new(ToyTracker(params.gain))
        }
    }

    fn toy() -> Variant {
        let all = Variant::all_of(Toy).unwrap_or_default();
        assert_eq!(all.len(), 1);
        all[0].clone()
    }

    #[test]
    fn the_card_comes_from_the_family_and_the_typed_parameters() {
        let v = toy();
        let card = v.card();
        assert_eq!((card.id.as_str(), card.family.as_str()), ("toy", "toy"));
        assert_eq!(card.inputs, Inputs::GREY);
        assert!(card.supports("hand27") && !card.supports("lwr4_sdh2"));
        assert_eq!(
            card.parameter_list(),
            [
                ("gain".to_string(), "0.5".to_string()),
                ("inner.mode".to_string(), "fast".to_string()),
                ("inner.steps".to_string(), "3".to_string()),
            ]
        );
    }

    #[test]
    fn reparameterised_variants_are_validated_and_name_the_field() {
        let v = toy();
        let patch = serde_json::json!({"gain": 2.0});
        let err = v.with_parameters("toy_loud", &patch).err();
        assert!(
            err.as_ref()
                .is_some_and(|e| e.to_string().contains("parameter `gain` = 2")),
            "{err:?}"
        );
        let typo = serde_json::json!({"inner": {"stepz": 1}});
        let err = v.with_parameters("toy_typo", &typo).err();
        assert!(
            err.as_ref()
                .is_some_and(|e| e.to_string().contains("stepz")),
            "{err:?}"
        );
        let quiet = v.with_parameters("toy_quiet", &serde_json::json!({"inner": {"steps": 0}}));
        let quiet = quiet.ok();
        assert!(quiet.as_ref().is_some_and(
            |q| q.card().inputs.is_empty() && q.card().parameters["inner"]["mode"] == "fast"
        ));
        let bad_id = v.with_parameters("Toy Loud", &serde_json::json!({}));
        assert!(matches!(bad_id, Err(VariantError::BadId(_))));
    }

    #[test]
    fn built_trackers_carry_the_parameters() {
        let v = toy();
        let mut tracker = v.build();
        let observation = Observation {
            frame: 0,
            time_s: 0.0,
            views: Vec::new(),
            detections: None,
        };
        let estimate = tracker.track(&observation).ok();
        assert_eq!(estimate.map(|e| e.confidence), Some(0.5));
    }
}
