//! DigitEyes integration tests, one binary with a module per topic.

mod conformance;
mod edges;
mod end_to_end;
mod gauss_newton;
mod jacobian;
mod robustness;
mod support;
