//! Integration tests of the detector crate (one binary; see the modules).

mod fixtures;
mod rendered;
mod statistics;
