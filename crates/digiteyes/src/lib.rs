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
//! | [`tracker`] | 5 | [`DigitEyes`], the `track_api::Tracker`, its [`Config`] and the [`variants`] |
//! | [`mouse`] | 6.1 | the mouse-pole mapping and the coupling analysis over the paper's four phases |
//! | [`synthetic`] | 6 | rendered test observations (two-camera hand, table-top mouse hand) |
//!
//! The tracker sees only the grey images of an `Observation` (no depth, no segmentation, no
//! ground truth); its protocol is the paper's known start (`InitProtocol::GroundTruthStart`).
//!
//! # Registering the variants
//!
//! [`variants`] returns one factory per variant (`digiteyes`, `digiteyes_1cam`,
//! `digiteyes_tangent`; see [`tracker::variant_list`]); each factory makes a fresh,
//! uninitialised tracker:
//!
//! ```
//! for make in digiteyes::variants() {
//!     let tracker = make();
//!     let info = tracker.info();
//!     assert!(info.supports("hand27") && info.supports("mouse_hand"));
//! }
//! ```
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
//! # Measured on the harness
//!
//! `artrack run --trackers digiteyes,digiteyes_1cam,oracle,frozen --scenarios
//! hand27_two_cameras,hand27_two_cameras_noisy,hand27_two_cameras_occluder,mouse_hand_3d_mouse
//! --threads 1` (release build, one core of a shared 2-core machine; mean joint error, mean
//! palm error, median / p95 time per frame):
//!
//! | scenario | `digiteyes` (two cameras) | `digiteyes_1cam` |
//! |---|---|---|
//! | `hand27_two_cameras` | 0.49 deg, 0.28 mm, 0.72 / 0.76 ms | 4.2 deg, 7.7 mm, 0.37 / 0.40 ms |
//! | `hand27_two_cameras_noisy` | 0.52 deg, 0.32 mm, 0.75 / 0.80 ms | 2.2 deg, 4.3 mm, 0.40 / 0.43 ms |
//! | `hand27_two_cameras_occluder` | 0.68 deg, 0.41 mm, 0.72 / 0.75 ms | 12.2 deg, 37 mm, lost (palm > 5 cm) from frame 96 |
//! | `mouse_hand_3d_mouse` (one camera) | 0.35 deg, 0.22 mm, 0.12 / 0.13 ms | the same |
//!
//! The occluder scenario's board crosses the first camera's view of the hand over frames
//! 66-84 and the second's over 100-116, hiding up to 48 % of the hand's pixels of both views
//! together. With two cameras the error rises to at most 2.5 degrees and 3.8 mm (frame 106)
//! and the track recovers as soon as the board has passed; with the first camera only, the
//! palm jumps by 2 cm when the board covers the hand (frame 72), the tracker flags the track
//! lost from frame 74, its palm is more than 5 cm off from frame 96, and it does not recover.
//! `hand27_two_cameras_occluder_both` moves a wide board close in front of the hand so that
//! it hides the hand from both cameras at once (both views over 80 % hidden on frames 85-96,
//! each wholly hidden for about 40 frames): there the paper's method loses the track with two
//! cameras too. The palm error is under 1 mm until frame 79, jumps to 3 cm over frames 80-82
//! as the second view closes, stays at 2-3.5 cm while neither camera sees the hand, and grows
//! to 5-7 cm from frame 108, after the board has passed; it does not recover (7.7 deg, 26 mm mean over the
//! sequence; `artrack run --trackers digiteyes --scenarios hand27_two_cameras_occluder_both`).
//! Over five noise seeds of `hand27_two_cameras_noisy` (`--seeds 5`) two cameras stay at
//! 0.52-0.55 degrees and 0.30-0.32 mm, one camera ranges from 2.2 to 12.1 degrees and 4 to
//! 13 mm: with one camera the fingers' depth is weakly observed and each seed drifts its own
//! way.
//! Other engineers' jobs on the shared machine can add a few ms to single frames (p95 up to
//! 4.8 ms in one run of the same command).
//!
//! `cargo run --release -p digiteyes --example sequence -- hand 300` measures accuracy and
//! time per frame on [`synthetic::hand27_rig`] (see the example's docs for noise, occluder,
//! resolution and parameter overrides), `... -- mouse 500` the 3D-mouse coupling report.
//!
//! This crate depends on kinematics, vision, track-api and render (for test images only) and
//! never on the scene crate.

pub mod error;
pub mod features;
pub mod geometry;
pub mod measure;
pub mod mouse;
pub mod occlusion;
pub mod residual;
pub mod solve;
pub mod synthetic;
pub mod tracker;

pub use error::DigitEyesError;
pub use features::{FeatureModel, LinkFeature, TipFeature};
pub use measure::{Contrast, LineMeasurement, MeasureSettings, TipMeasurement, ViewMeasurements};
pub use mouse::{MouseConfig, MouseMapping, MousePhases, MouseReport, MouseState, Phase, analyse};
pub use solve::Stabiliser;
pub use tracker::{CameraUse, Config, DigitEyes, Factory, FrameReport, Variant, variants};
