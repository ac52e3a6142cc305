//! ARCHITECTURE.md: tracker family crates (every workspace crate the `trackers` registry
//! depends on, besides `track-api`) and `track-api` itself may depend on neither `scene`,
//! `detector`, `eval`, `harness` nor `studies`, whatever the dependency kind (normal, dev or
//! build), so that no tracker, not even its tests, can name a ground-truth type.

use serde_json::Value;
use std::collections::BTreeSet;
use std::process::Command;

/// The crates that hold ground truth.
const TRUTH_ROOMS: [&str; 5] = ["scene", "detector", "eval", "harness", "studies"];

fn metadata() -> Value {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/../../Cargo.toml");
    let output = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .args(["--manifest-path", manifest])
        .output()
        .unwrap_or_else(|e| panic!("cargo metadata: {e}"));
    assert!(
        output.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap_or_else(|e| panic!("cargo metadata: {e}"))
}

/// Every dependency of workspace package `name`: (dependency name, kind).
fn dependencies(metadata: &Value, name: &str) -> Vec<(String, String)> {
    let packages = metadata["packages"].as_array().cloned().unwrap_or_default();
    let package = packages
        .iter()
        .find(|p| p["name"] == name)
        .unwrap_or_else(|| panic!("no workspace package `{name}`"));
    package["dependencies"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|d| {
            let dep = d["name"].as_str().unwrap_or_default().to_string();
            let kind = d["kind"].as_str().unwrap_or("normal").to_string();
            (dep, kind)
        })
        .collect()
}

fn workspace_names(metadata: &Value) -> BTreeSet<String> {
    metadata["packages"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|p| p["name"].as_str().map(str::to_string))
        .collect()
}

/// The family crates: what the registry depends on, among the workspace's own crates.
fn families(metadata: &Value) -> Vec<String> {
    let ours = workspace_names(metadata);
    dependencies(metadata, "trackers")
        .into_iter()
        .filter(|(dep, kind)| kind == "normal" && ours.contains(dep) && dep != "track-api")
        .map(|(dep, _)| dep)
        .collect()
}

/// The truth-holding dependencies of `name`, as `dep (kind)`.
fn violations(metadata: &Value, name: &str) -> Vec<String> {
    dependencies(metadata, name)
        .into_iter()
        .filter(|(dep, _)| TRUTH_ROOMS.contains(&dep.as_str()))
        .map(|(dep, kind)| format!("{dep} ({kind})"))
        .collect()
}

#[test]
fn no_family_crate_can_name_ground_truth() {
    let metadata = metadata();
    let families = families(&metadata);
    assert!(
        families.iter().any(|f| f == "digiteyes") && families.iter().any(|f| f == "coarse-to-fine"),
        "the registry's families were not found: {families:?}"
    );
    for name in families.iter().map(String::as_str).chain(["track-api"]) {
        let bad = violations(&metadata, name);
        assert!(
            bad.is_empty(),
            "crate `{name}` depends on {} (ARCHITECTURE.md: tracker crates may not depend on \
             {TRUTH_ROOMS:?}; move the code that needs them to crates/studies or the harness)",
            bad.join(", ")
        );
    }
}

#[test]
fn the_rule_catches_a_truth_dependency() {
    // The check itself, on the harness (which must hold truth): it is reported.
    let metadata = metadata();
    let bad = violations(&metadata, "harness");
    assert!(
        bad.iter().any(|d| d.starts_with("scene")) && bad.iter().any(|d| d.starts_with("eval")),
        "{bad:?}"
    );
}
