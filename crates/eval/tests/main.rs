//! Integration tests of the scorer (one binary, one module per topic).

mod fixtures;

mod articulated;
mod compare;
mod crlb;
mod inference;
mod motmetrics;
mod multi_target;
mod report;
mod results;
