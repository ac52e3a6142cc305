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
