//! Parameters of the simulated detector, as a suite or scenario sets them (a `[detector]`
//! table with `[detector.keypoints]` and `[detector.joints]`; every field optional, defaults
//! below). Unknown fields are refused so that a typo does not silently fall back to a
//! default.
//!
//! ```toml
//! [detector.keypoints]
//! pixel_sigma_px = 2.0
//! outlier_rate = 0.05
//! [detector.joints]
//! half_turn_confusion = 0.8
//! ```

use crate::error::DetectorError;
use serde::{Deserialize, Serialize};

/// Everything the simulated detector can be told.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimulatedDetectorParams {
    /// The keypoint model.
    pub keypoints: KeypointParams,
    /// The joint-position distribution model.
    pub joints: JointDistributionParams,
}

/// How true keypoints become detections (see [`crate::keypoints`] for the exact model).
///
/// Quantities that depend on occlusion are linear in the keypoint's two occluded fractions
/// ([`crate::KeypointTruth`]), `f_o` by scene objects and `f_s` by the body itself:
/// `x = x_visible + f_o (x_occluded - x_visible) + f_s (x_self_occluded - x_visible)`, clamped
/// to its range. A keypoint hidden by the robot itself is easier for a detector trained on
/// every projected keypoint than one hidden by an object: it keeps a usable score by default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KeypointParams {
    /// Pixel noise of an unoccluded keypoint, standard deviation per axis (px). Default 1.5
    /// (a heatmap peak of a 3 px Gaussian target, Rauch et al. sec. III-B, found to about half
    /// its width).
    pub pixel_sigma_px: f64,
    /// Pixel noise of a keypoint fully hidden by objects that is still reported (px).
    /// Default 6.
    pub occluded_pixel_sigma_px: f64,
    /// Pixel noise of a keypoint fully hidden by the body itself (px). Default 3.
    pub self_occluded_pixel_sigma_px: f64,
    /// Probability of missing an unoccluded keypoint. Default 0.02.
    pub dropout_visible: f64,
    /// Probability of missing a keypoint fully hidden by objects. Default 0.8.
    pub dropout_occluded: f64,
    /// Probability of missing a keypoint fully hidden by the body itself. Default 0.1.
    pub dropout_self_occluded: f64,
    /// Mean score of an unoccluded keypoint. Default 0.9.
    pub score_visible: f64,
    /// Mean score of a keypoint fully hidden by objects. Default 0.3 (below the tracker's 0.5
    /// cut, as a heatmap guessing through an occluder peaks low).
    pub score_occluded: f64,
    /// Mean score of a keypoint fully hidden by the body itself. Default 0.7.
    pub score_self_occluded: f64,
    /// Standard deviation of the score around its mean (clamped to [0, 1]). Default 0.08.
    pub score_sigma: f64,
    /// Probability that a reported keypoint is replaced by an outlier on a distractor object
    /// (uniformly over the image when no distractor pixel is in view). Default 0.02.
    pub outlier_rate: f64,
    /// Outlier scores are uniform in [outlier_score_min, outlier_score_max]. Default 0.5.
    pub outlier_score_min: f64,
    /// See `outlier_score_min`. Default 0.9.
    pub outlier_score_max: f64,
}

impl Default for KeypointParams {
    fn default() -> Self {
        Self {
            pixel_sigma_px: 1.5,
            occluded_pixel_sigma_px: 6.0,
            self_occluded_pixel_sigma_px: 3.0,
            dropout_visible: 0.02,
            dropout_occluded: 0.8,
            dropout_self_occluded: 0.1,
            score_visible: 0.9,
            score_occluded: 0.3,
            score_self_occluded: 0.7,
            score_sigma: 0.08,
            outlier_rate: 0.02,
            outlier_score_min: 0.5,
            outlier_score_max: 0.9,
        }
    }
}

/// How true joint values become joint-position distributions (see [`crate::joints`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointDistributionParams {
    /// Whether distributions are produced at all. Default true.
    pub enabled: bool,
    /// Bins over [-pi, pi). Default 60 (Rauch et al.: 6 degrees per bin).
    pub bins: usize,
    /// Width of each mode (rad). Default 0.1 (the paper's training target).
    pub mode_sigma_rad: f64,
    /// Standard deviation of the main mode's displacement from the true value (rad), drawn
    /// per joint and frame: the network's error. Default 0.05.
    pub centre_noise_rad: f64,
    /// Standard deviation (bins) of the circular Gaussian blur applied to the scores. Default
    /// 1.0. 0 disables the blur.
    pub blur_sigma_bins: f64,
    /// State parameters (joint names) whose links look alike turned by pi: they get a second
    /// mode at the half-turn. Default: the LWR4's roll joints `lwr_a1_joint`, `lwr_a3_joint`,
    /// `lwr_a5_joint`, `lwr_a7_joint`, which turn (nearly) cylindrical links about their own
    /// axes.
    pub half_turn_joints: Vec<String>,
    /// Height of the half-turn mode relative to the main one, in [0, 1]. Default 0.5
    /// (Rauch et al., Fig. 4, show two strong modes).
    pub half_turn_confusion: f64,
    /// Probability, per half-turn joint and frame, that the two modes swap heights (the
    /// detector prefers the wrong half-turn). Default 0.1.
    pub half_turn_swap_rate: f64,
    /// Score added to every bin, relative to the peak (a network never outputs exact zeros).
    /// Default 0.01.
    pub floor: f64,
}

impl Default for JointDistributionParams {
    fn default() -> Self {
        Self {
            enabled: true,
            bins: 60,
            mode_sigma_rad: 0.1,
            centre_noise_rad: 0.05,
            blur_sigma_bins: 1.0,
            half_turn_joints: [
                "lwr_a1_joint",
                "lwr_a3_joint",
                "lwr_a5_joint",
                "lwr_a7_joint",
            ]
            .map(String::from)
            .to_vec(),
            half_turn_confusion: 0.5,
            half_turn_swap_rate: 0.1,
            floor: 0.01,
        }
    }
}

/// `Err` unless `value` is finite and > 0.
fn positive(field: &'static str, value: f64) -> Result<(), DetectorError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DetectorError::Parameter {
            field,
            value: value.to_string(),
            fix: "give a positive, finite number",
        })
    }
}

/// `Err` unless `value` is finite and >= 0.
fn non_negative(field: &'static str, value: f64) -> Result<(), DetectorError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(DetectorError::Parameter {
            field,
            value: value.to_string(),
            fix: "give a finite number >= 0",
        })
    }
}

/// `Err` unless `value` is in [0, 1].
fn unit(field: &'static str, value: f64) -> Result<(), DetectorError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(DetectorError::Parameter {
            field,
            value: value.to_string(),
            fix: "give a value in [0, 1]",
        })
    }
}

impl KeypointParams {
    /// Checks every range.
    pub fn validate(&self) -> Result<(), DetectorError> {
        non_negative("keypoints.pixel_sigma_px", self.pixel_sigma_px)?;
        non_negative(
            "keypoints.occluded_pixel_sigma_px",
            self.occluded_pixel_sigma_px,
        )?;
        unit("keypoints.dropout_visible", self.dropout_visible)?;
        non_negative(
            "keypoints.self_occluded_pixel_sigma_px",
            self.self_occluded_pixel_sigma_px,
        )?;
        unit("keypoints.dropout_occluded", self.dropout_occluded)?;
        unit(
            "keypoints.dropout_self_occluded",
            self.dropout_self_occluded,
        )?;
        unit("keypoints.score_visible", self.score_visible)?;
        unit("keypoints.score_occluded", self.score_occluded)?;
        unit("keypoints.score_self_occluded", self.score_self_occluded)?;
        non_negative("keypoints.score_sigma", self.score_sigma)?;
        unit("keypoints.outlier_rate", self.outlier_rate)?;
        unit("keypoints.outlier_score_min", self.outlier_score_min)?;
        unit("keypoints.outlier_score_max", self.outlier_score_max)?;
        if self.outlier_score_min > self.outlier_score_max {
            return Err(DetectorError::Parameter {
                field: "keypoints.outlier_score_min",
                value: self.outlier_score_min.to_string(),
                fix: "give a value no larger than keypoints.outlier_score_max",
            });
        }
        Ok(())
    }
}

impl JointDistributionParams {
    /// Checks every range.
    pub fn validate(&self) -> Result<(), DetectorError> {
        if !(4..=3600).contains(&self.bins) {
            return Err(DetectorError::Parameter {
                field: "joints.bins",
                value: self.bins.to_string(),
                fix: "give 4 to 3600 bins (the paper uses 60)",
            });
        }
        positive("joints.mode_sigma_rad", self.mode_sigma_rad)?;
        non_negative("joints.centre_noise_rad", self.centre_noise_rad)?;
        non_negative("joints.blur_sigma_bins", self.blur_sigma_bins)?;
        unit("joints.half_turn_confusion", self.half_turn_confusion)?;
        unit("joints.half_turn_swap_rate", self.half_turn_swap_rate)?;
        non_negative("joints.floor", self.floor)?;
        Ok(())
    }
}

impl SimulatedDetectorParams {
    /// Checks every range; the error names the field and the fix.
    pub fn validate(&self) -> Result<(), DetectorError> {
        self.keypoints.validate()?;
        self.joints.validate()
    }

    /// The detector's name as reports print it: says it is simulated and gives the main
    /// parameters.
    pub fn label(&self) -> String {
        let k = &self.keypoints;
        let j = &self.joints;
        let joints = if j.enabled {
            format!(
                "; joint distributions {} bins, sigma {} rad, centre noise {} rad, half-turn confusion {} (swap rate {})",
                j.bins,
                j.mode_sigma_rad,
                j.centre_noise_rad,
                j.half_turn_confusion,
                j.half_turn_swap_rate
            )
        } else {
            String::new()
        };
        format!(
            "simulated detector (not a CNN): true keypoints + {} px noise, dropout {} unoccluded, {} hidden by objects, {} self-occluded, outliers {}{joints}",
            k.pixel_sigma_px,
            k.dropout_visible,
            k.dropout_occluded,
            k.dropout_self_occluded,
            k.outlier_rate
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_the_label_says_simulated() {
        let p = SimulatedDetectorParams::default();
        assert_eq!(p.validate(), Ok(()));
        assert!(p.label().starts_with("simulated detector (not a CNN)"));
    }

    #[test]
    fn out_of_range_values_name_their_field() {
        let mut p = SimulatedDetectorParams::default();
        p.keypoints.dropout_occluded = 1.5;
        let Err(DetectorError::Parameter { field, .. }) = p.validate() else {
            panic!("a dropout of 1.5 must be refused");
        };
        assert_eq!(field, "keypoints.dropout_occluded");
        let mut p = SimulatedDetectorParams::default();
        p.joints.bins = 2;
        assert!(p.validate().is_err());
        let mut p = SimulatedDetectorParams::default();
        p.keypoints.outlier_score_min = 0.95;
        assert!(p.validate().is_err());
    }
}
