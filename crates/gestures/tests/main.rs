//! Integration tests of the gesture room: mathematical properties (proptest), determinism,
//! reduced protocols end to end, and bad input giving errors rather than panics.

mod determinism;
mod properties;
mod protocols;
