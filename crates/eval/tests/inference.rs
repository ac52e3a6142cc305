//! eval::inference against reference values: scipy's `wilcoxon`, a textbook example, and
//! bootstrap coverage on known distributions (fixed seeds, stated tolerances).

use eval::inference::wilcoxon::MethodUsed;
use eval::inference::{Alternative, BlockScheme, Bootstrap, Method, wilcoxon};
use seeded::Stream;

/// Relative agreement with a reference p-value.
fn close(found: f64, expected: f64, rel: f64) -> bool {
    (found - expected).abs() <= rel * expected.abs().max(1e-300)
}

// Darwin's Zea mays data as Fisher analysed it (R. A. Fisher, The Design of Experiments,
// 1935, ch. III): height differences (eighths of an inch) of 15 cross- minus self-fertilised
// pairs. By hand: the negative differences -48 and -67 have ranks 10 and 14, so W- = 24 and
// W+ = 120 - 24 = 96. The same data is scipy.stats.wilcoxon's documentation example.
const DARWIN: [f64; 15] = [
    6.0, 8.0, 14.0, 16.0, 23.0, 24.0, 28.0, 29.0, 41.0, -48.0, 49.0, 56.0, 60.0, -67.0, 75.0,
];

// Reference values below: scipy 1.17.1 (numpy 2.4.6), `scipy.stats.wilcoxon(d, **kw)`, printed
// with repr by tests/reference/wilcoxon_ref.py (its output: wilcoxon_ref.out); the samples were
// drawn there with numpy.random.default_rng(20261217) and rounded as shown.
const SMALL: [f64; 9] = [
    -0.237, -0.007, -0.077, 0.568, -0.519, 0.857, 0.183, 0.241, 1.094,
];
const TIES: [f64; 12] = [0.0, -1.0, 1.0, 0.0, 3.0, 1.0, 0.0, 1.0, 1.0, -1.0, 2.0, 3.0];
const LARGE: [f64; 80] = [
    1.1, -0.3, 0.6, 1.6, -0.8, 0.9, -0.0, 1.7, -0.7, -0.4, 0.2, 0.4, 1.4, -1.5, -0.0, 0.7, 0.1,
    0.6, -0.3, 1.2, -0.0, 1.0, 1.8, -2.1, 0.2, 1.2, 2.6, 2.0, 0.5, -1.0, 0.1, 0.7, -0.2, 0.3, 0.7,
    -0.8, -1.4, 0.3, 1.3, -0.6, 0.6, 2.3, 0.9, 1.3, -0.5, -0.2, -0.1, 0.2, -1.2, 0.3, -1.2, 1.2,
    0.9, 0.5, -0.4, -0.3, 0.5, -0.5, 1.8, -0.8, -1.1, 0.5, -0.3, -0.0, 1.0, -0.4, 1.1, 0.7, -1.9,
    -1.4, 0.2, -0.4, 0.6, -0.7, 0.8, 1.3, 0.0, 1.0, -1.0, -1.1,
];

#[test]
fn darwin_textbook_example_exact_and_normal() {
    let two = wilcoxon(&DARWIN, Alternative::TwoSided, Method::Exact);
    assert_eq!(
        (two.w_plus, two.w_minus, two.statistic()),
        (96.0, 24.0, 24.0)
    );
    assert_eq!(two.method, MethodUsed::Exact);
    // scipy method="exact": pvalue=0.041259765625 (= 169 / 4096); alternative="greater":
    // 0.0206298828125.
    assert!(close(two.p_value, 0.041259765625, 1e-12), "{two:?}");
    let greater = wilcoxon(&DARWIN, Alternative::Greater, Method::Exact);
    assert!(
        close(greater.p_value, 0.0206298828125, 1e-12),
        "{greater:?}"
    );
    let auto = wilcoxon(&DARWIN, Alternative::TwoSided, Method::Auto);
    assert_eq!(auto.p_value, two.p_value, "n = 15 is exact under Auto");
    // scipy method="asymptotic", correction=False: p=0.04088813291185591, |z|=2.0446626032894333;
    // correction=True: p=0.043772323763041174, |z|=2.01626451157708.
    let plain = wilcoxon(
        &DARWIN,
        Alternative::TwoSided,
        Method::Normal { continuity: false },
    );
    assert!(close(plain.p_value, 0.04088813291185591, 1e-9), "{plain:?}");
    assert!(
        plain
            .z
            .is_some_and(|z| close(z.abs(), 2.0446626032894333, 1e-12))
    );
    let corrected = wilcoxon(
        &DARWIN,
        Alternative::TwoSided,
        Method::Normal { continuity: true },
    );
    assert!(
        close(corrected.p_value, 0.043772323763041174, 1e-9),
        "{corrected:?}"
    );
    assert!(
        corrected
            .z
            .is_some_and(|z| close(z.abs(), 2.01626451157708, 1e-12))
    );
}

#[test]
fn scipy_exact_without_ties() {
    // scipy method="exact": statistic=13.0 pvalue=0.30078125
    let r = wilcoxon(&SMALL, Alternative::TwoSided, Method::Auto);
    assert_eq!(r.statistic(), 13.0);
    assert!(close(r.p_value, 0.30078125, 1e-12), "{r:?}");
}

#[test]
fn scipy_ties_and_zeros_small_sample() {
    // scipy method="auto" (a permutation test enumerating all sign flips, n <= 13, because of
    // ties and zeros): statistic=7.0 pvalue=0.08984375; three zeros dropped.
    let r = wilcoxon(&TIES, Alternative::TwoSided, Method::Auto);
    assert_eq!((r.n, r.zeros, r.statistic()), (9, 3, 7.0));
    assert!(r.ties);
    assert!(close(r.p_value, 0.08984375, 1e-12), "{r:?}");
    // method="asymptotic", correction=True: pvalue=0.06636206645670888 z=-1.8359701840863139
    let n = wilcoxon(
        &TIES,
        Alternative::TwoSided,
        Method::Normal { continuity: true },
    );
    assert!(close(n.p_value, 0.06636206645670888, 1e-9), "{n:?}");
    assert!(n.z.is_some_and(|z| close(z.abs(), 1.8359701840863139, 1e-12)));
}

#[test]
fn scipy_large_sample_with_ties_and_zeros() {
    // method="asymptotic", correction=False: statistic=1067.5 pvalue=0.058930115569379965
    // z=-1.8887143438251435; correction=True: pvalue=0.05928514707367976 z=-1.8860727853023111.
    let plain = wilcoxon(
        &LARGE,
        Alternative::TwoSided,
        Method::Normal { continuity: false },
    );
    assert_eq!(plain.statistic(), 1067.5);
    assert!(
        close(plain.p_value, 0.058930115569379965, 1e-9),
        "{plain:?}"
    );
    assert!(
        plain
            .z
            .is_some_and(|z| close(z.abs(), 1.8887143438251435, 1e-12))
    );
    let auto = wilcoxon(&LARGE, Alternative::TwoSided, Method::Auto);
    assert_eq!(auto.method, MethodUsed::Normal, "n > 50 is approximated");
    assert!(close(auto.p_value, 0.05928514707367976, 1e-9), "{auto:?}");
    assert!(
        auto.z
            .is_some_and(|z| close(z.abs(), 1.8860727853023111, 1e-12))
    );
}

#[test]
fn exact_and_normal_agree_for_moderate_n() {
    // Without ties the two computations converge: at n = 50 they differ by under 2 % of p.
    let d: Vec<f64> = (1..=50)
        .map(|i| {
            if i % 3 == 0 {
                -f64::from(i)
            } else {
                f64::from(i) * 0.9
            }
        })
        .collect();
    let exact = wilcoxon(&d, Alternative::TwoSided, Method::Exact);
    let normal = wilcoxon(
        &d,
        Alternative::TwoSided,
        Method::Normal { continuity: true },
    );
    assert!(
        close(normal.p_value, exact.p_value, 0.02),
        "{exact:?} {normal:?}"
    );
}

/// Share of `trials` intervals that contain `truth`; each trial draws its sample from
/// `sample(stream)`.
fn coverage(
    trials: usize,
    truth: f64,
    mut sample: impl FnMut(&mut Stream) -> Vec<f64>,
    interval: impl Fn(&[f64], usize) -> Option<eval::inference::Interval>,
) -> f64 {
    let mut stream = Stream::new(11, "coverage/data");
    let hits = (0..trials)
        .filter(|&t| {
            let values = sample(&mut stream);
            interval(&values, t).is_some_and(|i| i.contains(truth))
        })
        .count();
    hits as f64 / trials as f64
}

#[test]
fn iid_bootstrap_covers_the_mean_of_a_normal_sample() {
    // 300 samples of 30 draws from N(1, 1); 95 % percentile intervals of 1000 resamples. The
    // percentile interval's coverage at n = 30 is about 0.93-0.94; with 300 trials the binomial
    // sd is 0.013, so 0.90..=0.98 is a 3-sd band.
    let b = Bootstrap {
        resamples: 1000,
        ..Bootstrap::default()
    };
    let cover = coverage(
        300,
        1.0,
        |s| (0..30).map(|_| s.gaussian(1.0, 1.0)).collect(),
        |v, t| b.iid_mean(v, &format!("trial/{t}")),
    );
    assert!((0.90..=0.98).contains(&cover), "coverage {cover}");
}

/// An AR(1) series x_t = phi x_{t-1} + e_t, e ~ N(0, 1), started from its stationary law.
fn ar1(stream: &mut Stream, n: usize, phi: f64) -> Vec<f64> {
    let mut x = stream.normal() / (1.0 - phi * phi).sqrt();
    (0..n)
        .map(|_| {
            x = phi * x + stream.normal();
            x
        })
        .collect()
}

#[test]
fn block_bootstrap_covers_an_autocorrelated_mean_where_iid_does_not() {
    // AR(1) with phi = 0.6, 240 frames, mean 0; 200 trials of 800 resamples. Theory: the i.i.d.
    // bootstrap's standard error is sqrt((1-phi)/(1+phi)) = 0.5 of the true one, so it covers
    // about 68 %; moving blocks of round(240^(1/3)) = 6 frames recover most of the correlation
    // (about 0.88-0.92 here). Stated tolerance: block >= 0.84 and at least 0.12 above i.i.d.
    let b = Bootstrap {
        resamples: 800,
        ..Bootstrap::default()
    };
    let sample = |s: &mut Stream| ar1(s, 240, 0.6);
    let block = coverage(200, 0.0, sample, |v, t| {
        b.block_mean(
            &[v],
            BlockScheme::default_for(v.len()),
            &format!("trial/{t}"),
        )
    });
    let stationary = coverage(200, 0.0, sample, |v, t| {
        b.block_mean(&[v], BlockScheme::Stationary(6.0), &format!("trial/{t}"))
    });
    let iid = coverage(200, 0.0, sample, |v, t| {
        b.iid_mean(v, &format!("trial/{t}"))
    });
    assert!(block >= 0.84, "moving-block coverage {block}");
    assert!(stationary >= 0.84, "stationary coverage {stationary}");
    assert!(block - iid >= 0.12, "block {block} vs iid {iid}");
}

#[test]
fn two_level_bootstrap_covers_across_replicates() {
    // 3 replicate runs of 60 AR(1) frames each, each run offset by its own N(0, 0.5^2) seed
    // effect (so runs differ, as seeds do); truth 0. The two-level interval resamples runs and
    // blocks; with 3 runs it is known to be narrow, so the stated band is 0.70..=1.0 over 200
    // trials, and it must cover more often than the frames-only block bootstrap.
    let b = Bootstrap {
        resamples: 600,
        ..Bootstrap::default()
    };
    let runs = |s: &mut Stream| {
        (0..3)
            .flat_map(|_| {
                let offset = s.gaussian(0.0, 0.5);
                ar1(s, 60, 0.6)
                    .into_iter()
                    .map(move |x| x + offset)
                    .collect::<Vec<_>>()
            })
            .collect::<Vec<f64>>()
    };
    let split = |v: &[f64]| v.chunks(60).map(|c| c.to_vec()).collect::<Vec<_>>();
    let two = coverage(200, 0.0, runs, |v, t| {
        let parts = split(v);
        let series: Vec<&[f64]> = parts.iter().map(Vec::as_slice).collect();
        b.two_level_mean(&series, BlockScheme::Moving(4), &format!("trial/{t}"))
    });
    let frames_only = coverage(200, 0.0, runs, |v, t| {
        let parts = split(v);
        let series: Vec<&[f64]> = parts.iter().map(Vec::as_slice).collect();
        b.block_mean(&series, BlockScheme::Moving(4), &format!("trial/{t}"))
    });
    assert!((0.70..=1.0).contains(&two), "two-level coverage {two}");
    assert!(
        two > frames_only,
        "two-level {two} vs frames only {frames_only}"
    );
}

#[test]
fn bootstrap_intervals_are_the_same_bytes_each_time() {
    let mut s = Stream::new(5, "det");
    let v: Vec<f64> = (0..50).map(|_| s.normal()).collect();
    let b = Bootstrap::default();
    let first = b.block_mean(&[&v], BlockScheme::Moving(4), "x");
    let again = b.block_mean(&[&v], BlockScheme::Moving(4), "x");
    let bits = |i: Option<eval::inference::Interval>| i.map(|i| (i.lo.to_bits(), i.hi.to_bits()));
    assert_eq!(bits(first), bits(again));
    let other_seed = Bootstrap { seed: 1, ..b }.block_mean(&[&v], BlockScheme::Moving(4), "x");
    assert_ne!(bits(first), bits(other_seed));
    let other_name = b.block_mean(&[&v], BlockScheme::Moving(4), "y");
    assert_ne!(bits(first), bits(other_name));
    assert_eq!(first.map(|i| i.estimate), eval::stats::mean(&v));
}
