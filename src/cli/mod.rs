//! The `tubesynth` command line.
//!
//! Every failure becomes one line on stderr, `tubesynth: <file>: <problem>`, and exit code 1
//! (2 for usage errors, from clap); outputs are written atomically, so a failed command never
//! leaves a partial file.

mod error;
mod export;
mod family;
mod identify;
pub mod invariant;
mod iterates;
pub mod merge;
mod model;
mod mrpi;
mod plot;
mod poly;
pub mod simulate;
mod svg_path;
mod synth;
mod tune;

pub use error::CliError;

use clap::{Parser, Subcommand};

/// Certified tubes and tightened constraint sets for tube-based robust NMPC.
#[derive(Debug, Parser)]
#[command(name = "tubesynth", version, about)]
pub struct Cli {
    /// What to do (default: `synth` on the built-in default car, writing `sets/gao2014.tube.ron`).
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
    /// Synthesise the certified tube and tightened sets of a vehicle file (default: built-in).
    Synth(synth::SynthArgs),
    /// SVG plots of a tube set file: projections of Z, Ξ and Ξ̄, K·Z, Algorithm 1's iterates.
    Plot(plot::PlotArgs),
    /// A maximal invariant set of a linear system (O∞, maximal RPI, C∞, robust C∞, N-step),
    /// certified.
    Invariant(invariant::InvariantArgs),
    /// The linear ε-mRPI set of e⁺ = A e + w, w ∈ W (Raković et al. 2005).
    Mrpi(mrpi::MrpiArgs),
    /// Re-check a tube set file's certificate and tightened sets from its data alone.
    Verify(synth::VerifyArgs),
    /// The tube-gain weights with the largest disturbance margin κ*, certified and verified.
    Tune(tune::TuneArgs),
    /// A family of certified tubes over a (v̄, μ) grid, for scheduling at run time.
    Family(family::FamilyArgs),
    /// Closed-loop runs of a scenario: Pacejka (or model) plant, robust and nominal MPC.
    Simulate(simulate::SimulateArgs),
    /// A campaign's parts (`simulate --shard`) into its `summary.json` and `trials.csv`.
    Merge(merge::MergeArgs),
    /// A verified set file for another controller: a self-contained C99 header.
    Export(export::ExportArgs),
    /// The disturbance set W from driving logs (one-step prediction errors), with its
    /// confidence; writes the vehicle file with the identified W.
    Identify(identify::IdentifyArgs),
}

/// Run a parsed command line, writing human output to `out`.
pub fn run(cli: Cli, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    match cli.command {
        None => default_job(out),
        Some(Command::Poly(cmd)) => poly::run(cmd, out),
        Some(Command::Model(args)) => model::run(args, out),
        Some(Command::Synth(args)) => synth::run(args, out).map(|_| ()),
        Some(Command::Verify(args)) => synth::run_verify(args, out),
        Some(Command::Mrpi(args)) => mrpi::run(args, out),
        Some(Command::Invariant(args)) => invariant::run(args, out),
        Some(Command::Plot(args)) => plot::run(args, out),
        Some(Command::Tune(args)) => tune::run(args, out).map(|_| ()),
        Some(Command::Family(args)) => family::run(args, out).map(|_| ()),
        Some(Command::Simulate(args)) => simulate::run(args, out).map(|_| ()),
        Some(Command::Merge(args)) => merge::run(args, out).map(|_| ()),
        Some(Command::Export(args)) => export::run(args, out),
        Some(Command::Identify(args)) => identify::run(args, out).map(|_| ()),
    }
}

/// The main job: synthesise the built-in default car into `sets/`, then draw its `--all`
/// figure next to it.
fn default_job(out: &mut dyn std::io::Write) -> Result<(), CliError> {
    let set = synth::run(
        synth::SynthArgs {
            vehicle: None,
            output: "sets".into(),
            mode: None,
        },
        out,
    )?;
    let tf = {
        use tubesynth_runtime::schema::{SchemaFile, TubeFile};
        TubeFile::load(&set).map_err(|e| CliError::Vehicle {
            path: set.display().to_string(),
            message: e.to_string(),
        })?
    };
    let svg = svg_path::default_svg_path(&set);
    plot::write_figure(&tf, &set.display().to_string(), &svg, plot::FigureKind::All)?;
    writeln!(
        out,
        "wrote {} (tube projections and K·Z per input)",
        svg.display()
    )?;
    Ok(())
}
