//! `tubesynth family VEHICLE --speeds LO:HI:STEP --mu LIST [--tune] [--overlap M] [-o DIR]`.
//!
//! Writes `DIR/members/<member>.tube.{ron,json}` for every cell that certified (each verified
//! first), then `DIR/NAME.family.{ron,json}` and the heat maps `DIR/NAME.family.svg`. A cell
//! with no tube is listed with its one-line reason; the command succeeds if at least one member
//! certified.

use super::synth::{load_vehicle, output_paths};
use super::CliError;
use crate::family::{
    build_members, family_file, parse_mu, parse_speeds, Cell, FamilySettings, DEFAULT_OVERLAP,
};
use crate::io::write_atomic;
use crate::plot::{family_figure::family_figure, render_svg};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;
use tubesynth_runtime::schema::FileFormat;

/// Arguments of `tubesynth family`.
#[derive(Debug, clap::Args)]
pub struct FamilyArgs {
    /// Template vehicle file (RON).
    pub vehicle: PathBuf,
    /// Nominal speeds, m/s: `LO:HI:STEP`.
    #[arg(long)]
    pub speeds: String,
    /// Friction coefficients, comma-separated.
    #[arg(long)]
    pub mu: String,
    /// Tune every member's weights first (`tubesynth tune`), seeded by a certified neighbour.
    #[arg(long)]
    pub tune: bool,
    /// Evaluations per member when tuning.
    #[arg(long, default_value_t = 500)]
    pub tune_budget: usize,
    /// Overlap M of neighbouring vx_p envelopes, m/s (Δ = STEP/2 + M).
    #[arg(long, default_value_t = DEFAULT_OVERLAP)]
    pub overlap: f64,
    /// Keep the template's yaw-rate bound instead of μg/v̄.
    #[arg(long)]
    pub fixed_yaw_rate: bool,
    /// Seed of the tuner.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output directory.
    #[arg(short, long, default_value = "families")]
    pub output: PathBuf,
}

fn write(path: &Path, text: &str) -> Result<(), CliError> {
    write_atomic(path, text)
        .map_err(|e| CliError::Usage(format!("{}: cannot write: {e}", path.display())))
}

fn create(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Usage(format!("{}: cannot create: {e}", dir.display())))
}

/// Run `family`; returns the family file (RON) written.
pub fn run(args: FamilyArgs, out: &mut dyn std::io::Write) -> Result<PathBuf, CliError> {
    let started = Instant::now();
    let (label, template) = load_vehicle(Some(&args.vehicle))?;
    let usage = |e: crate::family::FamilyError| CliError::Usage(e.to_string());
    let (speeds, step) = parse_speeds(&args.speeds).map_err(usage)?;
    let mu = parse_mu(&args.mu).map_err(usage)?;
    let settings = FamilySettings {
        step,
        overlap: args.overlap,
        fixed_yaw_rate: args.fixed_yaw_rate,
        tune_budget: args.tune.then_some(args.tune_budget),
        seed: args.seed,
    };
    settings.validate().map_err(usage)?;
    let n = speeds.len() * mu.len();
    writeln!(
        out,
        "family of {} ({label}): {} speeds × {} μ = {n} cells, vx_p within ±{:.3} m/s of v̄{}",
        template.name,
        speeds.len(),
        mu.len(),
        settings.delta(),
        if args.tune { ", tuned" } else { "" }
    )?;
    let bar = ProgressBar::new(n as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} members [{elapsed}]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let built = build_members(&template, &speeds, &mu, &settings, &|| bar.inc(1));
    bar.finish_and_clear();
    let cells: Vec<Cell> = built.map_err(|e| CliError::Vehicle {
        path: label.clone(),
        message: e.to_string(),
    })?;
    let members_dir = args.output.join("members");
    create(&members_dir)?;
    for c in &cells {
        if let Ok(m) = &c.outcome {
            let (ron_path, json_path) = output_paths(&members_dir, &m.vehicle.name);
            for (path, fmt) in [(&ron_path, FileFormat::Ron), (&json_path, FileFormat::Json)] {
                let text = m
                    .set
                    .render(fmt)
                    .map_err(|e| CliError::Usage(e.to_string()))?;
                write(path, &text)?;
            }
        }
    }
    let ff = family_file(&template, &speeds, &mu, &cells);
    let base = args.output.join(format!("{}.family", template.name));
    let svg = render_svg(&family_figure(&ff)).map_err(|e| CliError::Usage(e.to_string()))?;
    write(&base.with_extension("family.svg"), &svg)?;
    let ron_path = base.with_extension("family.ron");
    for (path, fmt) in [
        (ron_path.clone(), FileFormat::Ron),
        (base.with_extension("family.json"), FileFormat::Json),
    ] {
        let text = fmt
            .render(&ff)
            .map_err(|e| CliError::Usage(e.to_string()))?;
        write(&path, &text)?;
    }
    let failed: Vec<&Cell> = cells.iter().filter(|c| c.outcome.is_err()).collect();
    for c in &failed {
        if let Err(reason) = &c.outcome {
            writeln!(
                out,
                "  no tube at v̄ {} m/s, μ {}: {reason}",
                c.v_nominal, c.mu
            )?;
        }
    }
    let certified = n - failed.len();
    writeln!(
        out,
        "{certified} of {n} members certified, {} failed ({:.2} s); wrote {} (members in {})",
        failed.len(),
        started.elapsed().as_secs_f64(),
        ron_path.display(),
        members_dir.display()
    )?;
    if certified == 0 {
        return Err(CliError::Vehicle {
            path: label,
            message: format!("no member of the {n} cells certified; the family file lists why"),
        });
    }
    Ok(ron_path)
}
