//! argmin's particle swarm over the box of log-weights: one swarm, each generation evaluated in
//! parallel (the run's `bulk_cost`), as many generations as the budget holds.

use super::run::{Context, Cost, StopReason, Trial};
use super::space::{LOG10_HI, LOG10_LO};
use super::TuneError;
use argmin::core::Executor;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// One swarm of `particles` with at most `budget` evaluations.
pub(super) fn swarm(
    ctx: &Context<'_>,
    particles: usize,
    budget: usize,
    seed: u64,
) -> Result<(Vec<Trial>, StopReason), TuneError> {
    let dim = ctx.space.dim();
    let particles = particles.clamp(2, budget.max(2));
    let run = ctx.run(budget);
    let solver = ParticleSwarm::new((vec![LOG10_LO; dim], vec![LOG10_HI; dim]), particles)
        .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(seed));
    let generations = (budget / particles).saturating_sub(1) as u64;
    // an Err is the budget or the time limit (or a hard error, kept in the run)
    let _ = Executor::new(Cost(&run), solver)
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
