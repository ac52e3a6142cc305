//! Keypoint correspondences (Rauch et al. sec. III-E.1): one line of sight per accepted
//! keypoint detection, fixed for the frame.
//!
//! A detection (the best pixel of its heatmap) is accepted when its score is at least
//! `min_keypoint_score` (0.5). Its line of sight starts at the back-projected depth reading
//! when the detection has one **and** the observed depth image agrees around the pixel (every
//! 3 x 3 neighbour has a return within `keypoint_depth_discontinuity_m` of the reading);
//! otherwise it starts at the camera centre. The second condition is artrack's: at a depth
//! discontinuity a pixel-noisy detection may read the background, and the clamp of
//! [`crate::p2l`] would then drag the model point back to it.

use crate::p2l::LineOfSight;
use crate::params::Params;
use kinematics::{LinkId, Model, Poses};
use nalgebra::Point3;
use track_api::{Detections, View};
use vision::DepthImage;

/// One accepted keypoint detection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeypointObservation {
    /// Model keypoint index.
    pub keypoint: usize,
    /// The keypoint's link.
    pub link: LinkId,
    /// The keypoint in its link's frame.
    pub point_in_link: Point3<f64>,
    /// The detection's line of sight (world).
    pub line: LineOfSight,
}

impl KeypointObservation {
    /// The model keypoint at `poses`, world.
    pub fn model_point(&self, poses: &Poses) -> Point3<f64> {
        poses.point_in_world(self.link, &self.point_in_link)
    }

    /// `|d_v|` at `poses` (m).
    pub fn distance_m(&self, poses: &Poses) -> f64 {
        self.line.task(&self.model_point(poses)).d_v.norm()
    }
}

/// The accepted detections of every view.
pub fn accepted_keypoints(
    model: &Model,
    views: &[View],
    detections: Option<&Detections>,
    params: &Params,
) -> Vec<KeypointObservation> {
    let Some(detections) = detections else {
        return Vec::new();
    };
    let keypoints = model.keypoints();
    views
        .iter()
        .zip(&detections.keypoints)
        .flat_map(|(view, per_camera)| {
            per_camera.iter().filter_map(move |d| {
                let keypoint = keypoints.get(d.keypoint)?;
                let finite = d.pixel.iter().all(|c| c.is_finite()) && d.score.is_finite();
                if !finite || d.score < params.min_keypoint_score {
                    return None;
                }
                let [u, v] = d.pixel;
                let depth = d.depth_m.and_then(|z| {
                    trusted_depth(
                        &view.depth,
                        d.pixel,
                        z,
                        params.keypoint_depth_discontinuity_m,
                    )
                });
                Some(KeypointObservation {
                    keypoint: d.keypoint,
                    link: keypoint.link,
                    point_in_link: keypoint.point_in_link,
                    line: LineOfSight::of_pixel(&view.camera, u, v, depth),
                })
            })
        })
        .collect()
}

/// `reading_m` if it is positive and every 3 x 3 neighbour of the pixel has a return within
/// `tolerance_m` of it.
pub fn trusted_depth(
    depth: &DepthImage,
    pixel: [f64; 2],
    reading_m: f64,
    tolerance_m: f64,
) -> Option<f64> {
    if !(reading_m.is_finite() && reading_m > 0.0) {
        return None;
    }
    let (x, y) = (pixel[0].round() as i64, pixel[1].round() as i64);
    let consistent = (-1..=1).all(|dy| {
        (-1..=1).all(|dx| {
            depth
                .get(x + dx, y + dy)
                .is_some_and(|&d| d > 0.0 && (f64::from(d) - reading_m).abs() <= tolerance_m)
        })
    });
    consistent.then_some(reading_m)
}

/// The keypoint objective of the initialisation: the mean `|d_v|` of `observations` at
/// `poses` (m); `None` without observations.
pub fn keypoint_objective(observations: &[KeypointObservation], poses: &Poses) -> Option<f64> {
    (!observations.is_empty()).then(|| {
        observations
            .iter()
            .map(|o| o.distance_m(poses))
            .sum::<f64>()
            / observations.len() as f64
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_is_trusted_only_away_from_discontinuities() {
        let depth = DepthImage::from_fn(10, 10, |x, _| if x < 5 { 1.0 } else { 2.0 });
        assert_eq!(trusted_depth(&depth, [2.0, 4.0], 1.0, 0.03), Some(1.0));
        assert_eq!(trusted_depth(&depth, [4.2, 4.0], 1.0, 0.03), None);
        assert_eq!(
            trusted_depth(&depth, [0.0, 4.0], 1.0, 0.03),
            None,
            "the border has no full neighbourhood"
        );
        assert_eq!(trusted_depth(&depth, [2.0, 4.0], f64::NAN, 0.03), None);
    }
}
