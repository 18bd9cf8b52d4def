//! The search: argmin's Nelder–Mead (multi-start, with restarts) or particle swarm, over the
//! log-weights, under an evaluation budget and a time limit.
//!
//! Every evaluation is logged as a [`Trial`] in a deterministic order, so the same seed gives
//! the same trials whatever the thread schedule:
//!
//! * **Nelder–Mead.** `starts` independent searches, run in parallel by rayon, each with an equal
//!   share of the budget and its own seeded generator. Start 0 is the file's own weights; the
//!   others are uniform in the box. A search whose simplex collapses (standard deviation of the
//!   costs below [`NM_SD_TOL`]) restarts with a fresh simplex at its best point; when a restart
//!   brings no gain it jumps to a new uniform point. Logs are concatenated in start order.
//! * **Particle swarm.** One swarm; the particles of one generation are evaluated in parallel
//!   and logged in particle order.
//!
//! A time limit makes the trial list depend on the machine's speed, so determinism holds for
//! budget-limited runs only.

use super::objective::{evaluate, Evaluation};
use super::space::{SearchSpace, LOG10_HI, LOG10_LO};
use super::TuneError;
use crate::vehicle::VehicleFile;
use argmin::core::{CostFunction, Error as ArgminError, Executor};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Side of the initial simplex, in decades (×3.16 per weight).
pub const SIMPLEX_STEP: f64 = 0.5;
/// Nelder–Mead's stop: standard deviation of the simplex's costs.
pub const NM_SD_TOL: f64 = 1e-5;
/// Cost added per decade outside the bounds, so that Nelder–Mead does not wander there (the
/// design evaluated is the clamped one).
pub const BOUND_PENALTY: f64 = 1.0;

/// Which optimiser proposes the designs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Optimiser {
    /// argmin's Nelder–Mead, multi-start.
    NelderMead,
    /// argmin's particle swarm.
    ParticleSwarm,
}

impl Optimiser {
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Optimiser::NelderMead => "nelder-mead",
            Optimiser::ParticleSwarm => "particle-swarm",
        }
    }
}

/// One evaluated point.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// The log₁₀ weights evaluated (clamped into the bounds).
    pub x: Vec<f64>,
    /// What they gave.
    pub eval: Evaluation,
}

/// Why the search stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The evaluation budget is spent.
    Budget,
    /// The time limit passed.
    TimeLimit,
}

/// The shared state of one search thread: its budget, its log, the first hard error.
struct Run<'a> {
    file: &'a VehicleFile,
    space: &'a SearchSpace,
    budget: usize,
    used: AtomicUsize,
    /// `used` when the current optimiser run started (Nelder–Mead's first dim+1 calls are its
    /// initial simplex, which argmin evaluates with `unwrap`, so they are never refused).
    run_start: AtomicUsize,
    deadline: Option<Instant>,
    log: Mutex<Vec<Trial>>,
    error: Mutex<Option<TuneError>>,
    progress: &'a (dyn Fn(&Evaluation) + Sync),
}

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct Stop(&'static str);

impl Run<'_> {
    fn remaining(&self) -> usize {
        self.budget.saturating_sub(self.used.load(Ordering::SeqCst))
    }

    fn late(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    fn compute(&self, x: &[f64]) -> Result<(Trial, f64), ArgminError> {
        let xc = self.space.clamp(x);
        let gain = self.space.gain_at(&xc);
        let eval = evaluate(self.file, &gain).map_err(|e| {
            let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert(TuneError::Tube(e));
            ArgminError::new(Stop("the input cannot be evaluated"))
        })?;
        let cost = eval.cost() + BOUND_PENALTY * self.space.excess(x);
        (self.progress)(&eval);
        Ok((Trial { x: xc, eval }, cost))
    }

    fn push(&self, t: Trial) {
        self.log.lock().unwrap_or_else(|p| p.into_inner()).push(t);
    }

    fn into_trials(self) -> Result<Vec<Trial>, TuneError> {
        if let Some(e) = self.error.into_inner().unwrap_or_else(|p| p.into_inner()) {
            return Err(e);
        }
        Ok(self.log.into_inner().unwrap_or_else(|p| p.into_inner()))
    }
}

struct Cost<'a, 'b>(&'b Run<'a>);

impl CostFunction for Cost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, ArgminError> {
        let run = self.0;
        let n = run.used.fetch_add(1, Ordering::SeqCst);
        let in_init = n - run.run_start.load(Ordering::SeqCst) <= run.space.dim();
        if !in_init && (n >= run.budget || run.late()) {
            run.used.fetch_sub(1, Ordering::SeqCst);
            return Err(ArgminError::new(Stop("budget or time limit")));
        }
        match run.compute(x) {
            Ok((t, c)) => {
                run.push(t);
                Ok(c)
            }
            // argmin unwraps the initial simplex's costs; the error is kept in `run.error`
            Err(_) if in_init => Ok(f64::INFINITY),
            Err(e) => Err(e),
        }
    }

    fn bulk_cost<P>(&self, xs: &[P]) -> Result<Vec<f64>, ArgminError>
    where
        P: std::borrow::Borrow<Vec<f64>>,
    {
        let run = self.0;
        if run.remaining() < xs.len() || run.late() {
            return Err(ArgminError::new(Stop("budget or time limit")));
        }
        run.used.fetch_add(xs.len(), Ordering::SeqCst);
        // argmin's bound on P has no Send without its rayon feature; the points are copied
        let owned: Vec<Vec<f64>> = xs.iter().map(|x| x.borrow().clone()).collect();
        let done: Vec<Result<(Trial, f64), ArgminError>> =
            owned.par_iter().map(|x| run.compute(x)).collect();
        let mut costs = Vec::with_capacity(xs.len());
        for r in done {
            let (t, c) = r?;
            run.push(t);
            costs.push(c);
        }
        Ok(costs)
    }
}

/// A uniform point of the box.
fn uniform(rng: &mut Xoshiro256PlusPlus, dim: usize) -> Vec<f64> {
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
        if run
            .error
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .is_some()
        {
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

/// The settings of one search.
#[derive(Debug, Clone, Copy)]
pub struct SearchPlan {
    /// The optimiser.
    pub optimiser: Optimiser,
    /// Evaluations in all.
    pub budget: usize,
    /// The generator's seed.
    pub seed: u64,
    /// Nelder–Mead starts.
    pub starts: usize,
    /// Particles of the swarm.
    pub particles: usize,
    /// Stop here at the latest.
    pub deadline: Option<Instant>,
}

/// Search from `x0` (the file's point). Returns the trials in their deterministic order and
/// why the search stopped.
pub fn search(
    f: &VehicleFile,
    space: &SearchSpace,
    x0: &[f64],
    plan: &SearchPlan,
    progress: &(dyn Fn(&Evaluation) + Sync),
) -> Result<(Vec<Trial>, StopReason), TuneError> {
    let dim = space.dim();
    let new_run = |budget: usize| Run {
        file: f,
        space,
        budget,
        used: AtomicUsize::new(0),
        run_start: AtomicUsize::new(0),
        deadline: plan.deadline,
        log: Mutex::new(Vec::new()),
        error: Mutex::new(None),
        progress,
    };
    match plan.optimiser {
        Optimiser::NelderMead => {
            let starts = plan.starts.clamp(1, (plan.budget / (dim + 1)).max(1));
            let mut seeder = Xoshiro256PlusPlus::seed_from_u64(plan.seed);
            let points: Vec<(Vec<f64>, u64, usize)> = (0..starts)
                .map(|i| {
                    let share = plan.budget / starts + usize::from(i < plan.budget % starts);
                    let x = if i == 0 {
                        x0.to_vec()
                    } else {
                        uniform(&mut seeder, dim)
                    };
                    (x, seeder.random::<u64>(), share)
                })
                .collect();
            let results: Vec<Result<(Vec<Trial>, Option<StopReason>), TuneError>> = points
                .into_par_iter()
                .map(|(x, seed, share)| {
                    let run = new_run(share);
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
        Optimiser::ParticleSwarm => {
            let particles = plan.particles.clamp(2, plan.budget.max(2));
            let run = new_run(plan.budget);
            let swarm = ParticleSwarm::new((vec![LOG10_LO; dim], vec![LOG10_HI; dim]), particles)
                .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(plan.seed));
            let generations = (plan.budget / particles).saturating_sub(1) as u64;
            let _ = Executor::new(Cost(&run), swarm)
                .configure(|s| s.max_iters(generations))
                .run();
            let late = run.late();
            let trials = run.into_trials()?;
            let reason = if late {
                StopReason::TimeLimit
            } else {
                StopReason::Budget
            };
            Ok((trials, reason))
        }
    }
}
