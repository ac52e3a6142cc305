//! Overlay images for the report: one per scenario, on the first camera's observed colour
//! image of the middle frame (the scenario's first seed): the true model as a green wireframe
//! with its keypoints as green circles, and every tracker's estimated keypoints as crosses in
//! its own colour (reference baselines in greys). The caption says which colour is which.

use crate::error::HarnessError;
use crate::sequence::{OverlayFrame, SequenceHeader};
use eval::SequenceTruth;
use kinematics::{Camera, Model};
use render::overlay::{Marker, Overlay};
use render::{BodyMeshes, Tessellation};
use std::collections::BTreeMap;
use std::sync::Arc;
use vision::Rgb8;

/// Colours of published trackers (Okabe-Ito, as the report's plots) and of references.
const TRACKER_COLOURS: [([u8; 3], &str); 6] = [
    ([0, 114, 178], "blue"),
    ([213, 94, 0], "vermilion"),
    ([204, 121, 167], "pink"),
    ([230, 159, 0], "orange"),
    ([86, 180, 233], "sky blue"),
    ([240, 228, 66], "yellow"),
];
const REFERENCE_COLOURS: [([u8; 3], &str); 2] =
    [([255, 255, 255], "white"), ([130, 130, 130], "grey")];
const TRUTH_COLOUR: [u8; 3] = [0, 200, 80];

/// What an overlay is drawn on.
#[derive(Clone, Debug)]
pub struct OverlayBase {
    frame: usize,
    colour: Arc<Rgb8>,
    camera: Arc<Camera>,
    model: Arc<Model>,
    truth_state: Vec<f64>,
}

impl OverlayBase {
    /// The overlay frame `o` of a sequence, if the sequence has a camera.
    pub fn of(o: &OverlayFrame, header: &SequenceHeader, truth: &SequenceTruth) -> Option<Self> {
        Some(Self {
            frame: o.frame,
            colour: o.colour.clone(),
            camera: header.cameras.first()?.clone(),
            model: header.model.clone(),
            truth_state: truth.frames.get(o.frame)?.state.clone(),
        })
    }
}

/// One tracker's estimate at the overlay frame.
#[derive(Clone, Debug, PartialEq)]
pub struct OverlayEstimate {
    /// Scenario.
    pub scenario: String,
    /// Tracker name with protocol tags.
    pub tracker: String,
    /// Whether it is a reference baseline.
    pub reference: bool,
    /// The estimated raw state.
    pub state: Vec<f64>,
}

/// Projected keypoints of `state` (NaN where behind the camera).
fn keypoint_pixels(model: &Model, camera: &Camera, state: &[f64]) -> Vec<[f64; 2]> {
    let Ok(poses) = model.forward(state) else {
        return Vec::new();
    };
    model
        .keypoints()
        .iter()
        .map(|k| {
            camera
                .project(&poses.point_in_world(k.link, &k.point_in_link))
                .map_or([f64::NAN; 2], |p| [p.x, p.y])
        })
        .collect()
}

/// Draws one overlay per scenario that has a base; `estimates` in a stable order.
pub fn draw_overlays(
    bases: &BTreeMap<String, OverlayBase>,
    estimates: &[OverlayEstimate],
) -> Result<Vec<eval::Overlay>, HarnessError> {
    let coarse = Tessellation {
        segments: 10,
        rings: 4,
    };
    bases
        .iter()
        .map(|(scenario, base)| {
            let failure = |message: String| HarnessError::Overlay {
                scenario: scenario.clone(),
                message,
            };
            let mut overlay = Overlay::new(&base.colour).map_err(|e| failure(e.to_string()))?;
            let meshes = BodyMeshes::new(&base.model, &coarse);
            let poses = base
                .model
                .forward(&base.truth_state)
                .map_err(|e| failure(e.to_string()))?;
            let mut instances = Vec::new();
            meshes.instances(&base.model, &poses, &mut instances);
            overlay.draw_wireframe(&base.camera, &instances, TRUTH_COLOUR, 1.0);
            let truth_px = keypoint_pixels(&base.model, &base.camera, &base.truth_state);
            overlay.draw_keypoints(&truth_px, TRUTH_COLOUR, Marker::Circle, 7.0);
            let mut legend = vec!["green wireframe and circles: ground truth".to_string()];
            let (mut published, mut references) = (0usize, 0usize);
            for e in estimates.iter().filter(|e| &e.scenario == scenario) {
                let (colour, name) = if e.reference {
                    references += 1;
                    REFERENCE_COLOURS[(references - 1) % REFERENCE_COLOURS.len()]
                } else {
                    published += 1;
                    TRACKER_COLOURS[(published - 1) % TRACKER_COLOURS.len()]
                };
                let px = keypoint_pixels(&base.model, &base.camera, &e.state);
                overlay.draw_keypoints(&px, colour, Marker::Cross, 8.0);
                legend.push(format!("{name} crosses: {}", e.tracker));
            }
            Ok(eval::Overlay {
                scenario: scenario.clone(),
                tracker: "all".to_string(),
                caption: format!(
                    "frame {}, camera {}: {}",
                    base.frame,
                    base.camera.name(),
                    legend.join("; ")
                ),
                png: encode_png(&overlay.to_rgb8()).map_err(failure)?,
            })
        })
        .collect()
}

/// PNG bytes of an sRGB image.
pub fn encode_png(image: &Rgb8) -> Result<Vec<u8>, String> {
    let (w, h) = image.size();
    let (w32, h32) = (
        u32::try_from(w).map_err(|e| e.to_string())?,
        u32::try_from(h).map_err(|e| e.to_string())?,
    );
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, w32, h32);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    let flat: Vec<u8> = image.as_slice().iter().flatten().copied().collect();
    writer.write_image_data(&flat).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_bytes_have_the_signature_and_decode() {
        let img = Rgb8::from_fn(5, 3, |x, y| [x as u8 * 40, y as u8 * 80, 7]);
        let bytes = encode_png(&img).unwrap_or_default();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let reader = decoder.read_info();
        assert!(reader.is_ok_and(|r| r.info().width == 5 && r.info().height == 3));
    }
}
