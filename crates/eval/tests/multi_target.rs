//! Multi-target scores on hand-made cases from the papers' definitions, and label swaps.

use eval::assignment::min_cost_matching;
use eval::multi_target::{MatchCriterion, MultiTargetConfig, score_multi_target};
use eval::truth::TargetTruth;
use proptest::prelude::*;
use track_api::TargetEstimate;

fn gt(label: &str, u: f64) -> TargetTruth {
    TargetTruth {
        label: label.into(),
        present: true,
        centre_px: [u, 50.0],
        bbox_px: [u - 10.0, 40.0, u + 10.0, 60.0],
        position_m: None,
    }
}

fn est(label: &str, u: f64) -> TargetEstimate {
    TargetEstimate {
        label: label.into(),
        centre_px: [u, 50.0],
        position_m: None,
        bbox_px: [u - 10.0, 40.0, u + 10.0, 60.0],
    }
}

fn by_distance(max_px: f64) -> MultiTargetConfig {
    MultiTargetConfig {
        criterion: MatchCriterion::CentreDistancePx { max_px },
        merge_coverage: 0.8,
        ..MultiTargetConfig::default()
    }
}

fn score(
    truth: &[Vec<TargetTruth>],
    estimates: &[Vec<TargetEstimate>],
    config: &MultiTargetConfig,
) -> eval::multi_target::MultiTargetSummary {
    score_multi_target(truth, estimates, config).unwrap_or_default()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn swapping_two_labels_is_counted(frames in 3usize..20, swap_at in 1usize..19) {
        let k = swap_at.min(frames - 1);
        let truth: Vec<Vec<TargetTruth>> = (0..frames).map(|_| vec![gt("a", 100.0), gt("b", 300.0)]).collect();
        let estimates: Vec<Vec<TargetEstimate>> = (0..frames)
            .map(|f| {
                if f < k {
                    vec![est("a", 100.0), est("b", 300.0)]
                } else {
                    vec![est("a", 300.0), est("b", 100.0)]
                }
            })
            .collect();
        let s = score(&truth, &estimates, &MultiTargetConfig::default());
        prop_assert_eq!(s.false_labels, 1);
        // CLEAR MOT: both targets change hypothesis once
        prop_assert_eq!(s.id_switches, 2);
        prop_assert!((s.mota.unwrap_or(0.0) - (1.0 - 2.0 / (2 * frames) as f64)).abs() < 1e-12);
        // identity measures: the best single mapping keeps the longer half
        let expected_idf1 = k.max(frames - k) as f64 / frames as f64;
        prop_assert!((s.idf1.unwrap_or(0.0) - expected_idf1).abs() < 1e-12);
        // accuracy: same-label boxes are right only before the swap
        prop_assert!((s.accuracy.unwrap_or(0.0) - k as f64 / frames as f64).abs() < 1e-12);
    }

    #[test]
    fn hungarian_matches_brute_force(
        cells in proptest::collection::vec(proptest::option::weighted(0.7, 0.0f64..10.0), 1..=16),
        cols in 1usize..=4,
    ) {
        let rows = cells.len().div_ceil(cols);
        let mut cost: Vec<Vec<Option<f64>>> = cells.chunks(cols).map(|c| c.to_vec()).collect();
        if let Some(last) = cost.last_mut() { last.resize(cols, None); }
        let pairs = min_cost_matching(&cost);
        // valid: distinct rows and columns, allowed pairs only
        let mut used_r = vec![false; rows];
        let mut used_c = vec![false; cols];
        for &(r, c) in &pairs {
            prop_assert!(!used_r[r] && !used_c[c] && cost[r][c].is_some());
            used_r[r] = true;
            used_c[c] = true;
        }
        let total: f64 = pairs.iter().filter_map(|&(r, c)| cost[r][c]).sum();
        let best = brute_force(&cost, 0, &mut vec![false; cols]);
        prop_assert_eq!(pairs.len(), best.0);
        prop_assert!((total - best.1).abs() < 1e-9, "{} vs {}", total, best.1);
    }
}

/// (most pairs, least cost among those) by exhaustive search.
fn brute_force(cost: &[Vec<Option<f64>>], row: usize, used: &mut Vec<bool>) -> (usize, f64) {
    if row == cost.len() {
        return (0, 0.0);
    }
    let better = |a: (usize, f64), b: (usize, f64)| a.0 > b.0 || (a.0 == b.0 && a.1 < b.1);
    let mut best = brute_force(cost, row + 1, used);
    for c in 0..used.len() {
        if let (false, Some(v)) = (used[c], cost[row][c]) {
            used[c] = true;
            let (n, total) = brute_force(cost, row + 1, used);
            used[c] = false;
            if better((n + 1, total + v), best) {
                best = (n + 1, total + v);
            }
        }
    }
    best
}

#[test]
fn misses_and_false_positives_lower_mota() {
    // Bernardin & Stiefelhagen: MOTA = 1 - (misses + false positives + mismatches) / objects
    let truth: Vec<Vec<TargetTruth>> = (0..3)
        .map(|_| vec![gt("a", 100.0), gt("b", 300.0)])
        .collect();
    let estimates = vec![
        vec![est("a", 100.0), est("b", 300.0)],
        vec![est("a", 100.0)],                                   // b missed
        vec![est("a", 100.0), est("b", 300.0), est("c", 500.0)], // c false positive
    ];
    let s = score(&truth, &estimates, &MultiTargetConfig::default());
    assert_eq!((s.misses, s.false_positives, s.id_switches), (1, 1, 0));
    assert!((s.mota.unwrap_or(0.0) - (1.0 - 2.0 / 6.0)).abs() < 1e-12);
    // Ristani et al.: IDTP = 3 (a) + 2 (b); 6 true and 6 estimated detections
    assert!((s.idf1.unwrap_or(0.0) - 10.0 / 12.0).abs() < 1e-12);
    assert!((s.idp.unwrap_or(0.0) - 5.0 / 6.0).abs() < 1e-12);
    // accuracy over 3 frames x 2 targets: b missed once (c is not a truth label)
    assert!((s.accuracy.unwrap_or(0.0) - 5.0 / 6.0).abs() < 1e-12);
    assert_eq!(s.false_labels, 0);
}

#[test]
fn a_new_hypothesis_on_the_same_target_is_one_switch() {
    let truth: Vec<Vec<TargetTruth>> = (0..4).map(|f| vec![gt("a", 100.0 + f as f64)]).collect();
    let estimates: Vec<Vec<TargetEstimate>> = (0..4)
        .map(|f| vec![est(if f < 2 { "h1" } else { "h2" }, 100.0 + f as f64)])
        .collect();
    let s = score(&truth, &estimates, &MultiTargetConfig::default());
    assert_eq!(s.id_switches, 1);
    assert!((s.mota.unwrap_or(0.0) - 0.75).abs() < 1e-12);
    assert!((s.idf1.unwrap_or(0.0) - 0.5).abs() < 1e-12);
}

#[test]
fn valid_correspondences_persist_over_closer_hypotheses() {
    // CLEAR MOT keeps last frame's match while it stays within the threshold, even if another
    // hypothesis comes closer: no switch, the other one is a false positive.
    let truth = vec![vec![gt("a", 100.0)], vec![gt("a", 100.0)]];
    let estimates = vec![
        vec![est("h1", 100.0), est("h2", 115.0)],
        vec![est("h1", 112.0), est("h2", 101.0)],
    ];
    let s = score(&truth, &estimates, &by_distance(20.0));
    assert_eq!((s.id_switches, s.false_positives, s.misses), (0, 2, 0));
    assert_eq!(s.mota, Some(0.0));
    assert!((s.motp_px.unwrap_or(0.0) - 6.0).abs() < 1e-12);
}

#[test]
fn a_box_over_the_other_target_is_a_false_merge() {
    let truth: Vec<Vec<TargetTruth>> = (0..4)
        .map(|_| vec![gt("left", 100.0), gt("right", 160.0)])
        .collect();
    let mut estimates: Vec<Vec<TargetEstimate>> = (0..4)
        .map(|_| vec![est("left", 100.0), est("right", 160.0)])
        .collect();
    // frame 2: the left tracker jumped onto the right hand (covers all of its box)
    estimates[2][0] = est("left", 161.0);
    estimates[2][0].bbox_px = [140.0, 35.0, 185.0, 65.0];
    let s = score(&truth, &estimates, &MultiTargetConfig::default());
    assert_eq!(s.false_merge_ratio, Some(0.25));
    assert!(s.ote_px.unwrap_or(0.0) > 0.0);
    assert!(s.msor.unwrap_or(1.0) < 1.0);
}

#[test]
fn absent_targets_reported_absent_are_true_negatives() {
    let mut hidden = gt("b", 300.0);
    hidden.present = false;
    let truth = vec![
        vec![gt("a", 100.0), hidden.clone()],
        vec![gt("a", 100.0), hidden],
    ];
    let estimates = vec![
        vec![est("a", 100.0)],
        vec![est("a", 100.0), est("b", 300.0)],
    ];
    let s = score(&truth, &estimates, &MultiTargetConfig::default());
    // frame 0: TP + TN; frame 1: TP, b reported while absent
    assert!((s.accuracy.unwrap_or(0.0) - 0.75).abs() < 1e-12);
    assert_eq!(s.false_positives, 1);
}
