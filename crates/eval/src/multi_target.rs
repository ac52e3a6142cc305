//! Multi-target scores (face and hands, the CPMC papers' particle-filter family).
//!
//! A tracker's estimate of a target carries a label; the label is its identity. Scores:
//! - **OTE** (object tracking error, eq. 11 of the realtime-gestures paper): mean pixel
//!   distance between the true and estimated box centres of the same label, over the
//!   (frame, target) pairs where the target is present and the tracker reports it.
//! - **MSOR** (mean spatial overlap ratio, eq. 12): mean intersection over union of the true
//!   and estimated boxes over the same pairs.
//! - **accuracy** (eq. 13): (true positives + true negatives) / (frames x targets); a true
//!   positive is a present target whose same-label estimate passes the match criterion, a true
//!   negative an absent target for which the tracker reports nothing.
//! - **false-merge ratio**: share of frames where the estimated box of one target covers at
//!   least 80% (a parameter) of another present target's true box.
//! - **false labels**: how often the tracker's labels were swapped: each time an estimate
//!   that sat on its own target (or had not yet been placed) comes to sit on another target
//!   (frame-wise optimal matching by the criterion, ignoring labels); two labels swapped in the
//!   same frame count once.
//! - **CLEAR MOT** (Bernardin and Stiefelhagen 2008): per frame, correspondences of the
//!   previous frame are kept while still valid, the rest are matched by the Hungarian
//!   algorithm among valid pairs; a mismatch (identity switch) is counted when a target is
//!   matched to another hypothesis than the last one it was matched to;
//!   MOTA = 1 - (misses + false positives + mismatches) / true objects. MOTP is reported as
//!   the mean centre distance (px) of the matched pairs.
//! - **identity measures** (Ristani et al. 2016): a single one-to-one matching between true
//!   and estimated trajectories maximises the identity true positives (frames where both are
//!   present and pass the criterion); IDF1 = 2 IDTP / (true detections + estimated
//!   detections), IDP = IDTP / estimated detections, IDR = IDTP / true detections.
//!
//! The match criterion (intersection over union at least a threshold, or centre distance at
//! most a threshold) is a parameter shared by accuracy, CLEAR MOT and the identity measures.

use crate::assignment::min_cost_matching;
use crate::stats::mean;
use crate::truth::TargetTruth;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeSet, HashMap};
use track_api::TargetEstimate;

/// When an estimated box counts as finding a true one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum MatchCriterion {
    /// Intersection over union at least `min_iou` (distance 1 - IoU).
    Iou {
        /// Smallest overlap that matches, in (0, 1].
        min_iou: f64,
    },
    /// Centre distance at most `max_px` (distance in pixels).
    CentreDistancePx {
        /// Largest centre distance that matches (pixels).
        max_px: f64,
    },
}

impl MatchCriterion {
    /// The matching distance of a pair, `None` when the pair does not match.
    pub fn distance(&self, truth: &TargetTruth, estimate: &TargetEstimate) -> Option<f64> {
        match *self {
            MatchCriterion::Iou { min_iou } => {
                let iou = iou(&truth.bbox_px, &estimate.bbox_px);
                (iou >= min_iou).then_some(1.0 - iou)
            }
            MatchCriterion::CentreDistancePx { max_px } => {
                let d = centre_distance(truth, estimate);
                (d <= max_px).then_some(d)
            }
        }
    }
}

/// Parameters of the multi-target scores.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MultiTargetConfig {
    /// Match criterion of accuracy, CLEAR MOT and the identity measures.
    pub criterion: MatchCriterion,
    /// Share of a true box that another target's estimated box must cover for a false merge.
    pub merge_coverage: f64,
    /// Targets nearer than this (px) interact ([`crate::interactions`]).
    #[serde(default = "default_interaction_px")]
    pub interaction_px: f64,
}

fn default_interaction_px() -> f64 {
    50.0
}

impl Default for MultiTargetConfig {
    fn default() -> Self {
        Self {
            criterion: MatchCriterion::Iou { min_iou: 0.5 },
            merge_coverage: 0.8,
            interaction_px: default_interaction_px(),
        }
    }
}

/// Area of a (u_min, v_min, u_max, v_max) box (0 if degenerate).
pub fn box_area(b: &[f64; 4]) -> f64 {
    (b[2] - b[0]).max(0.0) * (b[3] - b[1]).max(0.0)
}

/// Area of the intersection of two boxes.
pub fn intersection_area(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    box_area(&[
        a[0].max(b[0]),
        a[1].max(b[1]),
        a[2].min(b[2]),
        a[3].min(b[3]),
    ])
}

/// Intersection over union of two boxes (0 when both are empty).
pub fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let inter = intersection_area(a, b);
    let union = box_area(a) + box_area(b) - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

fn centre_distance(truth: &TargetTruth, estimate: &TargetEstimate) -> f64 {
    let d0 = truth.centre_px[0] - estimate.centre_px[0];
    let d1 = truth.centre_px[1] - estimate.centre_px[1];
    (d0 * d0 + d1 * d1).sqrt()
}

/// Per-frame multi-target values (for the per-frame CSV).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MultiTargetFrame {
    /// Mean centre distance over the targets present and reported (px).
    pub ote_px: Option<f64>,
    /// Mean IoU over the targets present and reported.
    pub overlap: Option<f64>,
    /// Whether some present target was not found (no same-label estimate passing the
    /// criterion).
    pub target_missed: bool,
}

/// The multi-target scores of one run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MultiTargetSummary {
    /// Object tracking error (px).
    pub ote_px: Option<f64>,
    /// Mean spatial overlap ratio.
    pub msor: Option<f64>,
    /// (TP + TN) / (frames x targets).
    pub accuracy: Option<f64>,
    /// Share of frames with a false merge.
    pub false_merge_ratio: Option<f64>,
    /// Label swaps.
    pub false_labels: usize,
    /// CLEAR MOT accuracy.
    pub mota: Option<f64>,
    /// Mean centre distance of the CLEAR MOT matches (px).
    pub motp_px: Option<f64>,
    /// CLEAR MOT mismatches.
    pub id_switches: usize,
    /// CLEAR MOT misses.
    pub misses: usize,
    /// CLEAR MOT false positives.
    pub false_positives: usize,
    /// Identity F1.
    pub idf1: Option<f64>,
    /// Identity precision.
    pub idp: Option<f64>,
    /// Identity recall.
    pub idr: Option<f64>,
    /// Per-frame values.
    pub frames: Vec<MultiTargetFrame>,
}

/// The present true targets of a frame.
fn present(truth: &[TargetTruth]) -> Vec<&TargetTruth> {
    truth.iter().filter(|t| t.present).collect()
}

/// The first estimate carrying `label`.
fn by_label<'e>(estimates: &'e [TargetEstimate], label: &str) -> Option<&'e TargetEstimate> {
    estimates.iter().find(|e| e.label == label)
}

/// Scores a run; `None` when the truth has no targets at all. `truth[f]` and `estimates[f]`
/// are frame `f`'s targets.
pub fn score_multi_target(
    truth: &[Vec<TargetTruth>],
    estimates: &[Vec<TargetEstimate>],
    config: &MultiTargetConfig,
) -> Option<MultiTargetSummary> {
    let labels: BTreeSet<&str> = truth.iter().flatten().map(|t| t.label.as_str()).collect();
    if labels.is_empty() || truth.len() != estimates.len() {
        return None;
    }
    let mut out = MultiTargetSummary::default();
    let (mut distances, mut overlaps) = (Vec::new(), Vec::new());
    let mut correct = 0usize;
    let mut merge_frames = 0usize;
    for (gt, est) in truth.iter().zip(estimates) {
        let mut frame = MultiTargetFrame::default();
        let (mut frame_d, mut frame_o) = (Vec::new(), Vec::new());
        for label in &labels {
            let t = gt.iter().find(|t| t.label == *label && t.present);
            let e = by_label(est, label);
            match (t, e) {
                (Some(t), Some(e)) => {
                    frame_d.push(centre_distance(t, e));
                    frame_o.push(iou(&t.bbox_px, &e.bbox_px));
                    let found = config.criterion.distance(t, e).is_some();
                    correct += usize::from(found);
                    frame.target_missed |= !found;
                }
                (Some(_), None) => frame.target_missed = true,
                (None, None) => correct += 1,
                (None, Some(_)) => {}
            }
        }
        merge_frames += usize::from(has_false_merge(gt, est, config.merge_coverage));
        frame.ote_px = mean(&frame_d);
        frame.overlap = mean(&frame_o);
        distances.extend(frame_d);
        overlaps.extend(frame_o);
        out.frames.push(frame);
    }
    let frames = truth.len();
    out.ote_px = mean(&distances);
    out.msor = mean(&overlaps);
    out.accuracy = (frames > 0).then(|| correct as f64 / (frames * labels.len()) as f64);
    out.false_merge_ratio = (frames > 0).then(|| merge_frames as f64 / frames as f64);
    out.false_labels = count_false_labels(truth, estimates, &config.criterion);
    clear_mot(truth, estimates, &config.criterion, &mut out);
    identity_measures(truth, estimates, &config.criterion, &mut out);
    Some(out)
}

/// Whether an estimated box covers at least `coverage` of another present target's true box.
pub(crate) fn has_false_merge(gt: &[TargetTruth], est: &[TargetEstimate], coverage: f64) -> bool {
    let shown = present(gt);
    shown.iter().any(|own| {
        by_label(est, &own.label).is_some_and(|e| {
            shown.iter().any(|other| {
                other.label != own.label
                    && box_area(&other.bbox_px) > 0.0
                    && intersection_area(&e.bbox_px, &other.bbox_px) / box_area(&other.bbox_px)
                        >= coverage
            })
        })
    })
}

/// Optimal frame-wise matching of present true targets (rows) and estimates (columns) by the
/// criterion, ignoring labels.
fn frame_matching(
    gt: &[&TargetTruth],
    est: &[TargetEstimate],
    criterion: &MatchCriterion,
) -> Vec<(usize, usize)> {
    let cost: Vec<Vec<Option<f64>>> = gt
        .iter()
        .map(|t| est.iter().map(|e| criterion.distance(t, e)).collect())
        .collect();
    min_cost_matching(&cost)
}

/// Label swaps: an estimate that sat on its own target (or on none yet) comes to sit on
/// another target; a pair of labels exchanged in the same frame counts once.
fn count_false_labels(
    truth: &[Vec<TargetTruth>],
    estimates: &[Vec<TargetEstimate>],
    criterion: &MatchCriterion,
) -> usize {
    let mut sits_on_own: HashMap<&str, bool> = HashMap::new();
    let mut events = 0;
    for (gt, est) in truth.iter().zip(estimates) {
        let shown = present(gt);
        let mut newly_wrong: Vec<(&str, &str)> = Vec::new();
        for (row, col) in frame_matching(&shown, est, criterion) {
            let (truth_label, est_label) = (shown[row].label.as_str(), est[col].label.as_str());
            let own = truth_label == est_label;
            let was_own = sits_on_own.insert(est_label, own).unwrap_or(true);
            if was_own && !own {
                newly_wrong.push((est_label, truth_label));
            }
        }
        events += newly_wrong
            .iter()
            .filter(|&&(a, b)| !(a > b && newly_wrong.contains(&(b, a))))
            .count();
    }
    events
}

/// CLEAR MOT (Bernardin and Stiefelhagen 2008, section 2.1.3).
fn clear_mot(
    truth: &[Vec<TargetTruth>],
    estimates: &[Vec<TargetEstimate>],
    criterion: &MatchCriterion,
    out: &mut MultiTargetSummary,
) {
    // correspondences valid in the previous frame, and the last hypothesis of each target
    let mut previous: HashMap<String, String> = HashMap::new();
    let mut last_known: HashMap<String, String> = HashMap::new();
    let (mut objects, mut misses, mut false_positives, mut switches) = (0, 0, 0, 0);
    let mut match_distances_px = Vec::new();
    for (gt, est) in truth.iter().zip(estimates) {
        let shown = present(gt);
        let mut gt_used = vec![false; shown.len()];
        let mut est_used = vec![false; est.len()];
        let mut matches: Vec<(usize, usize)> = Vec::new();
        // 1. keep last frame's correspondences that are still valid
        for (g, t) in shown.iter().enumerate() {
            let Some(h) = previous.get(&t.label) else {
                continue;
            };
            let kept = est.iter().enumerate().find(|(k, e)| {
                !est_used[*k] && e.label == *h && criterion.distance(t, e).is_some()
            });
            if let Some((k, _)) = kept {
                gt_used[g] = true;
                est_used[k] = true;
                matches.push((g, k));
            }
        }
        // 2. match the rest optimally among valid pairs
        let free_gt: Vec<usize> = (0..shown.len()).filter(|g| !gt_used[*g]).collect();
        let free_est: Vec<usize> = (0..est.len()).filter(|k| !est_used[*k]).collect();
        let cost: Vec<Vec<Option<f64>>> = free_gt
            .iter()
            .map(|&g| {
                free_est
                    .iter()
                    .map(|&k| criterion.distance(shown[g], &est[k]))
                    .collect()
            })
            .collect();
        for (r, c) in min_cost_matching(&cost) {
            let (g, k) = (free_gt[r], free_est[c]);
            // 3. a new correspondence contradicting the last known one is a mismatch
            if last_known
                .get(&shown[g].label)
                .is_some_and(|h| *h != est[k].label)
            {
                switches += 1;
            }
            matches.push((g, k));
        }
        previous.clear();
        for &(g, k) in &matches {
            previous.insert(shown[g].label.clone(), est[k].label.clone());
            last_known.insert(shown[g].label.clone(), est[k].label.clone());
            match_distances_px.push(centre_distance(shown[g], &est[k]));
        }
        objects += shown.len();
        misses += shown.len() - matches.len();
        false_positives += est.len() - matches.len();
    }
    out.misses = misses;
    out.false_positives = false_positives;
    out.id_switches = switches;
    out.mota =
        (objects > 0).then(|| 1.0 - (misses + false_positives + switches) as f64 / objects as f64);
    out.motp_px = mean(&match_distances_px);
}

/// The identity measures (Ristani et al. 2016, section 4).
fn identity_measures(
    truth: &[Vec<TargetTruth>],
    estimates: &[Vec<TargetEstimate>],
    criterion: &MatchCriterion,
    out: &mut MultiTargetSummary,
) {
    let gt_ids: Vec<&str> = truth
        .iter()
        .flatten()
        .filter(|t| t.present)
        .map(|t| t.label.as_str())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let est_ids: Vec<&str> = estimates
        .iter()
        .flatten()
        .map(|e| e.label.as_str())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let gt_detections: usize = truth.iter().map(|f| present(f).len()).sum();
    let est_detections: usize = estimates.iter().map(Vec::len).sum();
    // co-presence within the criterion, per (true id, estimated id)
    let mut agreement = vec![vec![0usize; est_ids.len()]; gt_ids.len()];
    for (gt, est) in truth.iter().zip(estimates) {
        for t in present(gt) {
            let Ok(g) = gt_ids.binary_search(&t.label.as_str()) else {
                continue;
            };
            for e in est {
                if let (Ok(h), Some(_)) = (
                    est_ids.binary_search(&e.label.as_str()),
                    criterion.distance(t, e),
                ) {
                    agreement[g][h] += 1;
                }
            }
        }
    }
    let cost: Vec<Vec<Option<f64>>> = agreement
        .iter()
        .map(|row| row.iter().map(|&a| Some(-(a as f64))).collect())
        .collect();
    let idtp: usize = min_cost_matching(&cost)
        .into_iter()
        .map(|(g, h)| agreement[g][h])
        .sum();
    let total = gt_detections + est_detections;
    out.idf1 = (total > 0).then(|| 2.0 * idtp as f64 / total as f64);
    out.idp = (est_detections > 0).then(|| idtp as f64 / est_detections as f64);
    out.idr = (gt_detections > 0).then(|| idtp as f64 / gt_detections as f64);
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn truth_at(label: &str, u: f64) -> TargetTruth {
        TargetTruth {
            label: label.to_string(),
            present: true,
            centre_px: [u, 50.0],
            bbox_px: [u - 10.0, 40.0, u + 10.0, 60.0],
            position_m: None,
        }
    }

    pub(crate) fn estimate_at(label: &str, u: f64) -> TargetEstimate {
        TargetEstimate {
            label: label.to_string(),
            centre_px: [u, 50.0],
            position_m: None,
            bbox_px: [u - 10.0, 40.0, u + 10.0, 60.0],
        }
    }

    #[test]
    fn boxes() {
        let a = [0.0, 0.0, 2.0, 2.0];
        let b = [1.0, 0.0, 3.0, 2.0];
        assert_eq!(box_area(&a), 4.0);
        assert_eq!(intersection_area(&a, &b), 2.0);
        assert!((iou(&a, &b) - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(iou(&[0.0; 4], &[0.0; 4]), 0.0);
    }

    #[test]
    fn perfect_tracking_scores_perfectly() {
        let truth: Vec<Vec<TargetTruth>> = (0..5)
            .map(|f| vec![truth_at("a", 10.0 * f as f64), truth_at("b", 200.0)])
            .collect();
        let est: Vec<Vec<TargetEstimate>> = (0..5)
            .map(|f| vec![estimate_at("a", 10.0 * f as f64), estimate_at("b", 200.0)])
            .collect();
        let s = score_multi_target(&truth, &est, &MultiTargetConfig::default()).unwrap_or_default();
        assert_eq!(s.ote_px, Some(0.0));
        assert_eq!(s.msor, Some(1.0));
        assert_eq!(s.accuracy, Some(1.0));
        assert_eq!(s.mota, Some(1.0));
        assert_eq!(s.idf1, Some(1.0));
        assert_eq!((s.id_switches, s.false_labels), (0, 0));
        assert_eq!(s.false_merge_ratio, Some(0.0));
    }
}
