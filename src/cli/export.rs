//! `tubesynth export SET --to c [--prefix NAME] -o OUT.h`: a certified set file as one
//! self-contained C99 header (docs/export.md). A file that fails `verify` is refused.

use super::CliError;
use crate::export::{c_header, c_identifier};
use crate::io::{verify, write_atomic};
use sha2::{Digest, Sha256};
use std::path::PathBuf;
use tubesynth_runtime::schema::{FileFormat, SchemaFile, TubeFile};
use tubesynth_runtime::TubeSet;

/// Arguments of `tubesynth export`.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// Set file (`.tube.ron` or `.tube.json`).
    pub set: PathBuf,
    /// Target language.
    #[arg(long, value_enum)]
    pub to: ExportTarget,
    /// Prefix of every identifier (default: the vehicle name as an upper-case C identifier).
    #[arg(long)]
    pub prefix: Option<String>,
    /// Output file.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// `--to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportTarget {
    /// A C99 header (also valid C++).
    C,
}

/// Run `export`.
pub fn run(args: ExportArgs, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    let label = args.set.display().to_string();
    let fail = |message: String| CliError::Vehicle {
        path: label.clone(),
        message,
    };
    let bytes = std::fs::read(&args.set).map_err(|e| fail(format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes.clone()).map_err(|_| fail("not UTF-8 text".into()))?;
    let fmt = FileFormat::from_path(&args.set).map_err(|e| fail(e.to_string()))?;
    let tf = TubeFile::parse(&text, fmt).map_err(|e| fail(e.to_string()))?;
    verify(&tf).map_err(|e| fail(format!("does not verify, not exported: {e}")))?;
    let set = TubeSet::from_file(tf).map_err(|e| fail(e.to_string()))?;
    let prefix = match &args.prefix {
        Some(p) if c_identifier(p) == *p && !p.is_empty() => p.clone(),
        Some(p) => {
            return Err(CliError::Usage(format!(
                "--prefix {p:?} is not an upper-case C identifier (try {:?})",
                c_identifier(p)
            )))
        }
        None => c_identifier(&set.file().vehicle.name),
    };
    let sha: String = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let source = args
        .set
        .file_name()
        .map_or(label.clone(), |n| n.to_string_lossy().into_owned());
    let header = match args.to {
        ExportTarget::C => c_header(&set, &source, &sha, &prefix),
    };
    write_atomic(&args.output, &header)
        .map_err(|e| CliError::Usage(format!("{}: cannot write: {e}", args.output.display())))?;
    writeln!(
        out,
        "{label}: verified; wrote {} ({prefix}_*, SHA-256 {sha})",
        args.output.display()
    )?;
    Ok(())
}
