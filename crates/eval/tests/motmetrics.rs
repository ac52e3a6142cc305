//! Our CLEAR MOT and identity measures against py-motmetrics' published test cases: the
//! TUD-Campus and TUD-Stadtmitte files of py-motmetrics 1.4.0 with the values its test
//! `test_motchallenge_files` asserts (IoU >= 0.5 matching; tolerance 1e-3 as there).
//! Data and source: tests/data/motmetrics/README.md.

use eval::TargetTruth;
use eval::multi_target::{MatchCriterion, MultiTargetConfig, score_multi_target};
use std::collections::BTreeMap;
use track_api::TargetEstimate;

/// (frame, id, box) rows of a MOTChallenge file.
fn rows(path: &str) -> Vec<(usize, String, [f64; 4])> {
    let full = format!(
        "{}/tests/data/motmetrics/{path}",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{full}: {e}"));
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<f64> = l
                .split(',')
                .map(|x| {
                    x.trim()
                        .parse()
                        .unwrap_or_else(|e| panic!("{full}: `{l}`: {e}"))
                })
                .collect();
            (
                f[0] as usize,
                format!("{}", f[1] as i64),
                [f[2], f[3], f[2] + f[4], f[3] + f[5]],
            )
        })
        .collect()
}

/// Truth and estimates per frame, frames 1..=max over both files.
fn sequence(name: &str) -> (Vec<Vec<TargetTruth>>, Vec<Vec<TargetEstimate>>) {
    let gt = rows(&format!("{name}/gt.txt"));
    let test = rows(&format!("{name}/test.txt"));
    let frames = gt.iter().chain(&test).map(|r| r.0).max().unwrap_or(0);
    let mut truth: BTreeMap<usize, Vec<TargetTruth>> =
        (1..=frames).map(|f| (f, Vec::new())).collect();
    let mut est: BTreeMap<usize, Vec<TargetEstimate>> =
        (1..=frames).map(|f| (f, Vec::new())).collect();
    let centre = |b: &[f64; 4]| [(b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0];
    for (f, id, b) in gt {
        truth.entry(f).or_default().push(TargetTruth {
            label: id,
            present: true,
            centre_px: centre(&b),
            bbox_px: b,
            position_m: None,
        });
    }
    for (f, id, b) in test {
        est.entry(f).or_default().push(TargetEstimate {
            label: id,
            centre_px: centre(&b),
            position_m: None,
            bbox_px: b,
        });
    }
    (truth.into_values().collect(), est.into_values().collect())
}

/// (IDF1, IDP, IDR, false positives, misses, switches, MOTA) from py-motmetrics' test.
fn check(name: &str, expected: (f64, f64, f64, usize, usize, usize, f64)) {
    let (truth, est) = sequence(name);
    let config = MultiTargetConfig {
        criterion: MatchCriterion::Iou { min_iou: 0.5 },
        ..MultiTargetConfig::default()
    };
    let s = score_multi_target(&truth, &est, &config).unwrap_or_else(|| panic!("{name}: no score"));
    let close = |what: &str, got: Option<f64>, want: f64| {
        let got = got.unwrap_or(f64::NAN);
        assert!(
            (got - want).abs() < 1e-3,
            "{name}: {what} {got} vs py-motmetrics {want}"
        );
    };
    close("IDF1", s.idf1, expected.0);
    close("IDP", s.idp, expected.1);
    close("IDR", s.idr, expected.2);
    assert_eq!(s.false_positives, expected.3, "{name}: false positives");
    assert_eq!(s.misses, expected.4, "{name}: misses");
    assert_eq!(s.id_switches, expected.5, "{name}: switches");
    close("MOTA", s.mota, expected.6);
}

#[test]
fn tud_campus_matches_py_motmetrics() {
    check(
        "TUD-Campus",
        (0.557659, 0.729730, 0.451253, 13, 150, 7, 0.526462),
    );
}

#[test]
fn tud_stadtmitte_matches_py_motmetrics() {
    check(
        "TUD-Stadtmitte",
        (0.644619, 0.819760, 0.531142, 45, 452, 7, 0.564014),
    );
}
