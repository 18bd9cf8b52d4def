//! `tubesynth invariant --a A.json [--b B.json] [--k K.json | --lqr Q,R] --x X.json [--u U.json]
//! [--w W.json] --kind mpi|mrpi-max|ci|rci|nstep [--steps N] [--target T.json]
//! [--max-iterations N] -o OUT.json`: a maximal invariant set with its certificate.

use super::poly::{check_output, load, read_matrix};
use super::CliError;
use crate::invariant::{compute, InvariantError, InvariantSettings, Kind, Problem};
use crate::io::{to_invariant_file, write_atomic};
use crate::polytope::{Polytope, ZonotopeLimits};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};
use tubesynth_runtime::schema::FileFormat;

/// `--kind` of `tubesynth invariant`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum KindArg {
    /// O∞ of x⁺ = A x or (A + BK) x (Gilbert & Tan).
    Mpi,
    /// The maximal RPI set of x⁺ = A x + w (Kolmanovsky & Gilbert).
    MrpiMax,
    /// The maximal control invariant set C∞.
    Ci,
    /// The maximal robust control invariant set.
    Rci,
    /// The N-step backward reachable set K_N(X, T).
    Nstep,
}

impl KindArg {
    fn kind(self) -> Kind {
        match self {
            Self::Mpi => Kind::Mpi,
            Self::MrpiMax => Kind::MrpiMax,
            Self::Ci => Kind::Ci,
            Self::Rci => Kind::Rci,
            Self::Nstep => Kind::NStep,
        }
    }
}

/// Arguments of `tubesynth invariant`.
#[derive(Debug, clap::Args)]
pub struct InvariantArgs {
    /// A (n × n) as JSON, an array of rows.
    #[arg(long = "a")]
    pub a: PathBuf,
    /// B (n × m) as JSON rows.
    #[arg(long = "b")]
    pub b: Option<PathBuf>,
    /// A gain K (m × n, u = K x) as JSON rows: closes the loop for mpi/mrpi-max/nstep, seeds
    /// the inner set of ci/rci.
    #[arg(long = "k", conflicts_with = "lqr")]
    pub k: Option<PathBuf>,
    /// The LQR gain instead of --k: `Q,R`, each a number (times the identity) or a JSON
    /// matrix file, e.g. `1,0.1`.
    #[arg(long)]
    pub lqr: Option<String>,
    /// The state constraint X (polytope file).
    #[arg(long = "x")]
    pub x: PathBuf,
    /// The input constraint U (polytope file).
    #[arg(long = "u")]
    pub u: Option<PathBuf>,
    /// The disturbance set W (polytope file), for mrpi-max, rci and nstep.
    #[arg(long = "w")]
    pub w: Option<PathBuf>,
    /// Which set.
    #[arg(long, value_enum)]
    pub kind: KindArg,
    /// N of nstep.
    #[arg(long, default_value_t = 1)]
    pub steps: usize,
    /// The target T of nstep (polytope file).
    #[arg(long)]
    pub target: Option<PathBuf>,
    /// Largest t (mpi, mrpi-max) or number of pre-set steps (ci, rci).
    #[arg(long, default_value_t = InvariantSettings::default().max_iterations)]
    pub max_iterations: usize,
    /// Steps of the certified inner set grown from a seed when ci/rci does not converge.
    #[arg(long, default_value_t = InvariantSettings::default().inner_steps)]
    pub inner_steps: usize,
    /// Output file (.json or .ron).
    #[arg(short, long)]
    pub output: PathBuf,
}

fn set(path: &Path) -> Result<Polytope, CliError> {
    let p = load(path)?
        .to_polytope(&ZonotopeLimits::default())
        .map_err(|e| CliError::input(path.display().to_string(), e))?;
    Ok(p)
}

fn weight(text: &str, n: usize, what: &str) -> Result<DMatrix<f64>, CliError> {
    match text.trim().parse::<f64>() {
        Ok(q) if q.is_finite() => Ok(DMatrix::identity(n, n) * q),
        Ok(_) => Err(CliError::Usage(format!("--lqr: {what} is not finite"))),
        Err(_) => read_matrix(Path::new(text.trim()), n),
    }
}

fn lqr_gain(
    spec: &str,
    a: &DMatrix<f64>,
    b: Option<&DMatrix<f64>>,
) -> Result<DMatrix<f64>, CliError> {
    let b = b.ok_or_else(|| CliError::Usage("--lqr needs --b".into()))?;
    let Some((q, r)) = spec.split_once(',') else {
        return Err(CliError::Usage(format!(
            "--lqr takes `Q,R` (numbers or matrix files), got {spec:?}"
        )));
    };
    let q = weight(q, a.nrows(), "Q")?;
    let r = weight(r, b.ncols(), "R")?;
    crate::vehicle::lqr(a, b, &q, &r).map_err(|e| CliError::Usage(format!("--lqr: {e}")))
}

/// Which flag and file an argument of the library came from.
fn blame(e: InvariantError, args: &InvariantArgs) -> CliError {
    let InvariantError::Input { arg, problem } = &e else {
        if let InvariantError::Unstable { .. } = e {
            return CliError::Usage(format!("--a {}: {e}", args.a.display()));
        }
        return CliError::Usage(format!("invariant: {e}"));
    };
    let (flag, path): (&str, Option<&PathBuf>) = match *arg {
        "A" => ("--a", Some(&args.a)),
        "B" => ("--b", args.b.as_ref()),
        "K" => ("--k", args.k.as_ref()),
        "X" => ("--x", Some(&args.x)),
        "U" => ("--u", args.u.as_ref()),
        "W" => ("--w", args.w.as_ref()),
        "target" => ("--target", args.target.as_ref()),
        _ => ("invariant", None),
    };
    match path {
        Some(p) => CliError::Usage(format!("{flag} {}: {problem}", p.display())),
        None => CliError::Usage(format!("{flag}: {problem}")),
    }
}

/// Read the arguments into a [`Problem`].
pub fn problem(args: &InvariantArgs) -> Result<Problem, CliError> {
    let x = set(&args.x)?;
    let n = x.dim();
    let flag = |flag: &str, e: CliError| CliError::Usage(format!("{flag} {e}"));
    let a = read_matrix(&args.a, n).map_err(|e| flag("--a", e))?;
    if a.nrows() != n {
        return Err(CliError::Usage(format!(
            "--a {}: A has {} rows, X is {n}-D",
            args.a.display(),
            a.nrows()
        )));
    }
    let b = args
        .b
        .as_deref()
        .map(|p| read_matrix_any(p, n))
        .transpose()?;
    let k = match (&args.k, &args.lqr) {
        (Some(p), _) => Some(read_matrix(p, n).map_err(|e| flag("--k", e))?),
        (None, Some(spec)) => Some(lqr_gain(spec, &a, b.as_ref())?),
        (None, None) => None,
    };
    let opt = |p: &Option<PathBuf>| p.as_deref().map(set).transpose();
    Ok(Problem {
        kind: args.kind.kind(),
        a,
        b,
        k,
        x,
        u: opt(&args.u)?,
        w: opt(&args.w)?,
        target: opt(&args.target)?,
        steps: args.steps,
    })
}

/// B has n rows and any number of columns.
fn read_matrix_any(path: &Path, n: usize) -> Result<DMatrix<f64>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Usage(format!("{}: cannot read: {e}", path.display())))?;
    let rows: Vec<Vec<f64>> = serde_json::from_str(&text).map_err(|e| {
        CliError::Usage(format!(
            "{}: malformed matrix JSON (an array of rows): {e}",
            path.display()
        ))
    })?;
    let cols = rows.first().map_or(0, Vec::len);
    if rows.len() != n {
        return Err(CliError::Usage(format!(
            "--b {}: B has {} rows, X is {n}-D",
            path.display(),
            rows.len()
        )));
    }
    read_matrix(path, cols)
}

/// Run `invariant`.
pub fn run(args: InvariantArgs, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    check_output(&args.output)?;
    let problem = problem(&args)?;
    let settings = InvariantSettings {
        max_iterations: args.max_iterations,
        inner_steps: args.inner_steps,
        ..InvariantSettings::default()
    };
    let bar =
        ProgressBar::new_spinner().with_message(format!("{} iteration 0", args.kind.kind().name()));
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{elapsed}]")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(100));
    let started = std::time::Instant::now();
    let kind = problem.kind.name();
    let outcome = compute(&problem, &settings, &mut |p| {
        bar.set_message(format!("{kind} iteration {}, {} rows", p.iteration, p.rows))
    });
    bar.finish_and_clear();
    let outcome = outcome.map_err(|e| blame(e, &args))?;
    let elapsed = started.elapsed();
    let file = to_invariant_file(&problem, &outcome).map_err(|e| CliError::op("invariant", e))?;
    let fmt = FileFormat::from_path(&args.output).map_err(|e| CliError::Usage(e.to_string()))?;
    let text = fmt
        .render(&file)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    write_atomic(&args.output, &text)
        .map_err(|e| CliError::Usage(format!("{}: cannot write: {e}", args.output.display())))?;
    writeln!(out, "{kind}: {} — {}", outcome.verdict.name(), outcome.note)?;
    if let Some(s) = &outcome.set {
        let h = s.hrep().map_err(|e| CliError::op("invariant", e))?;
        let v = s.vertices().map_err(|e| CliError::op("invariant", e))?;
        writeln!(
            out,
            "set: {} facets, {} vertices{}",
            h.n_ineq(),
            v.ncols(),
            if outcome.invariant {
                ""
            } else {
                " (NOT invariant)"
            }
        )?;
    }
    if let Some(c) = &outcome.certificate {
        writeln!(out, "certificate: {}", c.describe())?;
    }
    if let Some(i) = &outcome.inner {
        writeln!(out, "inner set: {}; {}", i.method, i.certificate.describe())?;
    }
    writeln!(
        out,
        "wrote {} ({} iterations, {:.1} ms)",
        args.output.display(),
        outcome.iterations,
        elapsed.as_secs_f64() * 1e3
    )?;
    Ok(())
}

#[derive(serde::Deserialize)]
struct Head {
    format: String,
}

/// The invariant-set file at `path`, `Ok(None)` when the file is not one (`verify` and `plot`
/// then treat it as a tube set file).
fn read_invariant(path: &Path) -> Result<Option<crate::io::InvariantFile>, CliError> {
    use crate::io::{InvariantFile, INVARIANT_FORMAT};
    use tubesynth_runtime::schema::SchemaFile;
    let (Ok(fmt), Ok(text)) = (FileFormat::from_path(path), std::fs::read_to_string(path)) else {
        return Ok(None);
    };
    match fmt.parse::<Head>(&text) {
        Ok(h) if h.format == INVARIANT_FORMAT => InvariantFile::parse(&text, fmt)
            .map(Some)
            .map_err(|e| CliError::Vehicle {
                path: path.display().to_string(),
                message: e.to_string(),
            }),
        _ => Ok(None),
    }
}

/// `tubesynth verify` on an invariant-set file: `Ok(false)` when the file is not one.
pub fn verify_if_invariant(path: &Path, out: &mut dyn std::io::Write) -> Result<bool, CliError> {
    use crate::io::verify_invariant;
    let Some(f) = read_invariant(path)? else {
        return Ok(false);
    };
    let label = path.display().to_string();
    let v = verify_invariant(&f).map_err(|message| CliError::Vehicle {
        path: label.clone(),
        message,
    })?;
    match &v.certificate {
        Some(c) => writeln!(
            out,
            "{label}: {} set, certificate holds ({}){}",
            f.kind,
            c.describe(),
            if v.maximality_checked {
                format!("; O_{} recomputed from the problem equals the set (t* and maximality re-proved)", f.index.unwrap_or(0))
            } else {
                String::new()
            }
        )?,
        None => writeln!(
            out,
            "{label}: {} — no set is marked invariant ({})",
            f.verdict, f.note
        )?,
    }
    if let Some(c) = &v.inner {
        writeln!(
            out,
            "{label}: inner set certificate holds ({})",
            c.describe()
        )?;
    }
    Ok(true)
}

/// The vertices of a 2-D polygon in counter-clockwise order (empty for an empty set).
fn polygon(p: &Polytope, axes: (usize, usize)) -> Result<Vec<(f64, f64)>, CliError> {
    let fail = |e| CliError::op("plot", e);
    if p.is_empty().map_err(fail)? {
        return Ok(Vec::new());
    }
    let q = p.project(&[axes.0, axes.1]).map_err(fail)?;
    let v = q.vertices().map_err(fail)?;
    let mut pts: Vec<(f64, f64)> = v.column_iter().map(|c| (c[0], c[1])).collect();
    let n = pts.len().max(1) as f64;
    let (cx, cy) = pts
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p.0 / n, y + p.1 / n));
    pts.sort_by(|a, b| {
        (a.1 - cy)
            .atan2(a.0 - cx)
            .total_cmp(&(b.1 - cy).atan2(b.0 - cx))
    });
    Ok(pts)
}

/// `tubesynth plot` of an invariant-set file: `Ok(false)` when the file is not one.
pub fn plot_if_invariant(
    path: &Path,
    axes: &str,
    output: Option<&Path>,
    out: &mut dyn std::io::Write,
) -> Result<bool, CliError> {
    use crate::io::problem_of;
    use crate::plot::invariant_figure::{invariant_figure, InvariantPicture};
    let Some(f) = read_invariant(path)? else {
        return Ok(false);
    };
    let label = path.display().to_string();
    let fail = |message: String| CliError::Vehicle {
        path: label.clone(),
        message,
    };
    let problem = problem_of(&f).map_err(fail)?;
    let n = problem.a.nrows();
    // `x1,x2` or `1,2`; the tube plot's default names mean the first two states
    let index = |s: &str| -> Option<usize> {
        let s = s.trim().trim_start_matches('x');
        s.parse::<usize>()
            .ok()
            .filter(|&i| i >= 1 && i <= n)
            .map(|i| i - 1)
    };
    let picked = match axes.split_once(',') {
        _ if axes == "e_y,e_psi" => Some((0, 1.min(n - 1))),
        Some((a, b)) => index(a).zip(index(b)),
        None => None,
    };
    let Some(axes) = picked.filter(|(a, b)| a != b || n == 1) else {
        return Err(CliError::Usage(format!(
            "--axes: expected two different state indices `x1,x2` (1 to {n}) for this {n}-D set, got {axes:?}"
        )));
    };
    if n < 2 {
        return Err(CliError::Usage(
            "plot: a 1-D set has no 2-D projection".into(),
        ));
    }
    let read = |p: &tubesynth_runtime::schema::PolytopeFile| -> Result<Polytope, CliError> {
        crate::io::SetFile::to_polytope(
            &crate::io::read_set_file(p).map_err(|e| fail(e.to_string()))?,
            &ZonotopeLimits::default(),
        )
        .map_err(|e| fail(e.to_string()))
    };
    let constraint = Some(polygon(&problem.x, axes)?);
    let iterates = f
        .iterates
        .iter()
        .map(|p| read(p).and_then(|p| polygon(&p, axes)))
        .collect::<Result<Vec<_>, _>>()?;
    let set = match &f.set {
        Some(s) => Some((
            format!(
                "{} ({})",
                f.kind,
                if f.invariant {
                    "certified"
                } else {
                    "NOT invariant"
                }
            ),
            polygon(&read(s)?, axes)?,
        )),
        None => None,
    };
    let inner = match &f.inner {
        Some(i) => Some(polygon(&read(&i.set)?, axes)?),
        None => None,
    };
    let picture = InvariantPicture {
        title: format!("{} — {} ({label})", f.kind, f.verdict),
        x_label: format!("x{}", axes.0 + 1),
        y_label: format!("x{}", axes.1 + 1),
        constraint,
        iterates,
        set,
        inner,
    };
    let svg = crate::plot::render_svg(&invariant_figure(&picture))
        .map_err(|e| fail(format!("plot: {e}")))?;
    let out_path = output
        .map(Path::to_path_buf)
        .unwrap_or_else(|| super::svg_path::default_svg_path(path));
    if out_path.extension().is_none_or(|e| e != "svg") {
        return Err(CliError::Usage(format!(
            "{}: the output must end in .svg",
            out_path.display()
        )));
    }
    write_atomic(&out_path, &svg)
        .map_err(|e| CliError::Usage(format!("{}: cannot write: {e}", out_path.display())))?;
    writeln!(out, "wrote {}", out_path.display())?;
    Ok(true)
}
