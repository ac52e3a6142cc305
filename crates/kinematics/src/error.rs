//! Errors of the kinematics room.
//!
//! Every variant carries what a user needs to fix the input: the file, the element (link,
//! joint, field) and the offending value, and its message says what to do.

use std::path::PathBuf;

/// Where a model came from, for messages: a file path or `<memory>`.
pub(crate) fn display_source(path: &std::path::Path) -> String {
    if path.as_os_str().is_empty() {
        "<memory>".to_string()
    } else {
        path.display().to_string()
    }
}

/// Errors raised while reading or building a model.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("{}: cannot read the file: {source}; check the path and permissions", display_source(.path))]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file asks for more than a reader's resource limit ([`crate::limits`]); refused
    /// before anything proportional to it is allocated.
    #[error("{}: {what} is {found} {unit}, beyond the limit of {limit} {unit}; the file is damaged or generated wrongly (raise the limit in LoadOptions if it really is that large)", display_source(.path))]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// What is counted.
        what: &'static str,
        /// The amount found.
        found: u64,
        /// The limit.
        limit: u64,
        /// Its unit.
        unit: &'static str,
    },
    /// The file's extension names no format artrack reads.
    #[error("{}: unknown model format; use a .urdf file or a DH table ending in .dh.toml", display_source(.path))]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// A DH TOML file did not parse or does not follow the schema.
    #[error("{}:{line}:{column}: {message}", display_source(.path))]
    Toml {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong, from the TOML parser or the schema.
        message: String,
    },
    /// The URDF XML did not parse.
    #[error("{}: malformed URDF: {message}; the file must be plain URDF XML with a <robot> root", display_source(.path))]
    Urdf {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A xacro file (macros or substitutions) was given where plain URDF is needed.
    #[error("{}{}: {what} is xacro, not plain URDF; expand it first (`xacro {} > robot.urdf`) and load the .urdf", display_source(.path), .line.map(|l| format!(":{l}")).unwrap_or_default(), display_source(.path))]
    Xacro {
        /// The file.
        path: PathBuf,
        /// 1-based line of the first xacro content, when known.
        line: Option<usize>,
        /// What was found (e.g. `the element <xacro:macro>`).
        what: String,
    },
    /// A feature of the format that artrack does not support.
    #[error("{}: {element}: {what} is not supported; {fix}", display_source(.path))]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// The element (e.g. `joint "elbow"`).
        element: String,
        /// What is unsupported.
        what: String,
        /// What to do instead.
        fix: String,
    },
    /// Two links or two joints share a name.
    #[error("{}: two {kind}s are named \"{name}\"; names must be unique", display_source(.path))]
    DuplicateName {
        /// The file.
        path: PathBuf,
        /// `link`, `joint`, `keypoint` or `material`.
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A reference to a link, joint or material that does not exist.
    #[error("{}: {element} refers to {kind} \"{name}\", which does not exist; {fix}", display_source(.path))]
    UnknownReference {
        /// The file.
        path: PathBuf,
        /// The element holding the reference.
        element: String,
        /// `link`, `joint` or `material`.
        kind: &'static str,
        /// The missing name.
        name: String,
        /// What to do.
        fix: String,
    },
    /// The joints do not form a tree.
    #[error("{}: the joints do not form a tree: {detail}; every link but the root needs exactly one parent joint and no chain may loop", display_source(.path))]
    NotATree {
        /// The file.
        path: PathBuf,
        /// Which links break it.
        detail: String,
    },
    /// A value is out of its valid range or not finite.
    #[error("{}: {element}: {field} = {value} is invalid; {fix}", display_source(.path))]
    InvalidValue {
        /// The file.
        path: PathBuf,
        /// The element (e.g. `joint "elbow"`).
        element: String,
        /// The field.
        field: String,
        /// The value as written.
        value: String,
        /// What a valid value looks like.
        fix: String,
    },
    /// A mesh file referenced by the model is unusable.
    #[error("{}: mesh \"{mesh}\": {message}", display_source(.path))]
    Mesh {
        /// The model file.
        path: PathBuf,
        /// The mesh reference as written.
        mesh: String,
        /// What is wrong and what to do.
        message: String,
    },
}

/// Errors in a state vector handed to forward kinematics, Jacobians or limit checks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    /// Wrong number of values.
    #[error(
        "the state has {got} values but model \"{model}\" needs {expected} ({names}); pass them in `kin info` order"
    )]
    WrongLength {
        /// The model.
        model: String,
        /// Values needed.
        expected: usize,
        /// Values given.
        got: usize,
        /// The names, comma separated.
        names: String,
    },
    /// A value is NaN or infinite.
    #[error("state value {index} ({name}) is {value}; every value must be finite")]
    NotFinite {
        /// Index in the state.
        index: usize,
        /// Its name.
        name: String,
        /// The value.
        value: f64,
    },
    /// The base quaternion is (nearly) zero and has no rotation.
    #[error(
        "the base quaternion (w, x, y, z) = {wxyz:?} has no direction; give a non-zero quaternion, e.g. 1,0,0,0"
    )]
    ZeroQuaternion {
        /// The components.
        wxyz: [f64; 4],
    },
}

/// Errors looking up links, joints or keypoints by name.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LookupError {
    /// No link has that name.
    #[error("model \"{model}\" has no link \"{name}\"; its links are: {known}")]
    Link {
        /// The model.
        model: String,
        /// The name asked for.
        name: String,
        /// The names it has.
        known: String,
    },
    /// No joint has that name.
    #[error("model \"{model}\" has no joint \"{name}\"; its joints are: {known}")]
    Joint {
        /// The model.
        model: String,
        /// The name asked for.
        name: String,
        /// The names it has.
        known: String,
    },
}
