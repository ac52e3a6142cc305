//! Prints the run time of the hot image operations at 640 x 480, single-threaded and with the
//! default rayon pool. Run in release: `cargo run --release -p vision --example timing`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use vision::GrayF32;
use vision::canny::{Canny, CannyParams, EdgeMap};
use vision::distance::DistanceTransform;
use vision::filter::{GaussianBlur, Pyramid};
use vision::flow::{LkParams, track_points};

const WIDTH: usize = 640;
const HEIGHT: usize = 480;
const REPEATS: usize = 60;

/// A cluttered synthetic frame: shaded discs and bars over a textured background, plus noise.
fn synthetic_frame(shift_px: f32) -> GrayF32 {
    GrayF32::from_fn(WIDTH, HEIGHT, |x, y| {
        let (x, y) = (x as f32 - shift_px, y as f32);
        let texture = 0.3 + 0.1 * (0.07 * x).sin() * (0.05 * y).cos();
        let disc = |cx: f32, cy: f32, r: f32| ((x - cx).hypot(y - cy) < r) as u8 as f32;
        let bar = |x0: f32, x1: f32, y0: f32, y1: f32| {
            (x >= x0 && x < x1 && y >= y0 && y < y1) as u8 as f32
        };
        let hash =
            ((x as u32).wrapping_mul(73_856_093) ^ (y as u32).wrapping_mul(19_349_663)) % 1024;
        let noise = (hash as f32 / 1024.0 - 0.5) * 0.04;
        texture + 0.4 * disc(200.0, 180.0, 90.0) - 0.2 * disc(420.0, 300.0, 60.0)
            + 0.3 * bar(350.0, 600.0, 60.0, 120.0)
            + 0.25 * bar(80.0, 140.0, 250.0, 460.0)
            + noise
    })
}

/// (minimum, median) wall time of `REPEATS` runs of `f`. On a shared machine the minimum is the
/// better estimate of the undisturbed cost.
fn wall_times(mut f: impl FnMut()) -> (Duration, Duration) {
    f(); // warm up caches and buffers
    let mut times: Vec<Duration> = (0..REPEATS)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed()
        })
        .collect();
    times.sort();
    (times[0], times[REPEATS / 2])
}

fn report(name: &str, f: impl FnMut()) {
    let (min, median) = wall_times(f);
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!("{name:<44} {:>8.3} {:>8.3}", ms(min), ms(median));
}

fn run_all() {
    let frame = synthetic_frame(0.0);
    let next = synthetic_frame(1.3);
    let mut canny = Canny::new(CannyParams::default());
    let mut edges = EdgeMap::new();
    canny.detect_into(&frame, &mut edges);
    let mut blurred = GrayF32::new(0, 0, 0.0);
    let blur = GaussianBlur::new(CannyParams::default().sigma_px);
    let mut transform = DistanceTransform::new();
    let points: Vec<[f32; 2]> = edges
        .pixels()
        .iter()
        .step_by(20)
        .take(500)
        .map(|p| [p.x as f32, p.y as f32])
        .collect();
    let (prev_pyramid, next_pyramid) = (Pyramid::new(&frame, 3), Pyramid::new(&next, 3));

    report("gaussian blur (sigma 1.4)", || {
        blur.apply(black_box(&frame), &mut blurred)
    });
    report(
        &format!("canny (sigma 1.4, {} edge px)", edges.len()),
        || canny.detect_into(black_box(&frame), &mut edges),
    );
    report("distance transform of the canny edges", || {
        transform.compute_into(black_box(edges.mask()))
    });
    report(
        &format!("lucas-kanade, {} points, 15x15, 3 levels", points.len()),
        || {
            black_box(track_points(
                &prev_pyramid,
                &next_pyramid,
                &points,
                &LkParams::default(),
            ));
        },
    );
}

fn main() {
    for threads in [1, rayon::current_num_threads()] {
        println!("--- {WIDTH}x{HEIGHT}, {threads} thread(s), {REPEATS} runs ---");
        println!("{:<44} {:>8} {:>8}", "operation", "min ms", "med ms");
        match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
            Ok(pool) => pool.install(run_all),
            Err(error) => eprintln!("cannot build a {threads}-thread pool: {error}"),
        }
    }
}
