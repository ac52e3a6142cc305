//! Integration tests of the harness (one binary, one module per topic).

mod fixtures;

mod baselines;
mod byo;
mod provenance;
mod runner;
mod skin;
mod track;
