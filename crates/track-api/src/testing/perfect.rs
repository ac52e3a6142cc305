//! Noise-free detections of a known state, for tests, examples and benches.

use crate::observation::{JointDistributions, KeypointDetection, View};
use std::f64::consts::{PI, TAU};

/// Detections at the true projections: every keypoint of `model` at raw state `state` that
/// projects into `view`, at its true pixel, scored 0.95 where the depth image shows it and
/// `hidden_score` where something is in front (1 cm tolerance), with the observed depth
/// reading at the pixel ([`vision::image::depth_reading`]).
pub fn perfect_keypoints(
    model: &kinematics::Model,
    state: &[f64],
    view: &View,
    hidden_score: f64,
) -> Result<Vec<KeypointDetection>, String> {
    let depth = view.depth().map_err(|e| e.to_string())?;
    let poses = model.forward(state).map_err(|e| e.to_string())?;
    let world: Vec<_> = model
        .keypoints()
        .iter()
        .map(|k| poses.point_in_world(k.link, &k.point_in_link))
        .collect();
    Ok(render::keypoint_views(&view.camera, &world, depth, 0.01)
        .into_iter()
        .enumerate()
        .filter(|(_, v)| v.in_image)
        .map(|(k, v)| KeypointDetection {
            keypoint: k,
            pixel: v.pixel,
            score: if v.visible { 0.95 } else { hidden_score },
            depth_m: vision::image::depth_reading(depth, v.pixel),
        })
        .collect())
}

/// Joint distributions over 60 bins on [-pi, pi) with score 1 in the bin holding each of
/// `centres` (one per state parameter of `model`, layout order) and `floor` elsewhere: a
/// sampler draws within 6 degrees of the centres.
pub fn single_bin_distributions(
    model: &kinematics::Model,
    centres: &[f64],
    floor: f64,
) -> JointDistributions {
    const BINS: usize = 60;
    let scores = centres
        .iter()
        .map(|&x| {
            let b = ((x + PI).rem_euclid(TAU) / TAU * BINS as f64) as usize;
            (0..BINS)
                .map(|i| if i == b.min(BINS - 1) { 1.0 } else { floor })
                .collect()
        })
        .collect();
    JointDistributions {
        params: model
            .layout()
            .params()
            .iter()
            .map(|p| p.name.clone())
            .collect(),
        lower: -PI,
        upper: PI,
        scores,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_bin_rows_peak_at_their_centre() {
        let model =
            kinematics::load_model(kinematics::testing::robots_dir().join("kuka_lwr4.dh.toml"))
                .unwrap_or_else(|e| panic!("{e}"));
        let centres = [0.0, -3.0, 3.1, 1.0, -1.0, 0.5, 2.0];
        let d = single_bin_distributions(&model, &centres, 0.01);
        assert_eq!(d.params.len(), 7);
        let width = TAU / 60.0;
        for (row, &x) in d.scores.iter().zip(&centres) {
            assert_eq!(row.len(), 60);
            let peak = row.iter().position(|&s| s == 1.0).unwrap_or(usize::MAX);
            let lower = d.lower + peak as f64 * width;
            assert!((lower..lower + width).contains(&x), "{x} not in bin {peak}");
            assert_eq!(row.iter().filter(|&&s| s == 0.01).count(), 59);
        }
    }
}
