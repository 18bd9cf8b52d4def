//! One tuning run: the file's own design, the search, the choice among the trials (κ*, then
//! y_Z among near-ties), and the chosen weights rounded to readable values and evaluated again.

use super::objective::{evaluate, Evaluation};
use super::run::{StopReason, Trial};
use super::search::{search, Optimiser, SearchPlan};
use super::space::SearchSpace;
use super::TuneError;
use crate::vehicle::{TubeGain, VehicleFile, Weights};
use std::time::{Duration, Instant};

/// Designs whose κ* is within this fraction of the best count as tied; the smallest y_Z wins.
pub const TIE_REL: f64 = 0.01;
/// Significant digits the chosen weights are written with.
pub const WEIGHT_DIGITS: usize = 4;
/// Rounding may cost at most this fraction of κ*; otherwise the weights are written in full.
const ROUNDING_LOSS: f64 = 1e-3;

/// Settings of `tubesynth tune`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TuneSettings {
    /// Which optimiser proposes designs.
    pub optimiser: Optimiser,
    /// Evaluations in all, the file's own design included.
    pub budget: usize,
    /// Seed of every random choice.
    pub seed: u64,
    /// Wall-clock limit of the search.
    pub time_limit: Option<Duration>,
    /// Nelder–Mead starts (the first is the file's weights).
    pub starts: usize,
    /// Particles of the swarm.
    pub particles: usize,
    /// A cap on the tube's lateral half-width y_Z, m: one more constraint of the objective.
    pub max_y_z: Option<f64>,
}

impl Default for TuneSettings {
    fn default() -> Self {
        Self {
            optimiser: Optimiser::NelderMead,
            budget: 2000,
            seed: 0,
            time_limit: None,
            starts: 8,
            particles: 24,
            max_y_z: None,
        }
    }
}

impl TuneSettings {
    /// A budget that can run one simplex, positive counts, a positive time limit.
    pub fn validate(&self, dim: usize) -> Result<(), TuneError> {
        if self.budget < dim + 2 {
            return Err(TuneError::Settings(format!(
                "--budget {} is too small: the search needs at least {} evaluations ({} weights)",
                self.budget,
                dim + 2,
                dim
            )));
        }
        if self.starts == 0 || self.particles < 2 {
            return Err(TuneError::Settings(
                "starts must be ≥ 1 and particles ≥ 2".into(),
            ));
        }
        if let Some(y) = self.max_y_z {
            if !(y.is_finite() && y > 0.0) {
                return Err(TuneError::Settings(format!(
                    "--max-y-z must be a positive number of metres, is {y}"
                )));
            }
        }
        if let Some(t) = self.time_limit {
            if t.is_zero() {
                return Err(TuneError::Settings("--time-limit must be positive".into()));
            }
        }
        Ok(())
    }
}

/// What a tuning run found.
#[derive(Debug, Clone)]
pub struct TuneResult {
    /// The file's own weights.
    pub before: Evaluation,
    /// The chosen design (rounded weights, evaluated again).
    pub after: Evaluation,
    /// Every trial, the file's own first, in a deterministic order.
    pub trials: Vec<Trial>,
    /// Index into `trials` of the design chosen (before rounding).
    pub chosen: usize,
    /// Why the search stopped.
    pub stop: StopReason,
    /// Evaluations in all (the re-evaluation of the rounded design included).
    pub evaluations: usize,
    /// Wall-clock time.
    pub elapsed: Duration,
}

/// The index of the design chosen: the largest objective, then among those within [`TIE_REL`] of it
/// the smallest y_Z, then the first. Without any certified Z(1), the lowest cost (the smallest
/// ρ(M)).
pub fn select(trials: &[Trial]) -> Option<usize> {
    let best = trials
        .iter()
        .filter_map(|t| t.eval.figures().map(|f| f.objective))
        .fold(f64::NEG_INFINITY, f64::max);
    if best.is_finite() {
        let mut pick: Option<(usize, f64)> = None;
        for (i, t) in trials.iter().enumerate() {
            if let Some(f) = t.eval.figures() {
                if f.objective >= best * (1.0 - TIE_REL) && pick.is_none_or(|(_, y)| f.y_z < y) {
                    pick = Some((i, f.y_z));
                }
            }
        }
        return pick.map(|(i, _)| i);
    }
    (0..trials.len()).min_by(|&a, &b| trials[a].eval.cost().total_cmp(&trials[b].eval.cost()))
}

/// The certified trials (κ* > 1) on the Pareto front of (y_Z, largest K·Z input share), both
/// to be small.
pub fn pareto_front(trials: &[Trial]) -> Vec<usize> {
    let pts: Vec<(usize, f64, f64)> = trials
        .iter()
        .enumerate()
        .filter(|(_, t)| t.eval.certifies())
        .filter_map(|(i, t)| {
            t.eval.figures().map(|f| {
                (
                    i,
                    f.y_z,
                    f.input_share.iter().fold(0.0, |a: f64, b| a.max(*b)),
                )
            })
        })
        .collect();
    pts.iter()
        .filter(|(i, y, s)| {
            !pts.iter()
                .any(|(j, y2, s2)| j != i && y2 <= y && s2 <= s && (y2 < y || s2 < s || j < i))
        })
        .map(|p| p.0)
        .collect()
}

fn round_sig(v: f64) -> f64 {
    format!("{:.*e}", WEIGHT_DIGITS - 1, v).parse().unwrap_or(v)
}

/// The weights rounded to [`WEIGHT_DIGITS`] significant digits.
pub fn round_gain(g: &TubeGain) -> TubeGain {
    let r = |w: &Weights| Weights {
        q: w.q.iter().map(|v| round_sig(*v)).collect(),
        r: w.r.iter().map(|v| round_sig(*v)).collect(),
    };
    match g {
        TubeGain::BlockDiagonal {
            lateral,
            longitudinal,
        } => TubeGain::BlockDiagonal {
            lateral: r(lateral),
            longitudinal: r(longitudinal),
        },
        TubeGain::Full(w) => TubeGain::Full(r(w)),
    }
}

/// Tune the weights of `f`. `progress` hears every evaluation (from several threads).
pub fn tune(
    f: &VehicleFile,
    settings: &TuneSettings,
    progress: &(dyn Fn(&Evaluation) + Sync),
) -> Result<TuneResult, TuneError> {
    let started = Instant::now();
    let space = SearchSpace::of(f)?;
    settings.validate(space.dim())?;
    let before = evaluate(f, &f.tube_gain, settings.max_y_z)?;
    progress(&before);
    let x0 = space.point_of(&f.tube_gain);
    let plan = SearchPlan {
        optimiser: settings.optimiser,
        budget: settings.budget - 2,
        seed: settings.seed,
        starts: settings.starts,
        particles: settings.particles,
        deadline: settings.time_limit.map(|t| started + t),
        max_y_z: settings.max_y_z,
    };
    let (found, stop) = search(f, &space, &x0, &plan, progress)?;
    let mut trials = vec![Trial {
        x: x0,
        eval: before.clone(),
    }];
    trials.extend(found);
    let chosen = select(&trials).unwrap_or(0);
    let best = &trials[chosen].eval;
    let rounded = evaluate(f, &round_gain(&best.gain), settings.max_y_z)?;
    let after = if rounded.cost() <= best.cost() + ROUNDING_LOSS * best.objective() {
        rounded
    } else {
        best.clone()
    };
    let evaluations = trials.len() + 1;
    Ok(TuneResult {
        before,
        after,
        trials,
        chosen,
        stop,
        evaluations,
        elapsed: started.elapsed(),
    })
}
