//! Per-frame accuracy of an articulated estimate against the truth.
//!
//! For one frame and one estimated raw state it computes:
//! - joint-angle errors (degrees, wrapped to [-180, 180) before taking the magnitude, so that a
//!   continuous joint at +179 and -179 degrees is 2 degrees off, not 358), one per joint
//!   parameter, and their mean; prismatic joints separately in millimetres;
//! - base errors reported apart from the joints: translation (mm) and rotation (degrees; the
//!   angle of `R_true^T R_est` for a floating base, the wrapped yaw for a planar one);
//! - 3-D keypoint errors (mm; their mean over keypoints is the frame's MPJPE);
//! - palm / end-effector and forearm position errors (cm): the distance between the estimated
//!   and true origins of those links, as in Rauch et al. 2019;
//! - 2-D reprojection error (px): estimated keypoints projected into every camera against the
//!   true projections of the keypoints that camera sees.

use crate::error::EvalError;
use crate::stats::mean;
use crate::truth::{SequenceTruth, TruthFrame};
use kinematics::{ParamKind, Poses};
use nalgebra::{Point3, UnitQuaternion};
use std::f64::consts::PI;

/// Wraps an angle (radians) into [-pi, pi).
pub fn wrap_angle(angle: f64) -> f64 {
    if (-PI..PI).contains(&angle) {
        angle
    } else {
        (angle + PI).rem_euclid(2.0 * PI) - PI
    }
}

/// The errors of one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ArticulatedFrameError {
    /// Per joint-angle parameter (in [`joint_angle_params`] order), degrees.
    pub joint_err_deg: Vec<f64>,
    /// Mean of `joint_err_deg`.
    pub joint_err_deg_mean: Option<f64>,
    /// Mean prismatic-joint error (mm), where the model has prismatic joints.
    pub joint_err_mm_mean: Option<f64>,
    /// Base translation error (mm), for planar and floating bases.
    pub base_translation_err_mm: Option<f64>,
    /// Base rotation error (degrees), for planar and floating bases.
    pub base_rotation_err_deg: Option<f64>,
    /// Per keypoint (model order), millimetres.
    pub keypoint_err_mm: Vec<f64>,
    /// Mean of `keypoint_err_mm` (MPJPE of this frame).
    pub keypoint_err_mm_mean: Option<f64>,
    /// Mean error of the fingertip keypoints (names ending in `_tip`), millimetres; `None`
    /// for a body without fingertips.
    pub fingertip_err_mm_mean: Option<f64>,
    /// Palm / end-effector origin error (cm).
    pub palm_err_cm: Option<f64>,
    /// Forearm origin error (cm).
    pub forearm_err_cm: Option<f64>,
    /// Mean reprojection error (px) over every (camera, visible keypoint).
    pub reproj_err_px_mean: Option<f64>,
}

/// Indices of the raw parameters that are joint angles (not base, not prismatic), with names.
pub fn joint_angle_params(truth: &SequenceTruth) -> Vec<(usize, String)> {
    truth
        .model
        .layout()
        .params()
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(p.kind, ParamKind::JointAngle(_)))
        .map(|(i, p)| (i, p.name.clone()))
        .collect()
}

/// Computes per-frame articulated errors, reusing one forward-kinematics buffer.
pub struct ArticulatedScorer<'a> {
    truth: &'a SequenceTruth,
    poses: Poses,
}

impl<'a> ArticulatedScorer<'a> {
    /// A scorer for `truth`.
    pub fn new(truth: &'a SequenceTruth) -> Self {
        Self {
            truth,
            poses: Poses::for_model(&truth.model),
        }
    }

    /// The errors of `state` (raw, model layout) at frame `frame`.
    pub fn frame_error(
        &mut self,
        frame: usize,
        state: &[f64],
    ) -> Result<ArticulatedFrameError, EvalError> {
        let truth_frame = self.truth.frames.get(frame).ok_or(EvalError::BadEstimate {
            frame,
            what: "the sequence has no such frame".to_string(),
        })?;
        let model = &self.truth.model;
        model
            .forward_into(state, &mut self.poses)
            .map_err(|e| EvalError::BadEstimate {
                frame,
                what: format!("estimated state: {e}"),
            })?;
        let mut out = state_errors(self.truth, &truth_frame.state, state);
        let estimated_keypoints: Vec<Point3<f64>> = model
            .keypoints()
            .iter()
            .map(|k| self.poses.point_in_world(k.link, &k.point_in_link))
            .collect();
        out.keypoint_err_mm = estimated_keypoints
            .iter()
            .zip(&truth_frame.keypoints_world)
            .map(|(e, t)| (e - t).norm() * 1000.0)
            .collect();
        out.keypoint_err_mm_mean = mean(&out.keypoint_err_mm);
        let tips: Vec<f64> = model
            .keypoints()
            .iter()
            .zip(&out.keypoint_err_mm)
            .filter(|(k, _)| k.name.ends_with("_tip"))
            .map(|(_, e)| *e)
            .collect();
        out.fingertip_err_mm_mean = mean(&tips);
        let link_err_cm = |link: Option<kinematics::LinkId>| {
            link.map(|l| {
                let e = self.poses.world_from_link(l).translation.vector;
                let t = truth_frame.world_from_link[l.0].translation.vector;
                (e - t).norm() * 100.0
            })
        };
        out.palm_err_cm = link_err_cm(self.truth.palm_link);
        out.forearm_err_cm = link_err_cm(self.truth.forearm_link);
        out.reproj_err_px_mean = self.reprojection_error(truth_frame, &estimated_keypoints);
        Ok(out)
    }

    /// Mean pixel distance between projected estimated keypoints and the true projections of
    /// the keypoints each camera sees (estimated points behind a camera are left out).
    fn reprojection_error(
        &self,
        truth_frame: &TruthFrame,
        estimated_keypoints: &[Point3<f64>],
    ) -> Option<f64> {
        let mut errors = Vec::new();
        for (camera, row) in self.truth.cameras.iter().zip(&truth_frame.keypoints_px) {
            for (kp, estimated) in row.iter().zip(estimated_keypoints) {
                let (Some(true_px), true) = (kp.pixel, kp.visible) else {
                    continue;
                };
                if let Some(px) = camera.project(estimated) {
                    errors.push(((px.x - true_px[0]).powi(2) + (px.y - true_px[1]).powi(2)).sqrt());
                }
            }
        }
        mean(&errors)
    }
}

/// Joint and base errors from the raw states alone (no kinematics needed).
fn state_errors(truth: &SequenceTruth, true_state: &[f64], state: &[f64]) -> ArticulatedFrameError {
    let mut out = ArticulatedFrameError::default();
    let mut prismatic_mm = Vec::new();
    let mut base_translation_sq = None::<f64>;
    for (i, param) in truth.model.layout().params().iter().enumerate() {
        let diff = state[i] - true_state[i];
        match param.kind {
            ParamKind::JointAngle(_) => out.joint_err_deg.push(wrap_angle(diff).abs().to_degrees()),
            ParamKind::JointDisplacement(_) => prismatic_mm.push(diff.abs() * 1000.0),
            ParamKind::BaseTranslation(_) | ParamKind::PlanarPosition(_) => {
                *base_translation_sq.get_or_insert(0.0) += diff * diff;
            }
            ParamKind::PlanarYaw => {
                out.base_rotation_err_deg = Some(wrap_angle(diff).abs().to_degrees());
            }
            ParamKind::BaseQuaternion(0) => {
                out.base_rotation_err_deg =
                    Some(quaternion_angle(&true_state[i..i + 4], &state[i..i + 4]).to_degrees());
            }
            ParamKind::BaseQuaternion(_) => {}
        }
    }
    out.joint_err_deg_mean = mean(&out.joint_err_deg);
    out.joint_err_mm_mean = mean(&prismatic_mm);
    out.base_translation_err_mm = base_translation_sq.map(|s| s.sqrt() * 1000.0);
    out
}

/// The rotation angle (radians, in [0, pi]) between two (w, x, y, z) quaternions, which need
/// not be normalised.
pub fn quaternion_angle(a: &[f64], b: &[f64]) -> f64 {
    let q = |v: &[f64]| {
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(v[0], v[1], v[2], v[3]))
    };
    q(a).angle_to(&q(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_takes_the_short_way_round() {
        let close = wrap_angle(179f64.to_radians() - (-179f64).to_radians());
        assert!((close.abs().to_degrees() - 2.0).abs() < 1e-9);
        assert!((wrap_angle(3.0 * PI) + PI).abs() < 1e-12);
        assert!(wrap_angle(0.3) == 0.3);
    }

    #[test]
    fn quaternion_angle_ignores_sign_and_scale() {
        let a = [1.0, 0.0, 0.0, 0.0];
        let half = (0.25f64).sin();
        let b = [(0.25f64).cos(), half, 0.0, 0.0];
        assert!((quaternion_angle(&a, &b) - 0.5).abs() < 1e-12);
        let neg_scaled: Vec<f64> = b.iter().map(|v| -3.0 * v).collect();
        assert!((quaternion_angle(&a, &neg_scaled) - 0.5).abs() < 1e-12);
    }
}
