//! `artrack kin ...`: inspect a model, its forward kinematics and Jacobians, and check every
//! analytic Jacobian against central finite differences.
//!
//! Robot descriptions as ROS users ship them load here: `package://` meshes are found through
//! `--package-path`, `ROS_PACKAGE_PATH`, `AMENT_PREFIX_PATH` and the URDF's ancestors, and a
//! mesh that cannot be used is skipped with a warning on stderr (none of these commands needs
//! meshes); `--no-meshes` reads none.

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use kinematics::{
    LinkId, LoadOptions, MeshPolicy, Model, PackagePath, Wrt, check_jacobians, load_model_with,
};
use nalgebra::Point3;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Largest finite-difference disagreement `kin check` accepts.
const CHECK_TOLERANCE: f64 = 1e-6;

#[derive(Subcommand)]
pub enum KinCommand {
    /// List a model's links, joints, keypoints and its state layout with limits.
    Info {
        #[command(flatten)]
        model: ModelArg,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Print world_from_link (4 x 4, metres) of every link at a state.
    Fk {
        #[command(flatten)]
        model: ModelArg,
        #[command(flatten)]
        state: StateArg,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Print a link's 6 x n frame Jacobian (linear rows first), or with --point the 3 x n
    /// Jacobian of a point fixed to the link, in world coordinates.
    Jacobian {
        #[command(flatten)]
        model: ModelArg,
        #[command(flatten)]
        state: StateArg,
        /// The link's name (see `kin info`).
        #[arg(long)]
        link: String,
        /// A point fixed to the link, in the link's frame (metres): X,Y,Z.
        #[arg(
            long,
            value_name = "X,Y,Z",
            value_delimiter = ',',
            allow_negative_numbers = true
        )]
        point: Option<Vec<f64>>,
        /// Columns with respect to the raw state (quaternion components) or the tangent space
        /// (6-DOF base increment).
        #[arg(long, value_enum, default_value_t = WrtArg::Raw)]
        wrt: WrtArg,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Compare every analytic Jacobian (points and frames, raw and tangent) with central
    /// finite differences at random in-limit states and print the worst error.
    Check {
        /// Models to check (URDF or DH files).
        models: Vec<PathBuf>,
        #[command(flatten)]
        meshes: MeshArgs,
        /// Check every model in the robots/ folder.
        #[arg(long)]
        all: bool,
        /// Random states per model.
        #[arg(long, default_value_t = 20)]
        samples: usize,
        /// Seed of the random states.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Write a model as URDF (DH tails become fixed joints, so link frames are preserved).
    ExportUrdf {
        #[command(flatten)]
        model: ModelArg,
    },
}

/// A model file, optionally mirrored.
#[derive(Args)]
pub struct ModelArg {
    /// A URDF file or a DH table (*.dh.toml).
    model: PathBuf,
    /// Mirror the model through its root's x-z plane (a left hand from a right hand).
    #[arg(long)]
    mirror: bool,
    #[command(flatten)]
    meshes: MeshArgs,
}

/// Where meshes are found and whether they are read.
#[derive(Args)]
pub struct MeshArgs {
    /// Where `package://NAME/...` meshes are: NAME=DIR (DIR is package NAME's folder) or DIR
    /// (a package folder, or a folder holding packages). Repeatable; searched before
    /// ROS_PACKAGE_PATH, AMENT_PREFIX_PATH (PREFIX/share/NAME) and the URDF's ancestors.
    #[arg(long = "package-path", value_name = "[NAME=]DIR")]
    package_paths: Vec<PackagePath>,
    /// Read no mesh file (kinematics only).
    #[arg(long)]
    no_meshes: bool,
    /// Allow absolute mesh paths (/x.stl, file:///x.stl), refused by default.
    #[arg(long)]
    allow_absolute_mesh_paths: bool,
    /// Most links a model may have (a guard against damaged or generated files).
    #[arg(long, default_value_t = kinematics::limits::MAX_LINKS)]
    max_links: usize,
}

impl MeshArgs {
    /// The load options; `lenient`: skip (and warn about) meshes that cannot be used.
    fn options(&self, lenient: bool) -> LoadOptions {
        LoadOptions {
            package_paths: self.package_paths.clone(),
            allow_absolute_mesh_paths: self.allow_absolute_mesh_paths,
            meshes: if self.no_meshes {
                MeshPolicy::Skip
            } else if lenient {
                MeshPolicy::SkipUnusable
            } else {
                MeshPolicy::Required
            },
            limits: kinematics::options::ReaderLimits {
                max_links: self.max_links,
                ..Default::default()
            },
        }
        .with_ros_environment()
    }
}

/// A state given on the command line.
#[derive(Args)]
pub struct StateArg {
    /// State values in `kin info` order, comma separated: radians, metres, the quaternion as
    /// w,x,y,z. Default: the neutral state.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    q: Option<Vec<f64>>,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum WrtArg {
    /// The raw state parameters.
    Raw,
    /// The tangent space.
    Tangent,
}

pub fn run(cmd: KinCommand) -> Result<ExitCode> {
    match cmd {
        KinCommand::Info { model, json } => info(&load_arg(&model, true)?, json),
        KinCommand::Fk { model, state, json } => {
            let m = load_arg(&model, true)?;
            fk(&m, &state_of(&m, &state)?, json)
        }
        KinCommand::Jacobian {
            model,
            state,
            link,
            point,
            wrt,
            json,
        } => {
            let m = load_arg(&model, true)?;
            let q = state_of(&m, &state)?;
            let wrt = match wrt {
                WrtArg::Raw => Wrt::Raw,
                WrtArg::Tangent => Wrt::Tangent,
            };
            jacobian(&m, &q, &link, point.as_deref(), wrt, json)
        }
        KinCommand::Check {
            models,
            meshes,
            all,
            samples,
            seed,
        } => check(models, &meshes.options(true), all, samples, seed),
        KinCommand::ExportUrdf { model } => {
            crate::emit(&kinematics::urdf::to_urdf_string(&load_arg(&model, false)?))?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Loads a model, printing one warning on stderr per mesh that was skipped.
fn load(path: &Path, options: &LoadOptions) -> Result<Model> {
    let loaded = load_model_with(path, options)?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    Ok(loaded.model)
}

/// `lenient`: meshes that cannot be used are skipped with a warning (commands that need
/// only the kinematics).
fn load_arg(arg: &ModelArg, lenient: bool) -> Result<Model> {
    let m = load(&arg.model, &arg.meshes.options(lenient))?;
    Ok(if arg.mirror { m.mirrored() } else { m })
}

fn state_of(model: &Model, arg: &StateArg) -> Result<Vec<f64>> {
    let q = arg.q.clone().unwrap_or_else(|| model.layout().neutral());
    model.layout().validate(&q).context("--q")?;
    Ok(q)
}

/// A limit for JSON: `null` when unbounded.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

#[derive(Serialize)]
struct InfoJson {
    model: String,
    state: Vec<ParamJson>,
    links: Vec<String>,
    joints: Vec<JointJson>,
    keypoints: Vec<KeypointJson>,
}

#[derive(Serialize)]
struct ParamJson {
    name: String,
    lower: Option<f64>,
    upper: Option<f64>,
}

#[derive(Serialize)]
struct JointJson {
    name: String,
    #[serde(rename = "type")]
    joint_type: String,
    parent: String,
    child: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    mimic: Option<MimicJson>,
}

#[derive(Serialize)]
struct MimicJson {
    joint: String,
    multiplier: f64,
    offset: f64,
}

#[derive(Serialize)]
struct KeypointJson {
    name: String,
    link: String,
    xyz: [f64; 3],
}

fn info(m: &Model, json: bool) -> Result<ExitCode> {
    let doc = InfoJson {
        model: m.name().to_string(),
        state: m
            .layout()
            .params()
            .iter()
            .map(|p| ParamJson {
                name: p.name.clone(),
                lower: finite(p.lower),
                upper: finite(p.upper),
            })
            .collect(),
        links: m.links().iter().map(|l| l.name.clone()).collect(),
        joints: m
            .joints()
            .iter()
            .map(|j| JointJson {
                name: j.name.clone(),
                joint_type: j.joint_type.name().to_string(),
                parent: m.link(j.parent).name.clone(),
                child: m.link(j.child).name.clone(),
                mimic: j.mimic.as_ref().map(|mm| MimicJson {
                    joint: m.joint(mm.joint).name.clone(),
                    multiplier: mm.multiplier,
                    offset: mm.offset,
                }),
            })
            .collect(),
        keypoints: m
            .keypoints()
            .iter()
            .map(|k| KeypointJson {
                name: k.name.clone(),
                link: m.link(k.link).name.clone(),
                xyz: [k.point_in_link.x, k.point_in_link.y, k.point_in_link.z],
            })
            .collect(),
    };
    if json {
        outln!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(ExitCode::SUCCESS);
    }
    outln!(
        "model {} ({}), base {:?}",
        m.name(),
        m.source().display(),
        m.base()
    );
    outln!(
        "{} links, {} joints, {} state values ({} tangent), {} keypoints\n",
        m.links().len(),
        m.joints().len(),
        m.layout().len(),
        m.layout().tangent_len(),
        m.keypoints().len()
    );
    outln!("state (pass --q in this order):");
    for (i, p) in m.layout().params().iter().enumerate() {
        let (unit, scale) = if p.kind.is_angle() {
            ("deg", 180.0 / std::f64::consts::PI)
        } else {
            ("", 1.0)
        };
        let fmt = |v: f64| {
            if v.is_finite() {
                format!("{:.2}", v * scale)
            } else {
                "-".into()
            }
        };
        outln!(
            "  {i:>3} {:<28} [{:>8}, {:>8}] {unit}",
            p.name,
            fmt(p.lower),
            fmt(p.upper)
        );
    }
    outln!("\njoints:");
    for j in &doc.joints {
        let mimic = j
            .mimic
            .as_ref()
            .map(|mm| {
                format!(
                    "  (mimics {} x {} + {})",
                    mm.joint, mm.multiplier, mm.offset
                )
            })
            .unwrap_or_default();
        outln!(
            "  {:<26} {:<10} {} -> {}{mimic}",
            j.name,
            j.joint_type,
            j.parent,
            j.child
        );
    }
    outln!("\nkeypoints:");
    for k in &doc.keypoints {
        outln!(
            "  {:<26} on {:<24} at [{:.4}, {:.4}, {:.4}] m",
            k.name,
            k.link,
            k.xyz[0],
            k.xyz[1],
            k.xyz[2]
        );
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Serialize)]
struct FkJson {
    links: Vec<LinkPoseJson>,
}

#[derive(Serialize)]
struct LinkPoseJson {
    name: String,
    world_from_link: [[f64; 4]; 4],
}

fn fk(m: &Model, q: &[f64], json: bool) -> Result<ExitCode> {
    let poses = m.forward(q)?;
    let doc = FkJson {
        links: m
            .links()
            .iter()
            .enumerate()
            .map(|(i, l)| LinkPoseJson {
                name: l.name.clone(),
                world_from_link: kinematics::pose::to_rows(poses.world_from_link(LinkId(i))),
            })
            .collect(),
    };
    if json {
        outln!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        for l in &doc.links {
            outln!("{}:", l.name);
            for row in &l.world_from_link {
                outln!(
                    "  [{:>10.6} {:>10.6} {:>10.6} {:>10.6}]",
                    row[0],
                    row[1],
                    row[2],
                    row[3]
                );
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Serialize)]
struct JacobianJson {
    rows: usize,
    cols: usize,
    columns: Vec<String>,
    data: Vec<Vec<f64>>,
}

fn jacobian(
    m: &Model,
    q: &[f64],
    link: &str,
    point: Option<&[f64]>,
    wrt: Wrt,
    json: bool,
) -> Result<ExitCode> {
    let link = m.link_id(link)?;
    let poses = m.forward(q)?;
    let matrix: nalgebra::DMatrix<f64> = match point {
        Some(p) => {
            let [x, y, z] = p else {
                bail!("--point takes three numbers X,Y,Z")
            };
            let world = poses.point_in_world(link, &Point3::new(*x, *y, *z));
            let j = m.point_jacobian(&poses, link, &world, wrt);
            nalgebra::DMatrix::from_column_slice(3, j.ncols(), j.as_slice())
        }
        None => {
            let j = m.frame_jacobian(&poses, link, wrt);
            nalgebra::DMatrix::from_column_slice(6, j.ncols(), j.as_slice())
        }
    };
    let doc = JacobianJson {
        rows: matrix.nrows(),
        cols: matrix.ncols(),
        columns: m.layout().column_names(wrt),
        data: matrix
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
    };
    if json {
        outln!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        for (c, name) in doc.columns.iter().enumerate() {
            let col: Vec<String> = (0..doc.rows)
                .map(|r| format!("{:>10.6}", doc.data[r][c]))
                .collect();
            outln!("{name:<28} {}", col.join(" "));
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The robots/ folder: beside the current directory, or found from the binary's source tree.
fn robots_dir() -> Result<PathBuf> {
    let here = PathBuf::from("robots");
    if here.is_dir() {
        return Ok(here);
    }
    let source_tree = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    if source_tree.is_dir() {
        return Ok(source_tree);
    }
    bail!("no robots/ folder here; run from the repository root or name the models")
}

pub fn shipped_models() -> Result<Vec<PathBuf>> {
    let dir = robots_dir()?;
    let mut models: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            let n = p.to_string_lossy();
            n.ends_with(".urdf") || n.ends_with(".dh.toml")
        })
        .collect();
    models.sort();
    Ok(models)
}

/// The file name a check line starts with: several files may share one model name (the
/// seated-user subjects are all `seated_user`).
fn model_file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

fn check(
    mut models: Vec<PathBuf>,
    options: &LoadOptions,
    all: bool,
    samples: usize,
    seed: u64,
) -> Result<ExitCode> {
    if all {
        models.extend(shipped_models()?);
    }
    if models.is_empty() {
        bail!("name at least one model, or pass --all for every model in robots/");
    }
    let mut worst = 0.0_f64;
    for path in &models {
        let m = load(path, options)?;
        let start = std::time::Instant::now();
        let r = check_jacobians(&m, samples, seed)?;
        let verdict = if r.worst_error <= CHECK_TOLERANCE {
            "ok"
        } else {
            "FAIL"
        };
        outln!(
            "{verdict:<4} {:<22} {:<16} {:>7} entries at {} states, worst |analytic - finite difference| = {:.2e} ({}), {:.2} s",
            model_file_name(path),
            m.name(),
            r.entries,
            r.samples,
            r.worst_error,
            r.worst_at,
            start.elapsed().as_secs_f64()
        );
        worst = worst.max(r.worst_error);
    }
    if worst > CHECK_TOLERANCE {
        outln!("worst error {worst:.2e} exceeds the tolerance {CHECK_TOLERANCE:.0e}");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
