//! Studies of the trackers that read ground truth or drive the harness, kept out of the
//! tracker crates so that no tracker crate depends on the harness or the detector, not even as
//! a dev-dependency (ARCHITECTURE.md; checked by the trackers crate's tests). Each study is
//! an example of this crate:
//!
//! | example | what it measures |
//! |---|---|
//! | `coarse_to_fine_initialisation` | convergence of the sampled start over scenarios x seeds, and its sensitivity to the detector's half-turn confusion |
//! | `coarse_to_fine_reference_run` | every coarse-to-fine variant on the noise-free reference scene from a perturbed start |
//! | `digiteyes_sequence` | DigitEyes on the synthetic hand rig or the 3D-mouse sequence, with the coupling analysis |
//!
//! Run one with `cargo run --release -p studies --example NAME`; their figures are in
//! results/coarse-to-fine.md and results/digiteyes.md. This crate is never a dependency of
//! anything (it is the outermost room, beside the CLI).
