//! Integration tests of the scene crate (one binary, one module per topic).

mod bad_corpus;
mod bop_toolkit;
mod common;
mod physics;
mod plausibility;
mod rendering;
mod shipped;
mod trajectories;
