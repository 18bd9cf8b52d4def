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
use super::objective::Evaluation;
use super::run::{Context, StopReason, Trial, BOUND_PENALTY, SIMPLEX_STEP};
use super::space::SearchSpace;
use super::swarm::swarm;
use super::TuneError;
use crate::vehicle::VehicleFile;
use std::time::Instant;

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
