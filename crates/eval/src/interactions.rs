//! The CPMC papers' hand scores (issue 11): interaction events, tracking accuracy over the
//! two hands, and false labels per interaction.
//!
//! - **Interaction event**: a run of frames in which a pair of targets is closer than
//!   `interaction_px` (true centres, first camera) or both are present with overlapping true
//!   boxes; runs separated by fewer than [`MERGE_GAP_FRAMES`] quiet frames are one event. An
//!   absent target keeps its keypoint's projection as its centre (scene's targets module), so
//!   a hand hidden behind the other still interacts with it. Every pair counts ([S] includes
//!   face-hand pairs); `interactions` is the number of events.
//! - **tracking_accuracy** ([G] eq. 11, [S] eq. 13): (TP + TN) / (frames x hands), over the
//!   two hands (all targets when the truth has no hands). A true positive is a present hand
//!   whose same-label estimate has its centre inside the hand's true box (the notes' reading
//!   [R/C] of "found"; the IoU >= 0.5 variant over every target is `accuracy`); a true
//!   negative an absent hand that the tracker does not report.
//! - **false_labels** ([G] / [S], the notes' rule [C]): an event whose two targets are both
//!   present and both reported but assigned the other way round (the swapped pairing of
//!   estimates to true centres is cheaper than the labelled one) for at least
//!   [`SWAP_FRAMES`] consecutive frames, within the event or the [`AFTER_FRAMES`] frames after
//!   it; at most one per event.

use crate::truth::TargetTruth;
use std::collections::BTreeSet;
use track_api::TargetEstimate;

/// Quiet frames shorter than this between two interacting runs merge them into one event.
pub const MERGE_GAP_FRAMES: usize = 5;
/// Consecutive swapped frames that make an event a false label.
pub const SWAP_FRAMES: usize = 5;
/// Frames after an event still searched for a swap.
pub const AFTER_FRAMES: usize = 15;

/// One interaction event between targets `a` and `b` (labels, `a < b`), frames
/// `first..=last`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InteractionEvent {
    /// The first target's label.
    pub a: String,
    /// The second target's label.
    pub b: String,
    /// First frame.
    pub first: usize,
    /// Last frame.
    pub last: usize,
}

/// The hand scores of one run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HandScores {
    /// (TP + TN) / (frames x hands).
    pub tracking_accuracy: Option<f64>,
    /// Interaction events in the truth.
    pub interactions: usize,
    /// Events with a label swap.
    pub false_labels: usize,
}

fn by_label<'t>(frame: &'t [TargetTruth], label: &str) -> Option<&'t TargetTruth> {
    frame.iter().find(|t| t.label == label)
}

fn estimate<'e>(frame: &'e [TargetEstimate], label: &str) -> Option<&'e TargetEstimate> {
    frame.iter().find(|e| e.label == label)
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn boxes_overlap(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Whether targets `a` and `b` interact in one frame.
fn interacting(frame: &[TargetTruth], a: &str, b: &str, threshold_px: f64) -> bool {
    let (Some(ta), Some(tb)) = (by_label(frame, a), by_label(frame, b)) else {
        return false;
    };
    if !(ta.present || tb.present) {
        return false;
    }
    distance(ta.centre_px, tb.centre_px) < threshold_px
        || (ta.present && tb.present && boxes_overlap(&ta.bbox_px, &tb.bbox_px))
}

/// Runs of `true` in `flags` as (first, last), merging runs separated by fewer than `gap`
/// `false` frames.
pub fn merged_runs(flags: &[bool], gap: usize) -> Vec<(usize, usize)> {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for (f, _) in flags.iter().enumerate().filter(|(_, on)| **on) {
        match runs.last_mut() {
            Some((_, last)) if f - *last - 1 < gap => *last = f,
            _ => runs.push((f, f)),
        }
    }
    runs
}

/// Every interaction event of a sequence (`truth[f]` are frame `f`'s targets), ordered by
/// pair then time.
pub fn interaction_events(truth: &[Vec<TargetTruth>], threshold_px: f64) -> Vec<InteractionEvent> {
    let labels: Vec<&str> = truth
        .iter()
        .flatten()
        .map(|t| t.label.as_str())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let mut events = Vec::new();
    for (i, a) in labels.iter().enumerate() {
        for b in &labels[i + 1..] {
            let flags: Vec<bool> = truth
                .iter()
                .map(|f| interacting(f, a, b, threshold_px))
                .collect();
            events.extend(merged_runs(&flags, MERGE_GAP_FRAMES).into_iter().map(
                |(first, last)| InteractionEvent {
                    a: a.to_string(),
                    b: b.to_string(),
                    first,
                    last,
                },
            ));
        }
    }
    events
}

/// The labels tracking accuracy is over: the hands, or every label without hands.
fn accuracy_labels(truth: &[Vec<TargetTruth>]) -> Vec<String> {
    let all: BTreeSet<&str> = truth.iter().flatten().map(|t| t.label.as_str()).collect();
    let hands: Vec<String> = all
        .iter()
        .filter(|l| l.ends_with("hand"))
        .map(|l| l.to_string())
        .collect();
    if hands.is_empty() {
        all.into_iter().map(str::to_string).collect()
    } else {
        hands
    }
}

fn inside(p: [f64; 2], b: &[f64; 4]) -> bool {
    p[0] >= b[0] && p[0] <= b[2] && p[1] >= b[1] && p[1] <= b[3]
}

/// Whether a tracker is right about target `label` in one frame: a present target's
/// same-label estimate has its centre inside the true box (TP), an absent one is not
/// reported (TN).
fn correct(gt: &[TargetTruth], est: &[TargetEstimate], label: &str) -> bool {
    match (
        by_label(gt, label).filter(|t| t.present),
        estimate(est, label),
    ) {
        (Some(t), Some(e)) => inside(e.centre_px, &t.bbox_px),
        (None, None) => true,
        _ => false,
    }
}

/// (TP + TN) / (frames x labels) over `labels`.
fn tracking_accuracy(
    truth: &[Vec<TargetTruth>],
    estimates: &[Vec<TargetEstimate>],
    labels: &[String],
) -> Option<f64> {
    let cells = truth.len() * labels.len();
    let right = truth
        .iter()
        .zip(estimates)
        .map(|(gt, est)| labels.iter().filter(|l| correct(gt, est, l)).count())
        .sum::<usize>();
    (cells > 0).then(|| right as f64 / cells as f64)
}

/// Upper edges (px) of the hand-distance bins of [`distance_profile`]; the last bin is open.
pub const DISTANCE_EDGES_PX: [f64; 4] = [25.0, 50.0, 100.0, 200.0];

/// One bin of true hand distance ([G] Figs. 8-9): its frames, the frames with a false merge,
/// and the hand errors (hands not right by the tracking-accuracy rule: FP + FN).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DistanceBin {
    /// Lower edge (px).
    pub from_px: f64,
    /// Upper edge (px); none for the last bin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub to_px: Option<f64>,
    /// Frames whose true hand distance falls in the bin.
    pub frames: u64,
    /// Of those, frames with a false merge (one target's box covering `merge_coverage` of
    /// another's true box, as `false_merge_ratio` counts them).
    pub false_merges: u64,
    /// Hand errors in those frames (at most two a frame).
    pub hand_errors: u64,
}

/// False merges and hand errors against the distance between the true hand centres, binned
/// by [`DISTANCE_EDGES_PX`]; empty when the truth has no two hands. An absent hand keeps its
/// keypoint's projection as its centre, so a hidden hand still has a distance.
pub fn distance_profile(
    truth: &[Vec<TargetTruth>],
    estimates: &[Vec<TargetEstimate>],
    merge_coverage: f64,
) -> Vec<DistanceBin> {
    let hands = ["left_hand", "right_hand"];
    let mut bins: Vec<DistanceBin> = std::iter::once(0.0)
        .chain(DISTANCE_EDGES_PX)
        .zip(DISTANCE_EDGES_PX.map(Some).into_iter().chain([None]))
        .map(|(from_px, to_px)| DistanceBin {
            from_px,
            to_px,
            ..DistanceBin::default()
        })
        .collect();
    let mut any = false;
    for (gt, est) in truth.iter().zip(estimates) {
        let (Some(l), Some(r)) = (by_label(gt, hands[0]), by_label(gt, hands[1])) else {
            continue;
        };
        let d = distance(l.centre_px, r.centre_px);
        let k = DISTANCE_EDGES_PX.iter().filter(|&&e| d >= e).count();
        let bin = &mut bins[k];
        bin.frames += 1;
        bin.false_merges += u64::from(crate::multi_target::has_false_merge(
            gt,
            est,
            merge_coverage,
        ));
        bin.hand_errors += hands.iter().filter(|h| !correct(gt, est, h)).count() as u64;
        any = true;
    }
    if any { bins } else { Vec::new() }
}

/// Whether the estimates of `a` and `b` sit on each other's targets in this frame.
fn swapped(gt: &[TargetTruth], est: &[TargetEstimate], a: &str, b: &str) -> bool {
    let present = |l| by_label(gt, l).filter(|t| t.present);
    let (Some(ta), Some(tb), Some(ea), Some(eb)) =
        (present(a), present(b), estimate(est, a), estimate(est, b))
    else {
        return false;
    };
    let labelled = distance(ta.centre_px, ea.centre_px) + distance(tb.centre_px, eb.centre_px);
    let crossed = distance(ta.centre_px, eb.centre_px) + distance(tb.centre_px, ea.centre_px);
    crossed < labelled
}

/// Whether the event ends in (or passes through) a label swap.
fn falsely_labelled(
    truth: &[Vec<TargetTruth>],
    estimates: &[Vec<TargetEstimate>],
    event: &InteractionEvent,
) -> bool {
    let end = (event.last + AFTER_FRAMES).min(truth.len().saturating_sub(1));
    let mut run = 0;
    for f in event.first..=end {
        run = if swapped(&truth[f], &estimates[f], &event.a, &event.b) {
            run + 1
        } else {
            0
        };
        if run >= SWAP_FRAMES {
            return true;
        }
    }
    false
}

/// The hand scores of a run (`truth[f]`, `estimates[f]`: frame `f`); `None` when the truth
/// has no targets or the frame counts differ.
pub fn hand_scores(
    truth: &[Vec<TargetTruth>],
    estimates: &[Vec<TargetEstimate>],
    interaction_px: f64,
) -> Option<HandScores> {
    if truth.iter().all(Vec::is_empty) || truth.len() != estimates.len() {
        return None;
    }
    let events = interaction_events(truth, interaction_px);
    Some(HandScores {
        tracking_accuracy: tracking_accuracy(truth, estimates, &accuracy_labels(truth)),
        interactions: events.len(),
        false_labels: events
            .iter()
            .filter(|e| falsely_labelled(truth, estimates, e))
            .count(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hand(label: &str, u: f64) -> TargetTruth {
        TargetTruth {
            label: label.into(),
            present: true,
            centre_px: [u, 100.0],
            bbox_px: [u - 10.0, 90.0, u + 10.0, 110.0],
            position_m: None,
        }
    }

    fn est(label: &str, u: f64) -> TargetEstimate {
        TargetEstimate {
            label: label.into(),
            centre_px: [u, 100.0],
            position_m: None,
            bbox_px: [u - 10.0, 90.0, u + 10.0, 110.0],
        }
    }

    #[test]
    fn runs_merge_across_short_gaps_only() {
        let f = |s: &str| s.chars().map(|c| c == '1').collect::<Vec<_>>();
        assert_eq!(merged_runs(&f("0110000110"), 5), vec![(1, 8)]);
        assert_eq!(merged_runs(&f("01100000110"), 5), vec![(1, 2), (8, 9)]);
        assert_eq!(merged_runs(&f("000"), 5), vec![]);
    }

    /// Hands approach (distance 100 -> 0 -> 100 px); one event; a tracker swapping labels
    /// for the 8 frames after the meeting makes it a false label, and is wrong in accuracy.
    #[test]
    fn one_clap_one_event_and_a_swap() {
        let gaps = [
            100.0, 80.0, 60.0, 40.0, 20.0, 0.0, 20.0, 40.0, 60.0, 80.0, 100.0, 100.0,
        ];
        let truth: Vec<Vec<TargetTruth>> = gaps
            .iter()
            .map(|g| {
                vec![
                    hand("left_hand", 300.0 + g / 2.0),
                    hand("right_hand", 300.0 - g / 2.0),
                ]
            })
            .collect();
        let good: Vec<Vec<TargetEstimate>> = truth
            .iter()
            .map(|f| f.iter().map(|t| est(&t.label, t.centre_px[0])).collect())
            .collect();
        let s = hand_scores(&truth, &good, 50.0).unwrap_or_default();
        assert_eq!(s.interactions, 1);
        assert_eq!(s.false_labels, 0);
        assert_eq!(s.tracking_accuracy, Some(1.0));
        let mut bad = good.clone();
        for frame in bad.iter_mut().skip(6) {
            frame[0].label = "right_hand".into();
            frame[1].label = "left_hand".into();
        }
        let s = hand_scores(&truth, &bad, 50.0).unwrap_or_default();
        assert_eq!(s.false_labels, 1);
        // frames 6..12 swapped with the hands 20 px or more apart (boxes 20 px wide): each
        // swapped centre lies outside its hand's box, so both hands are wrong there
        let acc = s.tracking_accuracy.unwrap_or(0.0);
        assert!((acc - 12.0 / 24.0).abs() < 1e-12, "{acc}");
    }

    /// Hand gaps 0, 30, 60, 150, 300 px; the tracker puts both hands' boxes on the right
    /// hand in the 0 and 30 px frames (a false merge there, and the left hand wrong in the
    /// 30 px frame, where its estimate's centre leaves its 20 px box).
    #[test]
    fn distance_profile_bins_false_merges_and_hand_errors() {
        let gaps = [0.0, 30.0, 60.0, 150.0, 300.0];
        let truth: Vec<Vec<TargetTruth>> = gaps
            .iter()
            .map(|g| vec![hand("left_hand", 300.0 + g), hand("right_hand", 300.0)])
            .collect();
        let estimates: Vec<Vec<TargetEstimate>> = gaps
            .iter()
            .enumerate()
            .map(|(k, g)| {
                let left = if k < 2 { 300.0 } else { 300.0 + g };
                vec![est("left_hand", left), est("right_hand", 300.0)]
            })
            .collect();
        let bins = distance_profile(&truth, &estimates, 0.8);
        let counts: Vec<(u64, u64, u64)> = bins
            .iter()
            .map(|b| (b.frames, b.false_merges, b.hand_errors))
            .collect();
        assert_eq!(
            counts,
            vec![(1, 1, 0), (1, 1, 1), (1, 0, 0), (1, 0, 0), (1, 0, 0)]
        );
        assert_eq!((bins[0].from_px, bins[0].to_px), (0.0, Some(25.0)));
        assert_eq!((bins[4].from_px, bins[4].to_px), (200.0, None));
        let faces = vec![vec![hand("face", 300.0)]];
        assert!(distance_profile(&faces, &[vec![]], 0.8).is_empty());
    }

    #[test]
    fn absent_hand_reported_absent_is_a_true_negative() {
        let mut hidden = hand("left_hand", 300.0);
        hidden.present = false;
        let truth = vec![vec![hidden, hand("right_hand", 310.0)]];
        let estimates = vec![vec![est("right_hand", 310.0)]];
        let s = hand_scores(&truth, &estimates, 50.0).unwrap_or_default();
        assert_eq!(s.tracking_accuracy, Some(1.0));
        assert_eq!(
            s.interactions, 1,
            "a hidden hand 10 px away still interacts"
        );
    }
}
