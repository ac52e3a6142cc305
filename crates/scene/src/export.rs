//! One frame of a scenario as binary glTF 2.0 (through the renderer's exporter), to inspect a
//! scene in any viewer: body, objects, table, floor, cameras and lights.

use crate::error::DatasetError;
use crate::rendering::SceneAssets;
use crate::scenario::Scenario;
use kinematics::Camera;
use render::mesh::Tessellation;
use std::path::Path;

/// Writes frame `frame` of `scenario` to `path` (.glb).
pub fn export_gltf(
    scenario: &Scenario,
    frame: usize,
    path: impl AsRef<Path>,
) -> Result<(), DatasetError> {
    let path = path.as_ref();
    let sequence = scenario.sequence();
    let truth = sequence
        .frames
        .get(frame)
        .ok_or(DatasetError::NoSuchFrame {
            frame,
            frames: sequence.frames.len(),
        })?;
    let assets = SceneAssets::new(scenario, &Tessellation::default());
    let geometry = assets.geometry(truth);
    let cameras: Vec<Camera> = scenario
        .cameras()
        .iter()
        .map(|c| (*c.camera).clone())
        .collect();
    render::gltf_export::write_glb(path, &geometry, &cameras, Some(assets.lighting())).map_err(
        |e| DatasetError::Gltf {
            path: path.to_path_buf(),
            message: e.to_string(),
        },
    )
}
