//! Renders one path of the reference scene many times, for profiling (`perf stat`, `perf
//! record`, `valgrind --tool=callgrind`): `render_loop
//! full|moving|untextured|untextured_noshadow|labels_only|depth|depth_labels|colour_noise|kinect_depth
//! [frames]` (`moving` turns the camera a little every frame, defeating the still-camera caches;
//! `colour_noise` and `kinect_depth` render once and apply that sensor model every frame).
//! `render_loop hash` prints an FNV-1a hash of every output of the full frame (all outputs,
//! still and turned camera, untextured, body only), to check that a speed-up changed no bit.

use render::reference::ReferenceScene;
use render::{Background, RenderOptions, Renderer};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "full".into());
    let frames: usize = std::env::args()
        .nth(2)
        .and_then(|n| n.parse().ok())
        .unwrap_or(200);
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let r = ReferenceScene::kuka(&robots)?;
    let mut scene = r.scene_at(&r.state)?;
    if mode == "untextured" || mode == "untextured_noshadow" {
        scene.background = Background::Colour([0.5; 3]);
        for inst in &mut scene.instances {
            inst.surface.texture = None;
        }
    }
    let mut body = Vec::new();
    r.body_instances(&r.state, &mut body)?;
    let mut renderer = Renderer::new(640, 480);
    let options = RenderOptions {
        normals: false,
        shadows: !mode.ends_with("noshadow"),
        colour: mode != "labels_only",
        ..RenderOptions::ALL
    };
    if mode == "colour_noise" || mode == "kinect_depth" {
        return sensor_loop(&mode, frames, &r, &scene, &mut renderer);
    }
    if mode == "hash" {
        return print_hashes(&r, &scene, &body, &mut renderer);
    }
    let mut timer = FrameTimer::new(frames);
    let mut checksum = 0.0f64;
    for frame in 0..frames {
        timer.start();
        let camera = if mode == "moving" {
            let angle = 1e-5 * (frame + 1) as f64;
            let rotation =
                nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), angle);
            kinematics::Camera::new(
                "moving",
                *r.camera.intrinsics(),
                r.camera.projection(),
                kinematics::pose::pose_from_parts(
                    r.camera.world_from_camera().translation.vector,
                    rotation * r.camera.world_from_camera().rotation,
                ),
            )?
        } else {
            r.camera.clone()
        };
        let depth = match mode.as_str() {
            "depth" => renderer.render_depth(&camera, &body),
            "depth_labels" => renderer.render_depth_labels(&camera, &body).0,
            _ => {
                &renderer
                    .render(&camera, &scene, &r.lighting, &options)
                    .depth
            }
        };
        checksum += f64::from(depth.as_slice()[640 * 240 + 320]);
        timer.stop();
    }
    timer.report(mode.as_str(), checksum);
    Ok(())
}

/// Applies one sensor model to the same perfect frame `frames` times.
fn sensor_loop(
    mode: &str,
    frames: usize,
    r: &ReferenceScene,
    scene: &render::SceneGeometry,
    renderer: &mut Renderer,
) -> Result<(), Box<dyn std::error::Error>> {
    let frame = renderer
        .render(&r.camera, scene, &r.lighting, &RenderOptions::ALL)
        .clone();
    let (mut depth, mut colour) = (frame.depth.clone(), frame.colour.clone());
    let kinect = render::DepthSensor::KinectV1(render::KinectV1Params::default());
    let noisy = render::ColourSensor::Noisy {
        sigma: 2.0,
        shot: 0.05,
    };
    let mut timer = FrameTimer::new(frames);
    let mut checksum = 0.0f64;
    for i in 0..frames {
        timer.start();
        let mut rng = seeded::Stream::new(i as u64, mode);
        if mode == "kinect_depth" {
            depth.copy_from(&frame.depth);
            render::apply_depth(&kinect, &mut depth, &frame.normals, &r.camera, &mut rng);
            checksum += f64::from(depth.as_slice()[640 * 240 + 320]);
        } else {
            colour.copy_from(&frame.colour);
            render::apply_colour(&noisy, &mut colour, &mut rng);
            checksum += f64::from(colour.as_slice()[640 * 240 + 320][0]);
        }
        timer.stop();
    }
    timer.report(mode, checksum);
    Ok(())
}

/// Wall-clock time of every frame. On a shared machine the mean mixes in other processes'
/// time; the minimum and the lower quartile show what a frame costs on a core of its own.
struct FrameTimer {
    started: std::time::Instant,
    frame_ms: Vec<f64>,
}

impl FrameTimer {
    fn new(frames: usize) -> Self {
        Self {
            started: std::time::Instant::now(),
            frame_ms: Vec::with_capacity(frames),
        }
    }

    fn start(&mut self) {
        self.started = std::time::Instant::now();
    }

    fn stop(&mut self) {
        self.frame_ms
            .push(self.started.elapsed().as_secs_f64() * 1e3);
    }

    fn report(mut self, mode: &str, checksum: f64) {
        self.frame_ms.sort_by(f64::total_cmp);
        let n = self.frame_ms.len().max(1);
        let at = |q: f64| self.frame_ms.get(((n - 1) as f64 * q) as usize).copied();
        let mean = self.frame_ms.iter().sum::<f64>() / n as f64;
        let (min, quartile, median) = (at(0.0), at(0.25), at(0.5));
        println!(
            "{mode}: ms per frame (wall clock): min {:.3}, lower quartile {:.3}, median {:.3}, \
             mean {mean:.3}; checksum {checksum:.3}",
            min.unwrap_or(f64::NAN),
            quartile.unwrap_or(f64::NAN),
            median.unwrap_or(f64::NAN),
        );
    }
}

/// Hashes of the outputs of several render paths (see the module docs).
fn print_hashes(
    r: &ReferenceScene,
    scene: &render::SceneGeometry,
    body: &[render::Instance],
    renderer: &mut Renderer,
) -> Result<(), Box<dyn std::error::Error>> {
    let turned = kinematics::Camera::new(
        "turned",
        *r.camera.intrinsics(),
        r.camera.projection(),
        kinematics::pose::pose_from_parts(
            r.camera.world_from_camera().translation.vector,
            nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), 0.02)
                * r.camera.world_from_camera().rotation,
        ),
    )?;
    let mut untextured = scene.clone();
    untextured.background = Background::Colour([0.5; 3]);
    for inst in &mut untextured.instances {
        inst.surface.texture = None;
    }
    let without_normals = RenderOptions {
        normals: false,
        ..RenderOptions::ALL
    };
    for (name, camera, scene, options) in [
        ("full", &r.camera, scene, RenderOptions::ALL),
        (
            "full again (caches warm)",
            &r.camera,
            scene,
            RenderOptions::ALL,
        ),
        ("without normals", &r.camera, scene, without_normals),
        ("turned camera", &turned, scene, RenderOptions::ALL),
        ("untextured", &r.camera, &untextured, RenderOptions::ALL),
    ] {
        let frame = renderer.render(camera, scene, &r.lighting, &options);
        let mut hash = Fnv::default();
        frame
            .depth
            .as_slice()
            .iter()
            .for_each(|v| hash.eat(&v.to_le_bytes()));
        frame.colour.as_slice().iter().for_each(|v| hash.eat(v));
        frame
            .labels
            .as_slice()
            .iter()
            .for_each(|v| hash.eat(&v.to_le_bytes()));
        for n in frame.normals.as_slice() {
            n.iter().for_each(|v| hash.eat(&v.to_le_bytes()));
        }
        println!("{name}: {:016x}", hash.0);
    }
    let (depth, labels) = renderer.render_depth_labels(&r.camera, body);
    let mut hash = Fnv::default();
    depth
        .as_slice()
        .iter()
        .for_each(|v| hash.eat(&v.to_le_bytes()));
    labels
        .as_slice()
        .iter()
        .for_each(|v| hash.eat(&v.to_le_bytes()));
    println!("body depth and labels: {:016x}", hash.0);
    Ok(())
}

/// FNV-1a, 64 bits.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn eat(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}
