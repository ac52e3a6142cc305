//! Robustness to occlusion: per-frame errors binned by the body's occluded fraction.
//!
//! Bins are half-open `[from, to)` except the last, which includes 1. Each bin reports how
//! many frames fell in it and the mean of each main error over the frames of the bin that have
//! one (`palm_err_cm_mean` for bodies with a palm, `keypoint_err_mm_mean` for every body,
//! `ote_px` for multi-target sequences). Empty bins are kept (with `frames: 0` and no means)
//! so that the list has the same shape for every run of a suite.

use crate::stats::mean;
use serde::{Deserialize, Serialize};

/// Default bin edges over the occluded fraction.
pub const DEFAULT_OCCLUSION_EDGES: [f64; 7] = [0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0];

/// Occluded fraction from which a frame counts as heavily occluded in the summary metric
/// `err_occluded_mean`.
pub const HEAVY_OCCLUSION: f64 = 0.3;

/// One frame's errors, for binning.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OcclusionSample {
    /// The body's occluded fraction in [0, 1].
    pub occluded_fraction: f64,
    /// Palm error (cm), where measured.
    pub palm_err_cm: Option<f64>,
    /// Mean keypoint error (mm), where measured.
    pub keypoint_err_mm: Option<f64>,
    /// Mean object tracking error (px), where measured.
    pub ote_px: Option<f64>,
}

/// One bin of the error-vs-occlusion list (`error_by_occlusion` in results.json).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OcclusionBin {
    /// Lower edge of the occluded fraction.
    pub occluded_from: f64,
    /// Upper edge of the occluded fraction.
    pub occluded_to: f64,
    /// Frames whose occluded fraction fell in the bin.
    pub frames: usize,
    /// Mean palm error (cm) in the bin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub palm_err_cm_mean: Option<f64>,
    /// Mean keypoint error (mm) in the bin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub keypoint_err_mm_mean: Option<f64>,
    /// Mean object tracking error (px) in the bin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ote_px: Option<f64>,
}

/// Checks that `edges` rise strictly from 0 to 1 (at least two of them).
pub fn validate_edges(edges: &[f64]) -> Result<(), String> {
    let rising = edges.windows(2).all(|w| w[0] < w[1]);
    if edges.len() < 2 || !rising || edges[0] != 0.0 || edges[edges.len() - 1] != 1.0 {
        return Err(format!(
            "occlusion bin edges {edges:?} must rise strictly from 0 to 1, e.g. {DEFAULT_OCCLUSION_EDGES:?}"
        ));
    }
    Ok(())
}

/// The bin index of `fraction` (clamped into [0, 1]).
fn bin_of(edges: &[f64], fraction: f64) -> usize {
    let f = fraction.clamp(0.0, 1.0);
    let last = edges.len() - 2;
    edges[1..].partition_point(|to| *to <= f).min(last)
}

/// Bins `samples` by occluded fraction over `edges` (which [`validate_edges`] accepts).
pub fn bin_by_occlusion(edges: &[f64], samples: &[OcclusionSample]) -> Vec<OcclusionBin> {
    let mut members: Vec<Vec<&OcclusionSample>> = vec![Vec::new(); edges.len().saturating_sub(1)];
    if members.is_empty() {
        return Vec::new();
    }
    for s in samples {
        members[bin_of(edges, s.occluded_fraction)].push(s);
    }
    members
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let mean_of = |get: fn(&OcclusionSample) -> Option<f64>| {
                mean(&m.iter().filter_map(|s| get(s)).collect::<Vec<_>>())
            };
            OcclusionBin {
                occluded_from: edges[i],
                occluded_to: edges[i + 1],
                frames: m.len(),
                palm_err_cm_mean: mean_of(|s| s.palm_err_cm),
                keypoint_err_mm_mean: mean_of(|s| s.keypoint_err_mm),
                ote_px: mean_of(|s| s.ote_px),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(occluded_fraction: f64, palm: f64) -> OcclusionSample {
        OcclusionSample {
            occluded_fraction,
            palm_err_cm: Some(palm),
            ..Default::default()
        }
    }

    #[test]
    fn frames_land_in_half_open_bins_and_one_is_included() {
        let edges = [0.0, 0.5, 1.0];
        let bins = bin_by_occlusion(
            &edges,
            &[
                sample(0.0, 1.0),
                sample(0.5, 3.0),
                sample(1.0, 5.0),
                sample(0.2, 2.0),
            ],
        );
        assert_eq!(bins.len(), 2);
        assert_eq!(bins[0].frames, 2);
        assert_eq!(bins[0].palm_err_cm_mean, Some(1.5));
        assert_eq!(bins[1].frames, 2);
        assert_eq!(bins[1].palm_err_cm_mean, Some(4.0));
        assert_eq!(bins[1].keypoint_err_mm_mean, None);
    }

    #[test]
    fn edges_are_validated() {
        assert!(validate_edges(&DEFAULT_OCCLUSION_EDGES).is_ok());
        assert!(validate_edges(&[0.0, 0.5]).is_err());
        assert!(validate_edges(&[0.0, 0.5, 0.5, 1.0]).is_err());
        assert!(validate_edges(&[0.0]).is_err());
    }
}
