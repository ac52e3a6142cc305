//! The bad-input corpus (tests/bad-inputs/, contract: docs/input-contract.md) through
//! `artrack check`: every file is refused with the message its folder's expected.toml names,
//! never a panic; each folder's valid file passes (so a refusal is about the flaw, not the
//! fixture); each format has at least ten cases. Tampered datasets are made here from a
//! freshly generated one, because their flaws are edits of real files.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::repo;

fn corpus() -> PathBuf {
    repo().join("tests/bad-inputs")
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Expected {
    format: String,
    #[serde(default)]
    valid: Vec<String>,
    case: Vec<Case>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    file: String,
    #[serde(default)]
    format: Option<String>,
    expect: String,
}

/// `artrack check` on `paths` as `format`: each path's line (`ok ...` or `error ...`).
fn check(format: &str, paths: &[PathBuf], extra: &[&str]) -> BTreeMap<PathBuf, String> {
    let out = Command::new(env!("CARGO_BIN_EXE_artrack"))
        .arg("check")
        .args(["--format", format])
        .args(extra)
        .args(paths)
        .current_dir(repo())
        .output()
        .unwrap_or_else(|e| panic!("artrack runs: {e}"));
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{format}: {stderr}");
    paths
        .iter()
        .map(|p| {
            let shown = format!(" {}: ", p.display());
            let mut lines = stdout.lines().skip_while(|l| !l.contains(&shown));
            let first = lines.next().unwrap_or_else(|| {
                panic!(
                    "{format}: no verdict for {}:\n{stdout}{stderr}",
                    p.display()
                )
            });
            // the verdict and its indented continuation lines
            let rest = lines.take_while(|l| l.starts_with("       "));
            let block = std::iter::once(first)
                .chain(rest)
                .collect::<Vec<_>>()
                .join("\n");
            (p.clone(), block)
        })
        .collect()
}

/// Runs one corpus folder; `extra` are arguments every check of it needs.
fn replay(folder: &str, extra: &[&str]) {
    let dir = corpus().join(folder);
    let text = std::fs::read_to_string(dir.join("expected.toml"))
        .unwrap_or_else(|e| panic!("{folder}/expected.toml: {e}"));
    let expected: Expected =
        toml::from_str(&text).unwrap_or_else(|e| panic!("{folder}/expected.toml: {e}"));
    assert!(
        expected.case.len() >= 10,
        "{folder}: {} cases, want 10",
        expected.case.len()
    );
    let listed: Vec<&str> = expected
        .case
        .iter()
        .map(|c| c.file.as_str())
        .chain(expected.valid.iter().map(String::as_str))
        .collect();
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{folder}: {e}")) {
        let name = entry.map(|e| e.file_name()).unwrap_or_default();
        let name = name.to_string_lossy();
        if name != "expected.toml" {
            assert!(
                listed.contains(&&*name),
                "{folder}/{name} has no expectation"
            );
        }
    }
    let valid: Vec<PathBuf> = expected.valid.iter().map(|f| dir.join(f)).collect();
    if !valid.is_empty() {
        for (path, line) in check(&expected.format, &valid, extra) {
            assert!(
                line.starts_with("ok "),
                "{} must pass: {line}",
                path.display()
            );
        }
    }
    let mut by_format: BTreeMap<&str, Vec<&Case>> = BTreeMap::new();
    for case in &expected.case {
        let format = case.format.as_deref().unwrap_or(&expected.format);
        by_format.entry(format).or_default().push(case);
    }
    for (format, cases) in by_format {
        let paths: Vec<PathBuf> = cases.iter().map(|c| dir.join(&c.file)).collect();
        let verdicts = check(format, &paths, extra);
        for (case, path) in cases.iter().zip(&paths) {
            let line = &verdicts[path];
            assert!(
                line.starts_with("error ") && line.contains(&case.expect),
                "{folder}/{}: expected an error containing {:?}, got:\n{line}",
                case.file,
                case.expect
            );
        }
    }
}

#[test]
fn scenario_files() {
    replay("scenario", &[]);
}

#[test]
fn suite_files() {
    replay("suite", &[]);
}

#[test]
fn urdf_files() {
    replay("urdf", &[]);
}

#[test]
fn dh_tables() {
    replay("dh", &[]);
}

#[test]
fn results_files() {
    replay("results", &[]);
}

#[test]
fn tolerances_files() {
    replay("tolerances", &[]);
}

#[test]
fn png_images() {
    replay("png", &[]);
}

#[test]
fn mesh_files() {
    replay("mesh", &[]);
}

/// A 4-frame dataset of the mouse-hand scenario (one camera), generated into `dir`.
fn generate(dir: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_artrack"))
        .args([
            "generate",
            "scenarios/mouse_hand_3d_mouse.toml",
            "--frames",
            "4",
            "--out",
        ])
        .arg(dir)
        .current_dir(repo())
        .output()
        .unwrap_or_else(|e| panic!("artrack runs: {e}"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn estimates_files_on_a_generated_dataset() {
    let temp = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let dataset = temp.path().join("dataset");
    generate(&dataset);
    let dataset = dataset.to_string_lossy().to_string();
    replay("estimates", &["--dataset", &dataset]);
}

/// Copies a dataset folder (two levels: scene folders and their image folders).
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap_or_else(|e| panic!("{e}"));
    for entry in std::fs::read_dir(from)
        .unwrap_or_else(|e| panic!("{e}"))
        .flatten()
    {
        let target = to.join(entry.file_name());
        if entry.path().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

/// Rewrites a JSON file of the dataset through `edit`.
fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{e}"));
    let mut value: serde_json::Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
    edit(&mut value);
    std::fs::write(path, value.to_string()).unwrap_or_else(|e| panic!("{e}"));
}

fn remove_key(key: &'static str) -> impl FnOnce(&mut serde_json::Value) {
    move |v| {
        v.as_object_mut().map(|m| m.remove(key));
    }
}

#[test]
fn tampered_datasets_name_the_file_and_the_flaw() {
    let temp = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let clean = temp.path().join("clean");
    generate(&clean);
    let verdict = check("dataset", std::slice::from_ref(&clean), &[]);
    assert!(verdict[&clean].starts_with("ok "), "{verdict:?}");
    type Tamper = Box<dyn Fn(&Path)>;
    let scene = |d: &Path| d.join("000000");
    let cases: Vec<(&str, Tamper, &str, &str)> = vec![
        (
            "truncated-depth",
            Box::new(move |d| {
                let p = scene(d).join("depth/000002.png");
                let bytes = std::fs::read(&p).unwrap_or_default();
                std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap_or_default();
            }),
            "depth/000002.png",
            "truncated",
        ),
        (
            "missing-rgb",
            Box::new(move |d| {
                std::fs::remove_file(scene(d).join("rgb/000001.png")).unwrap_or_default()
            }),
            "rgb/000001.png",
            "cannot read",
        ),
        (
            "missing-mask",
            Box::new(move |d| {
                std::fs::remove_file(scene(d).join("mask_visib/000003_000000.png"))
                    .unwrap_or_default()
            }),
            "mask_visib/000003_000000.png",
            "cannot read",
        ),
        (
            "gt-frame-missing",
            Box::new(move |d| edit_json(&scene(d).join("scene_gt.json"), remove_key("3"))),
            "scene_gt.json",
            "holds 3 frame(s) but the dataset has 4: 1 missing (first: 3)",
        ),
        (
            "artrack-gt-frame-missing",
            Box::new(move |d| edit_json(&scene(d).join("scene_gt_artrack.json"), remove_key("0"))),
            "scene_gt_artrack.json",
            "1 missing (first: 0)",
        ),
        (
            "camera-frame-extra",
            Box::new(move |d| {
                edit_json(&scene(d).join("scene_camera.json"), |v| {
                    let first = v["0"].clone();
                    v["7"] = first;
                })
            }),
            "scene_camera.json",
            "frame 7 is beyond the last",
        ),
        (
            "incomplete",
            Box::new(|d| {
                edit_json(&d.join("dataset_artrack.json"), |v| {
                    v["frames_complete"] = 2.into()
                })
            }),
            "dataset_artrack.json",
            "only 2 of 4 frames were written",
        ),
        (
            "wrong-format",
            Box::new(|d| {
                edit_json(&d.join("dataset_artrack.json"), |v| {
                    v["format"] = "bop/0".into()
                })
            }),
            "dataset_artrack.json",
            "format `bop/0` is not `artrack-bop/1`",
        ),
        (
            "header-damaged",
            Box::new(|d| {
                std::fs::write(d.join("dataset_artrack.json"), "{\"format\": ").unwrap_or_default()
            }),
            "dataset_artrack.json",
            "EOF while parsing",
        ),
        (
            "depth-is-8-bit",
            Box::new(move |d| {
                let src = d.join("000000/mask_visib/000000_000000.png");
                let dst = scene(d).join("depth/000000.png");
                std::fs::copy(src, dst).unwrap_or_default();
            }),
            "depth/000000.png",
            "16-bit grey",
        ),
        (
            "wrong-folder",
            Box::new(|d| {
                edit_json(&d.join("dataset_artrack.json"), |v| {
                    v["cameras"][0]["scene_folder"] = "camera0".into()
                })
            }),
            "dataset_artrack.json",
            "names folder `camera0`",
        ),
    ];
    for (name, tamper, file, message) in &cases {
        let dir = temp.path().join(name);
        copy_dir(&clean, &dir);
        tamper(&dir);
        let line = &check("dataset", std::slice::from_ref(&dir), &[])[&dir];
        assert!(
            line.starts_with("error ") && line.contains(file) && line.contains(message),
            "{name}: expected {file}: ...{message}..., got:\n{line}"
        );
    }
    // `score` runs the same check before it reads estimates
    let dir = temp.path().join("truncated-depth");
    let estimates = temp.path().join("estimates.json");
    std::fs::write(
        &estimates,
        r#"{"format": "artrack-estimates/1", "tracker": "t", "frames": []}"#,
    )
    .unwrap_or_default();
    let out = Command::new(env!("CARGO_BIN_EXE_artrack"))
        .arg("score")
        .args([&dir, &estimates])
        .current_dir(repo())
        .output()
        .unwrap_or_else(|e| panic!("artrack runs: {e}"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("depth/000002.png"),
        "{stderr}"
    );
}

/// Every fuzzer find and corpus file under tests/fuzz/<target>/ (fuzz/README.md) parses to
/// a verdict, `Ok` or `Err`, without a panic: the finds stay fixed on stable CI.
#[test]
fn fuzz_finds_replay_without_panicking() {
    let root = repo().join("tests/fuzz");
    let mut replayed = 0;
    for target in harness::fuzzing::TARGETS {
        let Ok(entries) = std::fs::read_dir(root.join(target)) else {
            continue;
        };
        for entry in entries.flatten() {
            let data = std::fs::read(entry.path()).unwrap_or_else(|e| panic!("{e}"));
            let verdict = std::panic::catch_unwind(|| harness::fuzzing::parse(target, &data));
            assert!(
                verdict.is_ok(),
                "{target}: {} panics",
                entry.path().display()
            );
            replayed += 1;
        }
    }
    // the committed corpus holds at least the seed files of every target
    assert!(
        replayed >= harness::fuzzing::TARGETS.len(),
        "{replayed} files"
    );
}
