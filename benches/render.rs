//! Renderer throughput on the reference KUKA LWR4 + SDH2 scene (render::reference): 640 x 480,
//! the arm about 1 m from the camera on a textured table with a box and a cylinder.
//!
//! * `render/full_frame`: depth + colour with shadows + segmentation (normals off), the
//!   dataset-generation path; target >= 100 frames/s on one core.
//! * `render/full_frame_untextured`: the same with plain table and background colours.
//! * `render/full_frame_moving_camera`: the full frame with the camera turned by a different
//!   tiny angle every iteration, so that nothing cached for a still camera (background at
//!   infinity, textured albedo of static objects) can be reused.
//! * `render/hypothesis_depth`: depth of the body alone, the path model-based trackers use to
//!   render hypotheses; target >= 500 frames/s on one core.
//! * `render/hypothesis_depth_labels`: the same plus link labels.
//! * `sensor/colour_noise`: `render::apply_colour` (read plus shot noise) on the reference
//!   frame's colour image; target <= 3 ms on one core.
//! * `sensor/kinect_depth`: `render::apply_depth` with the default Kinect-v1 model on the
//!   reference frame's depth and normals; target <= 4 ms on one core.
//!
//! Single-core figures: `RAYON_NUM_THREADS=1 cargo bench -p artrack-benches --bench render`.
//! Measured on the 2-core 2.6 GHz Xeon this project is developed on, quiet: full frame
//! 9.12 ms (110 frames/s), untextured 8.98 ms, moving camera 27.2 ms (half of it procedural
//! texture sampling, which the still-camera cache otherwise saves), hypothesis depth 0.626 ms
//! (1600 frames/s), with labels 0.82 ms; colour noise 3.07 ms and Kinect depth 4.91 ms, both a
//! little over their targets.

use criterion::{Criterion, criterion_group, criterion_main};
use render::reference::ReferenceScene;
use render::{
    Background, ColourSensor, DepthSensor, KinectV1Params, RenderOptions, Renderer, apply_colour,
    apply_depth,
};
use std::hint::black_box;
use std::path::PathBuf;

fn reference() -> ReferenceScene {
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots");
    match ReferenceScene::kuka(&robots) {
        Ok(r) => r,
        Err(e) => panic!("the reference scene must load: {e}"),
    }
}

fn bench_render(c: &mut Criterion) {
    let reference = reference();
    let scene = match reference.scene_at(&reference.state) {
        Ok(s) => s,
        Err(e) => panic!("the reference state must be valid: {e}"),
    };
    let mut untextured = scene.clone();
    untextured.background = Background::Colour([0.5; 3]);
    for inst in &mut untextured.instances {
        inst.surface.texture = None;
    }
    let mut body = Vec::new();
    if let Err(e) = reference.body_instances(&reference.state, &mut body) {
        panic!("the reference state must be valid: {e}");
    }
    let (w, h) = reference.camera.size();
    let mut renderer = Renderer::new(w as usize, h as usize);
    let options = RenderOptions {
        normals: false,
        ..RenderOptions::ALL
    };
    let mut group = c.benchmark_group("render");
    group.bench_function("full_frame", |b| {
        b.iter(|| {
            let frame = renderer.render(&reference.camera, &scene, &reference.lighting, &options);
            black_box(frame.depth.as_slice()[0]);
        })
    });
    group.bench_function("full_frame_untextured", |b| {
        b.iter(|| {
            let frame = renderer.render(
                &reference.camera,
                &untextured,
                &reference.lighting,
                &options,
            );
            black_box(frame.depth.as_slice()[0]);
        })
    });
    let mut turn = 0u32;
    group.bench_function("full_frame_moving_camera", |b| {
        b.iter(|| {
            turn = turn.wrapping_add(1);
            let angle = 1e-5 * f64::from(turn % 1000 + 1);
            let rotation =
                nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), angle);
            let pose = kinematics::pose::pose_from_parts(
                reference.camera.world_from_camera().translation.vector,
                rotation * reference.camera.world_from_camera().rotation,
            );
            let camera = match kinematics::Camera::new(
                "moving",
                *reference.camera.intrinsics(),
                reference.camera.projection(),
                pose,
            ) {
                Ok(c) => c,
                Err(e) => panic!("a turned camera stays valid: {e}"),
            };
            let frame = renderer.render(&camera, &scene, &reference.lighting, &options);
            black_box(frame.depth.as_slice()[0]);
        })
    });
    group.bench_function("hypothesis_depth", |b| {
        b.iter(|| black_box(renderer.render_depth(&reference.camera, &body).as_slice()[0]))
    });
    group.bench_function("hypothesis_depth_labels", |b| {
        b.iter(|| {
            let (depth, labels) = renderer.render_depth_labels(&reference.camera, &body);
            black_box((depth.as_slice()[0], labels.as_slice()[0]))
        })
    });
    group.finish();
}

fn bench_sensors(c: &mut Criterion) {
    let reference = reference();
    let scene = match reference.scene_at(&reference.state) {
        Ok(s) => s,
        Err(e) => panic!("the reference state must be valid: {e}"),
    };
    let (w, h) = reference.camera.size();
    let mut renderer = Renderer::new(w as usize, h as usize);
    let frame = renderer
        .render(
            &reference.camera,
            &scene,
            &reference.lighting,
            &RenderOptions::ALL,
        )
        .clone();
    let mut group = c.benchmark_group("sensor");
    let colour_sensor = ColourSensor::Noisy {
        sigma: 2.0,
        shot: 0.05,
    };
    let mut colour = frame.colour.clone();
    group.bench_function("colour_noise", |b| {
        b.iter(|| {
            colour
                .as_mut_slice()
                .copy_from_slice(frame.colour.as_slice());
            let mut rng = seeded::Stream::new(1, "bench/colour");
            apply_colour(&colour_sensor, &mut colour, &mut rng);
            black_box(colour.as_slice()[0])
        })
    });
    let depth_sensor = DepthSensor::KinectV1(KinectV1Params::default());
    let mut depth = frame.depth.clone();
    group.bench_function("kinect_depth", |b| {
        b.iter(|| {
            depth.as_mut_slice().copy_from_slice(frame.depth.as_slice());
            let mut rng = seeded::Stream::new(1, "bench/depth");
            apply_depth(
                &depth_sensor,
                &mut depth,
                &frame.normals,
                &reference.camera,
                &mut rng,
            );
            black_box(depth.as_slice()[0])
        })
    });
    group.finish();
}

criterion_group!(benches, bench_render, bench_sensors);
criterion_main!(benches);
