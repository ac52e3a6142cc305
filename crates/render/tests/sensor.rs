//! The Kinect-v1 model's noise statistics, quantisation and missing returns, and colour noise.

use crate::common::{origin_camera, scene, slab};
use nalgebra::{Rotation3, Vector3};
use render::{
    ColourSensor, DepthSensor, KinectV1Params, Lighting, RenderOptions, Renderer, apply_colour,
    apply_depth,
};
use vision::Rgb8;

/// Perfect depth and normals of a wall facing the camera with its near face at `z`.
fn wall_at(
    z: f64,
    width: u32,
    height: u32,
) -> (vision::DepthImage, vision::NormalImage, kinematics::Camera) {
    let camera = origin_camera(width, height, 60.0);
    let s = scene(vec![slab([0.0, 0.0, z + 0.1], [20.0, 20.0, 0.1], 1)]);
    let mut renderer = Renderer::new(width as usize, height as usize);
    let frame = renderer.render(&camera, &s, &Lighting::default(), &RenderOptions::ALL);
    (frame.depth.clone(), frame.normals.clone(), camera)
}

fn mean_and_sigma(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

fn noisy_wall(params: KinectV1Params, z: f64, seed: u64) -> Vec<f64> {
    let (mut depth, normals, camera) = wall_at(z, 160, 120);
    let mut rng = seeded::Stream::new(seed, "wall");
    apply_depth(
        &DepthSensor::KinectV1(params),
        &mut depth,
        &normals,
        &camera,
        &mut rng,
    );
    depth
        .as_slice()
        .iter()
        .filter(|&&d| d > 0.0)
        .map(|&d| f64::from(d))
        .collect()
}

#[test]
fn axial_noise_has_the_published_mean_and_sigma_at_several_depths() {
    let params = KinectV1Params {
        disparity_step_px: 0.0,
        ..KinectV1Params::default()
    };
    for z in [0.6, 1.0, 2.0, 3.5] {
        let values = noisy_wall(params, z, 3);
        assert_eq!(
            values.len(),
            160 * 120,
            "a frontal wall in range keeps every return"
        );
        let (mean, sigma) = mean_and_sigma(&values);
        // Incidence varies over the image (up to ~37 degrees at the corners); the angle term
        // adds at most a few percent there. Compare with the model averaged over the pixels.
        let expected = params.axial_sigma_m(z, 0.0);
        let n = values.len() as f64;
        assert!(
            (mean - z).abs() < 5.0 * expected / n.sqrt(),
            "z = {z}: mean {mean}"
        );
        assert!(
            sigma > 0.97 * expected && sigma < 1.06 * expected,
            "z = {z}: sigma {sigma} vs model {expected}"
        );
    }
}

#[test]
fn quantised_depths_lie_on_the_disparity_grid_and_widen_the_spread() {
    let params = KinectV1Params::default();
    let fb = params.focal_px * params.baseline_m;
    for z in [1.0, 2.5] {
        let values = noisy_wall(params, z, 4);
        for &d in &values {
            let steps = fb / d / params.disparity_step_px;
            assert!((steps - steps.round()).abs() < 1e-3, "{d} is off the grid");
        }
        let step = z * z / fb * params.disparity_step_px;
        let sigma_z = params.axial_sigma_m(z, 0.0);
        let expected = (sigma_z * sigma_z + step * step / 12.0).sqrt();
        let (mean, sigma) = mean_and_sigma(&values);
        assert!((mean - z).abs() < 0.1 * step + 3.0 * sigma / (values.len() as f64).sqrt());
        assert!(
            (sigma / expected - 1.0).abs() < 0.1,
            "z = {z}: {sigma} vs {expected}"
        );
    }
}

#[test]
fn returns_go_missing_outside_the_range_and_at_grazing_angles() {
    assert!(noisy_wall(KinectV1Params::default(), 0.3, 1).is_empty());
    assert!(noisy_wall(KinectV1Params::default(), 4.5, 1).is_empty());
    // A wall turned about y: incidence grows with the turn.
    let returns = |turn_deg: f64| -> f64 {
        let camera = origin_camera(160, 120, 60.0);
        let rotation = Rotation3::from_axis_angle(&Vector3::y_axis(), turn_deg.to_radians());
        let mut wall = slab([0.0; 3], [20.0, 20.0, 0.05], 1);
        wall.world_from_mesh =
            kinematics::pose::pose_from_parts(Vector3::new(0.0, 0.0, 1.5), rotation);
        let mut renderer = Renderer::new(160, 120);
        let frame = renderer.render(
            &camera,
            &scene(vec![wall]),
            &Lighting::default(),
            &RenderOptions::ALL,
        );
        let rendered = frame.depth.as_slice().iter().filter(|&&d| d > 0.0).count();
        let mut depth = frame.depth.clone();
        let params = KinectV1Params {
            max_range_m: 100.0,
            ..KinectV1Params::default()
        };
        let mut rng = seeded::Stream::new(9, "grazing");
        apply_depth(
            &DepthSensor::KinectV1(params),
            &mut depth,
            &frame.normals,
            &camera,
            &mut rng,
        );
        depth.as_slice().iter().filter(|&&d| d > 0.0).count() as f64 / rendered as f64
    };
    assert!(returns(30.0) > 0.99);
    assert!(returns(87.0) < 0.05, "{}", returns(87.0));
}

#[test]
fn the_projector_shadow_falls_left_of_a_foreground_object() {
    let camera = origin_camera(160, 120, 60.0);
    let wall = slab([0.0, 0.0, 2.1], [20.0, 20.0, 0.1], 1);
    let post = slab([0.0, 0.0, 1.0], [0.05, 2.0, 0.05], 2);
    let mut renderer = Renderer::new(160, 120);
    let frame = renderer.render(
        &camera,
        &scene(vec![wall, post]),
        &Lighting::default(),
        &RenderOptions::ALL,
    );
    let params = KinectV1Params {
        discontinuity_dropout: 0.0,
        ..KinectV1Params::default()
    };
    let mut depth = frame.depth.clone();
    let mut rng = seeded::Stream::new(2, "shadow");
    apply_depth(
        &DepthSensor::KinectV1(params),
        &mut depth,
        &frame.normals,
        &camera,
        &mut rng,
    );
    let row = 60;
    let labels: Vec<u16> = (0..160).map(|x| *frame.labels.at(x, row)).collect();
    let left_edge = labels.iter().position(|&l| l == 2).expect("post in view");
    let right_edge = labels.iter().rposition(|&l| l == 2).expect("post in view");
    // Shadow width in pixels: fx b (1/z_near - 1/z_far).
    let fx = camera.intrinsics().fx;
    let width = fx * params.baseline_m * (1.0 / 0.95 - 1.0 / 2.0);
    let missing_left = (0..left_edge)
        .rev()
        .take_while(|&x| *depth.at(x, row) == 0.0)
        .count();
    assert!(
        (missing_left as f64 - width).abs() <= 2.0,
        "{missing_left} px missing left of the post, expected about {width:.1}"
    );
    let missing_right = (right_edge + 1..160)
        .take_while(|&x| *depth.at(x, row) == 0.0)
        .count();
    assert!(
        missing_right <= 1,
        "{missing_right} px missing right of the post"
    );
}

#[test]
fn perfect_sensors_change_nothing() {
    let (depth, normals, camera) = wall_at(1.0, 32, 24);
    let mut copy = depth.clone();
    let mut rng = seeded::Stream::new(1, "p");
    apply_depth(
        &DepthSensor::Perfect,
        &mut copy,
        &normals,
        &camera,
        &mut rng,
    );
    assert_eq!(copy, depth);
    let mut colour = Rgb8::new(8, 8, [10, 20, 30]);
    apply_colour(&ColourSensor::Perfect, &mut colour, &mut rng);
    assert!(colour.as_slice().iter().all(|&c| c == [10, 20, 30]));
}

#[test]
fn colour_noise_is_uncorrelated_between_neighbouring_pixels_and_rows() {
    let (w, h) = (200, 150);
    let mut colour = Rgb8::new(w, h, [128; 3]);
    let mut rng = seeded::Stream::new(6, "colour/correlation");
    apply_colour(
        &ColourSensor::Noisy {
            sigma: 3.0,
            shot: 0.0,
        },
        &mut colour,
        &mut rng,
    );
    let noise = |x: usize, y: usize, c: usize| f64::from(colour.at(x, y)[c]) - 128.0;
    // Correlation of the noise with the pixel to the right, the pixel below and the next
    // channel; with n pairs the standard error is about 1 / sqrt(n).
    let correlation = |dx: usize, dy: usize, dc: usize| {
        let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
        for y in 0..h - dy {
            for x in 0..w - dx {
                for c in 0..3 - dc {
                    let (a, b) = (noise(x, y, c), noise(x + dx, y + dy, c + dc));
                    sxy += a * b;
                    sxx += a * a;
                    syy += b * b;
                }
            }
        }
        sxy / (sxx * syy).sqrt()
    };
    for (dx, dy, dc) in [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 2, 0)] {
        let r = correlation(dx, dy, dc);
        assert!(
            r.abs() < 0.02,
            "correlation {r} at offset ({dx}, {dy}, channel {dc})"
        );
    }
}

#[test]
fn kinect_noise_depends_only_on_the_stream_and_the_images() {
    // The model keeps scratch buffers per thread: an image of another size in between must
    // not change the next result.
    let noisy = |z: f64, width: u32, seed: u64| {
        let (mut depth, normals, camera) = wall_at(z, width, width * 3 / 4);
        let mut rng = seeded::Stream::new(seed, "wall");
        let sensor = DepthSensor::KinectV1(KinectV1Params::default());
        apply_depth(&sensor, &mut depth, &normals, &camera, &mut rng);
        depth
    };
    let first = noisy(1.2, 160, 8);
    let _ = noisy(2.0, 320, 9);
    assert_eq!(noisy(1.2, 160, 8), first);
    assert_ne!(noisy(1.2, 160, 10), first);
}

#[test]
fn colour_noise_has_the_requested_sigma() {
    let mut colour = Rgb8::new(100, 100, [128; 3]);
    let mut rng = seeded::Stream::new(5, "colour");
    apply_colour(
        &ColourSensor::Noisy {
            sigma: 3.0,
            shot: 0.0,
        },
        &mut colour,
        &mut rng,
    );
    let values: Vec<f64> = colour
        .as_slice()
        .iter()
        .flatten()
        .map(|&c| f64::from(c))
        .collect();
    let (mean, sigma) = mean_and_sigma(&values);
    // Rounding to integer levels adds 1/12 to the variance.
    let expected = (9.0f64 + 1.0 / 12.0).sqrt();
    assert!((mean - 128.0).abs() < 0.1, "{mean}");
    assert!(
        (sigma / expected - 1.0).abs() < 0.03,
        "{sigma} vs {expected}"
    );
}
