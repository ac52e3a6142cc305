//! Keypoint correspondences (Rauch et al. sec. III-E.1): one line of sight per accepted
//! keypoint detection, fixed for the frame.
//!
//! A detection (the best pixel of its heatmap) is accepted when its score is at least
//! `min_keypoint_score` (0.5). Its line of sight starts at the depth of the **nearest surface**
//! of the observed depth image within `keypoint_depth_window_px` of the detected pixel (the
//! median of the returns near the nearest one, [`nearest_depth_around`]; back-projected
//! through the detected pixel), or at the camera centre when there is no return.
//!
//! Why the nearest return around the pixel rather than the reading at the pixel (artrack's
//! choice; the paper takes the pixel's reading): the clamp of [`crate::p2l`] lets a model
//! point lie behind the start but never in front of it. A detection a pixel or two off the
//! silhouette of its link reads the background, metres behind the true keypoint, and the clamp
//! would drag the model point there (measured on a noisy sequence of the reference scene:
//! finger joints driven into their limits). The nearest surface around the detection is one
//! the keypoint cannot be in front of whatever the pixel noise, so the one-sided constraint
//! stays true; on a link's interior it is the surface itself, a few millimetres of curvature
//! nearer. On a noisy moving sequence of the reference scene (examples/noisy_motion, Kinect-v1
//! depth, 2 % outliers, 60 frames, seeds 1 to 4) the keypoint-only palm error was 0.97 to
//! 1.09 cm with the pixel's own reading and 0.81 to 0.94 cm with the nearest surface of a
//! 7 x 7 window (before the outlier gate existed, 1.7 to 2.8 against 1.1 to 1.4 cm).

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
                let depth = view.depth.as_deref().and_then(|depth| {
                    nearest_depth_around(depth, d.pixel, params.keypoint_depth_window_px)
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

/// Returns within this of the nearest one belong to the nearest surface (m).
pub const NEAREST_SURFACE_BAND_M: f32 = 0.02;

/// The depth (m) of the nearest surface within `radius_px` (a square window) of `pixel`: the
/// median of the returns within [`NEAREST_SURFACE_BAND_M`] of the nearest return (the median
/// rather than the minimum, which sensor noise biases towards the camera: about two standard
/// deviations for a 7 x 7 window). `None` without any return there.
pub fn nearest_depth_around(depth: &DepthImage, pixel: [f64; 2], radius_px: usize) -> Option<f64> {
    let (x, y) = (pixel[0].round() as i64, pixel[1].round() as i64);
    let r = radius_px as i64;
    let mut returns: Vec<f32> = Vec::with_capacity(((2 * r + 1) * (2 * r + 1)) as usize);
    for dy in -r..=r {
        for dx in -r..=r {
            if let Some(&d) = depth
                .get(x + dx, y + dy)
                .filter(|d| **d > 0.0 && d.is_finite())
            {
                returns.push(d);
            }
        }
    }
    let nearest = returns.iter().copied().fold(f32::INFINITY, f32::min);
    returns.retain(|&d| d <= nearest + NEAREST_SURFACE_BAND_M);
    returns.sort_by(f32::total_cmp);
    returns.get(returns.len() / 2).map(|&d| f64::from(d))
}

/// The outlier gate on keypoint tasks (artrack's addition; the paper rejects keypoints by
/// score only): a task is an outlier when its `|d_v|` exceeds `max(floor_m, factor * median)`,
/// the median taken over the frame's accepted keypoints at the current state. A detector's
/// outliers (the simulated one puts 2 % on distractors by default) are decimetres off while
/// the inliers are within centimetres, and a link averages its few keypoint tasks, so one
/// outlier would otherwise move it by a decimetre (examples/noisy_motion, 2 % outliers, seeds
/// 1 and 2: mean palm errors of 3.0 and 10.1 cm without the gate, 0.8 and 0.9 cm with it).
/// Relative to the median, the gate opens when the whole estimate is off (initialisation,
/// recovery); it cannot tell a link that is off on its own from outliers, which is why the
/// per-link switching and the lost decision look at every distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeypointGate {
    /// Smallest threshold (m).
    pub floor_m: f64,
    /// Threshold in medians.
    pub factor: f64,
}

impl KeypointGate {
    /// The threshold (m) for these distances (m); infinite without any.
    pub fn threshold(&self, distances_m: &[f64]) -> f64 {
        let mut sorted: Vec<f64> = distances_m
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .collect();
        if sorted.is_empty() {
            return f64::INFINITY;
        }
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        self.floor_m.max(self.factor * median)
    }

    /// `|d_v|` of every observation at `poses`, `None` for the outliers.
    pub fn inlier_distances(
        &self,
        observations: &[KeypointObservation],
        poses: &Poses,
    ) -> Vec<Option<f64>> {
        let distances: Vec<f64> = observations.iter().map(|o| o.distance_m(poses)).collect();
        let threshold = self.threshold(&distances);
        distances
            .into_iter()
            .map(|d| (d <= threshold).then_some(d))
            .collect()
    }
}

/// The keypoint objective of the initialisation (the paper's "smallest average Euclidean
/// distance between the 3D keypoints and their corresponding line of sight"): the mean
/// `|d_v|` of the inliers of `observations` at `poses` (m); `None` without observations.
pub fn keypoint_objective(
    observations: &[KeypointObservation],
    poses: &Poses,
    gate: &KeypointGate,
) -> Option<f64> {
    let inliers: Vec<f64> = gate
        .inlier_distances(observations, poses)
        .into_iter()
        .flatten()
        .collect();
    (!inliers.is_empty()).then(|| inliers.iter().sum::<f64>() / inliers.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gate_follows_the_median_above_its_floor() {
        let gate = KeypointGate {
            floor_m: 0.05,
            factor: 3.0,
        };
        assert_eq!(gate.threshold(&[0.01, 0.02, 0.01, 0.5]), 0.05);
        assert!((gate.threshold(&[0.1, 0.2, 0.3]) - 0.6).abs() < 1e-12);
        assert!((gate.threshold(&[0.1, 0.2, 0.3, 0.4]) - 0.75).abs() < 1e-12);
        assert_eq!(gate.threshold(&[]), f64::INFINITY);
    }

    #[test]
    fn the_start_is_the_nearest_return_around_the_pixel() {
        // a link at 1 m for x < 5, the background at 2 m, no return at x = 9
        let depth = DepthImage::from_fn(10, 10, |x, _| match x {
            0..5 => 1.0,
            9 => 0.0,
            _ => 2.0,
        });
        assert_eq!(nearest_depth_around(&depth, [2.0, 4.0], 2), Some(1.0));
        // two pixels off the link's silhouette, on the background: still the link
        assert_eq!(nearest_depth_around(&depth, [6.0, 4.0], 2), Some(1.0));
        assert_eq!(nearest_depth_around(&depth, [8.0, 4.0], 1), Some(2.0));
        // noisy returns of one surface: the median of the nearest cluster, not the minimum
        let noisy = DepthImage::from_fn(9, 9, |x, y| if (x + y) % 2 == 0 { 0.99 } else { 1.01 });
        assert_eq!(
            nearest_depth_around(&noisy, [4.0, 4.0], 1),
            Some(f64::from(0.99f32))
        );
        let mostly_far =
            DepthImage::from_fn(9, 9, |x, y| if x == 4 && y == 4 { 0.99 } else { 1.01 });
        assert_eq!(
            nearest_depth_around(&mostly_far, [4.0, 4.0], 1),
            Some(f64::from(1.01f32))
        );
        assert_eq!(nearest_depth_around(&depth, [9.0, 4.0], 0), None);
        assert_eq!(nearest_depth_around(&depth, [40.0, 4.0], 3), None);
    }
}
