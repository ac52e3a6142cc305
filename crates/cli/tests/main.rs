//! End-to-end tests of the `artrack` binary: JSON formats users script against, and bad input
//! giving one clear message and a non-zero exit, never a panic.

mod bad_inputs;
mod deploy;
mod gestures;
mod kin;
mod mouse;
mod nightly;
mod suite;
