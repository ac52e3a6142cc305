//! The `machine` record of results.json: what computer and build a suite ran on, and the
//! calibration workload that makes runtimes comparable between machines.
//!
//! The calibration is a fixed workload of artrack's own: one depth frame of the renderer's
//! reference KUKA scene (robots/kuka_lwr4_sdh2.urdf, 640 x 480) plus a loop of forward
//! kinematics over the same arm, a few tens of milliseconds. It is timed with the CPU clock of
//! the thread that runs it, like the trackers, several times before the runs and once on a
//! worker before each (scenario, seed) group, so that its samples see the same load as the
//! runs; the median is the unit of the `xref_*` metrics ("x reference").
//!
//! This room reads /proc, /etc/os-release and the robots folder; it writes nothing.

use eval::{Calibration, Machine};
use kinematics::Poses;
use render::reference::ReferenceScene;
use render::{Instance, Renderer};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Forward-kinematics evaluations per calibration sample.
const FK_LOOP: usize = 4000;

/// Calibration samples taken before the runs start.
pub const SAMPLES_BEFORE_RUNS: usize = 5;

/// CPU time of the current thread so far (ms).
pub fn thread_cpu_ms() -> f64 {
    cpu_time::ThreadTime::now().as_duration().as_secs_f64() * 1000.0
}

/// The machine and the build, without the calibration (see [`Calibrator`]).
pub fn describe_machine(threads: usize) -> Machine {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |name: &str| {
        cpuinfo
            .lines()
            .find(|l| l.split(':').next().is_some_and(|k| k.trim() == name))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
    };
    let read = |path: &str| {
        std::fs::read_to_string(path)
            .map(|s| s.trim().to_string())
            .unwrap_or_default()
    };
    let commit = env!("ARTRACK_GIT_COMMIT");
    Machine {
        host: read("/proc/sys/kernel/hostname"),
        cpu_model: field("model name")
            .or_else(|| field("Processor"))
            .unwrap_or_else(|| std::env::consts::ARCH.to_string()),
        logical_cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        clock_mhz: field("cpu MHz").and_then(|v| v.parse().ok()),
        os: os_label(&read("/proc/sys/kernel/osrelease")),
        rustc: env!("ARTRACK_RUSTC_VERSION").to_string(),
        artrack_version: env!("CARGO_PKG_VERSION").to_string(),
        artrack_commit: (!commit.is_empty()).then(|| commit.to_string()),
        threads,
        calibration: Calibration::default(),
    }
}

/// `linux x86_64, Debian GNU/Linux 13 (trixie), kernel 6.1.0`.
fn os_label(kernel: &str) -> String {
    let release = std::fs::read_to_string("/etc/os-release").unwrap_or_default();
    let pretty = release
        .lines()
        .find_map(|l| l.strip_prefix("PRETTY_NAME="))
        .map(|v| v.trim_matches('"').to_string());
    let mut parts = vec![format!(
        "{} {}",
        std::env::consts::OS,
        std::env::consts::ARCH
    )];
    parts.extend(pretty);
    if !kernel.is_empty() {
        parts.push(format!("kernel {kernel}"));
    }
    parts.join(", ")
}

/// Where the reference scene's robot is: `<suite folder>/../robots`, `./robots`, or the
/// workspace's robots folder this build came from.
pub fn robots_dir(suite_path: &Path) -> Option<PathBuf> {
    let suite_folder = suite_path.parent().unwrap_or(Path::new("."));
    [
        suite_folder.join("..").join("robots"),
        PathBuf::from("robots"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots"),
    ]
    .into_iter()
    .find(|d| d.join("kuka_lwr4_sdh2.urdf").is_file())
}

/// One timed calibration workload.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sample {
    cpu_ms: f64,
    wall_ms: f64,
}

/// Runs and times the calibration workload; safe to call from several workers at once.
pub struct Calibrator {
    scene: ReferenceScene,
    instances: Vec<Instance>,
    states: Vec<Vec<f64>>,
    samples: Mutex<Vec<Sample>>,
}

impl std::fmt::Debug for Calibrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Calibrator(..)")
    }
}

/// What the calibration is, as results.json names it.
pub const WORKLOAD: &str = "reference KUKA scene: one 640x480 depth frame + 4000 forward \
    kinematics evaluations, thread CPU time";

impl Calibrator {
    /// Builds the reference scene from `robots_dir` (not timed).
    pub fn new(robots_dir: &Path) -> Result<Self, String> {
        let scene = ReferenceScene::kuka(robots_dir).map_err(|e| e.to_string())?;
        let mut instances = Vec::new();
        scene
            .body_instances(&scene.state, &mut instances)
            .map_err(|e| e.to_string())?;
        instances.extend(scene.objects.iter().cloned());
        let states = (0..16)
            .map(|k| {
                let t = k as f64 / 16.0;
                scene.state.iter().map(|q| q + 0.2 * t).collect()
            })
            .collect();
        Ok(Self {
            scene,
            instances,
            states,
            samples: Mutex::new(Vec::new()),
        })
    }

    /// Runs the workload once on this thread and keeps its times.
    pub fn sample(&self) {
        let (w, h) = self.scene.camera.size();
        let mut renderer = Renderer::new(w as usize, h as usize);
        let mut poses = Poses::for_model(&self.scene.model);
        let wall = Instant::now();
        let cpu = thread_cpu_ms();
        renderer.render_depth(&self.scene.camera, &self.instances);
        let mut sum = 0.0;
        for k in 0..FK_LOOP {
            let q = &self.states[k % self.states.len()];
            if self.scene.model.forward_into(q, &mut poses).is_ok() {
                sum += poses.all()[poses.all().len() - 1].translation.vector.x;
            }
        }
        std::hint::black_box(sum);
        let sample = Sample {
            cpu_ms: thread_cpu_ms() - cpu,
            wall_ms: wall.elapsed().as_secs_f64() * 1000.0,
        };
        if let Ok(mut s) = self.samples.lock() {
            s.push(sample);
        }
    }

    /// The figures of every sample so far.
    pub fn calibration(&self) -> Calibration {
        let samples = self.samples.lock().map(|s| s.clone()).unwrap_or_default();
        let cpu: Vec<f64> = samples.iter().map(|s| s.cpu_ms).collect();
        let wall: Vec<f64> = samples.iter().map(|s| s.wall_ms).collect();
        let fold = |f: fn(f64, f64) -> f64, init: f64| cpu.iter().copied().fold(init, f);
        Calibration {
            workload: WORKLOAD.to_string(),
            ms_cpu_median: eval::stats::median(&cpu).unwrap_or(0.0),
            ms_cpu_min: if cpu.is_empty() {
                0.0
            } else {
                fold(f64::min, f64::INFINITY)
            },
            ms_cpu_max: fold(f64::max, 0.0),
            ms_wall_median: eval::stats::median(&wall).unwrap_or(0.0),
            samples: samples.len(),
        }
    }
}
