//! The ground truth a simulated detector reads, and how to measure it from rendered buffers.
//!
//! The harness fills a [`DetectorTruth`] per frame from the scene's ground truth: the true raw
//! state, the true keypoints in the world, and per camera the keypoints' projections with
//! their visibility and occluded fraction, plus the pixels of distractor objects (where
//! outliers are placed). [`CameraTruth::measure`] computes the per-camera part from the
//! **perfect** (noise-free) depth render of the full scene and its label image, through
//! `render::stats::keypoint_views`.
//!
//! Occluded fraction of a keypoint ([`OcclusionProbe`]): the share of the pixels within
//! `radius_px` of its true projection (inside the image) whose rendered depth is nearer than
//! the keypoint by more than `tolerance_m`. A heatmap peak is built from a neighbourhood, so
//! a keypoint half covered by an occluder's edge is half occluded; a keypoint on the far side
//! of its own link (self-occlusion) counts as occluded too.

use crate::error::DetectorError;
use kinematics::{Camera, Model};
use nalgebra::Point3;
use render::KeypointView;
use vision::{DepthImage, LabelImage};

/// Ground truth of one frame, for simulated detectors.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectorTruth {
    /// The true raw state (model layout order).
    pub state: Vec<f64>,
    /// Every model keypoint in world coordinates (m), model order.
    pub keypoints_world: Vec<Point3<f64>>,
    /// One entry per camera, in `DetectorFrame::views` order.
    pub cameras: Vec<CameraTruth>,
}

/// What one camera sees of the truth.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraTruth {
    /// One entry per model keypoint, model order.
    pub keypoints: Vec<KeypointTruth>,
    /// Pixels (x, y) showing a distractor object (outliers land there).
    pub distractor_pixels: Vec<[u32; 2]>,
}

/// One keypoint seen by one camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeypointTruth {
    /// Projection, depth and visibility (from `render::keypoint_views`).
    pub view: KeypointView,
    /// Occluded fraction in [0, 1] (see the module docs); 1 outside the image.
    pub occluded_fraction: f64,
}

/// How the occluded fraction of a keypoint is measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OcclusionProbe {
    /// Radius of the disc around the projection (px). Default 3.
    pub radius_px: usize,
    /// A surface nearer than the keypoint by more than this hides it (m). Default 0.01, also
    /// used for the centre-pixel visibility test.
    pub tolerance_m: f64,
}

impl Default for OcclusionProbe {
    fn default() -> Self {
        Self {
            radius_px: 3,
            tolerance_m: 0.01,
        }
    }
}

impl OcclusionProbe {
    /// The occluded fraction of a keypoint seen as `view` against the perfect scene depth.
    pub fn occluded_fraction(&self, view: &KeypointView, scene_depth: &DepthImage) -> f64 {
        if !view.in_image {
            return 1.0;
        }
        let (cx, cy) = (view.pixel[0].round() as i64, view.pixel[1].round() as i64);
        let r = self.radius_px as i64;
        let limit_m = view.depth_m - self.tolerance_m;
        let (mut inside, mut hidden) = (0u32, 0u32);
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy > r * r {
                    continue;
                }
                let Some(&d) = scene_depth.get(cx + dx, cy + dy) else {
                    continue;
                };
                inside += 1;
                if d > 0.0 && f64::from(d) < limit_m {
                    hidden += 1;
                }
            }
        }
        if inside == 0 {
            1.0
        } else {
            f64::from(hidden) / f64::from(inside)
        }
    }
}

impl CameraTruth {
    /// Measures the keypoints `keypoints_world` (model order) in `camera` against the
    /// perfect depth render of the full scene, `scene_depth`.
    pub fn measure(
        camera: &Camera,
        keypoints_world: &[Point3<f64>],
        scene_depth: &DepthImage,
        probe: &OcclusionProbe,
        distractor_pixels: Vec<[u32; 2]>,
    ) -> Self {
        let keypoints =
            render::keypoint_views(camera, keypoints_world, scene_depth, probe.tolerance_m)
                .into_iter()
                .map(|view| KeypointTruth {
                    occluded_fraction: probe.occluded_fraction(&view, scene_depth),
                    view,
                })
                .collect();
        Self {
            keypoints,
            distractor_pixels,
        }
    }
}

/// The pixels (x, y) of `labels` whose label is a distractor's, in raster order.
pub fn distractor_pixels(
    labels: &LabelImage,
    is_distractor: impl Fn(u16) -> bool,
) -> Vec<[u32; 2]> {
    let width = labels.width();
    labels
        .as_slice()
        .iter()
        .enumerate()
        .filter(|&(_, &l)| is_distractor(l))
        .map(|(i, _)| [(i % width) as u32, (i / width) as u32])
        .collect()
}

impl DetectorTruth {
    /// Checks that the truth fits `model` and `views` cameras.
    pub fn check_against(&self, model: &Model, views: usize) -> Result<(), DetectorError> {
        let shape = |what, expected, got, fix| {
            if expected == got {
                Ok(())
            } else {
                Err(DetectorError::TruthShape {
                    what,
                    expected,
                    got,
                    fix,
                })
            }
        };
        shape(
            "state",
            model.layout().len(),
            self.state.len(),
            "give the model's raw state",
        )?;
        shape(
            "keypoints_world",
            model.keypoints().len(),
            self.keypoints_world.len(),
            "give every model keypoint, in model order",
        )?;
        shape(
            "cameras",
            views,
            self.cameras.len(),
            "give one CameraTruth per observed view",
        )?;
        for camera in &self.cameras {
            shape(
                "cameras[].keypoints",
                model.keypoints().len(),
                camera.keypoints.len(),
                "measure every model keypoint in every camera",
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view_at(x: f64, y: f64, depth_m: f64) -> KeypointView {
        KeypointView {
            pixel: [x, y],
            depth_m,
            in_image: true,
            visible: true,
        }
    }

    #[test]
    fn occluded_fraction_counts_nearer_pixels_in_the_disc() {
        // left half of the image holds a surface at 0.5 m, the right half one at 2 m
        let depth = DepthImage::from_fn(40, 40, |x, _| if x < 20 { 0.5 } else { 2.0 });
        let probe = OcclusionProbe::default();
        let behind_everything = view_at(10.0, 20.0, 3.0);
        assert_eq!(probe.occluded_fraction(&behind_everything, &depth), 1.0);
        let in_front = view_at(10.0, 20.0, 0.4);
        assert_eq!(probe.occluded_fraction(&in_front, &depth), 0.0);
        // on the boundary, at 1 m: only the left part of the disc (x < 20) hides it
        let on_edge = view_at(20.0, 20.0, 1.0);
        let f = probe.occluded_fraction(&on_edge, &depth);
        // the 29-pixel disc of radius 3 has 11 pixels with x < 20
        assert!((f - 11.0 / 29.0).abs() < 1e-12, "{f}");
        let outside = KeypointView {
            in_image: false,
            ..on_edge
        };
        assert_eq!(probe.occluded_fraction(&outside, &depth), 1.0);
    }

    #[test]
    fn distractor_pixels_are_listed_in_raster_order() {
        let labels = LabelImage::from_fn(4, 3, |x, y| if x == 1 && y > 0 { 1001 } else { 0 });
        assert_eq!(
            distractor_pixels(&labels, |l| l == 1001),
            vec![[1, 1], [1, 2]]
        );
    }
}
