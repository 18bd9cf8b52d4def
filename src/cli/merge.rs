//! `tubesynth merge PART... -o OUT [--require-complete]`: a campaign's parts into the
//! `summary.json` and `trials.csv` of the whole campaign (docs/campaigns.md).

use super::CliError;
use crate::campaign::merge::{merge_parts, part_paths};
use std::path::PathBuf;

/// Arguments of `tubesynth merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Part files written by `simulate --shard` / `--trial-range`, or directories holding them.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Output directory.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Refuse to merge when some trials of the campaign are in no part.
    #[arg(long)]
    pub require_complete: bool,
}

/// Run `merge`; returns the output directory.
pub fn run(args: MergeArgs, out: &mut dyn std::io::Write) -> Result<PathBuf, CliError> {
    let paths = part_paths(&args.parts)?;
    let merged = merge_parts(&paths, args.require_complete)?;
    writeln!(out, "{}", merged.table())?;
    for p in merged.write(&args.output)? {
        writeln!(out, "wrote {}", p.display())?;
    }
    Ok(args.output)
}
