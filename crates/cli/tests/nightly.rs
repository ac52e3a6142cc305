//! The nightly job: .github/workflows/nightly.yml is a valid workflow (the parts of GitHub's
//! workflow schema it uses) and runs exactly the commands of the justfile's `nightly` recipe.

use yaml_rust2::{Yaml, YamlLoader};

fn repo_file(path: &str) -> String {
    let path = crate::repo().join(path);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn workflow() -> Yaml {
    let docs = YamlLoader::load_from_str(&repo_file(".github/workflows/nightly.yml"))
        .unwrap_or_else(|e| panic!("nightly.yml does not parse: {e}"));
    assert_eq!(docs.len(), 1, "one YAML document");
    docs.into_iter().next().unwrap_or(Yaml::Null)
}

/// The lines of a justfile recipe (its indented body).
fn recipe(name: &str) -> Vec<String> {
    let text = repo_file("justfile");
    let mut lines = text
        .lines()
        .skip_while(|l| !l.starts_with(&format!("{name}:")));
    lines.next().unwrap_or_else(|| panic!("no `{name}` recipe"));
    lines
        .take_while(|l| l.starts_with("    "))
        .map(|l| l.trim().to_string())
        .collect()
}

fn keys(y: &Yaml) -> Vec<String> {
    y.as_hash()
        .map(|h| {
            h.keys()
                .filter_map(|k| k.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn the_workflow_is_valid_and_scheduled_and_manual() {
    let w = workflow();
    for key in keys(&w) {
        // the top-level keys GitHub's workflow schema allows
        assert!(
            [
                "name",
                "run-name",
                "on",
                "permissions",
                "env",
                "defaults",
                "concurrency",
                "jobs"
            ]
            .contains(&key.as_str()),
            "unknown top-level key {key}"
        );
    }
    let on = &w["on"];
    let crons = on["schedule"]
        .as_vec()
        .unwrap_or_else(|| panic!("no on.schedule list"));
    assert!(!crons.is_empty());
    for c in crons {
        let cron = c["cron"]
            .as_str()
            .unwrap_or_else(|| panic!("schedule entry without cron"));
        assert_eq!(cron.split_whitespace().count(), 5, "cron `{cron}`");
    }
    assert!(
        !on["workflow_dispatch"].is_badvalue(),
        "no workflow_dispatch"
    );
    let jobs = w["jobs"].as_hash().unwrap_or_else(|| panic!("no jobs"));
    assert!(!jobs.is_empty());
    for (id, job) in jobs {
        let id = id.as_str().unwrap_or_default();
        assert!(job["runs-on"].as_str().is_some(), "job {id}: runs-on");
        let steps = job["steps"]
            .as_vec()
            .unwrap_or_else(|| panic!("job {id}: steps"));
        for step in steps {
            let (uses, run) = (step["uses"].as_str(), step["run"].as_str());
            assert!(
                uses.is_some() != run.is_some(),
                "job {id}: a step has `uses` or `run`"
            );
            if let Some(uses) = uses {
                assert!(uses.contains('@'), "action `{uses}` without a version");
            }
        }
    }
}

#[test]
fn the_workflow_runs_the_just_nightly_commands_and_keeps_the_artifacts() {
    let w = workflow();
    let steps = w["jobs"]["suite"]["steps"]
        .as_vec()
        .cloned()
        .unwrap_or_default();
    let runs: Vec<String> = steps
        .iter()
        .filter_map(|s| s["run"].as_str())
        .flat_map(|r| r.lines().map(|l| l.trim().to_string()).collect::<Vec<_>>())
        .filter(|l| !l.is_empty())
        .collect();
    assert_eq!(runs, recipe("nightly"));
    assert!(
        runs.iter()
            .any(|r| r.contains(" compare results/baseline.json "))
    );
    let upload = steps
        .iter()
        .find(|s| {
            s["uses"]
                .as_str()
                .is_some_and(|u| u.starts_with("actions/upload-artifact@"))
        })
        .unwrap_or_else(|| panic!("no upload-artifact step"));
    assert_eq!(
        upload["if"].as_str(),
        Some("always()"),
        "artifacts kept when compare fails"
    );
    let paths = upload["with"]["path"].as_str().unwrap_or_default();
    for file in [
        "report.html",
        "results.json",
        "dashboard-smaller.json",
        "dashboard-bigger.json",
    ] {
        assert!(
            paths.contains(&format!("results/latest/{file}")),
            "{file} not uploaded"
        );
    }
}
