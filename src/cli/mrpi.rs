//! `tubesynth mrpi --a A.json --w W.json [--eps 1e-3] -o OUT`: the linear ε-mRPI set.

use super::poly::{check_output, load, read_matrix, save};
use super::CliError;
use crate::io::SetFile;
use crate::polytope::{PolytopeError, ZonotopeLimits};
use crate::tube::{mrpi, mrpi_polytope, MrpiOutcome, MrpiPolytopeOutcome, MrpiSettings, TubeError};
use std::path::PathBuf;

/// Default `--max-facets`: an exact conversion of this size takes a few seconds (a 4-D
/// zonotope with 40 generators has 19 760 facets).
pub const MRPI_MAX_FACETS: usize = 20_000;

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
    /// Largest facet (vertex) count of an explicit polytope output. Checked before anything
    /// is built (a zonotope's exact facet count, a Minkowski sum's vertex bound); above it the
    /// zonotope alone is written, or the implicit method answers. The default keeps every
    /// conversion to a few seconds.
    #[arg(long, default_value_t = MRPI_MAX_FACETS)]
    pub max_facets: usize,
    /// How a polytope W (not a zonotope) is handled: `auto` (explicit if its size bound fits
    /// under --max-facets, else implicit), `explicit` (F_s by Minkowski sums, refused at once
    /// if its size bound does not fit) or `implicit` (template hull, no Minkowski sums). A W
    /// that is a zonotope (a box, a parallelotope, …) always takes the zonotope path.
    #[arg(long, value_enum, default_value_t = Method::Auto)]
    pub method: Method,
    /// Random template directions of the implicit method, beyond ±eⱼ and W's facet normals.
    #[arg(long, default_value_t = 32)]
    pub templates: usize,
    /// Output polytope file (.json or .ron).
    #[arg(short, long)]
    pub output: PathBuf,
}

/// `--method` of `tubesynth mrpi`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Explicit when its size bound fits, else implicit.
    Auto,
    /// F_s by explicit Minkowski sums.
    Explicit,
    /// The template hull of F(α, s) from implicit support functions.
    Implicit,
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
    // a polytope that is a zonotope (boxes, parallelotopes, …) takes the zonotope path
    let w = match w {
        SetFile::Polytope(wp) => match wp.as_zonotope().map_err(|e| CliError::op("mrpi", e))? {
            Some(z) => {
                writeln!(
                    out,
                    "W is a zonotope ({} generators, within {:.0e} relative): zonotope path",
                    z.n_generators() - n,
                    crate::polytope::DETECT_TOL
                )?;
                SetFile::Zonotope(z)
            }
            None => SetFile::Polytope(wp),
        },
        z => z,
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
        SetFile::Polytope(wp) if args.method == Method::Implicit => {
            implicit(&a, &wp, &args, out)?;
        }
        SetFile::Polytope(wp) => {
            let outcome = mrpi_polytope(&a, &wp, &settings, args.max_facets).map_err(engine)?;
            if let (MrpiPolytopeOutcome::Limit(m), Method::Auto) = (&outcome, args.method) {
                writeln!(out, "{m}: using the implicit method")?;
                implicit(&a, &wp, &args, out)?;
                writeln!(out, "wrote {}", args.output.display())?;
                return Ok(());
            }
            match outcome {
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

fn implicit(
    a: &nalgebra::DMatrix<f64>,
    w: &crate::polytope::Polytope,
    args: &MrpiArgs,
    out: &mut dyn std::io::Write,
) -> Result<(), CliError> {
    let m = crate::tube::mrpi_implicit(a, w, args.eps, args.max_terms, args.templates, 0x7475_6265)
        .map_err(engine)?
        .ok_or_else(|| CliError::Usage(format!("mrpi: term limit {} reached", args.max_terms)))?;
    writeln!(
        out,
        "ε-mRPI template hull: s = {}, α = {:.3e}, {} templates, excess over the mRPI set ≤ {:.3e} \
         in every template direction; {}",
        m.s,
        m.alpha,
        m.templates,
        m.error_bound,
        if m.invariance_slack >= 0.0 {
            format!("robust positively invariant itself (smallest slack {:.3e})", m.invariance_slack)
        } else {
            format!(
                "not invariant itself (a row misses by {:.3e}): it contains the RPI set F(α, s)",
                -m.invariance_slack
            )
        }
    )?;
    save(&args.output, &m.set, None)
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
