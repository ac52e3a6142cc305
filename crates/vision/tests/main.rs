//! Cross-module checks of the vision crate: one test binary, one module per theme.
//!
//! The modules live in `tests/main/` and are named with `#[path]` so that Cargo does not
//! build each of them as a test binary of its own.

#[path = "main/colour.rs"]
mod colour;
#[path = "main/determinism.rs"]
mod determinism;
#[path = "main/edges.rs"]
mod edges;
#[path = "main/flow.rs"]
mod flow;
#[path = "main/io_files.rs"]
mod io_files;
#[path = "main/profiles.rs"]
mod profiles;
#[path = "main/support.rs"]
mod support;
