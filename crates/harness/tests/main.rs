//! Integration tests of the harness (one binary, one module per topic).

mod fixtures;

mod baselines;
mod bop_score;
mod byo;
mod dataset_run;
mod provenance;
mod runner;
mod skin;
mod streams;
mod track;
