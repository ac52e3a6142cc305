//! `artrack`: the one binary of the workspace.
//!
//! Subcommands map one to one onto library entry points; this file only parses arguments,
//! calls the libraries and prints. Errors are reported once, here, as one message naming the
//! file, the element and the fix, with a non-zero exit code (never a panic or a backtrace).

mod kin;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Articulated-tracker benchmark: reproducible synthetic scenes of hands and a KUKA LWR4 +
/// SDH2 arm, the trackers of four published families run on one harness, and one set of scores.
///
/// Start with `artrack kin info robots/hand27.dh.toml` to see a model, or `artrack kin check
/// --all` to verify every shipped model's Jacobians.
#[derive(Parser)]
#[command(name = "artrack", version, about, long_about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Kinematics tools: inspect models, forward kinematics, Jacobians, finite-difference checks.
    #[command(subcommand)]
    Kin(kin::KinCommand),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Kin(cmd) => kin::run(cmd),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
