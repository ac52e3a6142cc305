//! Every file in `tests/bad/` is malformed or implausible on purpose. Each must be refused
//! (never accepted, never a panic) with a message that names the file, contains every
//! substring its `# expect:` header lists (the field path and what a valid value is) and,
//! where its `# line:` header gives one, the line of the offending field.

use crate::common::{manifest_dir, toml_files};
use scene::Scenario;

struct Expectation {
    substrings: Vec<String>,
    line: Option<usize>,
}

fn expectation(text: &str) -> Option<Expectation> {
    let mut lines = text.lines();
    let expect = lines.next()?.strip_prefix("# expect: ")?;
    let line = lines.next()?.strip_prefix("# line: ")?;
    Some(Expectation {
        substrings: expect.split(" | ").map(str::to_string).collect(),
        line: line.trim().parse().ok(),
    })
}

#[test]
fn every_malformed_file_gets_a_clear_error_and_no_panic() {
    let files = toml_files(&manifest_dir().join("tests/bad"));
    assert!(files.len() >= 100, "the corpus has {} files", files.len());
    let mut problems = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        let Some(expect) = expectation(&text) else {
            problems.push(format!(
                "{}: no `# expect:` / `# line:` header",
                path.display()
            ));
            continue;
        };
        let outcome = std::panic::catch_unwind(|| Scenario::load(path));
        let message = match outcome {
            Err(_) => {
                problems.push(format!("{}: panicked", path.display()));
                continue;
            }
            Ok(Ok(_)) => {
                problems.push(format!("{}: was accepted", path.display()));
                continue;
            }
            Ok(Err(e)) => e.to_string(),
        };
        if !message.starts_with(&path.display().to_string()) {
            problems.push(format!(
                "{}: the message does not start with the file: {message}",
                path.display()
            ));
        }
        for s in &expect.substrings {
            if !message.contains(s.as_str()) {
                problems.push(format!("{}: missing `{s}` in: {message}", path.display()));
            }
        }
        if let Some(line) = expect.line {
            let at = format!("{}:{line}:", path.display());
            if !message.starts_with(&at) {
                problems.push(format!(
                    "{}: expected line {line} in: {message}",
                    path.display()
                ));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "{} problem(s):\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn unreadable_files_are_errors_naming_the_path() {
    let missing = manifest_dir().join("tests/bad/does-not-exist.toml");
    let e = Scenario::load(&missing)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("does-not-exist.toml") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn binary_garbage_is_refused_without_panic() {
    let dir_dir = crate::common::scratch("garbage");
    let dir = dir_dir.path();
    std::fs::create_dir_all(dir).expect("scratch folder");
    let path = dir.join("garbage.toml");
    std::fs::write(&path, [0xff_u8, 0xfe, 0x00, 0x41, 0x3d, 0x3d]).expect("write");
    let outcome = std::panic::catch_unwind(|| Scenario::load(&path));
    assert!(matches!(outcome, Ok(Err(_))), "garbage must give an error");
    let _ = std::fs::remove_dir_all(dir);
}
