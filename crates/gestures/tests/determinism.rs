//! Same seed, same bytes: whatever the order or thread that generates a recording.

use gestures::lexicon::{LexiconConfig, generate, generate_sample};
use gestures::{Gesture, LEXICON};

fn bytes<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_string(value).expect("json")
}

#[test]
fn recordings_do_not_depend_on_order_or_thread() {
    let config = LexiconConfig {
        subjects: 3,
        repetitions: 2,
        ..LexiconConfig::default()
    };
    let all = generate(&config).expect("all");
    let threads: Vec<_> = all
        .iter()
        .rev()
        .map(|s| {
            let config = config.clone();
            let (g, subject, rep) = (s.gesture, s.subject, s.repetition);
            std::thread::spawn(move || generate_sample(&config, g, subject, rep).expect("one"))
        })
        .collect();
    let mut again: Vec<_> = threads
        .into_iter()
        .map(|t| t.join().expect("thread"))
        .collect();
    again.reverse();
    assert_eq!(bytes(&all), bytes(&again));
    let other_seed = generate_sample(
        &LexiconConfig {
            seed: 2,
            ..config.clone()
        },
        Gesture::S,
        0,
        0,
    )
    .expect("other");
    assert_ne!(bytes(&other_seed), bytes(&all[6 * 2]));
    assert_eq!(LEXICON.len(), 8);
}
