//! The contract between the harness and every tracker, and the one shape of a tracker family.
//!
//! This room may name observations, estimates and the family interface; it may not name
//! ground truth: it does not depend on the scene, detector, eval or harness crates, so no
//! tracker (which depends on this crate, never on those) can even name a ground-truth type.
//! The separation is made by types and by the dependency graph (checked by the trackers
//! crate's tests over `cargo metadata`), not by discipline.
//!
//! - [`family`]: a [`Family`] offers [`VariantSpec`]s with typed, validated, serialisable
//!   parameters and builds trackers; a [`Variant`] (card + builder) is what the registry,
//!   harness and CLI hold.
//! - [`capabilities`]: typed [`Inputs`] a variant reads and the [`Estimates`] it returns.
//! - [`observation`]: per frame, an [`Observation`]: the (noisy) images of each camera, the
//!   cameras, and detector outputs, each present only where the variant declared it.
//! - [`tracker`]: the [`Tracker`] trait, its [`TrackerInit`], [`Estimate`] and [`TrackError`].
//!   Trackers whose protocol needs a known start (DigitEyes, the dynamics tracker) receive
//!   the frame-0 state in [`TrackerInit::initial_state`], and their card's
//!   [`InitProtocol`] says so, so every report can label them.
//! - `testing` (feature `testing`): the conformance kit every registered variant passes in its
//!   own crate's tests, and noise-free detections for fixtures.

pub mod capabilities;
pub mod family;
pub mod observation;
#[cfg(feature = "testing")]
pub mod testing;
pub mod tracker;

pub use capabilities::{Estimates, Inputs, Target};
pub use family::{Family, FamilyCard, ParamError, Variant, VariantCard, VariantError, VariantSpec};
pub use observation::{Detections, JointDistributions, KeypointDetection, Observation, View};
pub use tracker::{
    Estimate, EstimateViolation, InitProtocol, TargetEstimate, TrackError, Tracker, TrackerInit,
};
