//! Peer benchmark: our kinematics against Pinocchio on the same models, same machine, same run.
//!
//! Opt-in: it needs Pinocchio 4 from pip (`pip install pin cmeel-eigen cmeel-urdfdom-headers`:
//! the wheels ship the C++ headers, Eigen's and urdfdom's headers and the libraries) and a C++
//! compiler (`c++`, or `CXX`). Without them it prints
//! why it skipped and exits successfully. Run:
//!
//! ```text
//! cargo bench -p artrack-benches --bench peers            # PEERS_ROUNDS=N (default 3)
//! ```
//!
//! It writes our models as URDF (`kuka_lwr4.dh.toml` and `hand27.dh.toml` through the same
//! function `artrack kin export-urdf` prints with; `robots/kuka_lwr4_sdh2.urdf` as it is),
//! builds `peers/pinocchio_bench.cpp` against Pinocchio (header-only algorithms, `-O3
//! -DNDEBUG`, no `-march`, like our default release build; cached in the target folder) and
//! starts it as a batch server. For every case it then alternates batches of about 1 ms, one of
//! Pinocchio's (timed inside its process) and one of ours (the same loop bodies as the criterion
//! bench `kinematics`, see kin_cases.rs), `PEERS_PAIRS` pairs (default 200) per round and
//! `PEERS_ROUNDS` rounds (default 3), so that each pair of batches ran under the same load of a
//! shared machine. It prints, per case, the median ns per iteration of each, and the ratio
//! Pinocchio / ours over all pairs: median, interquartile range and the 5th..95th percentiles.

#[path = "kin_cases.rs"]
#[allow(dead_code)]
mod kin_cases;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn main() {
    match run() {
        Ok(()) => {}
        Err(Skip(why)) => println!("SKIPPED: {why}"),
    }
}

struct Skip(String);

/// Pinocchio's install prefix: `PINOCCHIO_PREFIX`, or the `cmeel.prefix` of python3's pip.
fn pinocchio_prefix() -> Result<PathBuf, Skip> {
    let prefix = match std::env::var_os("PINOCCHIO_PREFIX") {
        Some(p) => PathBuf::from(p),
        None => {
            let out = Command::new("python3")
                .args([
                    "-c",
                    "import sysconfig; print(sysconfig.get_paths()['purelib'])",
                ])
                .output()
                .map_err(|e| Skip(format!("python3 does not run ({e}); set PINOCCHIO_PREFIX")))?;
            PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()).join("cmeel.prefix")
        }
    };
    for needed in [
        "include/pinocchio",
        "include/eigen3",
        "include/urdfdom_headers",
        "lib",
    ] {
        if !prefix.join(needed).exists() {
            return Err(Skip(format!(
                "Pinocchio's C++ files are not installed ({} is missing); run `pip install pin cmeel-eigen cmeel-urdfdom-headers` or set PINOCCHIO_PREFIX",
                prefix.join(needed).display()
            )));
        }
    }
    Ok(prefix)
}

/// Writes the three URDF files; returns their paths.
fn write_models(dir: &Path) -> [PathBuf; 3] {
    let export = |file: &str, out: &str| {
        let m = kin_cases::model(file);
        let path = dir.join(out);
        std::fs::write(&path, kinematics::urdf::to_urdf_string(&m)).expect("write URDF");
        path
    };
    [
        export("kuka_lwr4.dh.toml", "kuka_lwr4.urdf"),
        export("hand27.dh.toml", "hand27.urdf"),
        kin_cases::robot_path("kuka_lwr4_sdh2.urdf"),
    ]
}

/// Builds the Pinocchio program into `dir` (minutes: Pinocchio is templates), unless a build
/// newer than the source is already there.
fn build(prefix: &Path, dir: &Path) -> Result<PathBuf, Skip> {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("peers/pinocchio_bench.cpp");
    let exe = dir.join("pinocchio_bench");
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if let (Some(built), Some(written)) = (modified(&exe), modified(&source))
        && built > written
    {
        return Ok(exe);
    }
    eprintln!(
        "building {} against Pinocchio (a few minutes)",
        source.display()
    );
    let cxx = std::env::var("CXX").unwrap_or_else(|_| "c++".into());
    let lib = prefix.join("lib");
    let status = Command::new(&cxx)
        .args(["-O3", "-DNDEBUG", "-std=c++17", "-w"])
        .args([
            "-DPINOCCHIO_WITH_URDFDOM",
            "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
            "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
            "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
        ])
        .arg(format!("-I{}", prefix.join("include").display()))
        .arg(format!("-I{}", prefix.join("include/eigen3").display()))
        .arg(format!(
            "-I{}",
            prefix.join("include/urdfdom_headers").display()
        ))
        .arg(&source)
        .arg("-o")
        .arg(&exe)
        .arg(format!("-L{}", lib.display()))
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .args(["-lpinocchio_parsers", "-lpinocchio_default"])
        .status()
        .map_err(|e| {
            Skip(format!(
                "the C++ compiler `{cxx}` does not run ({e}); set CXX"
            ))
        })?;
    if !status.success() {
        return Err(Skip(format!(
            "building {} against Pinocchio failed (see the compiler's messages above)",
            source.display()
        )));
    }
    Ok(exe)
}

/// The Pinocchio program, serving batches on its standard input and output.
struct Peer {
    child: std::process::Child,
    input: std::process::ChildStdin,
    output: std::io::BufReader<std::process::ChildStdout>,
    /// Case name -> its index in the program.
    cases: HashMap<String, usize>,
}

impl Peer {
    fn start(exe: &Path, models: &[PathBuf; 3]) -> Peer {
        use std::io::BufRead;
        use std::process::Stdio;
        let mut child = Command::new(exe)
            .args(models)
            .arg("sdh2_palm_link")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("the Pinocchio bench starts");
        let input = child.stdin.take().expect("stdin");
        let mut output = std::io::BufReader::new(child.stdout.take().expect("stdout"));
        let mut cases = HashMap::new();
        loop {
            let mut line = String::new();
            let n = output
                .read_line(&mut line)
                .expect("reading the Pinocchio bench");
            assert!(n > 0, "the Pinocchio bench stopped before it was ready");
            let line = line.trim();
            if line == "ready" {
                break;
            }
            if let Some((k, name)) = line.split_once('\t') {
                cases.insert(name.to_string(), k.parse().expect("case index"));
            }
        }
        Peer {
            child,
            input,
            output,
            cases,
        }
    }

    /// Runs case `k` `n` times; the elapsed nanoseconds.
    fn batch(&mut self, k: usize, n: usize) -> f64 {
        use std::io::{BufRead, Write};
        writeln!(self.input, "{k} {n}").expect("writing to the Pinocchio bench");
        self.input.flush().expect("flush");
        let mut line = String::new();
        self.output
            .read_line(&mut line)
            .expect("reading the Pinocchio bench");
        line.trim().parse().expect("elapsed ns")
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Runs `run` `n` times; the elapsed nanoseconds.
fn our_batch(run: &mut dyn FnMut(), n: usize) -> f64 {
    let s = Instant::now();
    for _ in 0..n {
        run();
    }
    s.elapsed().as_secs_f64() * 1e9
}

/// Iterations that take about `seconds` (after a 50 ms warm-up).
fn calibrate(mut batch: impl FnMut(usize) -> f64, seconds: f64) -> usize {
    let t0 = Instant::now();
    while t0.elapsed().as_secs_f64() < 0.05 {
        batch(64);
    }
    let mut n = 1;
    while batch(n) < seconds * 1e9 {
        n *= 2;
    }
    n
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn run() -> Result<(), Skip> {
    let prefix = pinocchio_prefix()?;
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"));
    let dir = target.join("peers");
    std::fs::create_dir_all(&dir).expect("the build folder");
    let models = write_models(&dir);
    let exe = build(&prefix, &dir)?;
    let env = |name: &str, default: usize| {
        std::env::var(name)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let (rounds, pairs) = (env("PEERS_ROUNDS", 3), env("PEERS_PAIRS", 200));
    let mut peer = Peer::start(&exe, &models);
    let mut cases = kin_cases::peer_cases();
    println!(
        "{rounds} rounds x {pairs} alternating pairs of ~1 ms batches per case; ns per iteration (median over batches); ratio = Pinocchio / ours per pair\n"
    );
    println!(
        "| case | Pinocchio ns | ours ns | ratio median | ratio IQR | ratio p5..p95 |\n|---|---|---|---|---|---|"
    );
    for case in &mut cases {
        let k = *peer
            .cases
            .get(case.name)
            .unwrap_or_else(|| panic!("the Pinocchio bench has no case \"{}\"", case.name));
        let n_theirs = calibrate(|n| peer.batch(k, n), 1e-3);
        let n_ours = calibrate(|n| our_batch(&mut case.run, n), 1e-3);
        let (mut theirs, mut ours, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
        for round in 0..rounds {
            for pair in 0..pairs {
                // Alternate which side goes first.
                let (t, o) = if (round + pair) % 2 == 0 {
                    let t = peer.batch(k, n_theirs) / n_theirs as f64;
                    (t, our_batch(&mut case.run, n_ours) / n_ours as f64)
                } else {
                    let o = our_batch(&mut case.run, n_ours) / n_ours as f64;
                    (peer.batch(k, n_theirs) / n_theirs as f64, o)
                };
                theirs.push(t);
                ours.push(o);
                ratios.push(t / o);
            }
        }
        ratios.sort_by(f64::total_cmp);
        println!(
            "| {} | {:.1} | {:.1} | {:.2}x | {:.2}x..{:.2}x | {:.2}x..{:.2}x |",
            case.name,
            median(&mut theirs),
            median(&mut ours),
            median(&mut ratios.clone()),
            percentile(&ratios, 0.25),
            percentile(&ratios, 0.75),
            percentile(&ratios, 0.05),
            percentile(&ratios, 0.95),
        );
    }
    Ok(())
}
