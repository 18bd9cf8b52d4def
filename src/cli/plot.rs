//! `tubesynth plot SETFILE [-o OUT.svg] [--axes X,Y] [--all | --iterations]`.

use super::iterates::iterate_outlines;
use super::svg_path::default_svg_path;
use super::CliError;
use crate::io::write_atomic;
use crate::plot::tube_figure::{
    all_figure, iterations_figure, pair_figure, picked_iterations, state_index,
};
use crate::plot::{render_svg, PlotError};
use std::path::{Path, PathBuf};
use tubesynth_runtime::schema::{SchemaFile, TubeFile};

/// Arguments of `tubesynth plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// Tube set file (`.tube.ron` or `.tube.json`), or an invariant-set file (its iterates,
    /// the set and its inner set on `--axes x1,x2`).
    pub set: PathBuf,
    /// Output SVG (default: the set file's name with `.svg`).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// The pair of states to project on, `x,y` (names as in the set file).
    #[arg(long, default_value = "e_y,e_psi")]
    pub axes: String,
    /// Small multiples of the informative pairs and K·Z per input.
    #[arg(long, conflicts_with = "iterations")]
    pub all: bool,
    /// Algorithm 1's nested iterates on the axes, and their box radii.
    #[arg(long)]
    pub iterations: bool,
}

/// Render a figure of `tf` and write it atomically.
pub fn write_figure(
    tf: &TubeFile,
    source: &str,
    out_path: &Path,
    kind: FigureKind,
) -> Result<(), CliError> {
    let fail = |e: PlotError| CliError::Vehicle {
        path: source.to_string(),
        message: format!("plot: {e}"),
    };
    let fig = match kind {
        FigureKind::All => all_figure(tf, source),
        FigureKind::Pair(x, y) => pair_figure(tf, source, x, y),
        FigureKind::Iterations(x, y) => {
            let picks = picked_iterations(tf.synthesis.record.len());
            let outlines =
                iterate_outlines(tf, (x, y), &picks).map_err(|e| fail(PlotError::Data(e)))?;
            iterations_figure(tf, source, (x, y), &picks, outlines)
        }
    }
    .map_err(fail)?;
    let svg = render_svg(&fig).map_err(fail)?;
    write_atomic(out_path, &svg)
        .map_err(|e| CliError::Usage(format!("{}: cannot write: {e}", out_path.display())))
}

/// Which figure.
#[derive(Debug, Clone, Copy)]
pub enum FigureKind {
    /// `--all`.
    All,
    /// One pair.
    Pair(usize, usize),
    /// `--iterations` on a pair.
    Iterations(usize, usize),
}

/// Run `plot`.
pub fn run(args: PlotArgs, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    if super::invariant::plot_if_invariant(&args.set, &args.axes, args.output.as_deref(), out)? {
        return Ok(());
    }
    let source = args.set.display().to_string();
    let tf = TubeFile::load(&args.set).map_err(|e| CliError::Vehicle {
        path: source.clone(),
        message: e.to_string(),
    })?;
    let usage = |e: PlotError| CliError::Usage(format!("--axes: {e}"));
    let names: Vec<&str> = args.axes.split(',').map(str::trim).collect();
    let [x, y] = names[..] else {
        return Err(CliError::Usage(format!(
            "--axes takes two state names, `x,y`; got {:?}",
            args.axes
        )));
    };
    let (x, y) = (
        state_index(x).map_err(usage)?,
        state_index(y).map_err(usage)?,
    );
    if x == y {
        return Err(CliError::Usage("--axes: the two states must differ".into()));
    }
    let kind = if args.all {
        FigureKind::All
    } else if args.iterations {
        FigureKind::Iterations(x, y)
    } else {
        FigureKind::Pair(x, y)
    };
    let path = args.output.unwrap_or_else(|| default_svg_path(&args.set));
    if path.extension().is_none_or(|e| e != "svg") {
        return Err(CliError::Usage(format!(
            "{}: the output must end in .svg",
            path.display()
        )));
    }
    write_figure(&tf, &source, &path, kind)?;
    writeln!(out, "wrote {}", path.display())?;
    Ok(())
}
