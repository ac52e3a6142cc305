//! Renders one path of the reference scene many times, for profiling (`perf stat`, `perf
//! record`): `render_loop full|moving|untextured|untextured_noshadow|labels_only|depth|depth_labels
//! [frames]` (`moving` turns the camera a little every frame, defeating the still-camera caches)..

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
    let start = std::time::Instant::now();
    let mut checksum = 0.0f64;
    for frame in 0..frames {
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
    }
    let ms = start.elapsed().as_secs_f64() * 1e3 / frames as f64;
    println!("{mode}: {ms:.3} ms per frame (wall clock), checksum {checksum:.3}");
    Ok(())
}
