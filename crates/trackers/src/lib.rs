//! The registry of tracker variants: one place where every published-method tracker the
//! harness runs is listed, by id.
//!
//! Each family lives in its own crate (`digiteyes`, `coarse-to-fine`, ...) and depends only on
//! `track-api`, `kinematics`, `vision` and `render`; this crate only collects their factories.
//! Reference baselines (oracle, frozen) are not here: they belong to the harness, the one room
//! allowed to read ground truth.

use track_api::{Tracker, TrackerInfo};

/// Makes fresh instances of one tracker variant.
pub struct TrackerFactory {
    /// The variant's identity card (id, paper, bodies, protocol, parameters).
    pub info: TrackerInfo,
    make: Box<dyn Fn() -> Box<dyn Tracker> + Send + Sync>,
}

impl TrackerFactory {
    /// A factory from a constructor.
    pub fn new(make: impl Fn() -> Box<dyn Tracker> + Send + Sync + 'static) -> Self {
        let info = make().info();
        Self { info, make: Box::new(make) }
    }

    /// A new, uninitialised tracker.
    pub fn make(&self) -> Box<dyn Tracker> {
        (self.make)()
    }
}

/// Every registered tracker variant, in a stable order.
pub fn registry() -> Vec<TrackerFactory> {
    Vec::new()
}

/// The variant with this id.
pub fn find(id: &str) -> Option<TrackerFactory> {
    registry().into_iter().find(|f| f.info.id == id)
}
