//! `artrack check-dataset`: a dataset folder against the artrack layout (`scene::check_dataset`,
//! what `score` and `run --dataset` need) and the BOP toolkit's files
//! (`scene::check_bop_files`); one verdict line each.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `artrack check-dataset`.
#[derive(Args)]
pub struct CheckDatasetArgs {
    /// The dataset folder (what `artrack generate --out` wrote, or a converted recording).
    dir: PathBuf,
    /// Only the artrack layout (datasets converted from elsewhere need not carry the BOP
    /// toolkit's files).
    #[arg(long)]
    artrack_only: bool,
}

/// Checks both layouts; exits non-zero when a checked one fails.
pub fn check(args: CheckDatasetArgs) -> Result<ExitCode> {
    let dir = &args.dir;
    let mut failed = false;
    match scene::check_dataset(dir) {
        Ok(d) => outln!(
            "ok     artrack layout: {} frames x {} cameras, {} images decoded",
            d.frames,
            d.cameras,
            d.images
        ),
        Err(e) => {
            failed = true;
            outln!(
                "error  artrack layout: {}",
                e.to_string().replace('\n', "\n       ")
            );
        }
    }
    if !args.artrack_only {
        match scene::check_bop_files(dir) {
            Ok(b) => outln!(
                "ok     BOP toolkit files: {} objects ({}), {} annotations with info and masks",
                b.obj_ids.len(),
                b.obj_ids
                    .iter()
                    .map(u32::to_string)
                    .collect::<Vec<_>>()
                    .join(", "),
                b.annotations
            ),
            Err(e) => {
                failed = true;
                outln!(
                    "error  BOP toolkit files: {}",
                    e.to_string().replace('\n', "\n       ")
                );
            }
        }
    }
    Ok(if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}
