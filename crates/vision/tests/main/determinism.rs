//! Every parallel operation gives bit-identical results for any rayon thread count.

use vision::canny::{CannyParams, canny};
use vision::distance::distance_transform;
use vision::filter::{Pyramid, gaussian_blur};
use vision::flow::{LkParams, dense_flow, track_points};
use vision::{GrayF32, Mask};

use crate::support::texture;

/// Bits of every output of a small pipeline.
fn pipeline_bits() -> Vec<u32> {
    let prev = GrayF32::from_fn(160, 120, |x, y| texture(x as f32, y as f32));
    let next = GrayF32::from_fn(160, 120, |x, y| texture(x as f32 - 0.6, y as f32 + 0.3));
    let edges = canny(
        &prev,
        &CannyParams {
            low_threshold: 0.005,
            high_threshold: 0.01,
            ..CannyParams::default()
        },
    );
    let transform = distance_transform(edges.mask());
    let (p0, p1) = (Pyramid::new(&prev, 3), Pyramid::new(&next, 3));
    let points: Vec<[f32; 2]> = edges
        .pixels()
        .iter()
        .step_by(7)
        .map(|p| [p.x as f32, p.y as f32])
        .collect();
    let flows = track_points(&p0, &p1, &points, &LkParams::default());
    let mask = Mask::from_fn(160, 120, |x, y| (x + y) % 5 == 0);
    let dense = dense_flow(&p0, &p1, &mask, &LkParams::default());

    let mut bits: Vec<u32> = Vec::new();
    bits.extend(
        gaussian_blur(&prev, 2.0)
            .as_slice()
            .iter()
            .map(|v| v.to_bits()),
    );
    bits.extend(
        edges
            .pixels()
            .iter()
            .flat_map(|p| [p.x, p.y, p.normal_rad.to_bits(), p.magnitude.to_bits()]),
    );
    bits.extend(transform.distance().as_slice().iter().map(|v| v.to_bits()));
    bits.extend(transform.nearest_index().as_slice());
    bits.extend(
        p0.levels()
            .iter()
            .flat_map(|l| l.as_slice().iter().map(|v| v.to_bits())),
    );
    bits.extend(flows.iter().flat_map(|f| {
        [
            f.flow[0].to_bits(),
            f.flow[1].to_bits(),
            f.min_eigenvalue.to_bits(),
        ]
    }));
    bits.extend(
        dense
            .flow
            .as_slice()
            .iter()
            .flat_map(|f| [f[0].to_bits(), f[1].to_bits()]),
    );
    bits
}

#[test]
fn outputs_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        pool.install(pipeline_bits)
    };
    let single = run(1);
    assert!(single.len() > 100_000);
    assert_eq!(single, run(2));
    assert_eq!(single, run(5));
}
