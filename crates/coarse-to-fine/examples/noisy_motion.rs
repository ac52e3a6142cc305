//! A sanity run under noise and motion, without the harness: the reference KUKA scene with the
//! arm moving (sinusoids of 0.25 rad on every arm joint, fingers closing), Kinect-v1 depth and
//! noisy colour from the renderer's sensor models, keypoint detections made here the way the
//! simulated detector makes them with its defaults (true projections + 1.5 px noise and score
//! 0.9 for visible keypoints; 3 px and 0.7 for hidden ones, which in this scene only the robot
//! itself hides; 2 % outliers anywhere in the image; depth read from the noisy depth image) and joint
//! distributions with sigma 0.1 rad around the truth plus a half-turn mode of 0.5 on the roll
//! joints. Prints the mean palm and forearm (`lwr_arm_4_link`) errors and the time per frame
//! of both variants. The harness's runs on the scenarios are the reference results; this is
//! for developing the tracker.
//!
//! `RAYON_NUM_THREADS=1 cargo run --release -p coarse-to-fine --example noisy_motion`
//! (`FRAMES`, default 90; `SEED`, default 1; `OUTLIERS`, default 0.02; `VARIANT`; `DEPTH_WINDOW` and `RERENDER_PX` override
//! those parameters; `VERBOSE=1` and `PALM=1` print per-frame errors)

use coarse_to_fine::CoarseToFine;
use render::reference::ReferenceScene;
use render::{ColourSensor, DepthSensor, KinectV1Params, RenderOptions, Renderer};
use seeded::Stream;
use std::f64::consts::{PI, TAU};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use track_api::{
    Detections, JointDistributions, KeypointDetection, Observation, Tracker, TrackerInit, View,
};

fn env<T: std::str::FromStr>(name: &str) -> Option<T> {
    std::env::var(name).ok().and_then(|s| s.parse().ok())
}

/// The true state at frame `f`.
fn state_at(base: &[f64], f: usize) -> Vec<f64> {
    let t = f as f64 / 30.0;
    base.iter()
        .enumerate()
        .map(|(i, q)| {
            if i < 7 {
                q + 0.25 * (TAU * t / 3.0 + i as f64).sin()
            } else {
                q + 0.3 * (t / 3.0).min(1.0)
            }
        })
        .collect()
}

/// Rows of 60 bins: a Gaussian of 0.1 rad at the truth, a half-turn mode of 0.5 for the roll
/// joints.
fn distributions(model: &kinematics::Model, q: &[f64]) -> JointDistributions {
    let roll = [
        "lwr_a1_joint",
        "lwr_a3_joint",
        "lwr_a5_joint",
        "lwr_a7_joint",
    ];
    let params: Vec<String> = model
        .layout()
        .params()
        .iter()
        .map(|p| p.name.clone())
        .collect();
    let scores = params
        .iter()
        .zip(q)
        .map(|(name, &x)| {
            let half = if roll.contains(&name.as_str()) {
                0.5
            } else {
                0.0
            };
            (0..60)
                .map(|b| {
                    let c = -PI + (b as f64 + 0.5) * TAU / 60.0;
                    let mode = |at: f64| {
                        (-0.5 * (((c - at + PI).rem_euclid(TAU) - PI) / 0.1).powi(2)).exp()
                    };
                    mode(x) + half * mode(x + PI) + 0.01
                })
                .collect()
        })
        .collect();
    JointDistributions {
        params,
        lower: -PI,
        upper: PI,
        scores,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let reference = ReferenceScene::kuka(&robots)?;
    let model = Arc::new(reference.model.clone());
    let frames: usize = env("FRAMES").unwrap_or(90);
    let seed: u64 = env("SEED").unwrap_or(1);
    let outlier_rate: f64 = env("OUTLIERS").unwrap_or(0.02);
    let (w, h) = reference.camera.size();
    let mut renderer = Renderer::new(w as usize, h as usize);
    let camera = Arc::new(reference.camera.clone());
    let depth_sensor = DepthSensor::KinectV1(KinectV1Params::default());
    let colour_sensor = ColourSensor::Noisy {
        sigma: 2.0,
        shot: 0.5,
    };
    let palm = model.link_id("sdh2_palm_link")?;
    let forearm = model.link_id("lwr_arm_4_link")?;
    let mut sequence = Vec::new();
    for f in 0..frames {
        let q = state_at(&reference.state, f);
        let geometry = reference.scene_at(&q)?;
        let frame = renderer.render(
            &reference.camera,
            &geometry,
            &reference.lighting,
            &RenderOptions::ALL,
        );
        let poses = model.forward(&q)?;
        let world: Vec<_> = model
            .keypoints()
            .iter()
            .map(|k| poses.point_in_world(k.link, &k.point_in_link))
            .collect();
        let views = render::keypoint_views(&camera, &world, &frame.depth, 0.01);
        let mut depth = frame.depth.clone();
        let mut colour = frame.colour.clone();
        render::apply_depth(
            &depth_sensor,
            &mut depth,
            &frame.normals,
            &camera,
            &mut Stream::new(seed, &format!("depth/{f}")),
        );
        render::apply_colour(
            &colour_sensor,
            &mut colour,
            &mut Stream::new(seed, &format!("colour/{f}")),
        );
        let mut rng = Stream::new(seed, &format!("keypoints/{f}"));
        let keypoints = views
            .iter()
            .enumerate()
            .filter(|(_, v)| v.in_image)
            .map(|(k, v)| {
                let (sigma, score) = if v.visible { (1.5, 0.9) } else { (3.0, 0.7) };
                let mut pixel = [
                    rng.gaussian(v.pixel[0], sigma),
                    rng.gaussian(v.pixel[1], sigma),
                ];
                // the simulated detector's default outlier rate, anywhere in the image
                if rng.bernoulli(outlier_rate) {
                    pixel = [
                        rng.uniform_in(0.0, w as f64 - 1.0),
                        rng.uniform_in(0.0, h as f64 - 1.0),
                    ];
                }
                let depth_m = depth
                    .get(pixel[0].round() as i64, pixel[1].round() as i64)
                    .copied()
                    .filter(|d| *d > 0.0)
                    .map(f64::from);
                KeypointDetection {
                    keypoint: k,
                    pixel,
                    score,
                    depth_m,
                }
            })
            .collect();
        let view = View::new(Arc::clone(&camera), Arc::new(depth), Arc::new(colour));
        let detections = Detections {
            detector: "example detections".into(),
            keypoints: vec![keypoints],
            joint_distributions: Some(distributions(&model, &q)),
        };
        let link_positions = (
            poses.world_from_link(palm).translation.vector,
            poses.world_from_link(forearm).translation.vector,
        );
        sequence.push((
            Observation {
                frame: f,
                time_s: f as f64 / 30.0,
                views: vec![view],
                detections: Some(Arc::new(detections)),
            },
            link_positions,
        ));
    }
    let only: Option<String> = env("VARIANT");
    for variant in track_api::Family::variants(&coarse_to_fine::CoarseToFineFamily) {
        if only.as_ref().is_some_and(|id| id != variant.id) {
            continue;
        }
        let mut params = variant.params.clone();
        if let Some(window) = env("DEPTH_WINDOW") {
            params.keypoint_depth_window_px = window;
        }
        if let Some(px) = env("RERENDER_PX") {
            params.rerender_px = px;
        }
        let mut tracker = CoarseToFine::new(params)?;
        tracker.init(&TrackerInit {
            model: Arc::clone(&model),
            cameras: vec![Arc::clone(&camera)],
            initial_state: None,
            frame_rate_hz: 30.0,
            seed,
        })?;
        let (mut palm_sum, mut forearm_sum, mut lost, mut renders) = (0.0, 0.0, 0, 0);
        let mut times = Vec::new();
        for (observation, (palm_true, forearm_true)) in &sequence {
            let start = Instant::now();
            let estimate = tracker.track(observation)?;
            times.push(start.elapsed().as_secs_f64() * 1e3);
            lost += usize::from(estimate.lost);
            renders += tracker.last_frame().renders;
            let q = estimate.state.unwrap_or_else(|| model.layout().neutral());
            let poses = model.forward(&q)?;
            let palm_delta = poses.world_from_link(palm).translation.vector - palm_true;
            let palm_err = palm_delta.norm();
            let in_camera = camera.camera_from_world().rotation * palm_delta;
            if std::env::var_os("PALM").is_some() {
                println!(
                    "palm error in camera frame (mm): {:.1} {:.1} {:.1}",
                    in_camera.x * 1e3,
                    in_camera.y * 1e3,
                    in_camera.z * 1e3
                );
            }
            palm_sum += palm_err;
            if std::env::var_os("VERBOSE").is_some() {
                let truth = state_at(&reference.state, observation.frame);
                let errors: Vec<f64> = q
                    .iter()
                    .zip(&truth)
                    .map(|(a, b)| ((a - b) * 100.0).round() / 100.0)
                    .collect();
                let r = tracker.last_frame();
                println!(
                    "{} frame {}: palm {:.1} mm, kp {:.1} mm, init {:?}, accepted {}, {:?}, on edges {}, joints {:?}",
                    variant.id,
                    observation.frame,
                    palm_err * 1e3,
                    r.keypoint_error_m.unwrap_or(f64::NAN) * 1e3,
                    r.init_objective_m,
                    r.keypoints_accepted,
                    r.stage,
                    r.links_on_edges,
                    errors
                );
            }
            forearm_sum +=
                (poses.world_from_link(forearm).translation.vector - forearm_true).norm();
        }
        times.sort_by(f64::total_cmp);
        let n = sequence.len() as f64;
        println!(
            "{:18}: mean palm error {:.2} cm, mean forearm error {:.2} cm, {lost} lost frames, {:.1} renders per frame, wall time median {:.2} ms, p95 {:.2} ms",
            variant.id,
            palm_sum / n * 100.0,
            forearm_sum / n * 100.0,
            renders as f64 / n,
            times[times.len() / 2],
            times[(times.len() * 95) / 100]
        );
    }
    Ok(())
}
