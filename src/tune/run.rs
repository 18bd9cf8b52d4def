//! The machinery every optimiser of the search shares: the trial log, why a search stopped,
//! the shared context of one search, a thread's budgeted run, and the cost that argmin's
//! solvers call. [`super::search`] drives the optimisers ([`super::nelder_mead`],
//! [`super::swarm`]), which take these from here and never call back into the driver.

use super::objective::{evaluate, Evaluation};
use super::space::SearchSpace;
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
