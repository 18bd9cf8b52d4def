//! `tubesynth simulate SCENARIO.ron [--set SETFILE] [--trials N] [--controller …] [-o DIR]
//! [--shard I/N | --trial-range A..B]`.

use super::family::FamilyArgs;
use super::synth::{certified_set, load_vehicle};
use super::CliError;
use crate::campaign::{Identity, Part, TrialRange};
use crate::io::verify;
use crate::sim::closed_loop::RunResult;
use crate::sim::closed_loop::{Context, Controller};
use crate::sim::monte_carlo::run_trial_range;
use crate::sim::report::{summaries, tallies, trials_csv_rows, write_outputs, RunInfo};
use crate::sim::scenario::{ControllerChoice, FamilySource, PlantChoice};
use crate::sim::Scenario;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tubesynth_runtime::family::TubeFamily;
use tubesynth_runtime::schema::{SchemaFile, TubeFile};
use tubesynth_runtime::TubeSet;

/// Arguments of `tubesynth simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Scenario file (RON).
    pub scenario: PathBuf,
    /// Set file to use instead of the scenario's (default: the scenario's `set`, else a tube
    /// synthesised from its vehicle file).
    #[arg(long)]
    pub set: Option<PathBuf>,
    /// Trials (default: the scenario's `trials`).
    #[arg(long)]
    pub trials: Option<usize>,
    /// Controllers (default: the scenario's `controller`).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Output directory (default: `out/<scenario name>`).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Also write every run as a driving log (docs/logs.md) into this directory.
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Let the run-time monitor restart the guarantee at every step whose e ∈ Z it confirms,
    /// not only at re-anchorings (docs/runtime.md, "The monitor").
    #[arg(long)]
    pub monitor_restart: bool,
    /// Run shard I of N (0-based: `$SLURM_ARRAY_TASK_ID/N`) of the campaign's trials and write
    /// its part file into the output directory, for `tubesynth merge` (docs/campaigns.md).
    #[arg(long, value_name = "I/N", conflicts_with = "trial_range")]
    pub shard: Option<String>,
    /// Run trials A..B (half-open) of the campaign and write their part file.
    #[arg(long, value_name = "A..B")]
    pub trial_range: Option<String>,
}

/// `--controller`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ControllerArg {
    /// u = ū + K(ξ − ξ̄) on the tightened sets.
    Robust,
    /// u = ū on the untightened sets.
    Nominal,
    /// Both, on the same realisations.
    Both,
    /// The scenario's family, scheduled.
    Family,
    /// The family, the single tube and the nominal controller.
    All,
}

fn scenario_error(path: &Path, message: impl std::fmt::Display) -> CliError {
    CliError::Vehicle {
        path: path.display().to_string(),
        message: message.to_string(),
    }
}

/// The set a scenario runs on, and a label saying where it came from.
fn load_set(args: &SimulateArgs, sc: &Scenario) -> Result<(TubeSet, String), CliError> {
    let base = args.scenario.parent().unwrap_or(Path::new("."));
    let set_path = args
        .set
        .clone()
        .or_else(|| sc.set.as_ref().map(|p| base.join(p)));
    let tf = match &set_path {
        Some(p) => {
            let tf = TubeFile::load(p).map_err(|e| scenario_error(p, e))?;
            verify(&tf).map_err(|e| scenario_error(p, format!("does not verify: {e}")))?;
            tf
        }
        None => {
            let vehicle = base.join(&sc.vehicle);
            let (label, f) = load_vehicle(Some(&vehicle))?;
            certified_set(&f, &label, &mut |_| {})?.2
        }
    };
    let label = match set_path {
        Some(p) => p.display().to_string(),
        None => format!("synthesised from {}", base.join(&sc.vehicle).display()),
    };
    let set = TubeSet::from_file(tf).map_err(|e| scenario_error(&args.scenario, e))?;
    Ok((set, label))
}

/// The scenario's family: built by `tubesynth family` into `OUT/family/` from the scenario's
/// vehicle, or read from its family file; loaded through `TubeFamily::load` either way, so
/// every member is checked as a set file is.
fn load_family(
    scenario: &Path,
    sc: &Scenario,
    dir: &Path,
    out: &mut dyn std::io::Write,
) -> Result<Option<(TubeFamily, String)>, CliError> {
    let base = scenario.parent().unwrap_or(Path::new("."));
    let path = match &sc.family {
        None => return Ok(None),
        Some(FamilySource::File(p)) => base.join(p),
        Some(FamilySource::Build {
            speeds,
            mu,
            tune_budget,
        }) => {
            let args = FamilyArgs {
                vehicle: base.join(&sc.vehicle),
                speeds: speeds.clone(),
                mu: mu.clone(),
                tune: tune_budget.is_some(),
                tune_budget: tune_budget.unwrap_or(0),
                overlap: crate::family::DEFAULT_OVERLAP,
                fixed_yaw_rate: false,
                seed: sc.seed,
                output: dir.join("family"),
            };
            super::family::run(args, out)?
        }
    };
    let family = TubeFamily::load(&path).map_err(|e| scenario_error(&path, e))?;
    Ok(Some((family, path.display().to_string())))
}

/// The campaign this run belongs to: its scenario, every set in use, the options that change
/// results.
fn campaign_identity(
    ctx: &Context,
    scenario_bytes: &[u8],
    trials: usize,
    controllers: &[Controller],
    args: &SimulateArgs,
) -> Identity {
    let canonical = |s: &TubeSet| serde_json::to_string(s.file()).unwrap_or_default();
    let mut sets = vec![canonical(&ctx.robust_set)];
    if let Some(f) = &ctx.family {
        sets.extend(f.family.members().iter().map(canonical));
    }
    Identity::new(
        &ctx.scenario.name,
        scenario_bytes,
        &sets,
        trials,
        controllers.iter().map(|c| c.name().to_string()).collect(),
        args.monitor_restart,
    )
}

/// A shard's output: its part file, and the one line that says where and how large.
fn write_part(
    dir: &Path,
    identity: Identity,
    range: TrialRange,
    info: RunInfo,
    runs: &[RunResult],
    wall: f64,
    out: &mut dyn std::io::Write,
) -> Result<PathBuf, CliError> {
    let serialising = Instant::now();
    let part = Part {
        format: crate::campaign::part::FORMAT.into(),
        campaign: identity,
        trials: range,
        run: info,
        tallies: tallies(runs),
        trials_csv: trials_csv_rows(runs),
    };
    let (path, bytes) = part.write(dir)?;
    let cost = serialising.elapsed().as_secs_f64();
    writeln!(
        out,
        "{} runs in {wall:.1} s; wrote {} ({bytes} bytes, {:.0} bytes per trial, written in {:.1} ms: {:.3} % of the runs' time)",
        runs.len(),
        path.display(),
        bytes as f64 / range.len() as f64,
        cost * 1e3,
        100.0 * cost / wall.max(1e-9)
    )?;
    Ok(path)
}

fn clear(d: Option<f64>) -> String {
    d.map_or("-".into(), |d| format!("{d:.3}"))
}

/// Run `simulate`; returns the output directory.
pub fn run(args: SimulateArgs, out: &mut dyn std::io::Write) -> Result<PathBuf, CliError> {
    let mut sc = Scenario::load(&args.scenario).map_err(|e| scenario_error(&args.scenario, e))?;
    if let Some(n) = args.trials {
        if n == 0 {
            return Err(CliError::Usage("--trials must be at least 1".into()));
        }
        sc.trials = n;
    }
    let choice = match args.controller {
        Some(ControllerArg::Robust) => ControllerChoice::Robust,
        Some(ControllerArg::Nominal) => ControllerChoice::Nominal,
        Some(ControllerArg::Both) => ControllerChoice::Both,
        Some(ControllerArg::Family) => ControllerChoice::Family,
        Some(ControllerArg::All) => ControllerChoice::All,
        None => sc.controller,
    };
    let controllers: Vec<Controller> = match choice {
        ControllerChoice::Robust => vec![Controller::Robust],
        ControllerChoice::Nominal => vec![Controller::Nominal],
        ControllerChoice::Both => vec![Controller::Nominal, Controller::Robust],
        ControllerChoice::Family => vec![Controller::Family],
        ControllerChoice::All => vec![Controller::Nominal, Controller::Robust, Controller::Family],
    };
    if controllers.contains(&Controller::Family) && sc.family.is_none() {
        return Err(CliError::Usage(format!(
            "{}: the family controller needs the scenario's `family`",
            args.scenario.display()
        )));
    }
    let trials = sc.trials;
    let part_range = match (&args.shard, &args.trial_range) {
        (Some(s), _) => Some(TrialRange::parse_shard(s, trials)?),
        (None, Some(r)) => Some(TrialRange::parse_range(r, trials)?),
        (None, None) => None,
    };
    let scenario_bytes = std::fs::read(&args.scenario)
        .map_err(|e| scenario_error(&args.scenario, format!("cannot read: {e}")))?;
    let (set, set_label) = load_set(&args, &sc)?;
    let dir = args.output.clone().unwrap_or_else(|| {
        let d = PathBuf::from("out").join(&sc.name);
        if part_range.is_some() {
            d.join("parts")
        } else {
            d
        }
    });
    let family = load_family(&args.scenario, &sc, &dir, out)?;
    let mut ctx = Context::new(sc, set).map_err(|e| scenario_error(&args.scenario, e))?;
    ctx.monitor_settings.restart_on_containment = args.monitor_restart;
    if let Some((family, label)) = family {
        writeln!(
            out,
            "family {label}: {} certified members",
            family.members().len()
        )?;
        ctx = ctx
            .with_family(family)
            .map_err(|e| scenario_error(&args.scenario, e))?;
    }
    let range = part_range.unwrap_or(TrialRange::all(trials));
    let identity = campaign_identity(&ctx, &scenario_bytes, trials, &controllers, &args);
    writeln!(
        out,
        "scenario {} on {set_label}: {} trial(s){} × {} controller(s), {} steps of {} s",
        ctx.scenario.name,
        range.len(),
        part_range.map_or(String::new(), |r| format!(
            " ({r} of the campaign's {trials}, campaign {})",
            &identity.id[..12]
        )),
        controllers.len(),
        ctx.steps(),
        ctx.robust_set.ts()
    )?;
    let started = Instant::now();
    let runs = run_trial_range(
        &ctx,
        &controllers,
        range.start..range.end,
        true,
        args.log.as_deref(),
    )
    .map_err(|e| scenario_error(&args.scenario, e))?;
    let wall = started.elapsed().as_secs_f64();
    let s = &ctx.settings;
    let info = RunInfo {
        scenario: ctx.scenario.name.clone(),
        set: set_label,
        plant: match ctx.scenario.plant {
            PlantChoice::Pacejka => "Pacejka",
            PlantChoice::Model => "Model",
        }
        .into(),
        steps_per_run: ctx.steps(),
        ts: ctx.robust_set.ts(),
        replan_every: ctx.scenario.replan_every,
        horizon: [s.hp, s.hc, s.hi],
        wall_time_s: wall,
        campaign: identity.id.clone(),
        campaign_trials: trials,
        missing_trials: Vec::new(),
    };
    if part_range.is_some() {
        return write_part(&dir, identity, range, info, &runs, wall, out);
    }
    let written = write_outputs(&dir, &ctx, &runs, &info).map_err(CliError::Usage)?;
    writeln!(out, "{} runs in {wall:.1} s", runs.len())?;
    writeln!(
        out,
        "{:<8} {:>6} {:>18} {:>9} {:>19} {:>10} {:>11} {:>13} {:>11} {:>12} {:>9}",
        "",
        "trials",
        "collisions CoG/CoP",
        "off road",
        "min clear CoG/CoP m",
        "max|e_y|",
        "in Z",
        "in Z (guar.)",
        "slack steps",
        "solve p99 ms",
        "fallbacks"
    )?;
    for (name, c) in summaries(&runs) {
        writeln!(
            out,
            "{:<8} {:>6} {:>18} {:>9} {:>19} {:>10.3} {:>11.4} {:>13} {:>11} {:>12.2} {:>9}",
            name,
            c.trials,
            format!("{}/{}", c.collisions, c.collisions_cop),
            c.road_departures,
            format!("{}/{}", clear(c.min_clearance), clear(c.min_clearance_cop)),
            c.max_abs_e_y,
            c.tube_containment,
            c.guaranteed_containment
                .map_or("n/a".into(), |g| format!("{g:.4} ({})", c.guaranteed_steps)),
            c.positive_slack_steps,
            c.solve_time_ms.p99,
            c.fallbacks
        )?;
    }
    for (name, c) in summaries(&runs) {
        if !ctx.scenario.speed_profile.is_empty() && c.per_member.is_empty() {
            writeln!(
                out,
                "{name}: max |vx_p − v_ref| {:.2} m/s",
                c.max_speed_error
            )?;
        }
        if c.per_member.is_empty() {
            continue;
        }
        writeln!(
            out,
            "{name}: {} switches, {} steps with no member, max |vx_p − v_ref| {:.2} m/s; per member (v̄, μ): steps, in Z, guaranteed in Z",
            c.switches, c.no_member_steps, c.max_speed_error
        )?;
        for m in &c.per_member {
            writeln!(
                out,
                "  ({:>5}, {:>4}): {:>5} {:>7.4} {:>6}/{}",
                m.v_nominal,
                m.mu,
                m.steps,
                m.contained as f64 / m.steps.max(1) as f64,
                m.guaranteed.1,
                m.guaranteed.0
            )?;
        }
    }
    for p in &written {
        writeln!(out, "wrote {}", p.display())?;
    }
    if let Some(dir) = &args.log {
        writeln!(out, "wrote {} logs into {}", runs.len(), dir.display())?;
    }
    Ok(dir)
}
