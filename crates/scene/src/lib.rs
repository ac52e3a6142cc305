//! Scenes for artrack: scenario files, ground-truth motion and physics, physical plausibility,
//! rendering of observation sequences with per-camera ground truth, and datasets on disk.
//!
//! The flow, and the functions the command line and the harness call:
//!
//! 1. [`Scenario::load`] reads a `scenarios/*.toml` file, validates every field (errors name
//!    the file, line, column and field, and what a valid value is), builds the motion, runs
//!    [`simulate()`] (forward kinematics of the motion, rapier3d for dropped objects) and
//!    [`check_plausibility`] (parry3d: no inter-penetration, joint limits), and keeps the
//!    simulated [`truth::SceneSequence`].
//! 2. [`render_sequence`] renders every frame from every camera with the `render` crate and
//!    applies the seeded sensor models: observed depth and colour in memory (shared with
//!    trackers through `Arc`s), plus ground truth per camera (keypoint projections and
//!    visibility, per-link visible and unoccluded pixel counts, occlusion ratios).
//! 3. [`write_dataset`] writes a rendered sequence in the BOP layout extended with articulated
//!    ground truth; [`export_gltf`] writes one frame as binary glTF.
//!
//! Ground truth lives in this crate only. Trackers depend on `track-api`, never on `scene`, so
//! they cannot name a ground-truth type; the harness builds their observations from the
//! rendered images. This room may not know trackers, detectors or scores, and draws no
//! progress bars: long renders report through the callback of
//! [`render_sequence_with_progress`].
//!
//! Modules: [`scenario`] (validated types), [`motion`] and [`trajectory`] (keyframes, scripts,
//! interpolation), [`ik`] (reach targets), [`physics`] (objects), [`plausibility`],
//! [`collision`] (the glam/parry boundary), [`simulate`](mod@simulate), [`truth`], [`targets`]
//! (face and hand boxes of the multi-target scenes), [`rendering`], [`bop`] and
//! [`bop_objects`] (the BOP toolkit's files), [`export`], [`error`].
//!
//! The scenario schema and the dataset format follow (they are `scenarios/README.md`).
//!
#![doc = include_str!("../../../scenarios/README.md")]

pub mod bop;
pub mod bop_check;
pub mod bop_objects;
pub mod collision;
pub mod dataset_check;
pub mod error;
pub mod export;
pub mod ik;
pub mod motion;
pub mod physics;
pub mod plausibility;
pub mod rendering;
pub mod scenario;
mod schema;
pub mod simulate;
mod spans;
pub mod targets;
pub mod trajectory;
pub mod truth;
mod validate;

pub use bop::{DatasetSummary, write_dataset, write_dataset_with};
pub use bop_check::{BopFiles, check_bop_files};
pub use bop_objects::DatasetOptions;
pub use dataset_check::{CheckedDataset, DatasetDamage, DatasetProblem, check_dataset};
pub use error::{Collider, DatasetError, Location, Penetration, ScenarioError};
pub use export::export_gltf;
pub use plausibility::{PlausibilityReport, check_plausibility};
pub use rendering::{
    CleanFrame, RenderSettings, RenderedFrame, RenderedSequence, RenderedView, SceneAssets,
    SequenceRenderer, render_sequence, render_sequence_with_progress,
};
pub use scenario::Scenario;
pub use schema::ObjectRole;
pub use simulate::simulate;
