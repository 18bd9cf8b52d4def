//! The outputs of `tubesynth simulate`: `summary.json`, `trials.csv` and the SVG figures, each
//! written atomically.

use super::closed_loop::{Context, Controller, RunResult};
use super::figures;
use super::monte_carlo::ControllerSummary;
use super::tally::Tally;
use crate::io::write_atomic;
use crate::plot::render_svg;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tubesynth_runtime::model::STATE_NAMES;
use tubesynth_runtime::MonitorStatus;

/// What ran, for the summary's header.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// Scenario name.
    pub scenario: String,
    /// Where the tube came from.
    pub set: String,
    /// The plant.
    pub plant: String,
    /// Tube steps per run and their length (s).
    pub steps_per_run: usize,
    /// Ts.
    pub ts: f64,
    /// Re-plan period in tube steps.
    pub replan_every: usize,
    /// Hp, Hc, Hi.
    pub horizon: [usize; 3],
    /// Wall-clock time of all runs (s; of a merged campaign, the sum over its parts).
    pub wall_time_s: f64,
    /// The campaign's id (`crate::campaign::Identity`): every part of it carries the same.
    pub campaign: String,
    /// The campaign's trials.
    pub campaign_trials: usize,
    /// Trial ranges [a, b) of the campaign that no part held (a merge of an incomplete set).
    pub missing_trials: Vec<(usize, usize)>,
}

/// The tally of every controller that ran, by name.
pub fn tallies(runs: &[RunResult]) -> BTreeMap<String, Tally> {
    [Controller::Family, Controller::Robust, Controller::Nominal]
        .into_iter()
        .filter_map(|c| {
            let mut of = runs.iter().filter(|r| r.controller == c).peekable();
            of.peek()
                .is_some()
                .then(|| (c.name().to_string(), Tally::of(of)))
        })
        .collect()
}

/// The summary of every controller that ran.
pub fn summaries(runs: &[RunResult]) -> BTreeMap<String, ControllerSummary> {
    tallies(runs)
        .iter()
        .map(|(name, t)| (name.clone(), ControllerSummary::from_tally(t)))
        .collect()
}

/// `summary.json`: the run's header, then each controller's summary.
pub fn summary_json(info: &RunInfo, tallies: &BTreeMap<String, Tally>) -> Result<String, String> {
    let mut summary = serde_json::Map::new();
    summary.insert(
        "run".into(),
        serde_json::to_value(info).map_err(|e| e.to_string())?,
    );
    for (name, t) in tallies {
        summary.insert(
            name.clone(),
            serde_json::to_value(ControllerSummary::from_tally(t)).map_err(|e| e.to_string())?,
        );
    }
    Ok(serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())? + "\n")
}

fn fmt_clearance(d: f64) -> String {
    if d.is_finite() {
        format!("{d:.4}")
    } else {
        String::new()
    }
}

/// `bundle.svg` draws the paths of the first this many trials.
pub const BUNDLE_TRIALS: usize = 200;

/// The header line of `trials.csv`.
pub const TRIALS_CSV_HEADER: &str = "trial,controller,collision,collision_cop,road_departure,min_clearance_m,min_clearance_cop_m,max_abs_e_y_m,tube_containment,\
         guaranteed_steps,guaranteed_contained,positive_slack_steps,reanchors,clipped_steps,\
         solve_median_ms,solve_max_ms,fallbacks,aborted,switches,no_member_steps,max_speed_error_m_s,\
         maneuver,w_outside_steps,soundness_failures\n";

/// The columns of `trials.csv` that measure the machine, not the trial.
pub const TRIALS_CSV_TIMING_COLUMNS: [&str; 2] = ["solve_median_ms", "solve_max_ms"];

/// `trials.csv`: one row per trial and controller.
pub fn trials_csv(runs: &[RunResult]) -> String {
    String::from(TRIALS_CSV_HEADER) + &trials_csv_rows(runs)
}

/// The rows of `trials.csv`, without the header.
pub fn trials_csv_rows(runs: &[RunResult]) -> String {
    let mut s = String::new();
    for r in runs {
        let monitor = r.monitor.as_ref();
        let t = super::monte_carlo::TimeStats::of(&r.solve_ms);
        let clearance = fmt_clearance(r.min_clearance);
        s += &format!(
            "{},{},{},{},{},{},{},{:.4},{:.6},{},{},{},{},{},{:.4},{:.4},{},{},{},{},{:.4},{},{},{}\n",
            r.trial,
            r.controller.name(),
            r.collision,
            r.collision_cop,
            r.road_departure,
            clearance,
            fmt_clearance(r.min_clearance_cop),
            r.max_abs_e_y,
            r.contained as f64 / r.steps.max(1) as f64,
            r.guaranteed.0,
            r.guaranteed.1,
            r.positive_slack_steps,
            r.reanchors,
            r.clipped_steps,
            t.median,
            t.max,
            r.fallbacks,
            r.aborted.is_some(),
            r.switches,
            r.no_member_steps,
            r.max_speed_error,
            r.maneuver.unwrap_or(""),
            monitor.map_or(String::new(), |m| m.w_outside_by_state.iter().sum::<u64>().to_string()),
            monitor.map_or(String::new(), |m| m.soundness_failures.to_string()),
        );
    }
    s
}

/// `trace.csv`: trial 0 of every controller, one row per tube step: the state, the driver's
/// reference, the friction and its estimate, the active member, e ∈ Z, the plan's slack,
/// whether the step is guaranteed, and the monitor's status for the coming steps with its reason
/// and the gauge of w in W_d (the state driving it).
pub fn trace_csv(ctx: &Context, runs: &[&RunResult]) -> String {
    let mut s = String::from(
        "controller,t_s,s_m,e_y_m,vx_p_m_s,v_ref_m_s,mu,mu_hat,member_v_nominal,member_mu,in_tube,slack,guaranteed,\
         status,void_reason,gauge,gauge_state\n",
    );
    let fmt = |x: f64| {
        if x.is_finite() {
            format!("{x:.6}")
        } else {
            String::new()
        }
    };
    for r in runs {
        let Some(tr) = &r.trace else { continue };
        for k in 0..tr.t.len() {
            let cell = match (tr.member[k], &ctx.family) {
                (Some(j), Some(f)) => f.family.cell(j),
                _ => (f64::NAN, f64::NAN),
            };
            let x = &tr.actual[k];
            let (status, reason, gauge, state) = match tr.monitor.get(k).copied().flatten() {
                Some(v) => {
                    let (status, reason) = match v.status {
                        MonitorStatus::Guaranteed => ("guaranteed", ""),
                        MonitorStatus::Void { reason, .. } => ("void", reason.name()),
                    };
                    (
                        status,
                        reason,
                        format!("{:.4e}", v.gauge),
                        STATE_NAMES[v.gauge_state],
                    )
                }
                None => ("", "", String::new(), ""),
            };
            s += &format!(
                "{},{:.3},{},{},{},{},{},{},{},{},{},{:.3e},{},{status},{reason},{gauge},{state}\n",
                r.controller.name(),
                tr.t[k],
                fmt(x[5]),
                fmt(x[4]),
                fmt(x[1]),
                fmt(tr.v_ref[k]),
                fmt(tr.mu[k]),
                fmt(tr.mu_hat[k]),
                fmt(cell.0),
                fmt(cell.1),
                tr.in_tube[k],
                tr.slack[k],
                tr.guaranteed[k]
            );
        }
    }
    s
}

/// Write everything into `dir`; returns the paths written.
pub fn write_outputs(
    dir: &Path,
    ctx: &Context,
    runs: &[RunResult],
    info: &RunInfo,
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut files: Vec<(PathBuf, String)> = Vec::new();
    files.push((
        dir.join("summary.json"),
        summary_json(info, &tallies(runs))?,
    ));
    files.push((dir.join("trials.csv"), trials_csv(runs)));
    let first: Vec<&RunResult> = runs.iter().filter(|r| r.trace.is_some()).collect();
    files.push((dir.join("trace.csv"), trace_csv(ctx, &first)));
    let mut figs = vec![("trajectory.svg", figures::trajectory(ctx, &first))];
    if let Some(r) = first
        .iter()
        .find(|r| r.controller == Controller::Family)
        .or_else(|| first.iter().find(|r| r.controller == Controller::Robust))
        .or(first.first())
    {
        if let Some(f) = figures::states(ctx, r) {
            figs.push(("states.svg", f));
        }
    }
    if let Some(f) = figures::schedule(ctx, &first) {
        figs.push(("schedule.svg", f));
    }
    if let Some(f) = figures::inputs(ctx, &first) {
        figs.push(("inputs.svg", f));
    }
    // a campaign's ten thousand paths would make a figure no viewer opens
    let bundled = runs.partition_point(|r| r.trial < BUNDLE_TRIALS);
    figs.push(("bundle.svg", figures::bundle(ctx, &runs[..bundled])));
    for (name, fig) in figs {
        let svg = render_svg(&fig).map_err(|e| format!("{name}: {e}"))?;
        files.push((dir.join(name), svg));
    }
    let mut written = Vec::new();
    for (path, text) in files {
        write_atomic(&path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}
