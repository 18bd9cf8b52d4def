//! `tubesynth tune VEHICLE [-o OUT.ron] [--report OUT.json] [--pareto OUT.svg] [--budget N]
//! [--seed S] [--time-limit SECONDS] [--optimiser nelder-mead|particle-swarm]`.
//!
//! The search runs first; the chosen weights are then synthesised in full and their set file
//! verified, and only then are the tuned vehicle file and its set files written. When no weights
//! certify at the file's W, no tube or tuned file is written, the report (if asked for) says
//! `"certified": false`, and the command fails with one line: the best κ*, the binding
//! constraint and the weights that reached it.

use super::synth::{certified_set, load_vehicle, output_paths};
use super::CliError;
use crate::io::write_atomic;
use crate::plot::{render_svg, tuning_figure::pareto_figure};
use crate::tune::{
    tune, tune_report, tuned_vehicle, tuned_vehicle_text, Evaluation, Optimiser, StopReason,
    TuneResult, TuneSettings,
};
use crate::vehicle::{TubeGain, Weights};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;
use tubesynth_runtime::schema::FileFormat;

/// Arguments of `tubesynth tune`.
#[derive(Debug, clap::Args)]
pub struct TuneArgs {
    /// Vehicle file (RON).
    pub vehicle: PathBuf,
    /// The tuned vehicle file (default: `NAME.tuned.ron` beside the input). Its set files go
    /// beside it, as `<name>_tuned.tube.ron` and `.json`.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write the before/after report as JSON.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Draw every certified design (y_Z against the largest K·Z share) to this SVG.
    #[arg(long)]
    pub pareto: Option<PathBuf>,
    /// Evaluations in all, the file's own design included.
    #[arg(long, default_value_t = 2000)]
    pub budget: usize,
    /// Seed of the random starts (the same seed and budget give the same result).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Stop the search after this many seconds (the result then depends on the machine).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Cap the tube's lateral half-width y_Z at this many metres: one more constraint of the
    /// objective, for controllers whose obstacles pay y_Z (constraint (33)).
    #[arg(long)]
    pub max_y_z: Option<f64>,
    /// The optimiser.
    #[arg(long, value_enum, default_value_t = OptimiserArg::NelderMead)]
    pub optimiser: OptimiserArg,
}

/// `--optimiser`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OptimiserArg {
    /// argmin's Nelder–Mead, eight starts with restarts (the default: docs/tuning.md).
    NelderMead,
    /// argmin's particle swarm, 24 particles.
    ParticleSwarm,
    /// The swarm on half the budget, then Nelder–Mead from its best designs.
    Hybrid,
}

fn settings_of(args: &TuneArgs) -> Result<TuneSettings, CliError> {
    let time_limit = match args.time_limit {
        Some(t) if !(t.is_finite() && t > 0.0) => {
            return Err(CliError::Usage(format!(
                "--time-limit must be a positive number of seconds, is {t}"
            )))
        }
        Some(t) => Some(Duration::from_secs_f64(t)),
        None => None,
    };
    Ok(TuneSettings {
        optimiser: match args.optimiser {
            OptimiserArg::NelderMead => Optimiser::NelderMead,
            OptimiserArg::ParticleSwarm => Optimiser::ParticleSwarm,
            OptimiserArg::Hybrid => Optimiser::Hybrid,
        },
        budget: args.budget,
        seed: args.seed,
        time_limit,
        max_y_z: args.max_y_z,
        ..TuneSettings::default()
    })
}

/// The command that made a tuned file, as its comment gives it.
fn command_line(args: &TuneArgs, s: &TuneSettings) -> String {
    let mut c = format!(
        "tubesynth tune {} --budget {} --seed {} --optimiser {}",
        args.vehicle.display(),
        s.budget,
        s.seed,
        s.optimiser.name()
    );
    if let Some(t) = args.time_limit {
        c.push_str(&format!(" --time-limit {t}"));
    }
    if let Some(y) = args.max_y_z {
        c.push_str(&format!(" --max-y-z {y}"));
    }
    c
}

/// `NAME.tuned.ron` beside the input.
pub fn default_output(vehicle: &Path) -> PathBuf {
    let stem = vehicle
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "vehicle".into());
    vehicle.with_file_name(format!("{stem}.tuned.ron"))
}

fn weights_text(g: &TubeGain) -> String {
    let w = |name: &str, w: &Weights| {
        let l = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!("{name} q [{}] r [{}]", l(&w.q), l(&w.r))
    };
    match g {
        TubeGain::BlockDiagonal {
            lateral,
            longitudinal,
        } => format!(
            "{}, {}",
            w("lateral", lateral),
            w("longitudinal", longitudinal)
        ),
        TubeGain::Full(x) => w("full", x),
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}"))
        .unwrap_or_else(|| "—".into())
}

/// The before/after table.
fn table(r: &TuneResult, out: &mut dyn std::io::Write) -> std::io::Result<()> {
    let row = |e: &Evaluation| {
        let f = e.figures();
        let share = |j: usize| opt(f.map(|f| 100.0 * f.input_share[j]), 1);
        let rho = match &e.outcome {
            crate::tune::Outcome::SmallGain(rho) => Some(*rho),
            _ => f.map(|f| f.small_gain),
        };
        format!(
            "{:>8} {:>9} {:>8} {:>8} {:>6} {:>6} {:>6} {:>7}  {}",
            format!("{:.4}", e.margin()),
            format!("{:.4}", e.objective()),
            opt(f.map(|f| f.y_z), 4),
            opt(f.map(|f| f.s_z), 4),
            share(0),
            share(1),
            share(2),
            opt(rho, 4),
            f.map(|f| f.binding.clone()).unwrap_or_else(|| e.verdict())
        )
    };
    writeln!(
        out,
        "{:<7}{:>8} {:>9} {:>8} {:>8} {:>6} {:>6} {:>6} {:>7}  binding",
        "", "κ*", "objective", "y_Z m", "s_Z m", "β_xf %", "β_yf %", "β_r %", "ρ(M)"
    )?;
    writeln!(out, "{:<7}{}", "before", row(&r.before))?;
    writeln!(out, "{:<7}{}", "after", row(&r.after))?;
    writeln!(
        out,
        "{} evaluations in {:.2} s ({}); K·Z columns: share of each input's range",
        r.evaluations,
        r.elapsed.as_secs_f64(),
        match r.stop {
            StopReason::Budget => "budget spent",
            StopReason::TimeLimit => "time limit",
        }
    )?;
    writeln!(out, "weights before: {}", weights_text(&r.before.gain))?;
    writeln!(out, "weights after:  {}", weights_text(&r.after.gain))
}

fn write_report(
    args: &TuneArgs,
    name: &str,
    r: &TuneResult,
    settings: &TuneSettings,
    certified: bool,
    out: &mut dyn std::io::Write,
) -> Result<(), CliError> {
    if let Some(p) = &args.report {
        let rep = tune_report(name, r, settings, certified);
        let text = serde_json::to_string_pretty(&rep)
            .map_err(|e| CliError::Usage(format!("report: {e}")))?;
        write_text(p, &format!("{text}\n"))?;
        writeln!(out, "wrote {}", p.display())?;
    }
    Ok(())
}

fn write_text(path: &Path, text: &str) -> Result<(), CliError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Usage(format!("{}: cannot create: {e}", dir.display())))?;
    }
    write_atomic(path, text)
        .map_err(|e| CliError::Usage(format!("{}: cannot write: {e}", path.display())))
}

/// Run `tune`; returns the tuned vehicle file written.
pub fn run(args: TuneArgs, out: &mut dyn std::io::Write) -> Result<PathBuf, CliError> {
    let (label, f) = load_vehicle(Some(&args.vehicle))?;
    let settings = settings_of(&args)?;
    let fail = |message: String| CliError::Vehicle {
        path: label.clone(),
        message,
    };
    writeln!(
        out,
        "vehicle {} ({label}): tuning the tube-gain weights for the disturbance margin κ*",
        f.name
    )?;
    let bar = ProgressBar::new(settings.budget as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} evaluations, best κ* {msg} [{elapsed}]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let best = Mutex::new(0.0_f64);
    let progress = |e: &Evaluation| {
        bar.inc(1);
        let mut b = best.lock().unwrap_or_else(|p| p.into_inner());
        if e.objective() > *b {
            *b = e.objective();
            bar.set_message(format!("{:.4}", *b));
        }
    };
    let tuned = tune(&f, &settings, &progress);
    bar.finish_and_clear();
    let r = tuned.map_err(|e| fail(e.to_string()))?;
    table(&r, out)?;
    if let Some(p) = &args.pareto {
        match pareto_figure(&r, &f.name) {
            Some(fig) => {
                let svg = render_svg(&fig).map_err(|e| CliError::Usage(e.to_string()))?;
                write_text(p, &svg)?;
                writeln!(out, "wrote {}", p.display())?;
            }
            None => writeln!(out, "no design certifies: {} not drawn", p.display())?,
        }
    }
    if !r.after.certifies() {
        write_report(&args, &f.name, &r, &settings, false, out)?;
        return Err(fail(format!(
            "no weights certify at the file's W{}: best κ* = {:.4} ({}), reached by {}; shrink \
             W by that factor or widen the envelope",
            args.max_y_z
                .map(|y| format!(" with y_Z ≤ {y} m"))
                .unwrap_or_default(),
            r.after.objective(),
            r.after
                .figures()
                .map(|x| format!("{} binds", x.binding))
                .unwrap_or_else(|| r.after.verdict()),
            weights_text(&r.after.gain)
        )));
    }
    let tuned_file = tuned_vehicle(&f, &r.after);
    let (s, margin, tf) = match certified_set(&tuned_file, &label, &mut |_| {}) {
        Ok(x) => x,
        Err(e) => {
            write_report(&args, &f.name, &r, &settings, false, out)?;
            return Err(e);
        }
    };
    let text = tuned_vehicle_text(
        &f,
        &tuned_file,
        &r.before,
        &r.after,
        &command_line(&args, &settings),
    )
    .map_err(|e| fail(e.to_string()))?;
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.vehicle));
    let dir = output
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let (ron_path, json_path) = output_paths(dir, &tuned_file.name);
    for (path, fmt) in [(&ron_path, FileFormat::Ron), (&json_path, FileFormat::Json)] {
        let t = tf.render(fmt).map_err(|e| CliError::Usage(e.to_string()))?;
        write_text(path, &t)?;
    }
    write_text(&output, &text)?;
    writeln!(
        out,
        "the tuned tube verifies (κ* {margin:.4}, synthesis {:.1} ms); wrote {}, {} and {}",
        s.elapsed.as_secs_f64() * 1e3,
        output.display(),
        ron_path.display(),
        json_path.display()
    )?;
    write_report(&args, &f.name, &r, &settings, true, out)?;
    Ok(output)
}
