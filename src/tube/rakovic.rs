//! The closing step of Raković, Kerrigan, Kouramas & Mayne (2005), "Invariant approximations
//! of the minimal robust positively invariant set", IEEE TAC 50(3).
//!
//! For e⁺ = A e + w, w ∈ W (convex, compact, 0 in its interior) and F_s = ⊕_{i<s} A^i W:
//! if A^s W ⊆ α W with α ∈ [0, 1), then F(α, s) = (1 − α)⁻¹ F_s is robust positively
//! invariant, and F_∞ ⊆ F(α, s) ⊆ F_∞ ⊕ α(1 − α)⁻¹ F_s.
//!
//! *Invariance*, using aW ⊕ bW = (a + b)W for convex W and a, b ≥ 0:
//! A F(α,s) ⊕ W = (1−α)⁻¹(⊕_{1≤i<s} A^i W ⊕ A^s W) ⊕ W
//! ⊆ (1−α)⁻¹ ⊕_{1≤i<s} A^i W ⊕ (α(1−α)⁻¹ + 1) W = (1−α)⁻¹ F_s.
//!
//! With W a zonotope G[−1,1]^m with facets aᵢᵀw ≤ bᵢ, the smallest such α for a given s is exact: α_s = maxᵢ h_W((A^s)ᵀaᵢ)/bᵢ = maxᵢ ‖aᵢᵀ A^s G‖₁ / bᵢ.

use super::TubeError;
use crate::polytope::Zonotope;
use nalgebra::{DMatrix, DVector};
use std::time::Instant;
use tubesynth_runtime::certificate::zonotope::{self, FacetError};

/// Relative enlargement of the computed α_s before it is used and stored: it absorbs the
/// rounding of the products A^s G (≤ s·n unit roundoffs, far below this for s ≤ 10⁵) and
/// lies above the certificate's own margin ([`super::CERT_MARGIN`]), so a re-check passes.
pub const ALPHA_MARGIN: f64 = 4e-9;

/// Bounds of the search for s.
#[derive(Debug, Clone, Copy)]
pub struct ClosingLimits {
    /// Largest s tried.
    pub max_terms: usize,
    /// Largest generator count of F_s.
    pub max_generators: usize,
    /// Stop when this instant has passed.
    pub deadline: Option<Instant>,
}

/// A closed set F(α, s) = (1 − α)⁻¹ ⊕_{i<s} A^i W.
#[derive(Debug, Clone, PartialEq)]
pub struct Closing {
    /// Number of terms s.
    pub s: usize,
    /// The factor α (already enlarged by [`ALPHA_MARGIN`]).
    pub alpha: f64,
    /// F(α, s) (centre 0).
    pub z: Zonotope,
}

/// How the search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum ClosingOutcome {
    /// An s was found.
    Closed(Closing),
    /// A bound was hit before the acceptance test passed (the message says which).
    Limit(String),
}

/// Facets (aᵢ, bᵢ) of W = G[−1,1]^m; W must be full-dimensional. The runtime's exact
/// enumeration ([`tubesynth_runtime::certificate::zonotope::facets`]), so that the closing
/// computes α_s from the same normals the certificate check uses.
pub fn facets_of(w: &DMatrix<f64>) -> Result<(DMatrix<f64>, DVector<f64>), TubeError> {
    match zonotope::facets(w) {
        Ok(f) => Ok((f.a, f.b)),
        Err(e @ FacetError::Flat(_)) => {
            Err(TubeError::Input(format!("the disturbance set is {e}")))
        }
        Err(e) => Err(TubeError::Limit(format!("the disturbance set is {e}"))),
    }
}

/// α_s = maxᵢ ‖aᵢᵀ P‖₁ / bᵢ for P = A^s G.
pub fn containment_factor(fa: &DMatrix<f64>, fb: &DVector<f64>, p: &DMatrix<f64>) -> f64 {
    let h = (fa * p).abs().column_sum();
    (0..fb.len()).map(|i| h[i] / fb[i]).fold(0.0, f64::max)
}

/// The smallest s for which `accept(radii of F_s, α_s)` holds with α_s < 1.
pub fn close(
    a: &DMatrix<f64>,
    w: &DMatrix<f64>,
    accept: &dyn Fn(&DVector<f64>, f64) -> bool,
    limits: &ClosingLimits,
) -> Result<ClosingOutcome, TubeError> {
    let n = a.nrows();
    if a.ncols() != n || w.nrows() != n {
        return Err(TubeError::Input("closing: A and W do not conform".into()));
    }
    let (fa, fb) = facets_of(w)?;
    let mut blocks: Vec<DMatrix<f64>> = Vec::new();
    let mut radii = DVector::<f64>::zeros(n);
    let mut cur = w.clone();
    let mut best = f64::INFINITY;
    for s in 1..=limits.max_terms {
        radii += cur.abs().column_sum();
        blocks.push(cur.clone());
        cur = a * &cur;
        let alpha = containment_factor(&fa, &fb, &cur) * (1.0 + ALPHA_MARGIN);
        best = best.min(alpha);
        if alpha < 1.0 && accept(&radii, alpha) {
            let m: usize = blocks.iter().map(|b| b.ncols()).sum();
            let mut g = DMatrix::<f64>::zeros(n, m);
            let mut col = 0;
            for b in &blocks {
                g.columns_mut(col, b.ncols()).copy_from(b);
                col += b.ncols();
            }
            g /= 1.0 - alpha;
            let z = Zonotope::new(DVector::zeros(n), g)?;
            return Ok(ClosingOutcome::Closed(Closing { s, alpha, z }));
        }
        let gens = (s + 1) * w.ncols();
        if gens > limits.max_generators {
            return Ok(ClosingOutcome::Limit(format!(
                "generator limit {} reached at s = {s} (α_s = {alpha:.3e})",
                limits.max_generators
            )));
        }
        if limits.deadline.is_some_and(|d| Instant::now() > d) {
            return Ok(ClosingOutcome::Limit(format!(
                "time limit reached at s = {s} (α_s = {alpha:.3e})"
            )));
        }
    }
    Ok(ClosingOutcome::Limit(format!(
        "term limit {} reached (smallest α_s = {best:.3e})",
        limits.max_terms
    )))
}
