//! The search: argmin's Nelder–Mead (multi-start, with restarts), its particle swarm, or the
//! swarm followed by Nelder–Mead from the swarm's best designs (the default, `hybrid`), over the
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
//! * **Hybrid.** Half the budget for the swarm, then Nelder–Mead from the file's weights and the
//!   swarm's best designs that lie at least [`SIMPLEX_STEP`] apart: the swarm finds the basin
//!   (the binding constraint), the simplex climbs it.
//!
//! A time limit makes the trial list depend on the machine's speed, so determinism holds for
//! budget-limited runs only.

use super::nelder_mead::{nelder_mead, nelder_mead_from};
use super::objective::{evaluate, Evaluation};
use super::space::SearchSpace;
use super::swarm::swarm;
use super::TuneError;
use crate::vehicle::VehicleFile;
use argmin::core::{CostFunction, Error as ArgminError};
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
    /// The swarm, then Nelder–Mead from its best designs.
    Hybrid,
}

impl Optimiser {
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Optimiser::NelderMead => "nelder-mead",
            Optimiser::ParticleSwarm => "particle-swarm",
            Optimiser::Hybrid => "hybrid",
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

/// What every run of one search shares.
#[derive(Clone, Copy)]
pub(super) struct Context<'a> {
    pub(super) file: &'a VehicleFile,
    pub(super) space: &'a SearchSpace,
    pub(super) deadline: Option<Instant>,
    pub(super) max_y_z: Option<f64>,
    pub(super) progress: &'a (dyn Fn(&Evaluation) + Sync),
}

impl<'a> Context<'a> {
    /// A run with its own budget and log.
    pub(super) fn run(&self, budget: usize) -> Run<'a> {
        Run {
            file: self.file,
            space: self.space,
            budget,
            used: AtomicUsize::new(0),
            run_start: AtomicUsize::new(0),
            deadline: self.deadline,
            max_y_z: self.max_y_z,
            log: Mutex::new(Vec::new()),
            error: Mutex::new(None),
            progress: self.progress,
        }
    }
}

/// The shared state of one search thread: its budget, its log, the first hard error.
pub(super) struct Run<'a> {
    file: &'a VehicleFile,
    pub(super) space: &'a SearchSpace,
    budget: usize,
    pub(super) used: AtomicUsize,
    /// `used` when the current optimiser run started (Nelder–Mead's first dim+1 calls are its
    /// initial simplex, which argmin evaluates with `unwrap`, so they are never refused).
    pub(super) run_start: AtomicUsize,
    deadline: Option<Instant>,
    max_y_z: Option<f64>,
    pub(super) log: Mutex<Vec<Trial>>,
    error: Mutex<Option<TuneError>>,
    progress: &'a (dyn Fn(&Evaluation) + Sync),
}

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct Stop(&'static str);

impl Run<'_> {
    pub(super) fn remaining(&self) -> usize {
        self.budget.saturating_sub(self.used.load(Ordering::SeqCst))
    }

    pub(super) fn late(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    fn compute(&self, x: &[f64]) -> Result<(Trial, f64), ArgminError> {
        let xc = self.space.clamp(x);
        let gain = self.space.gain_at(&xc);
        let eval = evaluate(self.file, &gain, self.max_y_z).map_err(|e| {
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

    pub(super) fn failed(&self) -> bool {
        self.error
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .is_some()
    }

    pub(super) fn into_trials(self) -> Result<Vec<Trial>, TuneError> {
        if let Some(e) = self.error.into_inner().unwrap_or_else(|p| p.into_inner()) {
            return Err(e);
        }
        Ok(self.log.into_inner().unwrap_or_else(|p| p.into_inner()))
    }
}

pub(super) struct Cost<'a, 'b>(pub(super) &'b Run<'a>);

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
    /// The y_Z cap of the objective.
    pub max_y_z: Option<f64>,
}

/// The file's point, then the best trials (by cost, then order) at least [`SIMPLEX_STEP`]
/// apart in every-coordinate distance, `count` in all.
fn distinct_best(x0: &[f64], trials: &[Trial], space: &SearchSpace, count: usize) -> Vec<Vec<f64>> {
    let mut order: Vec<usize> = (0..trials.len()).collect();
    let cost = |i: usize| trials[i].eval.cost() + BOUND_PENALTY * space.excess(&trials[i].x);
    order.sort_by(|&a, &b| cost(a).total_cmp(&cost(b)).then(a.cmp(&b)));
    let mut picked = vec![x0.to_vec()];
    for i in order {
        if picked.len() >= count {
            break;
        }
        let x = &trials[i].x;
        let far = |y: &Vec<f64>| x.iter().zip(y).any(|(a, b)| (a - b).abs() >= SIMPLEX_STEP);
        if picked.iter().all(far) {
            picked.push(x.clone());
        }
    }
    picked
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
    let ctx = Context {
        file: f,
        space,
        deadline: plan.deadline,
        max_y_z: plan.max_y_z,
        progress,
    };
    match plan.optimiser {
        Optimiser::NelderMead => nelder_mead(&ctx, x0, plan.starts, plan.budget, plan.seed),
        Optimiser::ParticleSwarm => swarm(&ctx, plan.particles, plan.budget, plan.seed),
        Optimiser::Hybrid => {
            let first = plan.budget / 2;
            let (mut trials, stop) = swarm(&ctx, plan.particles, first, plan.seed)?;
            if stop == StopReason::TimeLimit {
                return Ok((trials, stop));
            }
            let rest = plan.budget.saturating_sub(trials.len());
            let starts = distinct_best(x0, &trials, space, plan.starts);
            let (more, stop) = nelder_mead_from(&ctx, starts, rest, plan.seed.wrapping_add(1))?;
            trials.extend(more);
            Ok((trials, stop))
        }
    }
}
