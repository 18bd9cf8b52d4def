//! Trials in parallel (rayon) and the per-controller summary.
//!
//! Trial i draws its realisation once (seed + i) and runs every requested controller on it,
//! so the controllers are compared on identical disturbances and friction.

use super::closed_loop::{Context, Controller, MemberRun, RunResult};
use super::log_writer::{log_csv, log_path};
use super::SimError;
use crate::io::write_atomic;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;
use tubesynth_runtime::monitor::MonitorStats;

/// Median, 99th percentile and maximum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeStats {
    /// Median (ms).
    pub median: f64,
    /// 99th percentile, nearest rank (ms).
    pub p99: f64,
    /// Maximum (ms).
    pub max: f64,
}

impl TimeStats {
    /// Of a sample (all zero when empty).
    pub fn of(xs: &[f64]) -> Self {
        if xs.is_empty() {
            return Self {
                median: 0.0,
                p99: 0.0,
                max: 0.0,
            };
        }
        let mut v = xs.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        let rank = ((0.99 * n as f64).ceil() as usize).clamp(1, n);
        Self {
            median,
            p99: v[rank - 1],
            max: v[n - 1],
        }
    }
}

/// The summary of one controller over all trials (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerSummary {
    /// Trials run.
    pub trials: usize,
    /// Trials in which the CoG entered an obstacle ellipse.
    pub collisions: usize,
    /// Trials in which the CoP (the model's point, which the MPC keeps out) entered one.
    pub collisions_cop: usize,
    /// Smallest signed CoP distance to an obstacle (m).
    pub min_clearance_cop: Option<f64>,
    /// Trials in which the CoG left the road (or the run was aborted).
    pub road_departures: usize,
    /// Smallest signed CoG distance to an obstacle over all trials (m).
    pub min_clearance: Option<f64>,
    /// Per obstacle, the smallest signed distance over all trials (m).
    pub min_clearance_per_obstacle: Vec<Option<f64>>,
    /// Largest |e_y| of the CoG (m).
    pub max_abs_e_y: f64,
    /// Fraction of all steps with ξ − ξ̄ ∈ Z (exact membership).
    pub tube_containment: f64,
    /// The largest max_i |e_i|/R_i of ξ − ξ̄ over all steps (R: Z's box radii).
    pub max_box_ratio: f64,
    /// Steps the run-time monitor found covered by the tube guarantee (every condition held
    /// since the last re-anchoring: measured w ∈ W_d, no slack, no clipping, ξ ∈ Ξ, …), on any
    /// plant; tube controllers only.
    pub guaranteed_steps: usize,
    /// The fraction of them with ξ − ξ̄ ∈ Z: must be exactly 1 (`None`: no such steps).
    pub guaranteed_containment: Option<f64>,
    /// Covered steps with ξ − ξ̄ ∉ Z: soundness failures of the tool, must be 0.
    pub soundness_failures: u64,
    /// Steps with w = ξ_{k+1} − f_d(ξ_k, u_k) ∉ W_d, by the state that drove the gauge.
    pub w_outside_steps: PerState<u64>,
    /// The largest gauge of w in W_d per state (> 1: outside).
    pub max_gauge: PerState<f64>,
    /// Steps at which each of the guarantee's conditions failed (a step may fail several).
    pub void_steps: VoidCounts,
    /// Steps whose plan had a positive slack.
    pub positive_slack_steps: usize,
    /// The largest slack of any plan (a fraction of the violated row's half-width).
    pub max_slack: f64,
    /// All steps.
    pub steps: usize,
    /// Re-anchorings at the measured state after e left Z.
    pub reanchors: usize,
    /// Steps with the ancillary input clipped to U.
    pub clipped_steps: usize,
    /// MPC solve times.
    pub solve_time_ms: TimeStats,
    /// Plans that fell back.
    pub fallbacks: usize,
    /// QPs the active-set solver left to its Clarabel safety net.
    pub qp_resolves: usize,
    /// Runs stopped early.
    pub aborted: usize,
    /// Member switches (a scheduled family).
    pub switches: usize,
    /// Steps at which no member applied.
    pub no_member_steps: usize,
    /// Per member, summed over the trials (a scheduled family).
    pub per_member: Vec<MemberRun>,
    /// The largest |vx_p − v_ref| (m/s; 0 without a speed profile).
    pub max_speed_error: f64,
}

/// One value per state, in state order.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
#[allow(missing_docs)]
pub struct PerState<T> {
    pub vy_p: T,
    pub vx_p: T,
    pub yaw_rate: T,
    pub e_psi: T,
    pub e_y: T,
    pub s: T,
}

impl<T: Copy> PerState<T> {
    fn of(v: [T; 6]) -> Self {
        Self {
            vy_p: v[0],
            vx_p: v[1],
            yaw_rate: v[2],
            e_psi: v[3],
            e_y: v[4],
            s: v[5],
        }
    }
}

/// Steps per failed condition, in the order of [`tubesynth_runtime::monitor::REASONS`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
#[allow(missing_docs)]
pub struct VoidCounts {
    pub slack: u64,
    pub nominal_outside_tightened: u64,
    pub outside_envelope: u64,
    pub input_clipped: u64,
    pub disturbance_outside: u64,
    pub nominal_off_model: u64,
    pub no_member: u64,
    pub error_outside_z: u64,
}

impl VoidCounts {
    fn of(c: &[u64; 9]) -> Self {
        Self {
            slack: c[1],
            nominal_outside_tightened: c[2],
            outside_envelope: c[3],
            input_clipped: c[4],
            disturbance_outside: c[5],
            nominal_off_model: c[6],
            no_member: c[7],
            error_outside_z: c[8],
        }
    }
}

/// The per-member counts of `runs`, summed by (v̄, μ) and sorted by μ, then v̄.
fn per_member(runs: &[&RunResult]) -> Vec<MemberRun> {
    let mut out: Vec<MemberRun> = Vec::new();
    for m in runs.iter().flat_map(|r| &r.per_member) {
        match out
            .iter_mut()
            .find(|o| o.v_nominal == m.v_nominal && o.mu == m.mu)
        {
            Some(o) => {
                o.steps += m.steps;
                o.contained += m.contained;
                o.guaranteed.0 += m.guaranteed.0;
                o.guaranteed.1 += m.guaranteed.1;
            }
            None => out.push(m.clone()),
        }
    }
    out.sort_by(|a, b| {
        a.mu.total_cmp(&b.mu)
            .then(a.v_nominal.total_cmp(&b.v_nominal))
    });
    out
}

fn frac(a: usize, b: usize) -> f64 {
    if b == 0 {
        1.0
    } else {
        a as f64 / b as f64
    }
}

impl ControllerSummary {
    /// Of the runs of one controller.
    pub fn of(runs: &[&RunResult]) -> Self {
        let finite_min = |xs: &mut dyn Iterator<Item = f64>| {
            xs.filter(|x| x.is_finite())
                .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.min(x))))
        };
        // trials may draw their own obstacles: per index, over the trials that have it
        let n_obs = runs.iter().map(|r| r.clearances.len()).max().unwrap_or(0);
        let times: Vec<f64> = runs
            .iter()
            .flat_map(|r| r.solve_ms.iter().copied())
            .collect();
        let steps = runs.iter().map(|r| r.steps).sum();
        let guaranteed: usize = runs.iter().map(|r| r.guaranteed.0).sum();
        let mut monitor: Option<MonitorStats> = None;
        for m in runs.iter().filter_map(|r| r.monitor.as_ref()) {
            match &mut monitor {
                Some(s) => s.merge(m),
                None => monitor = Some(*m),
            }
        }
        let monitor = monitor.unwrap_or_default();
        Self {
            trials: runs.len(),
            collisions: runs.iter().filter(|r| r.collision).count(),
            collisions_cop: runs.iter().filter(|r| r.collision_cop).count(),
            min_clearance_cop: finite_min(&mut runs.iter().map(|r| r.min_clearance_cop)),
            road_departures: runs.iter().filter(|r| r.road_departure).count(),
            min_clearance: finite_min(&mut runs.iter().map(|r| r.min_clearance)),
            min_clearance_per_obstacle: (0..n_obs)
                .map(|i| finite_min(&mut runs.iter().filter_map(|r| r.clearances.get(i).copied())))
                .collect(),
            max_abs_e_y: runs.iter().map(|r| r.max_abs_e_y).fold(0.0, f64::max),
            tube_containment: frac(runs.iter().map(|r| r.contained).sum(), steps),
            max_box_ratio: runs.iter().map(|r| r.max_box_ratio).fold(0.0, f64::max),
            guaranteed_steps: guaranteed,
            guaranteed_containment: (guaranteed > 0)
                .then(|| frac(runs.iter().map(|r| r.guaranteed.1).sum(), guaranteed)),
            soundness_failures: monitor.soundness_failures,
            w_outside_steps: PerState::of(monitor.w_outside_by_state),
            max_gauge: PerState::of(monitor.max_gauge),
            void_steps: VoidCounts::of(&monitor.reason_counts),
            positive_slack_steps: runs.iter().map(|r| r.positive_slack_steps).sum(),
            max_slack: runs.iter().map(|r| r.max_slack).fold(0.0, f64::max),
            steps,
            reanchors: runs.iter().map(|r| r.reanchors).sum(),
            clipped_steps: runs.iter().map(|r| r.clipped_steps).sum(),
            solve_time_ms: TimeStats::of(&times),
            fallbacks: runs.iter().map(|r| r.fallbacks).sum(),
            qp_resolves: runs.iter().map(|r| r.qp_resolves).sum(),
            aborted: runs.iter().filter(|r| r.aborted.is_some()).count(),
            switches: runs.iter().map(|r| r.switches).sum(),
            no_member_steps: runs.iter().map(|r| r.no_member_steps).sum(),
            per_member: per_member(runs),
            max_speed_error: runs.iter().map(|r| r.max_speed_error).fold(0.0, f64::max),
        }
    }
}

/// Run `trials` trials of every controller in `controllers`, keeping the full trace of
/// trial 0; with `log_dir`, every run is also written there as a driving log
/// ([`super::log_writer`]). Results are ordered by trial, then controller.
pub fn run_trials(
    ctx: &Context,
    controllers: &[Controller],
    trials: usize,
    progress: bool,
    log_dir: Option<&Path>,
) -> Result<Vec<RunResult>, SimError> {
    let bar = if progress {
        let b = ProgressBar::new((trials * controllers.len()) as u64);
        if let Ok(style) =
            ProgressStyle::with_template("{bar:30} {pos}/{len} runs, {elapsed} ({eta} left)")
        {
            b.set_style(style);
        }
        b
    } else {
        ProgressBar::hidden()
    };
    if let Some(dir) = log_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| SimError::Log(format!("{}: cannot create: {e}", dir.display())))?;
    }
    let per_trial: Result<Vec<Vec<RunResult>>, SimError> = (0..trials)
        .into_par_iter()
        .map(|i| {
            let real = ctx.realisation(i);
            controllers
                .iter()
                .map(|&c| {
                    let mut r = ctx.run(c, i, &real, i == 0 || log_dir.is_some())?;
                    if let (Some(dir), Some(text)) = (log_dir, log_csv(ctx, &r)) {
                        let path = log_path(dir, &r);
                        write_atomic(&path, &text)
                            .map_err(|e| SimError::Log(format!("{}: {e}", path.display())))?;
                        if i != 0 {
                            r.trace = None;
                        }
                    }
                    bar.inc(1);
                    Ok(r)
                })
                .collect()
        })
        .collect();
    bar.finish_and_clear();
    Ok(per_trial?.into_iter().flatten().collect())
}
