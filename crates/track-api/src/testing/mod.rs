//! Test support for tracker crates (feature `testing`): the conformance kit every registered
//! variant passes in its own crate's tests ([`conformance`]), and noise-free detections of a
//! known state for fixtures ([`perfect`]). Tests may read the state they render; trackers never
//! see this module (it is behind a feature only dev-dependencies enable).

pub mod conformance;
pub mod perfect;

pub use conformance::{Fixture, check_variant};
pub use perfect::{perfect_keypoints, single_bin_distributions};
