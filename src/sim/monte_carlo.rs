//! Trials in parallel (rayon) and the per-controller summary.
//!
//! Trial i draws its realisation once (seed + i) and runs every requested controller on it,
//! so the controllers are compared on identical disturbances and friction.

use super::closed_loop::{Context, Controller, MemberRun, RunResult};
use super::log_writer::{log_csv, log_path};
use super::rates::{Proportion, Rate};
use super::tally::Tally;
use super::SimError;
use crate::io::write_atomic;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// Median, 99th percentile and maximum (read from a histogram: within 10⁻³ relative of the
/// sample's nearest-rank values, [`super::histogram`]).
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
    /// Trials with a CoG collision, with exact upper bounds on the rate ([`super::rates`]).
    pub collision_rate: Option<Rate>,
    /// The same for the CoP.
    pub collision_cop_rate: Option<Rate>,
    /// Trials that left the road (or were aborted), with exact upper bounds on the rate.
    pub road_departure_rate: Option<Rate>,
    /// Trials with ξ − ξ̄ ∈ Z at every step, with the exact two-sided 95 % interval.
    pub contained_trials: Option<Proportion>,
    /// Quantiles of the trials' smallest CoG clearance.
    pub min_clearance_quantiles_m: ClearanceQuantiles,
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

fn frac(a: u64, b: u64) -> f64 {
    if b == 0 {
        1.0
    } else {
        a as f64 / b as f64
    }
}

/// Quantiles of the trials' smallest CoG clearance, each rounded down to its histogram bucket
/// (a lower bound within 10⁻³ relative; trials without obstacles are not counted).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClearanceQuantiles {
    /// Trials counted.
    pub trials: u64,
    /// 0.1 % of the trials came closer than this (m).
    pub p0_1: Option<f64>,
    /// 1 %.
    pub p1: Option<f64>,
    /// 5 %.
    pub p5: Option<f64>,
    /// The median.
    pub p50: Option<f64>,
}

impl ControllerSummary {
    /// Of the runs of one controller.
    pub fn of(runs: &[&RunResult]) -> Self {
        Self::from_tally(&Tally::of(runs.iter().copied()))
    }

    /// Read off a tally (of one process's trials, or merged from a campaign's parts).
    pub fn from_tally(t: &Tally) -> Self {
        let mut per_member = t.per_member.clone();
        per_member.sort_by(|a, b| {
            a.mu.total_cmp(&b.mu)
                .then(a.v_nominal.total_cmp(&b.v_nominal))
        });
        let solve = &t.solve_time_ms;
        let c = &t.min_clearance_m;
        Self {
            trials: t.trials as usize,
            collisions: t.collisions as usize,
            collisions_cop: t.collisions_cop as usize,
            min_clearance_cop: t.min_clearance_cop,
            road_departures: t.road_departures as usize,
            min_clearance: t.min_clearance,
            min_clearance_per_obstacle: t.min_clearance_per_obstacle.clone(),
            max_abs_e_y: t.max_abs_e_y,
            tube_containment: frac(t.contained, t.steps),
            max_box_ratio: t.max_box_ratio,
            guaranteed_steps: t.guaranteed_steps as usize,
            guaranteed_containment: (t.guaranteed_steps > 0)
                .then(|| frac(t.guaranteed_contained, t.guaranteed_steps)),
            soundness_failures: t.soundness_failures,
            w_outside_steps: PerState::of(t.w_outside_by_state),
            max_gauge: PerState::of(t.max_gauge),
            void_steps: VoidCounts::of(&t.reason_counts),
            positive_slack_steps: t.positive_slack_steps as usize,
            max_slack: t.max_slack,
            steps: t.steps as usize,
            reanchors: t.reanchors as usize,
            clipped_steps: t.clipped_steps as usize,
            solve_time_ms: TimeStats {
                median: solve.quantile(0.5).unwrap_or(0.0),
                p99: solve.quantile(0.99).unwrap_or(0.0),
                max: solve.max(),
            },
            fallbacks: t.fallbacks as usize,
            qp_resolves: t.qp_resolves as usize,
            aborted: t.aborted as usize,
            switches: t.switches as usize,
            no_member_steps: t.no_member_steps as usize,
            per_member,
            max_speed_error: t.max_speed_error,
            collision_rate: Rate::of(t.collisions, t.trials),
            collision_cop_rate: Rate::of(t.collisions_cop, t.trials),
            road_departure_rate: Rate::of(t.road_departures, t.trials),
            contained_trials: Proportion::of(t.contained_trials, t.trials),
            min_clearance_quantiles_m: ClearanceQuantiles {
                trials: c.len(),
                p0_1: c.quantile_lower(0.001),
                p1: c.quantile_lower(0.01),
                p5: c.quantile_lower(0.05),
                p50: c.quantile_lower(0.5),
            },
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
    run_trial_range(ctx, controllers, 0..trials, progress, log_dir)
}

/// [`run_trials`] for the trials of `range` only (a campaign's shard): each gives exactly the
/// result it gives in the full run.
pub fn run_trial_range(
    ctx: &Context,
    controllers: &[Controller],
    range: std::ops::Range<usize>,
    progress: bool,
    log_dir: Option<&Path>,
) -> Result<Vec<RunResult>, SimError> {
    let bar = if progress {
        let b = ProgressBar::new((range.len() * controllers.len()) as u64);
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
    let per_trial: Result<Vec<Vec<RunResult>>, SimError> = range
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
