//! Percentage of correct keypoints (PCK) and the area under its curve.
//!
//! PCK at threshold `t` is the share of (frame, keypoint) pairs whose 3-D error is at most
//! `t`; a frame without an estimate counts every one of its keypoints as wrong. The curve is
//! sampled every millimetre from 0 to 50 mm, and its AUC is the trapezoidal area divided by the
//! range, so a perfect tracker scores 1 and the value reads as "mean PCK over 0-50 mm".

use serde::{Deserialize, Serialize};

/// Upper end of the PCK range (mm).
pub const PCK_MAX_MM: f64 = 50.0;
/// Spacing of the PCK curve samples (mm).
pub const PCK_STEP_MM: f64 = 1.0;

/// One sample of a PCK curve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PckPoint {
    /// Threshold (mm).
    pub threshold_mm: f64,
    /// Share of keypoints within it, in [0, 1].
    pub fraction: f64,
}

/// The PCK curve of `errors_mm` over a population of `population` keypoints (those without an
/// error count as beyond every threshold); `None` for an empty population.
pub fn pck_curve(errors_mm: &[f64], population: usize) -> Option<Vec<PckPoint>> {
    if population == 0 {
        return None;
    }
    let mut sorted = errors_mm.to_vec();
    sorted.sort_by(f64::total_cmp);
    let steps = (PCK_MAX_MM / PCK_STEP_MM).round() as usize;
    Some(
        (0..=steps)
            .map(|i| {
                let threshold_mm = i as f64 * PCK_STEP_MM;
                let within = sorted.partition_point(|e| *e <= threshold_mm);
                PckPoint {
                    threshold_mm,
                    fraction: within as f64 / population as f64,
                }
            })
            .collect(),
    )
}

/// Normalised trapezoidal area under a PCK curve, in [0, 1].
pub fn pck_auc(curve: &[PckPoint]) -> Option<f64> {
    let (first, last) = (curve.first()?, curve.last()?);
    let range = last.threshold_mm - first.threshold_mm;
    if range <= 0.0 {
        return Some(first.fraction);
    }
    let area: f64 = curve
        .windows(2)
        .map(|w| 0.5 * (w[0].fraction + w[1].fraction) * (w[1].threshold_mm - w[0].threshold_mm))
        .sum();
    Some(area / range)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perfect_keypoints_have_full_area() {
        let curve = pck_curve(&[0.0; 10], 10).unwrap_or_default();
        assert_eq!(curve.len(), 51);
        assert!(curve.iter().all(|p| p.fraction == 1.0));
        assert_eq!(pck_auc(&curve), Some(1.0));
    }

    #[test]
    fn missing_keypoints_count_as_wrong() {
        let curve = pck_curve(&[0.0], 2).unwrap_or_default();
        assert_eq!(curve.len(), 51, "thresholds 0, 1, ... 50 mm");
        assert!(curve.iter().all(|p| p.fraction == 0.5));
    }

    #[test]
    fn uniform_errors_give_a_ramp() {
        // errors 0.5, 1.5, ... 49.5 mm: the curve climbs 1/50 per mm; area about 0.5
        let errors: Vec<f64> = (0..50).map(|i| i as f64 + 0.5).collect();
        let curve = pck_curve(&errors, 50).unwrap_or_default();
        assert_eq!(curve[10].fraction, 10.0 / 50.0);
        let auc = pck_auc(&curve).unwrap_or(0.0);
        assert!((auc - 0.5).abs() < 0.011, "{auc}");
    }
}
