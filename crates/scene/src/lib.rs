//! Scenes for artrack (docs in progress).
pub mod collision;
pub mod error;
pub mod ik;
pub mod motion;
pub mod physics;
pub mod plausibility;
pub mod scenario;
mod schema;
pub mod simulate;
mod spans;
pub mod trajectory;
pub mod truth;
mod validate;

pub use error::{Collider, DatasetError, Location, ScenarioError};
pub use plausibility::{PlausibilityReport, check_plausibility};
pub use scenario::Scenario;
pub use schema::ObjectRole;
pub use simulate::simulate;
pub mod rendering;
pub use rendering::{
    RenderSettings, RenderedFrame, RenderedSequence, RenderedView, SceneAssets, render_sequence,
    render_sequence_with_progress,
};
pub mod bop;
pub mod export;
pub use bop::{DatasetSummary, write_dataset};
pub use export::export_gltf;
