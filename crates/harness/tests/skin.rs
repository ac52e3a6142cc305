//! The CPMC skin model learns from training subjects only.

use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn test_suites() -> Vec<PathBuf> {
    ["default-suite.toml", "cpmc-suite.toml"]
        .iter()
        .map(|s| repo().join("scenarios").join(s))
        .collect()
}

#[test]
fn the_learner_refuses_a_test_subject() {
    let test_subject = repo().join("scenarios/seated/seated_s3_cup.toml");
    let training = repo().join("scenarios/seated/seated_t1_cup.toml");
    let err = harness::skin::learn_skin_model(&[training, test_subject], &test_suites(), 1, 1)
        .err()
        .unwrap_or_else(|| panic!("a test subject's frames were learned from"));
    let message = err.to_string();
    assert!(message.contains("seated_s3_cup.toml"), "{message}");
    assert!(message.contains("test subject"), "{message}");
}

#[test]
fn the_shipped_model_was_learned_from_training_subjects_only() {
    let text = std::fs::read_to_string(repo().join("crates/cpmc/data/skin_model.txt"))
        .unwrap_or_else(|e| panic!("skin model: {e}"));
    let counts = cpmc::skin::SkinCounts::from_text(&text).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        !counts.trained_on.is_empty(),
        "the shipped skin model names no training scenario"
    );
    let training: Vec<PathBuf> = counts
        .trained_on
        .iter()
        .map(|name| repo().join("scenarios/seated").join(format!("{name}.toml")))
        .collect();
    harness::skin::check_training(&training, &test_suites())
        .unwrap_or_else(|e| panic!("the shipped skin model read a test subject: {e}"));
}
