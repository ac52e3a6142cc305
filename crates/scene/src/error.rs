//! Errors of this crate. Every message names the file and, where the input has one, the line,
//! column and field, and says what a valid value looks like.

use std::fmt;
use std::path::PathBuf;

/// Where in a scenario file something is: file, 1-based line and column (0 when unknown).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The scenario file.
    pub file: PathBuf,
    /// 1-based line, 0 when unknown.
    pub line: usize,
    /// 1-based column, 0 when unknown.
    pub column: usize,
}

impl Location {
    /// A location that only names the file.
    pub fn file(file: impl Into<PathBuf>) -> Self {
        Self {
            file: file.into(),
            line: 0,
            column: 0,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column)?;
        }
        Ok(())
    }
}

/// Two things that must not inter-penetrate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Collider {
    /// Shape `shape` (index in the link's collision shapes) of a body link.
    Link {
        /// Link name.
        link: String,
        /// Index of the shape on the link.
        shape: usize,
        /// Shape type (`cylinder`, ...).
        kind: &'static str,
    },
    /// A scene object (occluder or distractor).
    Object {
        /// Object name.
        name: String,
    },
    /// The table.
    Table,
    /// The floor plane.
    Floor,
}

impl fmt::Display for Collider {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Collider::Link { link, shape, kind } => {
                write!(f, "link \"{link}\" ({kind} shape {shape})")
            }
            Collider::Object { name } => write!(f, "object \"{name}\""),
            Collider::Table => write!(f, "the table"),
            Collider::Floor => write!(f, "the floor"),
        }
    }
}

/// Two shapes of a scenario inter-penetrate at some frame.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "{}: frame {frame} (t = {time_s:.3} s): {first} and {second} inter-penetrate by {depth_mm:.2} mm (allowed {tolerance_mm:.2} mm); change the motion or the object placement, or list the pair in plausibility.allowed_contacts if the contact is intended",
    file.display()
)]
pub struct Penetration {
    /// The scenario file.
    pub file: PathBuf,
    /// Frame index.
    pub frame: usize,
    /// Time of the frame.
    pub time_s: f64,
    /// First shape.
    pub first: Collider,
    /// Second shape.
    pub second: Collider,
    /// Penetration depth (mm).
    pub depth_mm: f64,
    /// The tolerance in force (mm).
    pub tolerance_mm: f64,
}

/// Why a scenario cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {}: {source}; check the path", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// TOML syntax, a wrong type, an unknown or a missing field (reported by the parser).
    #[error("{at}: {field}: {message}")]
    Syntax {
        /// Where.
        at: Location,
        /// The field path, e.g. `camera[1].fx` (`(file)` for the top level).
        field: String,
        /// The parser's message (it lists the valid fields or variants).
        message: String,
    },
    /// A value parsed but is not acceptable.
    #[error("{at}: {field} = {value} is invalid: {fix}")]
    Invalid {
        /// Where.
        at: Location,
        /// The field path.
        field: String,
        /// The offending value as written (or a summary).
        value: String,
        /// What a valid value looks like.
        fix: String,
    },
    /// The body model could not be loaded.
    #[error("{at}: body.model: {source}")]
    Model {
        /// Where the model is named.
        at: Location,
        /// The loader's error.
        source: Box<kinematics::ModelError>,
    },
    /// A camera is impossible.
    #[error("{at}: {field}: {source}")]
    Camera {
        /// Where.
        at: Location,
        /// The camera's field path.
        field: String,
        /// The camera model's error.
        source: Box<kinematics::CameraError>,
    },
    /// A mesh file could not be used.
    #[error("{at}: {field}: {message}")]
    Mesh {
        /// Where.
        at: Location,
        /// The field path.
        field: String,
        /// What is wrong with the mesh.
        message: String,
    },
    /// Ground-truth motion leaves a joint's limits.
    #[error(
        "{}: frame {frame} (t = {time_s:.3} s): {param} = {value:.6} leaves its limits [{lower:.6}, {upper:.6}] (radians or metres); change the keyframes or scripts (a cubic spline can overshoot: try interpolation = \"minimum_jerk\")",
        file.display()
    )]
    JointLimit {
        /// The scenario file.
        file: PathBuf,
        /// Frame index.
        frame: usize,
        /// Time of the frame.
        time_s: f64,
        /// State parameter.
        param: String,
        /// Its value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// Two shapes inter-penetrate at some frame.
    #[error("{0}")]
    Penetration(Box<Penetration>),
    /// A reach script's target cannot be reached.
    #[error(
        "{at}: motion.script[{script}] (reach): the target of link \"{link}\" is {miss_mm:.1} mm (position) / {miss_deg:.1} deg (orientation) away at best; move the target closer, drop target_rpy or allow more joints"
    )]
    Unreachable {
        /// Where the script is.
        at: Location,
        /// Script index.
        script: usize,
        /// The link that reaches.
        link: String,
        /// Remaining position error (mm).
        miss_mm: f64,
        /// Remaining orientation error (degrees).
        miss_deg: f64,
    },
    /// The motion produced an unusable state (not finite).
    #[error("{}: frame {frame}: the ground-truth motion gives an invalid state: {message}", file.display())]
    Motion {
        /// The scenario file.
        file: PathBuf,
        /// Frame index.
        frame: usize,
        /// What is wrong.
        message: String,
    },
    /// The physics simulation produced something unusable (a body flew away or became NaN).
    #[error("{}: physics: {message}", file.display())]
    Physics {
        /// The scenario file.
        file: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// Why rendering or writing a dataset failed.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The output folder exists and holds files.
    #[error(
        "{} already holds files; choose an empty or new folder (nothing was written)",
        dir.display()
    )]
    NotEmpty {
        /// The folder.
        dir: PathBuf,
    },
    /// A file or folder could not be written.
    #[error("cannot write {}: {source}; {frames_written} frame(s) were written completely before this and are kept", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
        /// Frames already complete on disk.
        frames_written: usize,
    },
    /// An image could not be encoded.
    #[error("{source}; {frames_written} frame(s) were written completely before this and are kept")]
    Png {
        /// The PNG writer's error (it names the file).
        source: vision::io::PngError,
        /// Frames already complete on disk.
        frames_written: usize,
    },
    /// A frame index is out of range.
    #[error("frame {frame} does not exist: the scenario has {frames} frame(s) (0..{frames})")]
    NoSuchFrame {
        /// The index asked for.
        frame: usize,
        /// The frame count.
        frames: usize,
    },
    /// The rendered sequence does not belong to this scenario.
    #[error(
        "the rendered sequence has {got} frame(s) x {got_cameras} camera(s) but the scenario has {expected} x {expected_cameras}; render it from this scenario"
    )]
    Mismatch {
        /// Frames in the sequence.
        got: usize,
        /// Cameras in the sequence.
        got_cameras: usize,
        /// Frames in the scenario.
        expected: usize,
        /// Cameras in the scenario.
        expected_cameras: usize,
    },
    /// The thread pool could not be built.
    #[error("cannot start {threads} render thread(s): {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// What rayon said.
        message: String,
    },
    /// glTF export failed.
    #[error("glTF export to {}: {message}", path.display())]
    Gltf {
        /// The output file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}
