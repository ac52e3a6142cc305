//! Integration tests of the coarse-to-fine tracker (one binary; see the modules).

mod conformance;
mod convergence;
mod fixtures;
mod model_edges;
mod p2l_gradient;
mod protocol;
mod sampling_statistics;
