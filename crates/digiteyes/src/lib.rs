//! DigitEyes (Rehg & Kanade 1993, CMU-CS-93-220): model-based articulated hand tracking from
//! grey images with line and point features, Gauss-Newton with a diagonal stabiliser, one or
//! more cameras, and the 3D-mouse application.
//!
//! | module | paper | what |
//! |---|---|---|
//! | [`features`] | 3.2 | link (cylinder axis) and tip (hemisphere centre) features from the model's shapes |
//! | [`geometry`] | 3.2 | exact projected silhouettes of cylinders and spheres (orthographic and pinhole) |
//! | [`measure`] | 4 | local trackers: slices, derivative peaks, axis-line fit, tip search |
//! | [`occlusion`] | 2 | self-occlusion in the predicted configuration, by analytic ray casting |
//! | [`residual`] | 5.1, 5.3 | link and tip residuals of all cameras and their Jacobian (eqs. 3, 6-10) |
//! | [`solve`] | 5.2 | Gauss-Newton with the constant diagonal stabiliser S (eq. 5), raw or tangent |
//! | [`tracker`] | 5 | [`DigitEyes`], the `track_api::Tracker`, its [`Config`] and [`DigitEyesFamily`] |
//! | [`mouse`] | 6.1 | the mouse-pole mapping (the coupling analysis is `harness::mouse`) |
//! | `synthetic` | 6 | rendered test observations (two-camera hand, table-top mouse hand); feature `testing` |
//!
//! The tracker sees only the grey images of an `Observation` (no depth, no segmentation, no
//! ground truth); its protocol is the paper's known start (`InitProtocol::GroundTruthStart`).
//!
//! # Registering the variants
//!
//! [`DigitEyesFamily`] is the crate's `track_api::Family`: its variants (`digiteyes`,
//! `digiteyes_1cam`, `digiteyes_tangent`) carry a validated [`Config`] and build fresh,
//! uninitialised trackers; the `trackers` registry lists it.
//!
//! # What the method needs
//!
//! DigitEyes is a local method: every feature is searched for near its prediction and the
//! nearest edge of the expected sign is taken as the right one (section 2). It therefore needs
//! what the paper's experiments had, and loses track (reported as `lost`, never as NaN) when
//! they are missing:
//!
//! * image motion between frames below about one projected finger radius (the search window
//!   is capped at 1.5 radii: a neighbouring finger lies one width away);
//! * the fingers in view, not curled behind the palm or seen end-on;
//! * a background of consistent contrast with the skin (a dark or plain table, not a texture
//!   as bright as the hand);
//! * two or more cameras for the 27-DOF hand (one camera leaves depth along its line of sight
//!   poorly constrained).
//!
//! Measured accuracy and time per frame on the harness's hand scenarios, with the commands
//! that produced them, are in results/digiteyes.md.
//!
//! # What this room may touch
//!
//! This crate depends on kinematics, vision, track-api, render (for its test rig only) and
//! seeded; never on scene, detector, eval or harness (the trackers crate's dependency test
//! fails if it does), so it cannot name a ground-truth type. The synthetic rig
//! ([`synthetic`], feature `testing`) renders known states for its own tests and benches.

pub mod error;
pub mod features;
pub mod geometry;
pub mod measure;
pub mod mouse;
pub mod occlusion;
pub mod residual;
pub mod solve;
#[cfg(feature = "testing")]
pub mod synthetic;
pub mod tracker;

pub use error::DigitEyesError;
pub use features::{FeatureModel, LinkFeature, TipFeature};
pub use measure::{Contrast, LineMeasurement, MeasureSettings, TipMeasurement, ViewMeasurements};
pub use mouse::{MouseConfig, MouseMapping, MouseState};
pub use solve::Stabiliser;
pub use tracker::{CameraUse, Config, DigitEyes, DigitEyesFamily, FrameReport};
