//! Learning the CPMC skin model from rendered training subjects (issue 11).
//!
//! The papers learn skin and non-skin HSV histograms from the Compaq database; we learn them
//! from our own training scenes, labelling each pixel from the ground-truth segmentation:
//! skin when its link's first visual has material `skin`. This needs the truth, so it lives
//! here (the harness is the one room holding observations and truth); the `cpmc` crate only
//! reads the result (`crates/cpmc/data/skin_model.txt`, written by
//! `cargo run -p studies --example cpmc_skin`).
//!
//! **No test subject**: [`learn_skin_model`] refuses a training scenario whose body model is
//! the body of any scenario of the given test suites, before rendering anything.

use crate::error::HarnessError;
use crate::suite::Suite;
use cpmc::skin::SkinCounts;
use scene::Scenario;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Every body model of the suites' scenarios, with the scenario and suite that use it.
fn test_bodies(test_suites: &[PathBuf]) -> Result<BTreeMap<PathBuf, String>, HarnessError> {
    let mut bodies = BTreeMap::new();
    for suite_path in test_suites {
        let suite = Suite::load(suite_path)?;
        for entry in &suite.scenarios {
            let scenario = Scenario::load(&entry.path)?;
            bodies
                .entry(canonical(scenario.model_path()))
                .or_insert_with(|| {
                    format!(
                        "scenario {} of suite {}",
                        scenario.name(),
                        suite_path.display()
                    )
                });
        }
    }
    Ok(bodies)
}

fn canonical(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

/// Which body links are skin (their first visual's material is named `skin`).
fn skin_links(scenario: &Scenario) -> Vec<bool> {
    let model = scenario.model();
    model
        .links()
        .iter()
        .map(|l| {
            l.visuals.first().is_some_and(|s| {
                model
                    .materials()
                    .get(usize::from(s.material.0))
                    .is_some_and(|m| m.name == "skin")
            })
        })
        .collect()
}

/// Loads the training scenarios, refusing any whose body is the body of a scenario of
/// `test_suites` (a test subject), before anything is rendered.
pub fn check_training(
    training: &[PathBuf],
    test_suites: &[PathBuf],
) -> Result<Vec<Scenario>, HarnessError> {
    let forbidden = test_bodies(test_suites)?;
    let mut scenarios = Vec::new();
    for path in training {
        let scenario = Scenario::load(path)?;
        if let Some(user) = forbidden.get(&canonical(scenario.model_path())) {
            return Err(HarnessError::SuiteInvalid {
                path: path.clone(),
                field: "body.model".into(),
                value: scenario.model_path().display().to_string(),
                fix: format!(
                    "the skin model learns from training subjects only; this body is the test \
                     subject of {user}: use a training subject's scenario"
                ),
            });
        }
        scenarios.push(scenario);
    }
    Ok(scenarios)
}

/// Skin and non-skin counts over every `every`-th frame of the first `frames` frames of
/// each training scenario (every second pixel of each frame), refusing any scenario whose
/// body is a test suite's body ([`check_training`]).
pub fn learn_skin_model(
    training: &[PathBuf],
    test_suites: &[PathBuf],
    frames: usize,
    every: usize,
) -> Result<SkinCounts, HarnessError> {
    let scenarios = check_training(training, test_suites)?;
    let mut counts = SkinCounts::default();
    for scenario in scenarios {
        let scenario = scenario.with_frames(frames.min(scenario.frames()).max(1))?;
        let skin = skin_links(&scenario);
        let rendered = scene::render_sequence(&scenario, &scene::RenderSettings::default())?;
        for images in rendered.frames.iter().step_by(every.max(1)) {
            let Some(view) = images.views.first() else {
                continue;
            };
            for (v, (row, labels)) in view.colour.rows().zip(view.labels.rows()).enumerate() {
                if v % 2 == 1 {
                    continue;
                }
                for (rgb, label) in row.iter().zip(labels).step_by(2) {
                    let is_skin = render::scene::link_of_label(*label)
                        .is_some_and(|l| skin.get(l).copied().unwrap_or(false));
                    counts.add(*rgb, is_skin);
                }
            }
        }
        counts.trained_on.push(scenario.name().to_string());
    }
    Ok(counts)
}
