//! The recipes for running past one machine (deploy/): a Slurm job array, a Kubernetes Indexed
//! Job and a GitHub Actions matrix agree on the shard count and all go through
//! deploy/run-shard.sh, which is run here as each scheduler would (its index variable set),
//! and whose shards `artrack merge` joins into the unsharded run's results.

use std::path::Path;
use std::process::Command;
use yaml_rust2::{Yaml, YamlLoader};

use crate::{ok_in, repo};

fn text(path: &str) -> String {
    std::fs::read_to_string(repo().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn yaml(path: &str) -> Yaml {
    YamlLoader::load_from_str(&text(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .into_iter()
        .next()
        .unwrap_or(Yaml::Null)
}

/// The shard count every recipe must agree on.
const SHARDS: i64 = 4;

#[test]
fn the_recipes_agree_on_the_shards() {
    // Kubernetes: an Indexed Job with one completion per shard, SHARD_COUNT set to match
    let job = yaml("deploy/kubernetes/artrack-shards.yaml");
    assert_eq!(job["kind"].as_str(), Some("Job"));
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"].as_str(), Some("Indexed"));
    assert_eq!(spec["completions"].as_i64(), Some(SHARDS));
    assert_eq!(spec["parallelism"].as_i64(), Some(SHARDS));
    let container = &spec["template"]["spec"]["containers"][0];
    assert_eq!(
        container["command"][0].as_str(),
        Some("deploy/run-shard.sh")
    );
    let env = container["env"].as_vec().cloned().unwrap_or_default();
    let count = env
        .iter()
        .find(|e| e["name"].as_str() == Some("SHARD_COUNT"))
        .and_then(|e| e["value"].as_str())
        .and_then(|v| v.parse::<i64>().ok());
    assert_eq!(count, Some(SHARDS));
    // Slurm: an array 0..N-1, SHARD_COUNT = N, run-shard.sh
    let sbatch = text("deploy/slurm/artrack-shards.sbatch");
    assert!(
        sbatch.contains(&format!("#SBATCH --array=0-{}", SHARDS - 1)),
        "{sbatch}"
    );
    assert!(sbatch.contains(&format!("export SHARD_COUNT={SHARDS}")));
    assert!(sbatch.contains("deploy/run-shard.sh"));
    // GitHub Actions: a matrix 0..N-1, SHARD_COUNT = N, run-shard.sh, then artrack merge
    let w = yaml(".github/workflows/sharded.yml");
    let shard = &w["jobs"]["shard"];
    let matrix: Vec<i64> = shard["strategy"]["matrix"]["shard"]
        .as_vec()
        .map(|v| v.iter().filter_map(Yaml::as_i64).collect())
        .unwrap_or_default();
    assert_eq!(matrix, (0..SHARDS).collect::<Vec<_>>());
    assert_eq!(shard["env"]["SHARD_COUNT"].as_i64(), Some(SHARDS));
    let runs = |job: &Yaml| -> Vec<String> {
        job["steps"]
            .as_vec()
            .map(|s| {
                s.iter()
                    .filter_map(|s| s["run"].as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    };
    assert!(runs(shard).iter().any(|r| r == "deploy/run-shard.sh"));
    assert!(
        runs(&w["jobs"]["merge"])
            .iter()
            .any(|r| r.contains(" merge results/shards/shard-*"))
    );
}

/// A results.json's runs without their timings, as JSON values.
fn runs_without_timings(path: &Path) -> Vec<serde_json::Value> {
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(path).expect("results.json")).expect("json");
    let mut runs = doc["runs"].as_array().cloned().unwrap_or_default();
    for r in &mut runs {
        if let Some(m) = r["metrics"].as_object_mut() {
            m.retain(|k, _| eval::metric_spec(k).is_none_or(|s| s.timing.is_none()));
        }
    }
    runs
}

#[test]
fn shards_run_as_each_scheduler_would_and_merge_into_the_whole() {
    let tmp = tempfile::tempdir().expect("temporary directory");
    let small = [
        "--scenarios",
        "mouse_hand_3d_mouse,hand20_finger_flex_side",
        "--trackers",
        "frozen,oracle",
        "--frames",
        "4",
    ];
    let whole = tmp.path().join("whole");
    let mut args = vec!["run", "--quiet", "--out", whole.to_str().expect("utf-8")];
    args.extend(small);
    ok_in(&repo(), &args);
    let shards = tmp.path().join("shards");
    for (index, variable) in [(0, "SLURM_ARRAY_TASK_ID"), (1, "JOB_COMPLETION_INDEX")] {
        let status = Command::new(repo().join("deploy/run-shard.sh"))
            .args(small)
            .current_dir(repo())
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .env_remove("SHARD_INDEX")
            .env(variable, index.to_string())
            .env("SHARD_COUNT", "2")
            .env("SHARD_OUT", &shards)
            .env("ARTRACK", env!("CARGO_BIN_EXE_artrack"))
            .status()
            .expect("run-shard.sh runs");
        assert!(status.success(), "shard {index} via {variable}");
    }
    let merged = tmp.path().join("merged");
    let out = ok_in(
        &repo(),
        &[
            "merge",
            shards.join("shard-1").to_str().expect("utf-8"),
            shards.join("shard-0").to_str().expect("utf-8"),
            "--out",
            merged.to_str().expect("utf-8"),
        ],
    );
    // 2 scenarios x 3 seeds (the default suite's) x 2 trackers; each shard holds seeds of
    // both scenarios, not in a row
    assert!(out.contains("12 runs of 2 shards merged"), "{out}");
    assert_eq!(
        runs_without_timings(&merged.join("results.json")),
        runs_without_timings(&whole.join("results.json"))
    );
    // without an index the script says what to set
    let out = Command::new(repo().join("deploy/run-shard.sh"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .env_remove("SHARD_INDEX")
        .output()
        .expect("run-shard.sh runs");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("JOB_COMPLETION_INDEX"));
}
