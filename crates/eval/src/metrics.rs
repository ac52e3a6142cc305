//! The `metrics` object of a run in results.json, and the catalogue of metric names with
//! their units and directions (which way is better), shared by reports, `compare` and the
//! dashboard export.
//!
//! Every field is optional: a metric that does not apply to a run (multi-target scores of an
//! arm tracker, a palm error for a body without a palm) or cannot be computed (no frame had a
//! usable estimate, the palm was never observable) is left out of the JSON. The names are a
//! stable interface: scripts read them, so rename nothing; add new ones.

use crate::occlusion::OcclusionBin;
use crate::pck::PckPoint;
use serde::{Deserialize, Serialize};

/// Mean error of one joint over a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointError {
    /// The joint's state parameter name.
    pub joint: String,
    /// Mean wrapped angle error (degrees).
    pub err_deg_mean: f64,
}

/// The scores of one run (see RESULTS.md beside this crate for the definitions).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Metrics {
    /// Mean joint-angle error (degrees, wrapped; base excluded).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_err_deg_mean: Option<f64>,
    /// 95th percentile of the per-frame mean joint-angle error (degrees).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_err_deg_p95: Option<f64>,
    /// Mean error per joint (degrees).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub joint_err_deg: Vec<JointError>,
    /// Mean prismatic-joint error (mm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_err_mm_mean: Option<f64>,
    /// Mean base translation error (mm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_translation_err_mm_mean: Option<f64>,
    /// Mean base rotation error (degrees).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_rotation_err_deg_mean: Option<f64>,
    /// Mean 3-D keypoint error (mm, MPJPE).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub keypoint_err_mm_mean: Option<f64>,
    /// 95th percentile of the per-frame MPJPE (mm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub keypoint_err_mm_p95: Option<f64>,
    /// Mean fingertip position error (mm; keypoints named `*_tip`), for hands.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fingertip_err_mm_mean: Option<f64>,
    /// Mean palm / end-effector position error (cm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub palm_err_cm_mean: Option<f64>,
    /// 95th percentile of the palm error (cm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub palm_err_cm_p95: Option<f64>,
    /// Root mean square palm error (cm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub palm_err_cm_rmse: Option<f64>,
    /// Mean forearm position error (cm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forearm_err_cm_mean: Option<f64>,
    /// 95th percentile of the forearm error (cm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forearm_err_cm_p95: Option<f64>,
    /// Mean 2-D reprojection error of the visible keypoints (px).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reproj_err_px_mean: Option<f64>,
    /// Area under the PCK curve over 0-50 mm, in [0, 1].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pck_auc_50mm: Option<f64>,
    /// The PCK curve, every millimetre from 0 to 50 mm.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub pck_curve: Vec<PckPoint>,
    /// Share of frames whose main position error is at most 1 cm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames_under_1cm: Option<f64>,
    /// Share of frames whose main position error is at most 2 cm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames_under_2cm: Option<f64>,
    /// Share of frames whose main position error is at most 5 cm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames_under_5cm: Option<f64>,
    /// Frames with a usable estimate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames_scored: Option<u64>,
    /// Frames lost (no estimate, or main error beyond the loss threshold).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lost_frames: Option<u64>,
    /// Separate losses (runs of lost frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_losses: Option<u64>,
    /// Losses that ended before the sequence did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reacquired: Option<u64>,
    /// Mean frames until re-acquisition, over losses that ended.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reacquire_frames_mean: Option<f64>,
    /// Mean seconds until re-acquisition, over losses that ended.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reacquire_s_mean: Option<f64>,
    /// Frames the tracker itself flagged as lost.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flagged_lost_frames: Option<u64>,
    /// Mean palm error (cm) over heavily occluded frames (occluded fraction >= 0.3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub palm_err_cm_occluded_mean: Option<f64>,
    /// Mean keypoint error (mm) over heavily occluded frames (occluded fraction >= 0.3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub keypoint_err_mm_occluded_mean: Option<f64>,
    /// Main error binned by the body's occluded fraction.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub error_by_occlusion: Vec<OcclusionBin>,
    /// Object tracking error (px).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ote_px: Option<f64>,
    /// Mean spatial overlap ratio.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub msor: Option<f64>,
    /// Tracking accuracy (TP + TN) / (frames x targets).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<f64>,
    /// CPMC tracking accuracy over the two hands, (TP + TN) / (frames x hands), a true
    /// positive's estimated centre inside the hand's true box ([`crate::interactions`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracking_accuracy: Option<f64>,
    /// Interaction events in the truth ([`crate::interactions`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interactions: Option<u64>,
    /// Share of frames with a false merge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub false_merge_ratio: Option<f64>,
    /// Interaction events with a label swap ([`crate::interactions`]; label swaps elsewhere
    /// show in `id_switches`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub false_labels: Option<u64>,
    /// False merges and hand errors against the true hand distance
    /// ([`crate::interactions::distance_profile`], [G] Figs. 8-9).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub hand_distance_profile: Vec<crate::interactions::DistanceBin>,
    /// CLEAR MOT accuracy.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mota: Option<f64>,
    /// Mean centre distance of CLEAR MOT matches (px).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motp_px: Option<f64>,
    /// Identity F1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub idf1: Option<f64>,
    /// Identity precision.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub idp: Option<f64>,
    /// Identity recall.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub idr: Option<f64>,
    /// CLEAR MOT mismatches.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub id_switches: Option<u64>,
    /// CLEAR MOT misses.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub misses: Option<u64>,
    /// CLEAR MOT false positives.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub false_positives: Option<u64>,
    /// RMS over frames of the per-frame palm Cramér-Rao floor (cm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crlb_palm_cm_rms: Option<f64>,
    /// Palm RMSE / RMS floor, over the frames that have both (1: the tracker reaches the bound).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crlb_ratio: Option<f64>,
    /// Frames whose palm is observable (that have a floor).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crlb_frames: Option<u64>,
    /// Median milliseconds per frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ms_per_frame_median: Option<f64>,
    /// 95th-percentile milliseconds per frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ms_per_frame_p95: Option<f64>,
    /// Median CPU milliseconds of the tracker's own thread per frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ms_cpu_median: Option<f64>,
    /// 95th-percentile CPU milliseconds of the tracker's own thread per frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ms_cpu_p95: Option<f64>,
    /// Median CPU time per frame in units of the run's calibration workload ("x reference").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub xref_cpu_median: Option<f64>,
    /// 95th-percentile CPU time per frame in units of the calibration workload.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub xref_cpu_p95: Option<f64>,
    /// Frames per second (wall clock).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fps: Option<f64>,
    /// Mean optimiser iterations per frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterations_per_frame: Option<f64>,
}

impl Metrics {
    /// Every scalar metric present, by name, in field order.
    pub fn scalars(&self) -> Vec<(String, f64)> {
        scalars_of_json(&serde_json::to_value(self).unwrap_or_default())
    }

    /// The family's main position error and its name: palm (cm), else keypoints (mm), else
    /// the object tracking error (px).
    pub fn main_error(&self) -> Option<(&'static str, f64)> {
        [
            ("palm_err_cm_mean", self.palm_err_cm_mean),
            ("keypoint_err_mm_mean", self.keypoint_err_mm_mean),
            ("ote_px", self.ote_px),
        ]
        .into_iter()
        .find_map(|(name, v)| v.map(|v| (name, v)))
    }
}

/// The numeric top-level fields of a metrics JSON object.
pub fn scalars_of_json(value: &serde_json::Value) -> Vec<(String, f64)> {
    value
        .as_object()
        .map(|o| {
            o.iter()
                .filter_map(|(k, v)| v.as_f64().map(|x| (k.clone(), x)))
                .collect()
        })
        .unwrap_or_default()
}

/// Which way a metric improves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Errors, times, counts of failures.
    SmallerIsBetter,
    /// Accuracies, overlaps, AUCs, rates.
    BiggerIsBetter,
    /// Descriptive counts with no better side (frames scored, frames with a floor).
    Neither,
}

/// What the catalogue knows of a metric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricSpec {
    /// Name in results.json.
    pub name: &'static str,
    /// Unit (`cm`, `mm`, `deg`, `px`, `ms`, `fps`, `ratio`, `frames`, `count`).
    pub unit: &'static str,
    /// Which way is better.
    pub direction: Direction,
    /// What kind of time it measures, if any (machine-dependent; compared with the `[timing]`
    /// tolerances, and in milliseconds or normalised units as [`Timing`] says).
    pub timing: Option<Timing>,
}

/// The clock a timing metric reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Timing {
    /// Wall-clock milliseconds (or fps): what a user waits; inflated when runs share cores.
    Wall,
    /// CPU milliseconds of the tracker's own thread.
    Cpu,
    /// CPU time in units of the run's calibration workload: comparable across machines.
    Normalised,
}

const fn spec(name: &'static str, unit: &'static str, direction: Direction) -> MetricSpec {
    MetricSpec {
        name,
        unit,
        direction,
        timing: None,
    }
}

const fn timing(name: &'static str, unit: &'static str, clock: Timing) -> MetricSpec {
    let direction = match unit.as_bytes() {
        b"fps" => Direction::BiggerIsBetter,
        _ => Direction::SmallerIsBetter,
    };
    MetricSpec {
        name,
        unit,
        direction,
        timing: Some(clock),
    }
}

use Direction::{BiggerIsBetter as Bigger, Neither, SmallerIsBetter as Smaller};

/// Every scalar metric the scorer writes.
pub const CATALOGUE: &[MetricSpec] = &[
    spec("joint_err_deg_mean", "deg", Smaller),
    spec("joint_err_deg_p95", "deg", Smaller),
    spec("joint_err_mm_mean", "mm", Smaller),
    spec("base_translation_err_mm_mean", "mm", Smaller),
    spec("base_rotation_err_deg_mean", "deg", Smaller),
    spec("keypoint_err_mm_mean", "mm", Smaller),
    spec("keypoint_err_mm_p95", "mm", Smaller),
    spec("fingertip_err_mm_mean", "mm", Smaller),
    spec("palm_err_cm_mean", "cm", Smaller),
    spec("palm_err_cm_p95", "cm", Smaller),
    spec("palm_err_cm_rmse", "cm", Smaller),
    spec("forearm_err_cm_mean", "cm", Smaller),
    spec("forearm_err_cm_p95", "cm", Smaller),
    spec("reproj_err_px_mean", "px", Smaller),
    spec("pck_auc_50mm", "ratio", Bigger),
    spec("frames_under_1cm", "ratio", Bigger),
    spec("frames_under_2cm", "ratio", Bigger),
    spec("frames_under_5cm", "ratio", Bigger),
    spec("frames_scored", "frames", Neither),
    spec("lost_frames", "frames", Smaller),
    spec("track_losses", "count", Smaller),
    spec("reacquired", "count", Neither),
    spec("reacquire_frames_mean", "frames", Smaller),
    spec("reacquire_s_mean", "s", Smaller),
    spec("flagged_lost_frames", "frames", Neither),
    spec("palm_err_cm_occluded_mean", "cm", Smaller),
    spec("keypoint_err_mm_occluded_mean", "mm", Smaller),
    spec("ote_px", "px", Smaller),
    spec("msor", "ratio", Bigger),
    spec("accuracy", "ratio", Bigger),
    spec("tracking_accuracy", "ratio", Bigger),
    spec("interactions", "count", Neither),
    spec("false_merge_ratio", "ratio", Smaller),
    spec("false_labels", "count", Smaller),
    spec("mota", "ratio", Bigger),
    spec("motp_px", "px", Smaller),
    spec("idf1", "ratio", Bigger),
    spec("idp", "ratio", Bigger),
    spec("idr", "ratio", Bigger),
    spec("id_switches", "count", Smaller),
    spec("misses", "count", Smaller),
    spec("false_positives", "count", Smaller),
    spec("crlb_palm_cm_rms", "cm", Neither),
    spec("crlb_ratio", "ratio", Smaller),
    spec("crlb_frames", "frames", Neither),
    timing("ms_per_frame_median", "ms", Timing::Wall),
    timing("ms_per_frame_p95", "ms", Timing::Wall),
    timing("ms_cpu_median", "ms", Timing::Cpu),
    timing("ms_cpu_p95", "ms", Timing::Cpu),
    timing("xref_cpu_median", "x reference", Timing::Normalised),
    timing("xref_cpu_p95", "x reference", Timing::Normalised),
    timing("fps", "fps", Timing::Wall),
    spec("iterations_per_frame", "count", Neither),
];

/// The catalogue entry of `name`.
pub fn metric_spec(name: &str) -> Option<&'static MetricSpec> {
    CATALOGUE.iter().find(|s| s.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scalar_field_is_catalogued() {
        // fill every Option<f64>/Option<u64> field through JSON and check the catalogue
        let names: Vec<String> = serde_json::to_value(Metrics::default())
            .ok()
            .and_then(|v| v.as_object().map(|o| o.keys().cloned().collect()))
            .unwrap_or_default();
        assert!(names.is_empty(), "defaults are all left out: {names:?}");
        for spec in CATALOGUE {
            let json = serde_json::json!({ spec.name: 1 });
            let parsed: Metrics = serde_json::from_value(json).unwrap_or_default();
            assert_eq!(
                parsed.scalars(),
                vec![(spec.name.to_string(), 1.0)],
                "{} is not a Metrics field",
                spec.name
            );
        }
    }

    #[test]
    fn main_error_prefers_palm() {
        let m = Metrics {
            palm_err_cm_mean: Some(2.0),
            keypoint_err_mm_mean: Some(30.0),
            ..Default::default()
        };
        assert_eq!(m.main_error(), Some(("palm_err_cm_mean", 2.0)));
    }
}
