//! The ground truth a simulated detector reads, and how to measure it from rendered buffers.
//!
//! The harness fills a [`DetectorTruth`] per frame from the scene's ground truth: the true raw
//! state, the true keypoints in the world, and per camera the keypoints' projections with
//! their visibility and occluded fraction, plus the pixels of distractor objects (where
//! outliers are placed). [`CameraTruth::measure`] computes the per-camera part from the
//! **perfect** (noise-free) depth render of the full scene and its label image, through
//! `render::stats::keypoint_views`.
//!
//! Occluded fractions of a keypoint ([`OcclusionProbe`]): among the pixels within `radius_px`
//! of its true projection (inside the image), the share whose rendered depth is nearer than
//! the keypoint by more than `tolerance_m` and that show a scene object (occlusion) or the body
//! itself (self-occlusion, e.g. a keypoint on the far side of its own link). A heatmap peak is
//! built from a neighbourhood, so a keypoint half covered by an occluder's edge is half
//! occluded. The two are kept apart because a detector trained on every projected keypoint,
//! visible or not (Rauch et al. sec. III-B), can infer a self-occluded keypoint from the
//! visible robot but not one hidden behind an object.

use crate::error::DetectorError;
use kinematics::{Camera, Model};
use nalgebra::Point3;
use render::{KeypointView, LINK_LABEL_BASE, OBJECT_LABEL_BASE};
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
    /// Fraction in [0, 1] hidden by scene objects (see the module docs); 1 outside the image.
    pub occluded_fraction: f64,
    /// Fraction in [0, 1] hidden by the body itself; 0 outside the image.
    pub self_occluded_fraction: f64,
}

impl KeypointTruth {
    /// The truth of a keypoint from its projection `view` (with the centre visibility of
    /// `render::keypoint_views`) and the full scene's label image, for callers without a
    /// perfect depth image: the object share is the share of the disc of `radius_px` around the
    /// projection that shows an occluder (`is_occluder(label)`); a hidden keypoint whose
    /// centre shows an occluder is fully hidden by objects, one whose centre shows the body is
    /// hidden by the body for the rest of the disc. Without depth an occluder pixel behind the
    /// keypoint also counts, so prefer [`CameraTruth::measure`] when the depth is at hand.
    pub fn from_labels(
        view: KeypointView,
        labels: &LabelImage,
        is_occluder: impl Fn(u16) -> bool,
        radius_px: usize,
    ) -> Self {
        if !view.in_image {
            return Self {
                view,
                occluded_fraction: 1.0,
                self_occluded_fraction: 0.0,
            };
        }
        let (cx, cy) = (view.pixel[0].round() as i64, view.pixel[1].round() as i64);
        let r = radius_px as i64;
        let (mut inside, mut covered) = (0u32, 0u32);
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy <= r * r
                    && let Some(&l) = labels.get(cx + dx, cy + dy)
                {
                    inside += 1;
                    covered += u32::from(is_occluder(l));
                }
            }
        }
        let share = if inside == 0 {
            1.0
        } else {
            f64::from(covered) / f64::from(inside)
        };
        let centre_occluded = labels.get(cx, cy).is_some_and(|&l| is_occluder(l));
        let (occluded_fraction, self_occluded_fraction) = match (view.visible, centre_occluded) {
            (true, _) => (share, 0.0),
            (false, true) => (1.0, 0.0),
            (false, false) => (share, 1.0 - share),
        };
        Self {
            view,
            occluded_fraction,
            self_occluded_fraction,
        }
    }
}

/// The two occluded fractions of one keypoint.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Occlusion {
    /// Hidden by scene objects.
    pub by_objects: f64,
    /// Hidden by the body itself.
    pub by_body: f64,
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
    /// The occluded fractions of a keypoint seen as `view` against the perfect depth and
    /// labels of the full scene.
    pub fn occlusion(
        &self,
        view: &KeypointView,
        scene_depth: &DepthImage,
        scene_labels: &LabelImage,
    ) -> Occlusion {
        if !view.in_image {
            return Occlusion {
                by_objects: 1.0,
                by_body: 0.0,
            };
        }
        let (cx, cy) = (view.pixel[0].round() as i64, view.pixel[1].round() as i64);
        let r = self.radius_px as i64;
        let limit_m = view.depth_m - self.tolerance_m;
        let (mut inside, mut by_objects, mut by_body) = (0u32, 0u32, 0u32);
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
                    let label = scene_labels.get(cx + dx, cy + dy).copied().unwrap_or(0);
                    if (LINK_LABEL_BASE..OBJECT_LABEL_BASE).contains(&label) {
                        by_body += 1;
                    } else {
                        by_objects += 1;
                    }
                }
            }
        }
        if inside == 0 {
            return Occlusion {
                by_objects: 1.0,
                by_body: 0.0,
            };
        }
        Occlusion {
            by_objects: f64::from(by_objects) / f64::from(inside),
            by_body: f64::from(by_body) / f64::from(inside),
        }
    }
}

impl CameraTruth {
    /// Measures the keypoints `keypoints_world` (model order) in `camera` against the
    /// perfect depth and label render of the full scene.
    pub fn measure(
        camera: &Camera,
        keypoints_world: &[Point3<f64>],
        scene_depth: &DepthImage,
        scene_labels: &LabelImage,
        probe: &OcclusionProbe,
        distractor_pixels: Vec<[u32; 2]>,
    ) -> Self {
        let keypoints =
            render::keypoint_views(camera, keypoints_world, scene_depth, probe.tolerance_m)
                .into_iter()
                .map(|view| {
                    let o = probe.occlusion(&view, scene_depth, scene_labels);
                    KeypointTruth {
                        view,
                        occluded_fraction: o.by_objects,
                        self_occluded_fraction: o.by_body,
                    }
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
    fn occluded_fractions_count_nearer_pixels_in_the_disc_by_what_they_show() {
        // left half: an object (label 1000) at 0.5 m; right half: a body link (label 3) at 2 m
        let depth = DepthImage::from_fn(40, 40, |x, _| if x < 20 { 0.5 } else { 2.0 });
        let labels = LabelImage::from_fn(40, 40, |x, _| if x < 20 { 1000 } else { 3 });
        let probe = OcclusionProbe::default();
        let behind_everything = probe.occlusion(&view_at(20.0, 20.0, 3.0), &depth, &labels);
        // the 29-pixel disc of radius 3 has 11 pixels with x < 20
        assert!((behind_everything.by_objects - 11.0 / 29.0).abs() < 1e-12);
        assert!((behind_everything.by_body - 18.0 / 29.0).abs() < 1e-12);
        let in_front = probe.occlusion(&view_at(10.0, 20.0, 0.4), &depth, &labels);
        assert_eq!(in_front, Occlusion::default());
        // at 1 m on the boundary: only the object part of the disc hides it
        let on_edge = probe.occlusion(&view_at(20.0, 20.0, 1.0), &depth, &labels);
        assert!((on_edge.by_objects - 11.0 / 29.0).abs() < 1e-12 && on_edge.by_body == 0.0);
        let outside = KeypointView {
            in_image: false,
            ..view_at(20.0, 20.0, 1.0)
        };
        assert_eq!(probe.occlusion(&outside, &depth, &labels).by_objects, 1.0);
    }

    #[test]
    fn label_based_truth_splits_object_and_self_occlusion() {
        // an occluder (label 1000) covers x < 20, the body (label 3) the rest
        let labels = LabelImage::from_fn(40, 40, |x, _| if x < 20 { 1000 } else { 3 });
        let occluder = |l: u16| l >= 1000;
        let hidden = |x: f64| KeypointView {
            visible: false,
            ..view_at(x, 20.0, 1.0)
        };
        let behind_object = KeypointTruth::from_labels(hidden(10.0), &labels, occluder, 3);
        assert_eq!(
            (
                behind_object.occluded_fraction,
                behind_object.self_occluded_fraction
            ),
            (1.0, 0.0)
        );
        let behind_body = KeypointTruth::from_labels(hidden(30.0), &labels, occluder, 3);
        assert_eq!(
            (
                behind_body.occluded_fraction,
                behind_body.self_occluded_fraction
            ),
            (0.0, 1.0)
        );
        // visible at the occluder's edge (centre on the body): 11 of the 29 disc pixels covered
        let at_edge = KeypointTruth::from_labels(view_at(20.0, 20.0, 1.0), &labels, occluder, 3);
        assert!((at_edge.occluded_fraction - 11.0 / 29.0).abs() < 1e-12);
        assert_eq!(at_edge.self_occluded_fraction, 0.0);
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
