//! `tubesynth poly …`: scriptable polytope operations on files.

use super::CliError;
use crate::io::{read_set, write_set, SetFile};
use crate::polytope::{
    simplify, Polytope, PolytopeError, SimplifySettings, Zonotope, ZonotopeLimits,
};
use clap::Subcommand;
use nalgebra::DMatrix;
use serde::Serialize;
use std::path::{Path, PathBuf};
use tubesynth_runtime::schema::FileFormat;

/// Polytope subcommands.
#[derive(Debug, Subcommand)]
pub enum PolyCommand {
    /// Minimal H and V of a set (a zonotope file is converted exactly).
    Convert {
        /// Input file.
        input: PathBuf,
        /// Output file (.json or .ron).
        #[arg(short, long)]
        output: PathBuf,
        /// Largest number of candidate facets of an exact zonotope conversion.
        #[arg(long, default_value_t = ZonotopeLimits::default().max_facets)]
        max_facets: usize,
        /// Instead of every exact vertex of an H-set, a small vertex set whose hull is within
        /// TOL·scale of it (two-sided Hausdorff); prints the guaranteed distance as JSON.
        #[arg(long, value_name = "TOL")]
        simplify: Option<f64>,
    },
    /// Minkowski sum A ⊕ B.
    Minkowski(BinaryArgs),
    /// Pontryagin difference A ⊖ B = {x : x + B ⊆ A}.
    Pontryagin(BinaryArgs),
    /// Intersection A ∩ B.
    Intersect(BinaryArgs),
    /// Convex hull of the union A ∪ B.
    Hull(BinaryArgs),
    /// Image M·A under a matrix given as a JSON array of rows.
    Map {
        /// Input file.
        input: PathBuf,
        /// JSON file with the matrix (array of rows, dim columns).
        #[arg(long)]
        matrix: PathBuf,
        /// Output file.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Projection onto a list of coordinates.
    Project {
        /// Input file.
        input: PathBuf,
        /// Coordinates to keep, e.g. 0,2.
        #[arg(long, value_delimiter = ',', required = true)]
        dims: Vec<usize>,
        /// Output file.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Print a JSON summary of a set to stdout.
    Info {
        /// Input file.
        input: PathBuf,
    },
}

/// Operands and output of a binary operation.
#[derive(Debug, clap::Args)]
pub struct BinaryArgs {
    /// First operand file.
    pub a: PathBuf,
    /// Second operand file.
    pub b: PathBuf,
    /// Output file (.json or .ron).
    #[arg(short, long)]
    pub output: PathBuf,
}

fn show(p: &Path) -> String {
    p.display().to_string()
}

pub(super) fn load(path: &Path) -> Result<SetFile, CliError> {
    read_set(path).map_err(|source| CliError::read(show(path), source))
}

fn as_polytope(path: &Path, s: &SetFile, limits: &ZonotopeLimits) -> Result<Polytope, CliError> {
    let p = s
        .to_polytope(limits)
        .map_err(|source| CliError::input(show(path), source))?;
    // force the conversion here, so that an unbounded or broken input is blamed on its file
    p.canonical()
        .map_err(|source| CliError::input(show(path), source))?;
    Ok(p)
}

pub(super) fn check_output(path: &Path) -> Result<(), CliError> {
    FileFormat::from_path(path)
        .map(|_| ())
        .map_err(|e| CliError::write(show(path), e.into()))
}

fn same_dim(a: &Path, da: usize, b: &Path, db: usize) -> Result<(), CliError> {
    if da == db {
        Ok(())
    } else {
        Err(CliError::Input {
            path: show(b),
            source: Box::new(PolytopeError::DimensionMismatch {
                what: format!("operand (first operand {} is {da}-D)", show(a)),
                expected: da,
                got: db,
            }),
        })
    }
}

pub(super) fn save(path: &Path, p: &Polytope, z: Option<&Zonotope>) -> Result<(), CliError> {
    write_set(path, p, z).map_err(|source| CliError::write(show(path), source))
}

fn op<T>(name: &str, r: Result<T, PolytopeError>) -> Result<T, CliError> {
    r.map_err(|source| CliError::op(name, source))
}

/// What `poly convert --simplify` prints.
#[derive(Serialize)]
struct SimplifyReport {
    vertices: usize,
    distance: f64,
    scale: f64,
    tol: f64,
    met: bool,
    rounds: usize,
    lps: usize,
}

fn run_simplify(
    input: &Path,
    output: &Path,
    tol: f64,
    out: &mut dyn std::io::Write,
) -> Result<(), CliError> {
    let s = load(input)?;
    let h = match &s {
        SetFile::Polytope(p) => p.given_hrep().cloned(),
        SetFile::Zonotope(_) => None,
    }
    .ok_or_else(|| CliError::Input {
        path: show(input),
        source: Box::new(PolytopeError::InvalidArgument(
            "--simplify takes a set given by half-spaces (an `h` entry only)".into(),
        )),
    })?;
    let settings = SimplifySettings {
        tol,
        ..SimplifySettings::default()
    };
    let r = simplify(&h, &settings).map_err(|source| CliError::input(show(input), source))?;
    let p = op("simplify", Polytope::from_points(r.vertices.clone()))?;
    save(output, &p, None)?;
    let report = SimplifyReport {
        vertices: r.vertices.ncols(),
        distance: r.distance,
        scale: r.scale,
        tol,
        met: r.met,
        rounds: r.rounds,
        lps: r.lps,
    };
    let line = serde_json::to_string(&report).expect("plain numbers");
    writeln!(out, "{line}").map_err(|e| CliError::write("stdout".into(), e.into()))?;
    if !r.met {
        eprintln!(
            "tubesynth: simplify did not reach {tol:e}·scale: the guaranteed distance is {:.3e}·scale",
            r.distance / r.scale
        );
    }
    Ok(())
}

/// Run one `poly` subcommand.
pub fn run(cmd: PolyCommand, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    let limits = ZonotopeLimits::default();
    match cmd {
        PolyCommand::Convert {
            input,
            output,
            simplify: Some(tol),
            ..
        } => {
            check_output(&output)?;
            run_simplify(&input, &output, tol, out)
        }
        PolyCommand::Convert {
            input,
            output,
            max_facets,
            simplify: None,
        } => {
            check_output(&output)?;
            let s = load(&input)?;
            let lim = ZonotopeLimits { max_facets };
            let p = as_polytope(&input, &s, &lim)?;
            let z = match &s {
                SetFile::Zonotope(z) => Some(z),
                _ => None,
            };
            save(&output, &p, z)
        }
        PolyCommand::Minkowski(x) => run_binary("minkowski", &x),
        PolyCommand::Pontryagin(x) => run_binary("pontryagin", &x),
        PolyCommand::Intersect(x) => run_binary("intersect", &x),
        PolyCommand::Hull(x) => run_binary("hull", &x),
        PolyCommand::Map {
            input,
            matrix,
            output,
        } => {
            check_output(&output)?;
            let s = load(&input)?;
            let m = read_matrix(&matrix, s.dim())?;
            match &s {
                SetFile::Zonotope(z) => {
                    let zm = op("map", z.linear_map(&m))?;
                    let p = op("map", zm.to_polytope(&limits))?;
                    save(&output, &p, Some(&zm))
                }
                SetFile::Polytope(_) => {
                    let p = as_polytope(&input, &s, &limits)?;
                    let r = op("map", p.linear_map(&m))?;
                    save(&output, &r, None)
                }
            }
        }
        PolyCommand::Project {
            input,
            dims,
            output,
        } => {
            check_output(&output)?;
            let s = load(&input)?;
            let p = as_polytope(&input, &s, &limits)?;
            let r = op("project", p.project(&dims))?;
            save(&output, &r, None)
        }
        PolyCommand::Info { input } => {
            let s = load(&input)?;
            let info = info(&input, &s, &limits)?;
            serde_json::to_writer(&mut *out, &info).map_err(|e| CliError::Stdout(e.into()))?;
            writeln!(out)?;
            Ok(())
        }
    }
}

/// A binary operation on two files.
fn run_binary(name: &str, args: &BinaryArgs) -> Result<(), CliError> {
    let (a, b, output) = (args.a.as_path(), args.b.as_path(), args.output.as_path());
    let limits = ZonotopeLimits::default();
    check_output(output)?;
    let (sa, sb) = (load(a)?, load(b)?);
    same_dim(a, sa.dim(), b, sb.dim())?;
    if name == "minkowski" {
        if let (SetFile::Zonotope(za), SetFile::Zonotope(zb)) = (&sa, &sb) {
            let z = op(name, za.minkowski_sum(zb))?;
            let p = op(name, z.to_polytope(&limits))?;
            return save(output, &p, Some(&z));
        }
    }
    let (pa, pb) = (as_polytope(a, &sa, &limits)?, as_polytope(b, &sb, &limits)?);
    let r = match name {
        "minkowski" => op(name, pa.minkowski_sum(&pb))?,
        "pontryagin" => op(name, pa.pontryagin_diff(&pb))?,
        "intersect" => op(name, pa.intersect(&pb))?,
        "hull" => op(name, pa.hull_union(&pb))?,
        other => return Err(CliError::Usage(format!("unknown operation {other}"))),
    };
    op(name, r.canonical().map(|_| ()))?;
    save(output, &r, None)
}

pub(super) fn read_matrix(path: &Path, cols: usize) -> Result<DMatrix<f64>, CliError> {
    let bad = |problem: String| CliError::Usage(format!("{}: {problem}", show(path)));
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let rows: Vec<Vec<f64>> = serde_json::from_str(&text)
        .map_err(|e| bad(format!("malformed matrix JSON (an array of rows): {e}")))?;
    if rows.is_empty() {
        return Err(bad("the matrix has no rows".into()));
    }
    for (i, r) in rows.iter().enumerate() {
        if r.len() != cols {
            return Err(bad(format!(
                "row {i} has {} entries, the set is {cols}-D",
                r.len()
            )));
        }
        if let Some(j) = r.iter().position(|x| !x.is_finite()) {
            return Err(bad(format!("entry [{i}][{j}] is not finite")));
        }
    }
    Ok(DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j]))
}

/// The JSON summary printed by `poly info`.
#[derive(Debug, Serialize)]
pub struct Info {
    /// Ambient dimension.
    pub dim: usize,
    /// Is the set empty?
    pub empty: bool,
    /// Is it bounded? (false only for an unbounded H-set; then the rest is null)
    pub bounded: bool,
    /// Dimension of the affine hull (null when empty or unbounded).
    pub affine_dim: Option<usize>,
    /// Number of facets (inequality rows of the minimal H-form).
    pub n_facets: Option<usize>,
    /// Number of equality rows of the minimal H-form (flat sets).
    pub n_equalities: Option<usize>,
    /// Number of vertices.
    pub n_vertices: Option<usize>,
    /// Volume (0 for flat sets).
    pub volume: Option<f64>,
    /// Chebyshev centre (within the affine hull for flat sets).
    pub chebyshev_center: Option<Vec<f64>>,
    /// Chebyshev radius in R^n (0 for flat sets).
    pub chebyshev_radius: Option<f64>,
    /// Lower corner of the box hull.
    pub box_lo: Option<Vec<f64>>,
    /// Upper corner of the box hull.
    pub box_hi: Option<Vec<f64>>,
}

fn info(path: &Path, s: &SetFile, limits: &ZonotopeLimits) -> Result<Info, CliError> {
    let input_err = |source| CliError::input(show(path), source);
    let p = s.to_polytope(limits).map_err(input_err)?;
    let dim = p.dim();
    let mut info = Info {
        dim,
        empty: false,
        bounded: true,
        affine_dim: None,
        n_facets: None,
        n_equalities: None,
        n_vertices: None,
        volume: None,
        chebyshev_center: None,
        chebyshev_radius: None,
        box_lo: None,
        box_hi: None,
    };
    if !p.is_bounded().map_err(input_err)? {
        info.bounded = false;
        return Ok(info);
    }
    let c = p.canonical().map_err(input_err)?;
    if c.is_empty() {
        info.empty = true;
        info.n_facets = Some(0);
        info.n_equalities = Some(0);
        info.n_vertices = Some(0);
        info.volume = Some(0.0);
        return Ok(info);
    }
    info.affine_dim = Some(c.affine_dim());
    info.n_facets = Some(c.h.n_ineq());
    info.n_equalities = Some(c.h.n_eq());
    info.n_vertices = Some(c.vertices.ncols());
    info.volume = Some(p.volume().map_err(input_err)?);
    let ball = p.chebyshev().map_err(input_err)?;
    info.chebyshev_center = Some(ball.center.iter().copied().collect());
    info.chebyshev_radius = Some(ball.radius);
    let (lo, hi) = p.box_hull().map_err(input_err)?;
    info.box_lo = Some(lo.iter().copied().collect());
    info.box_hi = Some(hi.iter().copied().collect());
    Ok(info)
}
