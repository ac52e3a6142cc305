//! The four recognisers [G] Table IV compares CONDENSATION with. The papers do not describe
//! their internals; each module says which reading (the notes' [C] choices) it implements.

pub mod basic_motion;
pub mod dtw_nn;
pub mod hmm;
pub mod motion_pca;

pub use basic_motion::BasicMotion;
pub use dtw_nn::DtwNearest;
pub use hmm::{HmmClassifier, HmmConfig, LeftRightHmm};
pub use motion_pca::MotionPca;
