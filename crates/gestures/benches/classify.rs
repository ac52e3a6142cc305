//! Classification time per gesture on one thread: `cargo bench -p gestures`.
//!
//! Models are learned from 9 subjects of the default data set; the benchmark classifies one
//! spotted test gesture (subject 9's S) with each method, and with CONDENSATION's earlier
//! configuration (sampled amplitude, 100 samples, window stride 3, a step every frame) for the
//! ratio in the same run.

use criterion::{Criterion, criterion_group, criterion_main};
use gestures::features::{Channels, FeatureScale, velocities};
use gestures::lexicon::{LexiconConfig, generate};
use gestures::{LEXICON, Labelled, METHODS, MotionModels, Recogniser, RecogniserConfig};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let config = LexiconConfig {
        gestures: LEXICON.to_vec(),
        repetitions: 4,
        ..LexiconConfig::default()
    };
    let samples = generate(&config).expect("samples");
    let segment = |s: &gestures::Sample| {
        let f = velocities(&s.trajectory, None).expect("features");
        f[s.motion_frames.0 - 1..s.motion_frames.1 - 1].to_vec()
    };
    let raw: Vec<_> = samples.iter().map(segment).collect();
    let scale = FeatureScale::fit(&raw, Channels::Xyz).expect("scale");
    let (train, test): (Vec<_>, Vec<_>) = samples
        .iter()
        .zip(&raw)
        .map(|(s, f)| Labelled {
            gesture: s.gesture,
            subject: s.subject,
            features: scale.apply(f),
        })
        .partition(|l| l.subject != 9);
    let models = MotionModels::build(&train, &LEXICON).expect("models");
    let probe = test
        .iter()
        .find(|l| l.gesture == gestures::Gesture::S)
        .expect("probe");
    let mut group = c.benchmark_group("classify_one_gesture");
    for method in METHODS {
        let r = Recogniser::train(
            method,
            &train,
            &models,
            &LEXICON,
            &RecogniserConfig::default(),
        )
        .expect("train");
        group.bench_function(method.id(), |b| {
            b.iter(|| {
                let mut rng = seeded::Stream::new(1, "bench");
                black_box(
                    r.classify(black_box(&probe.features), &mut rng)
                        .expect("classify"),
                )
            })
        });
    }
    // The configuration before the fitted amplitude and the frame stride (sampled amplitude,
    // 100 samples, every third window frame, a step every frame), measured in the same run.
    let before = RecogniserConfig {
        condensation: gestures::CondensationConfig {
            amplitude: gestures::condensation::Amplitude::Sampled,
            samples: 100,
            window_stride: 3,
            frame_stride: 1,
            ..Default::default()
        },
        ..RecogniserConfig::default()
    };
    let r = Recogniser::train(
        gestures::Method::Condensation,
        &train,
        &models,
        &LEXICON,
        &before,
    )
    .expect("train");
    group.bench_function("condensation_sampled_100_stride3", |b| {
        b.iter(|| {
            let mut rng = seeded::Stream::new(1, "bench");
            black_box(
                r.classify(black_box(&probe.features), &mut rng)
                    .expect("classify"),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
