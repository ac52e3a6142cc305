//! End-to-end tests of the `artrack` binary: JSON formats users script against, and bad input
//! giving one clear message and a non-zero exit, never a panic.

mod bad_inputs;
mod deploy;
mod gestures;
mod kin;
mod mouse;
mod nightly;
mod resume;
mod studies;
mod suite;

/// The repository root: the binary runs there, as a user's shell would.
pub(crate) fn repo() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}
