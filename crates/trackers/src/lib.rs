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
        Self {
            info,
            make: Box::new(make),
        }
    }

    /// A new, uninitialised tracker.
    pub fn make(&self) -> Box<dyn Tracker> {
        (self.make)()
    }
}

/// Every registered tracker variant, in a stable order: DigitEyes (Rehg & Kanade 1993), then
/// the coarse-to-fine arm tracker (Rauch et al. 2019).
pub fn registry() -> Vec<TrackerFactory> {
    let digiteyes = digiteyes::variants().into_iter().map(TrackerFactory::new);
    let coarse_to_fine = coarse_to_fine::variants()
        .into_iter()
        .map(|v| TrackerFactory::new(move || v.make()));
    digiteyes.chain(coarse_to_fine).collect()
}

/// The variant with this id.
pub fn find(id: &str) -> Option<TrackerFactory> {
    registry().into_iter().find(|f| f.info.id == id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_unique_and_published_methods_are_not_references() {
        let all = registry();
        assert!(
            all.len() >= 4,
            "digiteyes and coarse-to-fine variants are registered"
        );
        let mut ids: Vec<&str> = all.iter().map(|f| f.info.id.as_str()).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), all.len(), "duplicate tracker ids");
        assert!(
            all.iter()
                .all(|f| !f.info.reference && !f.info.bodies.is_empty())
        );
        assert!(find("coarse_to_fine").is_some_and(|f| f.make().info().id == "coarse_to_fine"));
    }
}
