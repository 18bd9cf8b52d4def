//! The certificate of a tube, re-checked from its data alone (SPEC §9).
//!
//! For every block b, with A = A_K,b and the stored (s, α, W̃_b, r̄):
//!
//! 1. W_d,b ⊕ B_b(r̄) ⊆ W̃_b: the required disturbance set is recomputed from the design and
//!    its support in every facet normal of W̃_b stays below the facet's offset;
//! 2. A^s W̃_b ⊆ α W̃_b with α < 1: α_s is recomputed exactly from W̃_b's facets;
//! 3. Z_b = (1−α)⁻¹ ⊕_{i<s} A^i W̃_b: recomputed, and the stored generators must agree;
//! 4. the box hull of Z = Π Z_b lies inside r̄, so every e ∈ Z has its Lipschitz box inside
//!    B(r̄).
//!
//! (1)–(2) make Z_b RPI for the linear system with W̃_b (Raković), (3)–(4) make Z RPI for the
//! nonlinear error system. Every inequality must hold with the relative margin
//! [`CERT_MARGIN`]; the smallest relative slack found is reported.

use super::certified::{check_blocks, Tube, CERT_MARGIN};
use super::rakovic::{containment_factor, facets_of};
use super::TubeError;
use crate::polytope::Zonotope;
use crate::vehicle::{TubeDesign, STATE_NAMES};
use nalgebra::{DMatrix, DVector};

/// Relative agreement required between stored and recomputed generators.
pub const GENERATOR_AGREEMENT: f64 = 1e-9;

/// What the check found.
#[derive(Debug, Clone, PartialEq)]
pub struct Certificate {
    /// minⱼ (r̄ⱼ − radiusⱼ(Z)) / r̄ⱼ over the states with r̄ⱼ > 0.
    pub radius_slack: f64,
    /// min_b (1 − α_b) — how far each closing is from α = 1.
    pub alpha_slack: f64,
    /// min over blocks and facets of (bᵢ − h_{W_d ⊕ B(r̄)}(aᵢ)) / bᵢ.
    pub disturbance_slack: f64,
}

impl Certificate {
    /// The smallest of the three slacks.
    pub fn min_slack(&self) -> f64 {
        self.radius_slack
            .min(self.alpha_slack)
            .min(self.disturbance_slack)
    }
}

/// Check `tube` against `design`; an error names the first failing inequality.
pub fn check(design: &TubeDesign, tube: &Tube) -> Result<Certificate, TubeError> {
    check_blocks(design)?;
    let mut disturbance_slack = f64::INFINITY;
    let mut alpha_slack = f64::INFINITY;
    let mut covered = [false; 6];
    for b in &tube.blocks {
        let nb = b.states.len();
        let a = DMatrix::from_fn(nb, nb, |i, j| design.ak[(b.states[i], b.states[j])]);
        let required =
            super::algorithm1::step_disturbance(design, tube.mode, &b.states, &tube.r_bar);
        let (fa, fb) = facets_of(&b.w_tilde)?;
        let h = (&fa * &required).abs().column_sum();
        for i in 0..fb.len() {
            if h[i] * (1.0 + CERT_MARGIN) > fb[i] {
                return Err(TubeError::Certificate(format!(
                    "{} block: W_d ⊕ B(r̄) is not inside the stored W̃ (facet {i}: {:.6e} > {:.6e})",
                    b.name, h[i], fb[i]
                )));
            }
            disturbance_slack = disturbance_slack.min((fb[i] - h[i]) / fb[i]);
        }
        let mut power = DMatrix::<f64>::identity(nb, nb);
        let mut gens = DMatrix::<f64>::zeros(nb, b.s * b.w_tilde.ncols());
        for i in 0..b.s {
            let term = &power * &b.w_tilde;
            gens.columns_mut(i * b.w_tilde.ncols(), b.w_tilde.ncols())
                .copy_from(&term);
            power = &a * power;
        }
        let alpha_s = containment_factor(&fa, &fb, &(&power * &b.w_tilde));
        if !(b.alpha < 1.0 && alpha_s * (1.0 + CERT_MARGIN) <= b.alpha) {
            return Err(TubeError::Certificate(format!(
                "{} block: A_K^s W̃ ⊆ α W̃ fails (α_s = {alpha_s:.6e}, stored α = {:.6e}, s = {})",
                b.name, b.alpha, b.s
            )));
        }
        alpha_slack = alpha_slack.min(1.0 - b.alpha);
        gens /= 1.0 - b.alpha;
        let stored = b.z.generators();
        let scale = gens.amax().max(f64::MIN_POSITIVE);
        if stored.shape() != gens.shape()
            || (stored - &gens).amax() > GENERATOR_AGREEMENT * scale
            || b.z.center().amax() != 0.0
        {
            return Err(TubeError::Certificate(format!(
                "{} block: the stored Z is not (1−α)⁻¹ ⊕_{{i<s}} A_K^i W̃",
                b.name
            )));
        }
        let z = Zonotope::new(DVector::zeros(nb), gens)?;
        let r = z.interval_radius();
        for (i, &st) in b.states.iter().enumerate() {
            covered[st] = true;
            if r[i] * (1.0 + CERT_MARGIN) > tube.r_bar[st] {
                return Err(TubeError::Certificate(format!(
                    "the tube's half-width in {} is {:.6e}, above r̄ = {:.6e}",
                    STATE_NAMES[st], r[i], tube.r_bar[st]
                )));
            }
        }
    }
    if covered.iter().any(|c| !c) {
        return Err(TubeError::Certificate(
            "the blocks do not cover every state".into(),
        ));
    }
    let radii = tube.radii();
    let radius_slack = (0..radii.len())
        .filter(|&i| tube.r_bar[i] > 0.0)
        .map(|i| (tube.r_bar[i] - radii[i]) / tube.r_bar[i])
        .fold(f64::INFINITY, f64::min);
    Ok(Certificate {
        radius_slack,
        alpha_slack,
        disturbance_slack,
    })
}
