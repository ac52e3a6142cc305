//! The trackers crate's integration tests: the dependency rule of ARCHITECTURE.md, checked
//! over `cargo metadata` for every family crate this registry lists.

mod dependency_rule;
