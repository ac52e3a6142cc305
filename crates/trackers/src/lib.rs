//! The registry of tracker variants: the one list of every published-method family the
//! harness runs.
//!
//! Each family lives in its own crate (`digiteyes`, `coarse-to-fine`, ...), implements
//! `track_api::Family`, and depends only on `track-api`, `kinematics`, `vision`, `render` and
//! `seeded`, never on `scene`, `detector`, `eval`, `harness` or `studies` (which hold ground
//! truth); this crate's tests check that rule over `cargo metadata` for every crate listed
//! here. Adding a family is one line in [`registry`]. Reference baselines (oracle, frozen)
//! are not here: they belong to the harness, the one room allowed to read ground truth.

use track_api::{Variant, VariantError};

/// Every registered variant, in a stable order: DigitEyes (Rehg & Kanade 1993), the
/// coarse-to-fine arm tracker (Rauch et al. 2019), then the multi-cue shading-flow hand
/// tracker (Lu, Metaxas et al., seed 001), then CPMC and its baselines (Jiang, Wachs,
/// Duerstock). Each variant's parameters are validated.
pub fn registry() -> Result<Vec<Variant>, VariantError> {
    let families = [
        Variant::all_of(digiteyes::DigitEyesFamily)?,
        Variant::all_of(coarse_to_fine::CoarseToFineFamily)?,
        Variant::all_of(shading_flow::ShadingFlowFamily)?,
        Variant::all_of(cpmc::CpmcFamily)?,
    ];
    Ok(families.into_iter().flatten().collect())
}

/// The variant with this id.
pub fn find(id: &str) -> Result<Option<Variant>, VariantError> {
    Ok(registry()?.into_iter().find(|v| v.id() == id))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_unique_and_published_methods_are_not_references() {
        let all = registry().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            all.len(),
            16,
            "three DigitEyes, three coarse-to-fine, six shading-flow and four CPMC variants"
        );
        let mut ids: Vec<&str> = all.iter().map(Variant::id).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), all.len(), "duplicate tracker ids");
        assert!(
            all.iter()
                .all(|v| !v.card().reference && !v.card().bodies.is_empty())
        );
        let found = find("coarse_to_fine").unwrap_or_else(|e| panic!("{e}"));
        assert!(found.is_some_and(|v| v.card().family == "coarse_to_fine"));
    }
}
