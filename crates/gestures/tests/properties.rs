//! Properties of the mathematical pieces, checked on random inputs.

use gestures::baselines::hmm::{HmmConfig, LeftRightHmm};
use gestures::condensation::{normalise_log_weights, resample_systematic};
use gestures::dtw::{align, distance};
use gestures::{CHANNELS, Frame, SavitzkyGolay};
use proptest::prelude::*;

fn frames(max_len: usize) -> impl Strategy<Value = Vec<Frame>> {
    prop::collection::vec(prop::array::uniform6(-3.0f64..3.0), 2..max_len)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn dtw_distance_is_zero_on_identity_and_symmetric(a in frames(30), b in frames(30)) {
        prop_assert_eq!(distance(&a, &a, 0.2).expect("self"), 0.0);
        let (n, m) = (a.len().min(b.len()), 0);
        // Equal lengths: the band is the same either way round, so DTW is symmetric.
        let (a2, b2) = (&a[m..n], &b[m..n]);
        if n >= 2 {
            let ab = distance(a2, b2, 0.2).expect("ab");
            let ba = distance(b2, a2, 0.2).expect("ba");
            prop_assert!((ab - ba).abs() <= 1e-9 * (1.0 + ab), "{} vs {}", ab, ba);
        }
        let path = align(&a, &b, 0.2).expect("align").path;
        prop_assert_eq!(path[0], (0, 0));
        prop_assert_eq!(*path.last().expect("end"), (a.len() - 1, b.len() - 1));
        for w in path.windows(2) {
            let (di, dj) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            prop_assert!(di <= 1 && dj <= 1 && di + dj >= 1, "steps are unit and monotone");
        }
    }

    #[test]
    fn savitzky_golay_reproduces_polynomials_up_to_its_order(
        half in 1usize..8,
        order in 0usize..4,
        coef in prop::array::uniform4(-2.0f64..2.0),
        len in 1usize..60,
    ) {
        let window = 2 * half + 1;
        prop_assume!(order < window);
        let f = SavitzkyGolay::new(window, order).expect("filter");
        let x: Vec<f64> = (0..len)
            .map(|i| {
                let t = i as f64 / 10.0;
                (0..=order).map(|k| coef[k] * t.powi(k as i32)).sum()
            })
            .collect();
        let y = f.smooth(&x);
        prop_assert_eq!(y.len(), x.len());
        for (a, b) in y.iter().zip(&x) {
            prop_assert!((a - b).abs() < 1e-7 * (1.0 + b.abs()), "{} vs {}", a, b);
        }
    }

    #[test]
    fn log_weights_normalise_to_one(log_w in prop::collection::vec(-800.0f64..50.0, 1..200)) {
        let mut w = vec![0.0; log_w.len()];
        normalise_log_weights(&log_w, &mut w);
        prop_assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        prop_assert!(w.iter().all(|v| *v >= 0.0));
    }

    #[test]
    fn systematic_resampling_keeps_the_count_and_follows_the_mass(
        raw in prop::collection::vec(0.0f64..1.0, 1..100),
        seed in 0u64..1000,
    ) {
        let total: f64 = raw.iter().sum();
        prop_assume!(total > 1e-6);
        let w: Vec<f64> = raw.iter().map(|v| v / total).collect();
        let items: Vec<usize> = (0..w.len()).collect();
        let mut out = Vec::new();
        resample_systematic(&items, &w, &mut seeded::Stream::new(seed, "p"), &mut out);
        prop_assert_eq!(out.len(), items.len());
        let n = w.len() as f64;
        for (i, wi) in w.iter().enumerate() {
            let copies = out.iter().filter(|&&j| j == i).count() as f64;
            // Systematic resampling: copies within one of n w_i.
            prop_assert!((copies - n * wi).abs() <= 1.0 + 1e-9, "{} copies for weight {}", copies, wi);
        }
    }

    #[test]
    fn hmm_forward_matches_brute_force_and_posteriors_sum_to_one(
        x in prop::collection::vec(prop::array::uniform6(-2.0f64..2.0), 1..5),
        stay in prop::collection::vec(0.05f64..0.95, 3),
        means in prop::collection::vec(prop::array::uniform6(-1.0f64..1.0), 3),
    ) {
        let mut stay = stay;
        stay[2] = 1.0;
        let hmm = LeftRightHmm { means, variances: vec![[0.7; CHANNELS]; 3], stay };
        // Brute force: every state path that starts in 0 and moves right by at most one.
        fn paths(len: usize, states: usize) -> Vec<Vec<usize>> {
            let mut all = vec![vec![0]];
            for _ in 1..len {
                all = all
                    .into_iter()
                    .flat_map(|p| {
                        let last = *p.last().expect("path");
                        let mut next = vec![];
                        for s in [last, last + 1] {
                            if s < states {
                                let mut q = p.clone();
                                q.push(s);
                                next.push(q);
                            }
                        }
                        next
                    })
                    .collect();
            }
            all
        }
        let mut total = 0.0;
        for p in paths(x.len(), 3) {
            let mut log_p = hmm.log_emission(p[0], &x[0]);
            for t in 1..x.len() {
                let a = if p[t] == p[t - 1] { hmm.stay[p[t]] } else { 1.0 - hmm.stay[p[t - 1]] };
                log_p += a.ln() + hmm.log_emission(p[t], &x[t]);
            }
            total += log_p.exp();
        }
        let forward = hmm.log_likelihood(&x);
        prop_assert!((forward - total.ln()).abs() < 1e-9, "{} vs {}", forward, total.ln());
        for row in hmm.posteriors(&x) {
            prop_assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        }
    }
}

/// Baum–Welch is an EM algorithm: the training likelihood never decreases.
#[test]
fn baum_welch_never_lowers_the_likelihood() {
    let mut rng = seeded::Stream::new(11, "bw");
    let seqs: Vec<Vec<Frame>> = (0..6)
        .map(|_| {
            (0..30)
                .map(|t| {
                    let mut f = [0.0; CHANNELS];
                    f[0] = if t < 15 { 1.0 } else { -1.0 } + 0.3 * rng.normal();
                    f[1] = 0.3 * rng.normal();
                    f
                })
                .collect()
        })
        .collect();
    let refs: Vec<&[Frame]> = seqs.iter().map(Vec::as_slice).collect();
    let config = HmmConfig::default();
    let mut model = LeftRightHmm::initialise(&refs, &config);
    let mut last = f64::NEG_INFINITY;
    for _ in 0..8 {
        let (next, ll) = model.baum_welch_step(&refs, &config);
        assert!(ll >= last - 1e-6, "{ll} < {last}");
        last = ll;
        model = next;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The fitted amplitude is the window's least-squares one within `alpha_range`, so no
    /// sampled amplitude in that range weighs a sample higher.
    #[test]
    fn a_fitted_amplitude_weighs_at_least_as_high_as_any_sampled_one(
        model in frames(40),
        z in frames(40),
        phase in 0.0f64..40.0,
        rho in 0.3f64..3.0,
        alpha in prop::array::uniform2(0.3f64..1.6),
    ) {
        use gestures::condensation::{Amplitude, State};
        let models = gestures::MotionModels {
            models: vec![gestures::MotionModel { gesture: gestures::Gesture::Up, frames: model }],
        };
        let with = |amplitude| {
            let config = gestures::CondensationConfig { amplitude, ..Default::default() };
            gestures::Condensation::new(models.clone(), config)
                .unwrap_or_else(|e| panic!("recogniser: {e}"))
        };
        let state = State { model: 0, phase: [phase, phase * 0.9], alpha, rho: [rho, rho] };
        let t = z.len() - 1;
        let sampled = with(Amplitude::Sampled).log_likelihood(&state, &z, t);
        let fitted = with(Amplitude::Fitted).log_likelihood(&state, &z, t);
        prop_assert!(sampled.is_finite() && fitted.is_finite());
        prop_assert!(fitted >= sampled - 1e-9 * (1.0 + sampled.abs()), "{} < {}", fitted, sampled);
    }
}
