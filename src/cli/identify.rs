//! `tubesynth identify VEHICLE LOG... [--form box|rate|zonotope] [--holdout F] [--discard K]
//! [--confidence B] [--synth] [-o OUT.ron] [--report R.json] [--plot FIG.svg]`.

use super::synth::{certified_set, load_vehicle, output_paths};
use super::CliError;
use crate::family::{parse_mu, parse_speeds};
use crate::identify::figure::identification_figure;
use crate::identify::vehicle_text::identified_text;
use crate::identify::{identify, read_logs, FamilySpec, Form, IdentifySettings, LogSettings};
use crate::io::write_atomic;
use crate::plot::render_svg;
use crate::vehicle::{TubeDesign, STATE_NAMES};
use std::path::{Path, PathBuf};
use tubesynth_runtime::schema::FileFormat;

/// Arguments of `tubesynth identify`.
#[derive(Debug, clap::Args)]
pub struct IdentifyArgs {
    /// Vehicle file (RON) whose model and envelope the residuals are taken with.
    pub vehicle: PathBuf,
    /// Logs (CSV, docs/logs.md).
    #[arg(required = true)]
    pub logs: Vec<PathBuf>,
    /// The form of W.
    #[arg(long, value_enum, default_value = "box")]
    pub form: Form,
    /// Share of the trials held out of the fit (seeded), whose coverage is reported.
    #[arg(long, default_value_t = 0.0)]
    pub holdout: f64,
    /// Discard this many residuals (the largest) before the fit.
    #[arg(long, default_value_t = 0)]
    pub discard: usize,
    /// β: ε holds with confidence 1 − β.
    #[arg(long, default_value_t = 1e-3)]
    pub confidence: f64,
    /// Seed of the hold-out and direction splits.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Turn unparsable or non-finite values and non-increasing times into counted splits.
    #[arg(long)]
    pub skip_bad_rows: bool,
    /// Identify the template W of a family over these speeds (`LO:HI:STEP`, m/s, as `tubesynth
    /// family --speeds`): each sample is taken against the member in charge of it.
    #[arg(long, requires = "family_mu")]
    pub family_speeds: Option<String>,
    /// The family's μ (comma-separated, as `tubesynth family --mu`).
    #[arg(long, requires = "family_speeds")]
    pub family_mu: Option<String>,
    /// The family's overlap between neighbouring members' vx_p ranges, m/s.
    #[arg(long, default_value_t = crate::family::DEFAULT_OVERLAP)]
    pub overlap: f64,
    /// Go on to the certified set files, next to OUT.
    #[arg(long)]
    pub synth: bool,
    /// The identified vehicle file (default: `<vehicle>.identified.ron` beside the vehicle).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write the report (JSON) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write the figure (SVG) here.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Write every residual here (CSV: file, trial, t, member, the six errors, its gauge in the
    /// identified W, held out or not), to see which state and which part of a manoeuvre drive W.
    #[arg(long)]
    pub residuals: Option<PathBuf>,
}

fn default_output(vehicle: &Path) -> PathBuf {
    let stem = vehicle
        .file_stem()
        .map_or("vehicle".into(), |s| s.to_string_lossy().into_owned());
    vehicle.with_file_name(format!("{stem}.identified.ron"))
}

/// Every residual as a CSV row.
fn residuals_csv(id: &crate::identify::Identification, logs: &crate::identify::Logs) -> String {
    use std::fmt::Write;
    let r = &id.residuals;
    let mut s = String::from(
        "file,trial,t,member,e_vy_p,e_vx_p,e_yaw_rate,e_e_psi,e_e_y,e_s,gauge,held_out\n",
    );
    let members: Vec<String> = match &id.report.members[..] {
        [] => vec![id.report.vehicle.clone()],
        m => m.iter().map(|(name, _)| name.clone()).collect(),
    };
    for k in 0..r.e.len() {
        let trial = r.trial[k] as usize;
        let t = &logs.trials[trial];
        let e = &r.e[k];
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{:.6},{}",
            logs.files[t.file].file,
            t.label,
            r.t[k],
            members.get(r.member[k] as usize).map_or("", String::as_str),
            e[0],
            e[1],
            e[2],
            e[3],
            e[4],
            e[5],
            id.gauges[k],
            !id.training[trial]
        );
    }
    s
}

fn list(xs: &[f64]) -> String {
    xs.iter()
        .map(|x| format!("{x:.4e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Run `identify`; returns the identified vehicle file's path.
pub fn run(args: IdentifyArgs, out: &mut dyn std::io::Write) -> Result<PathBuf, CliError> {
    let (label, f) = load_vehicle(Some(&args.vehicle))?;
    let original = std::fs::read_to_string(&args.vehicle).map_err(|e| CliError::Vehicle {
        path: label.clone(),
        message: format!("cannot read: {e}"),
    })?;
    let fail = |e: crate::identify::IdentifyError| CliError::Usage(e.to_string());
    let paths: Vec<&Path> = args.logs.iter().map(PathBuf::as_path).collect();
    let logs = read_logs(
        &paths,
        &LogSettings {
            ts: f.ts,
            skip_bad_rows: args.skip_bad_rows,
        },
    )
    .map_err(fail)?;
    let family = match (&args.family_speeds, &args.family_mu) {
        (Some(speeds), Some(mu)) => {
            let grid = |e: crate::family::FamilyError| CliError::Usage(e.to_string());
            let (speeds, step) = parse_speeds(speeds).map_err(grid)?;
            if !(args.overlap.is_finite() && args.overlap >= 0.0) {
                return Err(CliError::Usage(format!(
                    "--overlap must be a non-negative number of m/s, is {}",
                    args.overlap
                )));
            }
            Some(FamilySpec {
                speeds,
                mu: parse_mu(mu).map_err(grid)?,
                delta: step / 2.0 + args.overlap,
            })
        }
        _ => None,
    };
    if args.synth && family.is_some() {
        return Err(CliError::Usage(
            "--synth makes one car's set files; for a family run `tubesynth family` on the \
             identified template"
                .into(),
        ));
    }
    let settings = IdentifySettings {
        form: args.form,
        holdout: args.holdout,
        discard: args.discard,
        beta: args.confidence,
        seed: args.seed,
        family,
    };
    let id = identify(&f, &logs, &settings).map_err(fail)?;
    let rep = &id.report;
    let rows: usize = rep.logs.iter().map(|l| l.read.rows).sum();
    let outside: usize = rep.logs.iter().map(|l| l.outside_envelope).sum();
    let trials: usize = rep.logs.iter().map(|l| l.read.trials).sum();
    writeln!(
        out,
        "{} logs, {trials} trials, {rows} rows: {} residuals in Ξ × U ({outside} samples outside \
         left out), {} trials fitted, {} held out",
        rep.logs.len(),
        rep.residuals.0 + rep.residuals.1,
        rep.trials.0,
        rep.trials.1
    )?;
    let empty: Vec<&str> = rep
        .logs
        .iter()
        .filter(|l| l.residuals == 0)
        .map(|l| l.read.file.as_str())
        .collect();
    if !empty.is_empty() {
        writeln!(
            out,
            "{} logs gave no residual in Ξ × U (listed in the report), e.g. {}",
            empty.len(),
            empty[0]
        )?;
    }
    writeln!(out, "states: {}", STATE_NAMES.join(", "))?;
    match (&rep.w, &rep.generators) {
        (Some(w), _) => writeln!(out, "{} W: w = [{}]", rep.form, list(w))?,
        (None, Some(g)) => writeln!(out, "zonotope W: {} generators", g.len())?,
        _ => {}
    }
    writeln!(out, "  W_d half-widths      [{}]", list(&rep.w_d_radius))?;
    writeln!(
        out,
        "  the file's W_d       [{}] ({})",
        list(&rep.file_w.w_d_radius),
        rep.file_w.reading
    )?;
    let bias: Vec<f64> = rep.stats.iter().map(|s| s.mean).collect();
    writeln!(out, "  mean residual (bias) [{}]", list(&bias))?;
    let holdout = rep.coverage_holdout.map_or("no hold-out".into(), |c| {
        format!("hold-out coverage {c:.4}")
    });
    let eps = |e: Option<f64>| e.map_or("n/a (too few samples)".into(), |e| format!("{e:.3e}"));
    let thin = &rep.confidence_by_unit[1];
    writeln!(
        out,
        "coverage: training {:.4}, {holdout}; ε = {} over {} trials at confidence {}",
        rep.coverage_train,
        eps(rep.epsilon),
        rep.confidence_by_unit[0].samples,
        rep.confidence
    )?;
    match thin.lag {
        Some(lag) => writeln!(
            out,
            "  ε = {} over {} residuals thinned at their decorrelation lag {lag}",
            eps(thin.epsilon),
            thin.samples
        )?,
        None => writeln!(out, "  thinned residuals: {}", thin.assumes)?,
    }
    for (name, m) in &rep.members {
        match m.kappa {
            Some(k) => writeln!(out, "  member {name}: κ* = {k:.3} (binding: {})", m.binding)?,
            None => writeln!(out, "  member {name}: no tube ({})", m.binding)?,
        }
    }
    let whose = if rep.members.is_empty() {
        "with the file's tube gain"
    } else {
        "for the weakest member"
    };
    match rep.margin.kappa {
        Some(k) => writeln!(
            out,
            "disturbance margin κ* = {k:.3} {whose} (binding: {})",
            rep.margin.binding
        )?,
        None => writeln!(out, "no tube at any scale: {}", rep.margin.binding)?,
    }
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.vehicle));
    let write = |path: &Path, text: &str| {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| CliError::Usage(format!("{}: cannot create: {e}", dir.display())))?;
        }
        write_atomic(path, text)
            .map_err(|e| CliError::Usage(format!("{}: cannot write: {e}", path.display())))
    };
    let mut certified = rep.certified;
    let mut set_paths = None;
    if args.synth {
        if !certified {
            let why = match rep.margin.kappa {
                Some(k) => format!(
                    "κ* = {k:.3} < 1: W must shrink by that factor, the binding constraint is {}",
                    rep.margin.binding
                ),
                None => rep.margin.binding.clone(),
            };
            return Err(CliError::Vehicle {
                path: label,
                message: format!("no tube with the identified W: {why}"),
            });
        }
        let (_, _, tf) = certified_set(&id.vehicle, &label, &mut |_| {})?;
        certified = true;
        let dir = output.parent().unwrap_or(Path::new("."));
        let (ron_path, json_path) = output_paths(dir, &id.vehicle.name);
        for (path, fmt) in [(&ron_path, FileFormat::Ron), (&json_path, FileFormat::Json)] {
            write(
                path,
                &tf.render(fmt).map_err(|e| CliError::Usage(e.to_string()))?,
            )?;
        }
        set_paths = Some((ron_path, json_path));
    }
    write(&output, &identified_text(&original, &id.vehicle))?;
    writeln!(out, "wrote {}", output.display())?;
    if let Some((r, j)) = set_paths {
        writeln!(out, "wrote {} and {} (verified)", r.display(), j.display())?;
    }
    if let Some(path) = &args.report {
        let mut report = id.report.clone();
        report.certified = certified;
        let text =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Usage(e.to_string()))?;
        write(path, &(text + "\n"))?;
        writeln!(out, "wrote {}", path.display())?;
    }
    if let Some(path) = &args.residuals {
        write(path, &residuals_csv(&id, &logs))?;
        writeln!(out, "wrote {}", path.display())?;
    }
    if let Some(path) = &args.plot {
        let design = TubeDesign::new(&f).map_err(|e| CliError::Vehicle {
            path: label.clone(),
            message: e.to_string(),
        })?;
        let file_radius = design.w_radius();
        let svg = render_svg(&identification_figure(&id, &file_radius))
            .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
        write(path, &svg)?;
        writeln!(out, "wrote {}", path.display())?;
    }
    Ok(output)
}
