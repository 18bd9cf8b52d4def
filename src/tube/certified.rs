//! The certified tube: Algorithm 1's fixed point closed soundly (SPEC §9).
//!
//! Take radii r̄ = (1 + ε) r* just above the small-gain fixed point r*. For every block, the
//! linear system e⁺ = A_K e + w̃ with w̃ ∈ W̃ = W_d ⊕ B(r̄) has a minimal RPI set with box-hull
//! radii a + M r̄ = r̄ − ε a < r̄ (componentwise mode; the paper mode likewise), so a Raković
//! closing F(α, s) of it with box hull ≤ r̄ exists. Such a Z is RPI for the *nonlinear* error
//! system: for e ∈ Z the box radii are ≤ r̄, so Γ(g(ξ) − g(ξ̄)) ∈ B(r̄) (mean-value theorem on
//! the convex Ξ, with ξ, ξ̄ ∈ Ξ), hence e⁺ ∈ A_K Z ⊕ W̃ ⊆ Z. The blocks are independent because
//! A_K, Γ and W_d are block-diagonal in the design's partition (checked here); only B couples
//! them, through r̄.

use super::algorithm1::step_disturbance;
use super::rakovic::{close, ClosingLimits, ClosingOutcome};
use super::small_gain::{Mode, SmallGain};
use super::TubeError;
use crate::polytope::Zonotope;
use crate::vehicle::{TubeDesign, STATE_NAMES};
use nalgebra::{DMatrix, DVector};
use std::time::{Duration, Instant};

/// Relative safety margin of every certified inequality (radii ≤ r̄, W̃ containment, the
/// tightened bounds), defined with the runtime's certificate check that re-checks them.
pub use tubesynth_runtime::certificate::CERT_MARGIN;
/// A disturbance set whose smallest singular value is below this fraction of its largest is
/// fattened by a cube of that relative size (sound: a larger W̃ only enlarges Z) so that 0
/// lies in its interior, as the closing needs.
pub const W_FLOOR_REL: f64 = 1e-9;

/// Settings of the engine (from the vehicle file's `synthesis` record).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TubeSettings {
    /// Bounding mode.
    pub mode: Mode,
    /// Relative accuracy: r̄ = (1 + ε) r*, and Algorithm 1 stops below this step.
    pub epsilon: f64,
    /// Iterations of Algorithm 1 and terms s of the closing.
    pub max_iterations: usize,
    /// Generators of any iterate or of Z.
    pub max_generators: usize,
    /// Wall-clock limit of the whole synthesis.
    pub time_limit: Duration,
}

impl Default for TubeSettings {
    fn default() -> Self {
        Self {
            mode: Mode::Componentwise,
            epsilon: 1e-3,
            max_iterations: 1000,
            max_generators: 200_000,
            time_limit: Duration::from_secs(120),
        }
    }
}

impl TubeSettings {
    /// ε ∈ (0, 1), positive limits.
    pub fn validate(&self) -> Result<(), TubeError> {
        if !(self.epsilon > 0.0 && self.epsilon < 1.0) {
            return Err(TubeError::Input(format!(
                "synthesis.epsilon must lie in (0, 1), is {}",
                self.epsilon
            )));
        }
        if self.max_iterations == 0 || self.max_generators == 0 {
            return Err(TubeError::Input("synthesis limits must be positive".into()));
        }
        Ok(())
    }
}

/// One block of Z with its closing data.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockTube {
    /// Block name.
    pub name: &'static str,
    /// States of the block.
    pub states: Vec<usize>,
    /// Z_b = F(α, s) for W̃_b (centre 0).
    pub z: Zonotope,
    /// Terms s.
    pub s: usize,
    /// Factor α with A_K,b^s W̃_b ⊆ α W̃_b.
    pub alpha: f64,
    /// Generators of W̃_b = W_d,b ⊕ B_b(r̄) (possibly fattened).
    pub w_tilde: DMatrix<f64>,
}

/// The certified tube Z = Π_b Z_b.
#[derive(Debug, Clone, PartialEq)]
pub struct Tube {
    /// Bounding mode.
    pub mode: Mode,
    /// The radii r̄ the Lipschitz box was taken at.
    pub r_bar: DVector<f64>,
    /// The blocks.
    pub blocks: Vec<BlockTube>,
}

impl Tube {
    /// Box-hull half-widths of Z (six states).
    pub fn radii(&self) -> DVector<f64> {
        let mut r = DVector::zeros(self.r_bar.len());
        for b in &self.blocks {
            let rb = b.z.interval_radius();
            for (i, &s) in b.states.iter().enumerate() {
                r[s] = rb[i];
            }
        }
        r
    }

    /// Support function h_Z(d) = Σ_b h_{Z_b}(d_b).
    pub fn support(&self, d: &DVector<f64>) -> f64 {
        self.blocks
            .iter()
            .map(|b| {
                let db = DVector::from_fn(b.states.len(), |i, _| d[b.states[i]]);
                b.z.generators().tr_mul(&db).abs().sum() + b.z.center().dot(&db)
            })
            .sum()
    }

    /// Generators in total.
    pub fn generators(&self) -> usize {
        self.blocks.iter().map(|b| b.z.n_generators()).sum()
    }
}

/// Check that A_K, Γ and W_d have no entry coupling two blocks (the runtime's check, which the
/// set-file certificate runs too).
pub fn check_blocks(d: &TubeDesign) -> Result<(), TubeError> {
    let states: Vec<&[usize]> = d.blocks.iter().map(|b| b.states.as_slice()).collect();
    d.dynamics(Mode::Componentwise)
        .check_blocks(&states)
        .map_err(|e| TubeError::Input(e.problem().to_string()))
}

/// W̃_b = W_d,b ⊕ B_b(r̄), fattened if it is flat.
pub fn w_tilde(d: &TubeDesign, mode: Mode, states: &[usize], r_bar: &DVector<f64>) -> DMatrix<f64> {
    let g = step_disturbance(d, mode, states, r_bar);
    let nb = states.len();
    let sv = g.clone().svd(false, false).singular_values;
    let (smax, smin) = (sv.max(), if sv.len() < nb { 0.0 } else { sv.min() });
    if smin > W_FLOOR_REL * smax && smax > 0.0 {
        return g;
    }
    let delta = W_FLOOR_REL * smax.max(f64::MIN_POSITIVE.sqrt());
    let mut out = DMatrix::zeros(nb, g.ncols() + nb);
    out.columns_mut(0, g.ncols()).copy_from(&g);
    out.columns_mut(g.ncols(), nb)
        .copy_from(&(DMatrix::<f64>::identity(nb, nb) * delta));
    out
}

/// The certified tube of a design whose small-gain margin is below 1.
pub fn certified_tube(
    d: &TubeDesign,
    sg: &SmallGain,
    settings: &TubeSettings,
    started: Instant,
) -> Result<Tube, TubeError> {
    settings.validate()?;
    check_blocks(d)?;
    let r_star = sg
        .r_star
        .as_ref()
        .ok_or_else(|| TubeError::SmallGain(sg.diagnosis()))?;
    if let Some(j) = (0..r_star.len()).find(|&j| r_star[j] <= 0.0) {
        // the closing needs a full-dimensional W̃; a state that nothing disturbs has the
        // degenerate tube {0} in that coordinate, which no Raković closing reaches
        return Err(TubeError::Input(format!(
            "{}: no disturbance reaches this state (w_max and the Jacobian bound give it a \
             tube of width 0); give disturbance component {j} a positive bound",
            STATE_NAMES[j]
        )));
    }
    let r_bar = r_star * (1.0 + settings.epsilon);
    let limits = ClosingLimits {
        max_terms: settings.max_iterations,
        max_generators: settings.max_generators,
        deadline: Some(started + settings.time_limit),
    };
    let mut blocks = Vec::new();
    for b in &d.blocks {
        let nb = b.states.len();
        let ab = DMatrix::from_fn(nb, nb, |i, j| d.ak[(b.states[i], b.states[j])]);
        // enlarged so the certificate's check W_d ⊕ B(r̄) ⊆ W̃ holds with its margin
        let wt = w_tilde(d, settings.mode, &b.states, &r_bar) * (1.0 + 4.0 * CERT_MARGIN);
        let rb = DVector::from_fn(nb, |i, _| r_bar[b.states[i]]);
        let accept = |radii: &DVector<f64>, alpha: f64| {
            (0..nb).all(|i| radii[i] / (1.0 - alpha) * (1.0 + CERT_MARGIN) <= rb[i])
        };
        match close(&ab, &wt, &accept, &limits)? {
            ClosingOutcome::Closed(c) => blocks.push(BlockTube {
                name: b.name,
                states: b.states.clone(),
                z: c.z,
                s: c.s,
                alpha: c.alpha,
                w_tilde: wt,
            }),
            ClosingOutcome::Limit(m) => {
                return Err(TubeError::Limit(format!(
                    "closing the {} block: {m}; raise synthesis.max_iterations or \
                     synthesis.epsilon",
                    b.name
                )))
            }
        }
    }
    Ok(Tube {
        mode: settings.mode,
        r_bar,
        blocks,
    })
}
