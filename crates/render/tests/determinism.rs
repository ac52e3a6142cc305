//! Rendering and sensor noise give the same bytes at any thread count.

use render::reference::ReferenceScene;
use render::{
    ColourSensor, DepthSensor, KinectV1Params, RenderOptions, Renderer, apply_colour, apply_depth,
};

/// FNV-1a over the bytes of every buffer of a frame plus the noisy depth and colour.
fn frame_hash(threads: usize) -> u64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    pool.install(|| {
        let r = ReferenceScene::kuka(&crate::common::robots()).expect("loads");
        let scene = r.scene_at(&r.state).expect("valid");
        let mut renderer = Renderer::new(640, 480);
        let frame = renderer
            .render(&r.camera, &scene, &r.lighting, &RenderOptions::ALL)
            .clone();
        let mut noisy = frame.depth.clone();
        let mut rng = seeded::Stream::new(42, "kinect");
        apply_depth(
            &DepthSensor::KinectV1(KinectV1Params::default()),
            &mut noisy,
            &frame.normals,
            &r.camera,
            &mut rng,
        );
        let mut noisy_colour = frame.colour.clone();
        apply_colour(
            &ColourSensor::Noisy {
                sigma: 2.0,
                shot: 0.05,
            },
            &mut noisy_colour,
            &mut seeded::Stream::new(42, "colour"),
        );
        let mut body = Vec::new();
        r.body_instances(&r.state, &mut body).expect("valid");
        let hypothesis = renderer.render_depth(&r.camera, &body).clone();
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut eat = |bytes: &[u8]| {
            for &b in bytes {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for d in frame
            .depth
            .as_slice()
            .iter()
            .chain(noisy.as_slice())
            .chain(hypothesis.as_slice())
        {
            eat(&d.to_le_bytes());
        }
        for c in frame
            .colour
            .as_slice()
            .iter()
            .chain(noisy_colour.as_slice())
        {
            eat(c);
        }
        for l in frame.labels.as_slice() {
            eat(&l.to_le_bytes());
        }
        for n in frame.normals.as_slice() {
            for c in n {
                eat(&c.to_le_bytes());
            }
        }
        h
    })
}

#[test]
fn buffers_are_bit_identical_at_one_two_and_three_threads() {
    let one = frame_hash(1);
    assert_eq!(one, frame_hash(2));
    assert_eq!(one, frame_hash(3));
}
