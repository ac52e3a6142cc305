//! Gesture recognition from tracked hands and gestural control of a simulated robot: the
//! recogniser half of the CPMC papers (Jiang, Wachs & Duerstock; [G] the 2013 gestural
//! interface paper, [S] the real-time SCI paper).
//!
//! The room works on **hand-centroid trajectories** and nothing else: ground-truth
//! trajectories generated here ([`lexicon`]) or the trajectories a tracker produced of the
//! same recordings rendered as sequences (rendered, tracked and mapped into the user frame by
//! the caller: `artrack gestures --source cpmc`; gaps filled by [`observed`]). It must not depend on scenes, the renderer, the
//! harness, the scorer or any tracker crate: the recogniser's input is a trajectory, whoever
//! made it.
//!
//! * [`lexicon`]: the 8 + 2 gestures, performed by synthetic subjects.
//! * [`features`]: velocity features; [`smoothing`]: Savitzky–Golay; [`dtw`]: alignment.
//! * [`models`]: motion models by DTW ([S] Algorithm 5.1).
//! * [`condensation`]: two-hand CONDENSATION classification (Black & Jepson; [G] eq. 10).
//! * [`spotting`]: the rest-position model that cuts a stream into gestures.
//! * [`baselines`]: basic motion, motion PCA, DTW nearest neighbour, HMM.
//! * [`observed`]: a tracker's per-frame hand reports (with gaps) as trajectories.
//! * [`protocol`]: cross-validation by subject, one-shot learning, window sweep;
//!   [`stats`]: confusion matrices and bootstrap intervals; [`results`]: results.json and
//!   report.md.
//! * [`robot`]: the papers' command mapping, discrete / continuous / hybrid control of a
//!   simulated unicycle base and arm, and the lab task driven by scripted users.
//!
//! Every random draw comes from a `seeded` stream named after what it is for, so results are
//! the same bytes at any thread count.

pub mod baselines;
pub mod condensation;
pub mod dtw;
pub mod error;
pub mod features;
pub mod lexicon;
pub mod models;
pub mod observed;
pub mod protocol;
pub mod recogniser;
pub mod results;
pub mod robot;
pub mod smoothing;
pub mod spotting;
pub mod stats;

pub use condensation::{Condensation, CondensationConfig, Posterior};
pub use error::{GestureError, Result};
pub use features::{CHANNELS, Channels, FeatureScale, Features, Frame};
pub use lexicon::{EXTENDED_LEXICON, Gesture, LEXICON, LexiconConfig, Sample, Trajectory};
pub use models::{Labelled, MotionModel, MotionModels};
pub use protocol::{Protocol, ProtocolConfig, Source, run_protocol, run_protocol_on};
pub use recogniser::{METHODS, Method, Recogniser, RecogniserConfig};
pub use results::ProtocolResults;
pub use smoothing::SavitzkyGolay;
