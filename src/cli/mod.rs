//! The `tubesynth` command line.
//!
//! Every failure becomes one line on stderr, `tubesynth: <file>: <problem>`, and exit code 1
//! (2 for usage errors, from clap); outputs are written atomically, so a failed command never
//! leaves a partial file.

mod demo;
mod error;
mod model;
mod poly;

pub use error::CliError;

use clap::{Parser, Subcommand};

/// Certified tubes and tightened constraint sets for tube-based robust NMPC.
#[derive(Debug, Parser)]
#[command(name = "tubesynth", version, about)]
pub struct Cli {
    /// What to do (default: the built-in demonstration).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Top-level commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Polytope and zonotope operations on polytope files (.json or .ron).
    #[command(subcommand)]
    Poly(poly::PolyCommand),
    /// The derived model quantities of a vehicle file (or of the built-in default car).
    Model(model::ModelArgs),
}

/// Run a parsed command line, writing human output to `out`.
pub fn run(cli: Cli, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    match cli.command {
        None => demo::run(out),
        Some(Command::Poly(cmd)) => poly::run(cmd, out),
        Some(Command::Model(args)) => model::run(args, out),
    }
}
