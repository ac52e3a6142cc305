//! Simulated keypoint detections: what a heatmap maximum would report for each true keypoint.
//!
//! Per camera and model keypoint, with `x(f)` the parameter blended by the keypoint's occluded
//! fractions as [`crate::params::KeypointParams`] describes (`x_visible` when unoccluded):
//!
//! 1. a keypoint that does not project into the image (behind the camera or outside it) is
//!    never reported;
//! 2. it is dropped with probability `dropout`;
//! 3. otherwise, with probability `outlier_rate`, the report is an outlier: a pixel drawn
//!    uniformly from the distractor objects' pixels (uniformly over the image when none is in
//!    view), with a score uniform in `[outlier_score_min, outlier_score_max]`;
//! 4. otherwise it is the true projection plus isotropic Gaussian noise of standard deviation
//!    `pixel_sigma` per axis (clamped into the image), with a score `N(score, score_sigma)`
//!    clamped to [0, 1];
//! 5. the depth reading is the **observed** depth image at the reported pixel (rounded to
//!    the nearest pixel centre), `None` where the sensor has no return: never the true depth.
//!
//! Every keypoint draws the same fixed sequence of numbers from its own stream
//! (`detector/<scenario>/<frame>/keypoints/<camera>/<keypoint>`), so changing one rate does
//! not reshuffle the noise of the others and results do not depend on scheduling.

use crate::FrameKey;
use crate::params::KeypointParams;
use crate::truth::{CameraTruth, KeypointTruth};
use seeded::Stream;
use track_api::KeypointDetection;
use vision::DepthImage;

/// The detections of one camera, in model keypoint order.
pub fn detect_camera(
    params: &KeypointParams,
    observed_depth: &DepthImage,
    truth: &CameraTruth,
    key: &FrameKey,
    camera: usize,
) -> Vec<KeypointDetection> {
    truth
        .keypoints
        .iter()
        .enumerate()
        .filter_map(|(k, kp)| {
            let mut rng = key.stream(&format!("keypoints/{camera}/{k}"));
            detect_keypoint(
                params,
                k,
                kp,
                observed_depth,
                &truth.distractor_pixels,
                &mut rng,
            )
        })
        .collect()
}

/// The random numbers one keypoint consumes, always all of them and in this order.
struct Draws {
    dropout: f64,
    outlier: f64,
    noise: [f64; 2],
    score_noise: f64,
    outlier_at: [f64; 2],
    outlier_score: f64,
}

impl Draws {
    fn new(rng: &mut Stream) -> Self {
        Self {
            dropout: rng.uniform(),
            outlier: rng.uniform(),
            noise: [rng.normal(), rng.normal()],
            score_noise: rng.normal(),
            outlier_at: [rng.uniform(), rng.uniform()],
            outlier_score: rng.uniform(),
        }
    }
}

/// One keypoint's detection, or `None` when it is not reported.
pub fn detect_keypoint(
    params: &KeypointParams,
    keypoint: usize,
    truth: &KeypointTruth,
    observed_depth: &DepthImage,
    distractor_pixels: &[[u32; 2]],
    rng: &mut Stream,
) -> Option<KeypointDetection> {
    let draws = Draws::new(rng);
    let (width, height) = observed_depth.size();
    if !truth.view.in_image || width == 0 || height == 0 {
        return None;
    }
    let by_objects = truth.occluded_fraction.clamp(0.0, 1.0);
    let by_body = truth.self_occluded_fraction.clamp(0.0, 1.0 - by_objects);
    let blend = |visible: f64, occluded: f64, self_occluded: f64| {
        (visible + by_objects * (occluded - visible) + by_body * (self_occluded - visible)).max(0.0)
    };
    let dropout = blend(
        params.dropout_visible,
        params.dropout_occluded,
        params.dropout_self_occluded,
    );
    if draws.dropout < dropout {
        return None;
    }
    let (pixel, score) = if draws.outlier < params.outlier_rate {
        let pixel = outlier_pixel(distractor_pixels, (width, height), draws.outlier_at);
        let score = params.outlier_score_min
            + draws.outlier_score * (params.outlier_score_max - params.outlier_score_min);
        (pixel, score)
    } else {
        let sigma = blend(
            params.pixel_sigma_px,
            params.occluded_pixel_sigma_px,
            params.self_occluded_pixel_sigma_px,
        );
        let [u, v] = truth.view.pixel;
        let pixel = [
            (u + sigma * draws.noise[0]).clamp(0.0, width as f64 - 1.0),
            (v + sigma * draws.noise[1]).clamp(0.0, height as f64 - 1.0),
        ];
        let mean = blend(
            params.score_visible,
            params.score_occluded,
            params.score_self_occluded,
        );
        let score = (mean + params.score_sigma * draws.score_noise).clamp(0.0, 1.0);
        (pixel, score)
    };
    Some(KeypointDetection {
        keypoint,
        pixel,
        score,
        depth_m: vision::image::depth_reading(observed_depth, pixel),
    })
}

/// An outlier's pixel: a distractor pixel picked by `u[0]`, or (no distractor in view) a
/// uniform position over the image.
fn outlier_pixel(
    distractors: &[[u32; 2]],
    (width, height): (usize, usize),
    u: [f64; 2],
) -> [f64; 2] {
    if distractors.is_empty() {
        [u[0] * (width as f64 - 1.0), u[1] * (height as f64 - 1.0)]
    } else {
        let i = ((u[0] * distractors.len() as f64) as usize).min(distractors.len() - 1);
        distractors[i].map(f64::from)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use render::KeypointView;

    fn truth_at(u: f64, v: f64, occluded_fraction: f64) -> KeypointTruth {
        KeypointTruth {
            view: KeypointView {
                pixel: [u, v],
                depth_m: 1.0,
                in_image: true,
                visible: occluded_fraction < 0.5,
            },
            occluded_fraction,
            self_occluded_fraction: 0.0,
        }
    }

    #[test]
    fn keypoints_outside_the_image_are_never_reported() {
        let params = KeypointParams {
            dropout_visible: 0.0,
            ..KeypointParams::default()
        };
        let depth = DepthImage::new(10, 10, 1.0);
        let mut outside = truth_at(50.0, 5.0, 0.0);
        outside.view.in_image = false;
        let mut rng = Stream::new(1, "t");
        for _ in 0..50 {
            assert!(detect_keypoint(&params, 0, &outside, &depth, &[], &mut rng).is_none());
        }
    }

    #[test]
    fn outliers_land_on_distractor_pixels() {
        let params = KeypointParams {
            dropout_visible: 0.0,
            outlier_rate: 1.0,
            ..KeypointParams::default()
        };
        let depth = DepthImage::new(20, 20, 1.0);
        let distractors = [[15, 2], [16, 2]];
        let mut rng = Stream::new(2, "t");
        for _ in 0..50 {
            let d = detect_keypoint(
                &params,
                3,
                &truth_at(5.0, 5.0, 0.0),
                &depth,
                &distractors,
                &mut rng,
            );
            let Some(d) = d else {
                panic!("no dropout was asked for")
            };
            assert!(
                distractors.iter().any(|p| p.map(f64::from) == d.pixel),
                "{d:?}"
            );
            assert!((0.5..=0.9).contains(&d.score));
            assert_eq!(d.keypoint, 3);
        }
    }
}
