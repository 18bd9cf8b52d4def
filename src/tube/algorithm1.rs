//! Algorithm 1 of the paper, run explicitly per block on zonotopes, for its record.
//!
//! Ω₀ = {0}, Ω_i = A_K Ω_{i−1} ⊕ W_d ⊕ B(Ω_{i−1}) with the Lipschitz box recomputed from
//! Ω_{i−1}'s box hull each time (SPEC §9 reading of line 6). With 0 ∈ W_d the iterates are
//! nested, so the paper's union with Ω_{i−1} changes nothing. The iterates are zonotopes:
//! the sum, the map and the box hull are exact, and the generator count grows by the
//! generators of W_d ⊕ B per step. A stable A_K that is not nilpotent never reaches
//! Ω_i = Ω_{i−1}; the run stops when the box radii change by less than ε (relatively) and is
//! *not* the certified tube — [`super::certified`] closes it soundly.

use super::small_gain::Mode;
use super::TubeError;
use crate::vehicle::TubeDesign;
use nalgebra::{DMatrix, DVector};
use std::time::Instant;

/// One iteration of the record.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationRecord {
    /// Box-hull half-widths of Ω_i (all six states).
    pub radii: Vec<f64>,
    /// maxⱼ |r_i − r_{i−1}|ⱼ / r_i,ⱼ.
    pub step: f64,
    /// Generators of Ω_i, summed over the blocks.
    pub generators: usize,
}

/// Why the run stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum IterationStatus {
    /// The step fell below ε.
    Converged,
    /// A bound was hit (the message says which); the record is still valid.
    Limit(String),
}

/// The run's record and last iterate (generator matrices per block, centre 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Algorithm1 {
    /// One entry per iteration, Ω₁ first.
    pub record: Vec<IterationRecord>,
    /// Stop reason.
    pub status: IterationStatus,
    /// Generators of the last Ω per block (block order of the design).
    pub last: Vec<DMatrix<f64>>,
}

/// Bounds of the run.
#[derive(Debug, Clone, Copy)]
pub struct IterationLimits {
    /// Relative step below which the run stops.
    pub epsilon: f64,
    /// Most iterations.
    pub max_iterations: usize,
    /// Most generators (summed over blocks).
    pub max_generators: usize,
    /// Deadline.
    pub deadline: Option<Instant>,
}

/// Generators of the disturbance plus Lipschitz box for the radii `r` of the current set,
/// restricted to a block: W_d,b ⊕ B_b(r) (the runtime's
/// [`ErrorDynamics::step_disturbance`](tubesynth_runtime::certificate::ErrorDynamics), which
/// the certificate check uses too).
pub fn step_disturbance(
    d: &TubeDesign,
    mode: Mode,
    states: &[usize],
    r: &DVector<f64>,
) -> DMatrix<f64> {
    d.dynamics(mode).step_disturbance(states, r)
}

fn drop_zero_columns(g: DMatrix<f64>) -> DMatrix<f64> {
    let keep: Vec<usize> = (0..g.ncols())
        .filter(|&j| g.column(j).iter().any(|x| *x != 0.0))
        .collect();
    g.select_columns(&keep)
}

/// Run Algorithm 1 until the radii settle or a bound is hit.
pub fn algorithm1(
    d: &TubeDesign,
    mode: Mode,
    limits: &IterationLimits,
) -> Result<Algorithm1, TubeError> {
    algorithm1_observed(d, mode, limits, &mut |_, _| {})
}

/// [`algorithm1`], calling `observe(i, generators per block)` with every iterate Ω_i
/// (centre 0), e.g. to keep the projections a plot of the nested iterates needs.
pub fn algorithm1_observed(
    d: &TubeDesign,
    mode: Mode,
    limits: &IterationLimits,
    observe: &mut dyn FnMut(usize, &[DMatrix<f64>]),
) -> Result<Algorithm1, TubeError> {
    let n = d.ak.nrows();
    let dynamics = d.dynamics(mode);
    let mut gens: Vec<DMatrix<f64>> = d
        .blocks
        .iter()
        .map(|b| DMatrix::zeros(b.states.len(), 0))
        .collect();
    let mut r = DVector::<f64>::zeros(n);
    let mut record = Vec::new();
    let status = loop {
        let mut next_r = DVector::<f64>::zeros(n);
        for (b, g) in d.blocks.iter().zip(gens.iter_mut()) {
            let nb = b.states.len();
            let ab = DMatrix::from_fn(nb, nb, |i, j| d.ak[(b.states[i], b.states[j])]);
            let w = dynamics.step_disturbance(&b.states, &r);
            let mapped = &ab * &*g;
            let mut new = DMatrix::zeros(nb, mapped.ncols() + w.ncols());
            new.columns_mut(0, mapped.ncols()).copy_from(&mapped);
            new.columns_mut(mapped.ncols(), w.ncols()).copy_from(&w);
            *g = drop_zero_columns(new);
            let rb = g.abs().column_sum();
            for (i, &s) in b.states.iter().enumerate() {
                next_r[s] = rb[i];
            }
        }
        let step = (0..n)
            .filter(|&i| next_r[i] > 0.0)
            .map(|i| (next_r[i] - r[i]).abs() / next_r[i])
            .fold(0.0, f64::max);
        let generators = gens.iter().map(|g| g.ncols()).sum();
        r = next_r;
        observe(record.len() + 1, &gens);
        record.push(IterationRecord {
            radii: r.iter().copied().collect(),
            step,
            generators,
        });
        if !r.iter().all(|x| x.is_finite()) {
            return Err(TubeError::SmallGain(format!(
                "Algorithm 1 diverged at iteration {}",
                record.len()
            )));
        }
        if step < limits.epsilon {
            break IterationStatus::Converged;
        }
        let i = record.len();
        if i >= limits.max_iterations {
            break IterationStatus::Limit(format!(
                "iteration limit {} reached with step {step:.3e}",
                limits.max_iterations
            ));
        }
        if generators > limits.max_generators {
            break IterationStatus::Limit(format!(
                "generator limit {} reached at iteration {i}",
                limits.max_generators
            ));
        }
        if limits.deadline.is_some_and(|t| Instant::now() > t) {
            break IterationStatus::Limit(format!("time limit reached at iteration {i}"));
        }
    };
    Ok(Algorithm1 {
        record,
        status,
        last: gens,
    })
}
