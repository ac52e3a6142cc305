//! Helpers shared by the test modules.

use scene::Scenario;
use std::path::{Path, PathBuf};

/// The crate's folder.
pub fn manifest_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The repository's scenarios folder.
pub fn scenarios_dir() -> PathBuf {
    manifest_dir().join("../../scenarios")
}

/// A scenario from text, as if it were a file in `tests/` (models resolve through the
/// repository's robots/ folder).
pub fn scenario(text: &str) -> Result<Scenario, scene::ScenarioError> {
    Scenario::from_toml(&manifest_dir().join("tests").join("inline.toml"), text)
}

/// A fresh, empty scratch folder under the target's tmp dir.
/// A fresh temporary directory, removed when dropped.
pub fn scratch(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("artrack-scene-{name}-"))
        .tempdir()
        .unwrap_or_else(|e| panic!("temporary directory: {e}"))
}

/// Every `*.toml` directly in `dir`, sorted.
pub fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.retain(|p| p.extension().is_some_and(|e| e == "toml"));
    files.sort();
    files
}
