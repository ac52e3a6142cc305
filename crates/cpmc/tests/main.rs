//! The cpmc crate's one integration-test binary.
mod conformance;
mod fixtures;
mod kalman;
mod likelihood;
