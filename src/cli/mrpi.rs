//! `tubesynth mrpi --a A.json --w W.json [--eps 1e-3] -o OUT`: the linear ε-mRPI set.

use super::poly::{check_output, load, read_matrix, save};
use super::CliError;
use crate::io::SetFile;
use crate::polytope::{PolytopeError, ZonotopeLimits};
use crate::tube::{mrpi, mrpi_polytope, MrpiOutcome, MrpiPolytopeOutcome, MrpiSettings, TubeError};
use std::path::PathBuf;

/// Arguments of `tubesynth mrpi`.
#[derive(Debug, clap::Args)]
pub struct MrpiArgs {
    /// The Schur-stable matrix A as JSON, an array of rows.
    #[arg(long = "a")]
    pub a: PathBuf,
    /// The disturbance set W (polytope file; a `z` entry makes it a zonotope).
    #[arg(long = "w")]
    pub w: PathBuf,
    /// Accuracy ε in the ∞-norm (absolute).
    #[arg(long, default_value_t = 1e-3)]
    pub eps: f64,
    /// Largest number of terms s.
    #[arg(long, default_value_t = MrpiSettings::default().max_terms)]
    pub max_terms: usize,
    /// Largest facet (vertex) count of an explicit polytope output.
    #[arg(long, default_value_t = ZonotopeLimits::default().max_facets)]
    pub max_facets: usize,
    /// Output polytope file (.json or .ron).
    #[arg(short, long)]
    pub output: PathBuf,
}

fn engine(e: TubeError) -> CliError {
    CliError::op("mrpi", PolytopeError::InvalidArgument(e.to_string()))
}

/// Run `mrpi`.
pub fn run(args: MrpiArgs, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    check_output(&args.output)?;
    let w = load(&args.w)?;
    let n = w.dim();
    let a = read_matrix(&args.a, n)?;
    if a.nrows() != n {
        return Err(CliError::Usage(format!(
            "{}: A has {} rows, W is {n}-D",
            args.a.display(),
            a.nrows()
        )));
    }
    let settings = MrpiSettings {
        epsilon: args.eps,
        max_terms: args.max_terms,
        ..MrpiSettings::default()
    };
    let limits = ZonotopeLimits {
        max_facets: args.max_facets,
    };
    match w {
        SetFile::Zonotope(wz) => match mrpi(&a, &wz, &settings).map_err(engine)? {
            MrpiOutcome::Done(m) => {
                writeln!(
                    out,
                    "ε-mRPI: s = {}, α = {:.3e}, {} generators, distance to the mRPI set ≤ {:.3e} (∞-norm)",
                    m.s,
                    m.alpha,
                    m.z.n_generators(),
                    m.error_bound
                )?;
                match m.z.to_polytope(&limits) {
                    Ok(p) => save(&args.output, &p, Some(&m.z))?,
                    Err(PolytopeError::TooLarge { needed, limit, .. }) => {
                        writeln!(
                            out,
                            "(the exact H/V form needs {needed} candidate facets, above {limit}: \
                             writing the zonotope only)"
                        )?;
                        write_zonotope_only(&args.output, &m.z)?;
                    }
                    Err(e) => return Err(CliError::op("mrpi", e)),
                }
            }
            MrpiOutcome::Limit(m) => return Err(CliError::Usage(format!("mrpi: {m}"))),
        },
        SetFile::Polytope(wp) => {
            match mrpi_polytope(&a, &wp, &settings, args.max_facets).map_err(engine)? {
                MrpiPolytopeOutcome::Done {
                    set,
                    s,
                    alpha,
                    error_bound,
                } => {
                    writeln!(
                        out,
                        "ε-mRPI: s = {s}, α = {alpha:.3e}, distance to the mRPI set ≤ {error_bound:.3e} (∞-norm)"
                    )?;
                    save(&args.output, &set, None)?;
                }
                MrpiPolytopeOutcome::Limit(m) => return Err(CliError::Usage(format!("mrpi: {m}"))),
            }
        }
    }
    writeln!(out, "wrote {}", args.output.display())?;
    Ok(())
}

fn write_zonotope_only(
    path: &std::path::Path,
    z: &crate::polytope::Zonotope,
) -> Result<(), CliError> {
    use tubesynth_runtime::schema::{
        FileFormat, PolytopeFile, ZFile, POLYTOPE_FORMAT, POLYTOPE_VERSION,
    };
    let rows =
        |m: &nalgebra::DMatrix<f64>| m.row_iter().map(|r| r.iter().copied().collect()).collect();
    let f = PolytopeFile {
        format: POLYTOPE_FORMAT.into(),
        version: POLYTOPE_VERSION,
        dim: z.dim(),
        h: None,
        v: None,
        z: Some(ZFile {
            center: z.center().iter().copied().collect(),
            generators: rows(z.generators()),
        }),
    };
    let fmt = FileFormat::from_path(path).map_err(|e| CliError::Usage(e.to_string()))?;
    let text = fmt.render(&f).map_err(|e| CliError::Usage(e.to_string()))?;
    crate::io::write_atomic(path, &text)
        .map_err(|e| CliError::Usage(format!("{}: cannot write: {e}", path.display())))
}
