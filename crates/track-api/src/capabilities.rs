//! Typed capabilities of a tracker variant: which inputs it reads ([`Inputs`]) and what it
//! estimates ([`Estimates`]). The harness hands each run exactly the inputs its variant
//! declares (see [`crate::Observation::restricted_to`]) and the reports' labels are made from
//! the same declaration, so what a report says a tracker read and what it could read agree.

use serde::{Deserialize, Serialize};

bitflags::bitflags! {
    /// The parts of an [`crate::Observation`] a variant reads (a set; combine with `|`).
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
    pub struct Inputs: u8 {
        /// The colour image as grey levels in [0, 1].
        const GREY = 1;
        /// The observed 8-bit sRGB colour image.
        const COLOUR = 1 << 1;
        /// The observed z-depth image.
        const DEPTH = 1 << 2;
        /// A detector's 2-D keypoint detections.
        const KEYPOINTS = 1 << 3;
        /// A detector's per-joint position distributions.
        const JOINT_DISTRIBUTIONS = 1 << 4;
    }
}

/// Each input's name in results.json, `artrack list --json` and reports.
const INPUT_NAMES: [(Inputs, &str); 5] = [
    (Inputs::GREY, "grey"),
    (Inputs::COLOUR, "colour"),
    (Inputs::DEPTH, "depth"),
    (Inputs::KEYPOINTS, "keypoints"),
    (Inputs::JOINT_DISTRIBUTIONS, "joint_distributions"),
];

impl Inputs {
    /// The detector outputs.
    pub const DETECTIONS: Inputs = Inputs::KEYPOINTS.union(Inputs::JOINT_DISTRIBUTIONS);

    /// The names of the inputs in the set, in declaration order.
    pub fn names(self) -> Vec<&'static str> {
        INPUT_NAMES
            .iter()
            .filter(|(flag, _)| self.contains(*flag))
            .map(|(_, name)| *name)
            .collect()
    }

    /// The input called `name` (as [`Inputs::names`] spells it).
    pub fn from_input_name(name: &str) -> Option<Inputs> {
        INPUT_NAMES
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(flag, _)| *flag)
    }

    /// Whether the variant reads any detector output.
    pub fn reads_detector(self) -> bool {
        self.intersects(Inputs::DETECTIONS)
    }

    /// The names joined for messages (`grey + depth`, or `nothing`).
    pub fn label(self) -> String {
        let names = self.names();
        if names.is_empty() {
            "nothing".to_string()
        } else {
            names.join(" + ")
        }
    }
}

impl Serialize for Inputs {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.names())
    }
}

impl<'de> Deserialize<'de> for Inputs {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let names = Vec::<String>::deserialize(deserializer)?;
        names.iter().try_fold(Inputs::empty(), |set, name| {
            Inputs::from_input_name(name)
                .map(|flag| set | flag)
                .ok_or_else(|| {
                    serde::de::Error::custom(format!(
                        "unknown input \"{name}\" (known: {})",
                        Inputs::all().names().join(", ")
                    ))
                })
        })
    }
}

/// A target of the multi-target family (face and hands of a seated user).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// The face.
    Face,
    /// The left hand.
    LeftHand,
    /// The right hand.
    RightHand,
}

impl Target {
    /// Every target, in a stable order.
    pub const ALL: [Target; 3] = [Target::Face, Target::LeftHand, Target::RightHand];

    /// The label estimates and ground truth use (`face`, `left_hand`, `right_hand`).
    pub fn label(self) -> &'static str {
        match self {
            Target::Face => "face",
            Target::LeftHand => "left_hand",
            Target::RightHand => "right_hand",
        }
    }

    /// The target labelled `label`.
    pub fn from_label(label: &str) -> Option<Target> {
        Target::ALL.into_iter().find(|t| t.label() == label)
    }
}

/// What a variant estimates.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Estimates {
    /// The full articulated state (model layout order) every frame.
    pub state: bool,
    /// Per-target centres and boxes, for these targets.
    pub targets: Vec<Target>,
}

impl Estimates {
    /// A full articulated state and no targets.
    pub fn state() -> Self {
        Self {
            state: true,
            targets: Vec::new(),
        }
    }

    /// Centres and boxes of `targets`, no articulated state.
    pub fn targets(targets: &[Target]) -> Self {
        Self {
            state: false,
            targets: targets.to_vec(),
        }
    }

    /// For messages: `articulated state`, `targets face, left_hand`, or both.
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        if self.state {
            parts.push("articulated state".to_string());
        }
        if !self.targets.is_empty() {
            let names: Vec<&str> = self.targets.iter().map(|t| t.label()).collect();
            parts.push(format!("targets {}", names.join(", ")));
        }
        if parts.is_empty() {
            "nothing".to_string()
        } else {
            parts.join(" + ")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_round_trip_through_their_names() {
        let set = Inputs::GREY | Inputs::DEPTH | Inputs::JOINT_DISTRIBUTIONS;
        let json = serde_json::to_string(&set).unwrap_or_default();
        assert_eq!(json, r#"["grey","depth","joint_distributions"]"#);
        let back: Inputs = serde_json::from_str(&json).unwrap_or_default();
        assert_eq!(back, set);
        assert!(set.reads_detector() && !Inputs::GREY.reads_detector());
        assert_eq!(Inputs::empty().label(), "nothing");
        let bad = serde_json::from_str::<Inputs>(r#"["gray"]"#);
        assert!(bad.is_err_and(|e| e.to_string().contains("unknown input \"gray\"")));
    }

    #[test]
    fn target_labels_are_the_ground_truth_labels() {
        for t in Target::ALL {
            assert_eq!(Target::from_label(t.label()), Some(t));
        }
        assert_eq!(
            Estimates::targets(&[Target::Face, Target::RightHand]).label(),
            "targets face, right_hand"
        );
    }
}
