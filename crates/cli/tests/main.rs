//! End-to-end tests of the `artrack` binary: JSON formats users script against, and bad input
//! giving one clear message and a non-zero exit, never a panic.

mod bad_inputs;
mod deploy;
mod gestures;
mod kin;
mod mouse;
mod nightly;
mod resume;
mod studies;
mod suite;

/// The repository root: the binary runs there, as a user's shell would.
pub(crate) fn repo() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `artrack ARGS` run in the repository root.
pub(crate) fn artrack(args: &[&str]) -> std::process::Output {
    artrack_in(&repo(), args)
}

/// `artrack ARGS` run in `dir`.
pub(crate) fn artrack_in(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_artrack"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| panic!("artrack runs: {e}"))
}

/// The standard output of `artrack ARGS` in the repository root, which must succeed.
pub(crate) fn ok(args: &[&str]) -> String {
    ok_in(&repo(), args)
}

/// The standard output of `artrack ARGS` in `dir`, which must succeed.
pub(crate) fn ok_in(dir: &std::path::Path, args: &[&str]) -> String {
    let out = artrack_in(dir, args);
    assert!(
        out.status.success(),
        "{args:?}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// A fresh temporary directory named `artrack-cli-NAME-...`, removed when dropped.
pub(crate) fn temp(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("artrack-cli-{name}-"))
        .tempdir()
        .unwrap_or_else(|e| panic!("temporary directory: {e}"))
}
