//! Nelder–Mead starts (argmin's solver), each in its own run with an equal share of the budget,
//! in parallel; a start whose simplex collapses restarts at its best point, or at a uniform
//! point when the restart brought no gain.

use super::run::{Context, Cost, Run, StopReason, Trial, BOUND_PENALTY, NM_SD_TOL, SIMPLEX_STEP};
use super::space::{SearchSpace, LOG10_HI, LOG10_LO};
use super::TuneError;
use argmin::core::Executor;
use argmin::solver::neldermead::NelderMead;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::sync::atomic::Ordering;

/// A uniform point of the box.
pub(super) fn uniform(rng: &mut Xoshiro256PlusPlus, dim: usize) -> Vec<f64> {
    (0..dim)
        .map(|_| rng.random_range(LOG10_LO..LOG10_HI))
        .collect()
}

/// x and x ± step·eᵢ, stepping inwards where x is near a bound.
fn simplex_around(x: &[f64]) -> Vec<Vec<f64>> {
    let mut s = vec![x.to_vec()];
    for i in 0..x.len() {
        let mut y = x.to_vec();
        y[i] += if x[i] + SIMPLEX_STEP <= LOG10_HI {
            SIMPLEX_STEP
        } else {
            -SIMPLEX_STEP
        };
        s.push(y);
    }
    s
}

fn best_of(trials: &[Trial], space: &SearchSpace) -> Option<(Vec<f64>, f64)> {
    trials
        .iter()
        .map(|t| {
            (
                t.x.clone(),
                t.eval.cost() + BOUND_PENALTY * space.excess(&t.x),
            )
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

fn nelder_mead_start(
    run: &Run<'_>,
    mut x: Vec<f64>,
    seed: u64,
) -> Result<Option<StopReason>, TuneError> {
    let dim = run.space.dim();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut best = f64::INFINITY;
    loop {
        if run.remaining() <= dim {
            return Ok(Some(StopReason::Budget));
        }
        if run.late() {
            return Ok(Some(StopReason::TimeLimit));
        }
        let solver = NelderMead::new(simplex_around(&x))
            .with_sd_tolerance(NM_SD_TOL)
            .map_err(|e| TuneError::Settings(e.to_string()))?;
        run.run_start
            .store(run.used.load(Ordering::SeqCst), Ordering::SeqCst);
        // an Err here is the budget or the time limit (or a hard error, kept in `run.error`)
        let _ = Executor::new(Cost(run), solver)
            .configure(|s| s.max_iters(u64::MAX))
            .run();
        if run.failed() {
            return Ok(None);
        }
        let log = run.log.lock().unwrap_or_else(|p| p.into_inner());
        match best_of(&log, run.space) {
            Some((bx, bc)) if bc < best - 1e-9 * best.abs().max(1.0) => {
                best = bc;
                x = bx;
            }
            _ => x = uniform(&mut rng, dim),
        }
    }
}

/// The trials of one start and why it stopped (None: a hard error, kept in the run).
type StartOutcome = (Vec<Trial>, Option<StopReason>);

/// `starts` searches: the file's point and uniform points of the box.
pub(super) fn nelder_mead(
    ctx: &Context<'_>,
    x0: &[f64],
    starts: usize,
    budget: usize,
    seed: u64,
) -> Result<(Vec<Trial>, StopReason), TuneError> {
    let dim = ctx.space.dim();
    let starts = starts.clamp(1, (budget / (dim + 1)).max(1));
    let mut seeder = Xoshiro256PlusPlus::seed_from_u64(seed);
    let points = (0..starts)
        .map(|i| {
            if i == 0 {
                x0.to_vec()
            } else {
                uniform(&mut seeder, dim)
            }
        })
        .collect();
    nelder_mead_from(ctx, points, budget, seeder.random())
}

/// One search from each of `points`, the budget shared equally.
pub(super) fn nelder_mead_from(
    ctx: &Context<'_>,
    points: Vec<Vec<f64>>,
    budget: usize,
    seed: u64,
) -> Result<(Vec<Trial>, StopReason), TuneError> {
    let n = points
        .len()
        .clamp(1, (budget / (ctx.space.dim() + 1)).max(1));
    let mut seeder = Xoshiro256PlusPlus::seed_from_u64(seed);
    let jobs: Vec<(Vec<f64>, u64, usize)> = points
        .into_iter()
        .take(n)
        .enumerate()
        .map(|(i, x)| {
            (
                x,
                seeder.random::<u64>(),
                budget / n + usize::from(i < budget % n),
            )
        })
        .collect();
    let results: Vec<Result<StartOutcome, TuneError>> = jobs
        .into_par_iter()
        .map(|(x, seed, share)| {
            let run = ctx.run(share);
            let stop = nelder_mead_start(&run, x, seed)?;
            Ok((run.into_trials()?, stop))
        })
        .collect();
    let mut trials = Vec::new();
    let mut reason = StopReason::Budget;
    for r in results {
        let (t, stop) = r?;
        trials.extend(t);
        if stop == Some(StopReason::TimeLimit) {
            reason = StopReason::TimeLimit;
        }
    }
    Ok((trials, reason))
}
