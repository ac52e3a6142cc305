//! `artrack`: the one binary of the workspace.
//!
//! Subcommands map one to one onto library entry points; this file only parses arguments,
//! calls the libraries and prints. Errors are reported once, here, as one message naming the
//! file, the element and the fix, with a non-zero exit code (never a panic or a backtrace).

/// Prints a line to standard output; a closed pipe (`artrack ... | head`) ends the program
/// quietly instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::emit(&format!("{}\n", format_args!($($arg)*)))?
    };
}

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

/// Writes `text` to standard output. A reader that went away (broken pipe) is not an error
/// worth reporting: exit successfully.
pub(crate) fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        other => Ok(other?),
    }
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
