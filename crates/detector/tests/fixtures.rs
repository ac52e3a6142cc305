//! Shared test fixtures: the KUKA model, views with constant images, synthetic truths.

use detector::{CameraTruth, DetectorTruth, KeypointTruth};
use kinematics::{Camera, Intrinsics, Model, Projection};
use nalgebra::{Point3, Vector3};
use render::KeypointView;
use std::sync::Arc;
use track_api::View;
use vision::{DepthImage, GrayF32, Rgb8};

pub const WIDTH: usize = 640;
pub const HEIGHT: usize = 480;

pub fn kuka() -> Arc<Model> {
    kinematics::testing::shipped_model("kuka_lwr4_sdh2.urdf")
}

pub fn camera() -> Camera {
    Camera::look_at(
        "test",
        Intrinsics::from_fov(WIDTH as u32, HEIGHT as u32, 60.0),
        Projection::Pinhole,
        Point3::new(1.5, 0.0, 0.6),
        Point3::new(0.0, 0.0, 0.5),
        Vector3::z(),
    )
    .unwrap_or_else(|e| panic!("test camera: {e}"))
}

/// A view whose observed depth is `depth` everywhere.
pub fn constant_view(depth_m: f32) -> View {
    let depth = DepthImage::new(WIDTH, HEIGHT, depth_m);
    view_with_depth(depth)
}

pub fn view_with_depth(depth: DepthImage) -> View {
    let (w, h) = depth.size();
    View {
        camera: Arc::new(camera()),
        depth: Some(Arc::new(depth)),
        colour: Some(Arc::new(Rgb8::new(w, h, [128; 3]))),
        grey: Some(Arc::new(GrayF32::new(w, h, 0.5))),
    }
}

/// A truth whose keypoints all sit in the image at pixels spread over a grid, with fractions
/// occluded by objects from `fraction(k)` and none self-occluded.
pub fn grid_truth(
    model: &Model,
    fraction: impl Fn(usize) -> f64,
    distractors: Vec<[u32; 2]>,
) -> DetectorTruth {
    grid_truth_with(model, |k| (fraction(k), 0.0), distractors)
}

/// [`grid_truth`] with (object, self) occluded fractions from `fractions(k)`.
pub fn grid_truth_with(
    model: &Model,
    fractions: impl Fn(usize) -> (f64, f64),
    distractors: Vec<[u32; 2]>,
) -> DetectorTruth {
    let n = model.keypoints().len();
    let keypoints = (0..n)
        .map(|k| KeypointTruth {
            view: KeypointView {
                pixel: [
                    100.0 + 20.0 * (k % 10) as f64 + 0.3,
                    100.0 + 30.0 * (k / 10) as f64 + 0.6,
                ],
                depth_m: 1.2,
                in_image: true,
                visible: fractions(k).0 + fractions(k).1 < 0.5,
            },
            occluded_fraction: fractions(k).0,
            self_occluded_fraction: fractions(k).1,
        })
        .collect();
    DetectorTruth {
        state: model.layout().neutral(),
        keypoints_world: vec![Point3::origin(); n],
        cameras: vec![CameraTruth {
            keypoints,
            distractor_pixels: distractors,
        }],
    }
}
