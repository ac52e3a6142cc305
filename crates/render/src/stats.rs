//! Statistics read off rendered buffers: pixel counts per label, occlusion ratios, and the
//! projection and visibility of keypoints.

use kinematics::Camera;
use nalgebra::{Point2, Point3};
use std::collections::BTreeMap;
use vision::{DepthImage, LabelImage};

/// Number of pixels of every label present in `labels` (the background included).
pub fn label_counts(labels: &LabelImage) -> BTreeMap<u16, u32> {
    let mut dense = vec![0u32; usize::from(u16::MAX) + 1];
    for &l in labels.as_slice() {
        dense[usize::from(l)] += 1;
    }
    dense
        .into_iter()
        .enumerate()
        .filter(|&(_, n)| n > 0)
        .map(|(l, n)| (l as u16, n))
        .collect()
}

/// Visible and unoccluded pixel counts of one label.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Visibility {
    /// Pixels of the label in the full scene.
    pub visible: u32,
    /// Pixels of the label when only the body is rendered (no occluders).
    pub unoccluded: u32,
}

impl Visibility {
    /// Occluded fraction `1 - visible / unoccluded` in [0, 1]; 0 when the label is not in
    /// view at all.
    pub fn occlusion_ratio(&self) -> f64 {
        if self.unoccluded == 0 {
            0.0
        } else {
            (1.0 - f64::from(self.visible) / f64::from(self.unoccluded)).clamp(0.0, 1.0)
        }
    }
}

/// Per-label visibility from a full-scene label image and a body-only label image of the
/// same camera; every label present in either appears.
pub fn visibility(scene: &LabelImage, body_only: &LabelImage) -> BTreeMap<u16, Visibility> {
    let mut out: BTreeMap<u16, Visibility> = BTreeMap::new();
    for (l, n) in label_counts(scene) {
        out.entry(l).or_default().visible = n;
    }
    for (l, n) in label_counts(body_only) {
        out.entry(l).or_default().unoccluded = n;
    }
    out
}

/// How a 3-D point appears in one camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeypointView {
    /// Projected pixel (x, y), pixel centres at integers; NaN when behind the camera.
    pub pixel: [f64; 2],
    /// z-depth of the point in the camera frame (m); negative behind the camera.
    pub depth_m: f64,
    /// In front of the camera (z-depth above [`NEAR_LIMIT_M`], for both projections) and
    /// projecting inside the image: see [`in_view`].
    pub in_image: bool,
    /// In the image and not hidden: the depth buffer at its pixel is empty or not nearer than
    /// `depth_m - tolerance_m`.
    pub visible: bool,
}

/// Smallest z-depth (m) at which a point counts as in front of a camera, pinhole or
/// orthographic (the same limit as the pinhole case of [`Camera::project`]).
pub const NEAR_LIMIT_M: f64 = 1e-3;

/// Whether a point at camera z-depth `depth_m` projecting to `pixel` is in view: in front of
/// the camera (beyond [`NEAR_LIMIT_M`]) and inside the image. An orthographic camera projects
/// points behind it too, so the depth test matters for both projections. The one rule behind
/// [`KeypointView::in_image`], which the ground-truth keypoint visibility builds on.
pub fn in_view(camera: &Camera, depth_m: f64, pixel: &Point2<f64>) -> bool {
    depth_m > NEAR_LIMIT_M && camera.in_image(pixel)
}

/// Projections and visibility of world points against a rendered depth image of `camera`.
pub fn keypoint_views(
    camera: &Camera,
    points_world: &[Point3<f64>],
    depth: &DepthImage,
    tolerance_m: f64,
) -> Vec<KeypointView> {
    points_world
        .iter()
        .map(|p| {
            let depth_m = camera.point_in_camera(p).z;
            let Some(px) = camera.project(p) else {
                return KeypointView {
                    pixel: [f64::NAN; 2],
                    depth_m,
                    in_image: false,
                    visible: false,
                };
            };
            let in_image = in_view(camera, depth_m, &px);
            let visible = in_image && {
                let (x, y) = (px.x.round() as i64, px.y.round() as i64);
                depth
                    .get(x, y)
                    .is_some_and(|&d| d <= 0.0 || f64::from(d) >= depth_m - tolerance_m)
            };
            KeypointView {
                pixel: [px.x, px.y],
                depth_m,
                in_image,
                visible,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::{Intrinsics, Projection};
    use nalgebra::Vector3;

    fn camera_at_origin_looking_down_z(projection: Projection) -> Camera {
        let intrinsics = Intrinsics {
            fx: 100.0,
            fy: 100.0,
            cx: 31.5,
            cy: 23.5,
            width: 64,
            height: 48,
        };
        Camera::look_at(
            "c",
            intrinsics,
            projection,
            Point3::origin(),
            Point3::new(0.0, 0.0, 1.0),
            -Vector3::y(),
        )
        .expect("valid camera")
    }

    #[test]
    fn points_behind_either_camera_are_not_in_view() {
        let empty = DepthImage::new(64, 48, 0.0);
        for projection in [Projection::Pinhole, Projection::Orthographic] {
            let camera = camera_at_origin_looking_down_z(projection);
            let points = [
                Point3::new(0.0, 0.0, 1.0),
                Point3::new(0.0, 0.0, -1.0),
                Point3::new(0.0, 0.0, 0.0),
            ];
            let views = keypoint_views(&camera, &points, &empty, 0.01);
            assert!(views[0].in_image && views[0].visible, "{projection:?}");
            for v in &views[1..] {
                assert!(!v.in_image && !v.visible, "{projection:?}: {v:?}");
            }
        }
    }

    #[test]
    fn counts_and_occlusion_ratios() {
        let scene = LabelImage::from_vec(4, 1, vec![0, 3, 3, 1000]).expect("size");
        let body = LabelImage::from_vec(4, 1, vec![0, 3, 3, 3]).expect("size");
        let counts = label_counts(&scene);
        assert_eq!(counts.get(&3), Some(&2));
        assert_eq!(counts.get(&1000), Some(&1));
        let vis = visibility(&scene, &body);
        assert_eq!(
            vis[&3],
            Visibility {
                visible: 2,
                unoccluded: 3
            }
        );
        assert!((vis[&3].occlusion_ratio() - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(vis[&1000].occlusion_ratio(), 0.0);
    }
}
