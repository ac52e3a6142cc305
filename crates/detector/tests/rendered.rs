//! The truth measured from a real render of the reference KUKA scene, and detections on it.

use crate::fixtures::view_with_depth;
use detector::truth::distractor_pixels;
use detector::{
    CameraTruth, Detector, DetectorFrame, DetectorTruth, FrameKey, OcclusionProbe,
    SimulatedDetector, SimulatedDetectorParams,
};
use render::reference::ReferenceScene;
use render::{RenderOptions, Renderer};
use std::sync::Arc;

struct Rendered {
    reference: ReferenceScene,
    truth: DetectorTruth,
    depth: vision::DepthImage,
}

fn rendered() -> Rendered {
    let reference =
        ReferenceScene::kuka(&kinematics::testing::robots_dir()).unwrap_or_else(|e| panic!("{e}"));
    let scene = reference
        .scene_at(&reference.state)
        .unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = reference.camera.size();
    let mut renderer = Renderer::new(w as usize, h as usize);
    let options = RenderOptions {
        colour: false,
        shadows: false,
        normals: false,
        labels: true,
    };
    let frame = renderer.render(&reference.camera, &scene, &reference.lighting, &options);
    let poses = reference
        .model
        .forward(&reference.state)
        .unwrap_or_else(|e| panic!("{e}"));
    let keypoints_world: Vec<_> = reference
        .model
        .keypoints()
        .iter()
        .map(|k| poses.point_in_world(k.link, &k.point_in_link))
        .collect();
    // the box and the cylinder are distractors; the table (object 0) is not
    let distractors = distractor_pixels(&frame.labels, |l| {
        l == render::scene::object_label(1) || l == render::scene::object_label(2)
    });
    let camera = CameraTruth::measure(
        &reference.camera,
        &keypoints_world,
        &frame.depth,
        &frame.labels,
        &OcclusionProbe::default(),
        distractors,
    );
    let truth = DetectorTruth {
        state: reference.state.clone(),
        keypoints_world,
        cameras: vec![camera],
    };
    let depth = frame.depth.clone();
    Rendered {
        reference,
        truth,
        depth,
    }
}

#[test]
fn measured_occlusion_agrees_with_visibility() {
    let r = rendered();
    let camera = &r.truth.cameras[0];
    assert!(
        !camera.distractor_pixels.is_empty(),
        "the box and cylinder are in view"
    );
    let mut visible = 0;
    for k in &camera.keypoints {
        assert!(
            k.view.in_image,
            "every reference keypoint projects into the image"
        );
        let hidden = k.occluded_fraction + k.self_occluded_fraction;
        assert!((0.0..=1.0 + 1e-12).contains(&hidden));
        if k.view.visible {
            visible += 1;
            assert!(hidden < 1.0, "{k:?}");
        } else {
            // the centre pixel itself hides it: at least one of the 29 disc pixels
            assert!(hidden >= 1.0 / 29.0 - 1e-12, "{k:?}");
            // in the reference scene nothing stands between the camera and the robot
            assert!(k.self_occluded_fraction > k.occluded_fraction, "{k:?}");
        }
    }
    assert!(
        (5..22).contains(&visible),
        "{visible} of 22 keypoints visible"
    );
}

#[test]
fn noise_free_detections_sit_on_the_truth_with_observed_depth() {
    let r = rendered();
    // the observed depth: the render pushed back by 3 cm (a biased sensor)
    let observed = r.depth.map(|&d| if d > 0.0 { d + 0.03 } else { 0.0 });
    let views = vec![view_with_depth(observed.clone())];
    let mut params = SimulatedDetectorParams::default();
    params.keypoints.pixel_sigma_px = 0.0;
    params.keypoints.occluded_pixel_sigma_px = 0.0;
    params.keypoints.dropout_visible = 0.0;
    params.keypoints.dropout_occluded = 0.0;
    params.keypoints.dropout_self_occluded = 0.0;
    params.keypoints.self_occluded_pixel_sigma_px = 0.0;
    params.keypoints.outlier_rate = 0.0;
    let detector = SimulatedDetector::new(params).unwrap_or_else(|e| panic!("{e}"));
    let model = Arc::new(r.reference.model.clone());
    let frame = DetectorFrame {
        key: FrameKey {
            seed: 1,
            scenario: "reference",
            frame: 0,
        },
        model: &model,
        views: &views,
        truth: Some(&r.truth),
    };
    let d = detector.detect(&frame).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(d.keypoints[0].len(), 22);
    let mut checked = 0;
    for k in &d.keypoints[0] {
        let t = &r.truth.cameras[0].keypoints[k.keypoint];
        assert_eq!(k.pixel, t.view.pixel);
        let (x, y) = (k.pixel[0].round() as usize, k.pixel[1].round() as usize);
        let reading = *observed.at(x, y);
        assert_eq!(k.depth_m, (reading > 0.0).then_some(f64::from(reading)));
        let clear = t.view.visible && t.occluded_fraction + t.self_occluded_fraction == 0.0;
        if let (true, Some(z)) = (clear, k.depth_m) {
            // the reading is the surface at the keypoint plus the 3 cm bias, not the truth
            assert!(
                (z - t.view.depth_m - 0.03).abs() < 0.015,
                "{z} vs {}",
                t.view.depth_m
            );
            checked += 1;
        }
    }
    assert!(checked >= 3, "{checked} clear keypoints with a return");
}
