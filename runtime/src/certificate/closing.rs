//! The Raković closing of every block, re-checked from its stored (s, α, W̃) (SPEC §9).
//!
//! For a block b with A = A_K,b, the stored s, α and W̃_b, and the stored radii r̄:
//!
//! 1. **W_d,b ⊕ B_b(r̄) ⊆ W̃_b**: the disturbance the block must absorb (recomputed from the
//!    model, the vehicle record's W and the recomputed J̄ or L_d) has, in every facet normal aᵢ
//!    of W̃_b, a support value h(aᵢ) with h(aᵢ)(1 + m) ≤ bᵢ;
//! 2. **A^s W̃_b ⊆ α W̃_b with α < 1**: α_s = maxᵢ ‖aᵢᵀ A^s W̃_b‖₁ / bᵢ is recomputed exactly and
//!    α_s (1 + m) ≤ α;
//! 3. **Z_b = (1 − α)⁻¹ ⊕_{i<s} A^i W̃_b**: recomputed; the stored generators must agree to
//!    [`GENERATOR_AGREEMENT`] and the stored centre must be 0;
//! 4. **box(Z) ⊆ B(r̄)**: every half-width of the recomputed Z, times (1 + m), is ≤ r̄.
//!
//! Here m = [`CERT_MARGIN`]. Why this proves A_K Z ⊕ W_d ⊕ B(Z) ⊆ Z: Raković et al. (2005)
//! show that (1)–(2) make (1 − α)⁻¹ F_s, F_s = ⊕_{i<s} A^i W̃, robust positively invariant for
//! e⁺ = A e + w̃, w̃ ∈ W̃ — with aW̃ ⊕ bW̃ = (a + b)W̃ for convex W̃,
//! A F(α,s) ⊕ W̃ = (1−α)⁻¹(⊕_{1≤i<s} A^i W̃ ⊕ A^s W̃) ⊕ W̃ ⊆ (1−α)⁻¹ F_s. By (4), every e ∈ Z has
//! |e| ≤ r̄, so its nonlinear term lies in B(r̄) ⊆ W̃ ⊖ W_d by (1), and e⁺ ∈ A_K Z ⊕ W̃ ⊆ Z.
//! The blocks are independent because A_K, Γ and W_d are block-diagonal (checked first); only
//! B couples them, through r̄.
//!
//! All support values are exact (zonotopes); the facets of W̃ are enumerated exactly
//! ([`super::zonotope`]). Nothing here needs an LP.

use super::tolerance::{CERT_MARGIN, GENERATOR_AGREEMENT};
use super::zonotope::{containment_factor, facets, interval_radius, ZonotopeProduct};
use super::{CertificateError, ErrorDynamics};
use crate::model::STATE_NAMES;
use nalgebra::{DMatrix, DVector};

/// One block's stored closing data, as the check reads it.
#[derive(Debug, Clone, Copy)]
pub struct BlockClosing<'a> {
    /// Block name (for messages).
    pub name: &'a str,
    /// Its states.
    pub states: &'a [usize],
    /// The stored centre of Z_b.
    pub center: &'a DVector<f64>,
    /// The stored generators of Z_b.
    pub generators: &'a DMatrix<f64>,
    /// Terms s.
    pub s: usize,
    /// Factor α.
    pub alpha: f64,
    /// Generators of W̃_b.
    pub w_tilde: &'a DMatrix<f64>,
}

/// The slacks of a certificate that holds.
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

/// A certified tube: the slacks, and Z as recomputed from the closing data (the set every
/// later check takes its support values from).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedTube {
    /// The slacks.
    pub certificate: Certificate,
    /// Z = Π_b (1 − α_b)⁻¹ ⊕_{i<s_b} A_K,b^i W̃_b.
    pub z: ZonotopeProduct,
}

fn shapes(d: &ErrorDynamics, r_bar: &DVector<f64>) -> Result<(), CertificateError> {
    let n = d.ak.nrows();
    let square = |m: &DMatrix<f64>| m.shape() == (n, n);
    if !(square(&d.ak) && square(&d.gamma) && square(&d.jbar))
        || d.w_generators.nrows() != n
        || d.w_max.len() != n
        || r_bar.len() != n
    {
        return Err(CertificateError::unusable(
            "tube",
            format!("A_K, Γ, J̄, W_d, w_max and r̄ must all have dimension {n}"),
        ));
    }
    Ok(())
}

/// Check every block's closing (1)–(4) against `dynamics` at the radii `r_bar`. An error
/// names the first failing inequality and the field (`tube.blocks[k].…`, `tube.r_bar[i]`).
pub fn check_tube(
    dynamics: &ErrorDynamics,
    r_bar: &DVector<f64>,
    blocks: &[BlockClosing],
) -> Result<CheckedTube, CertificateError> {
    shapes(dynamics, r_bar)?;
    let states: Vec<&[usize]> = blocks.iter().map(|b| b.states).collect();
    dynamics.check_blocks(&states)?;
    let n = dynamics.ak.nrows();
    let mut disturbance_slack = f64::INFINITY;
    let mut alpha_slack = f64::INFINITY;
    let mut z = ZonotopeProduct {
        dim: n,
        blocks: Vec::new(),
    };
    for (k, b) in blocks.iter().enumerate() {
        let field = |f: &str| format!("tube.blocks[{k}].{f}");
        let nb = b.states.len();
        if b.w_tilde.nrows() != nb || b.generators.nrows() != nb || b.center.len() != nb {
            return Err(CertificateError::unusable(
                field("w_tilde"),
                format!("W̃, the generators and the centre must have {nb} rows"),
            ));
        }
        let a = DMatrix::from_fn(nb, nb, |i, j| dynamics.ak[(b.states[i], b.states[j])]);
        // (1) W_d ⊕ B(r̄) ⊆ W̃
        let required = dynamics.step_disturbance(b.states, r_bar);
        let f = facets(b.w_tilde)
            .map_err(|e| CertificateError::unusable(field("w_tilde"), format!("W̃ is {e}")))?;
        let h = (&f.a * &required).abs().column_sum();
        for i in 0..f.b.len() {
            if !(h[i] * (1.0 + CERT_MARGIN) <= f.b[i]) {
                return Err(CertificateError::inequality(
                    field("w_tilde"),
                    format!(
                        "{} block: W_d ⊕ B(r̄) is not inside the stored W̃ (facet {i}: h = \
                         {:.6e} > {:.6e})",
                        b.name, h[i], f.b[i]
                    ),
                ));
            }
            disturbance_slack = disturbance_slack.min((f.b[i] - h[i]) / f.b[i]);
        }
        // Z has s · (columns of W̃) generators: refuse a mismatch before any work
        let wc = b.w_tilde.ncols();
        let expected = b.s.saturating_mul(wc);
        if b.s == 0 || b.generators.ncols() != expected {
            return Err(CertificateError::inequality(
                field("s"),
                format!(
                    "{} block: s = {} terms of W̃'s {wc} generators make {expected} generators \
                     of Z, the stored Z has {}",
                    b.name,
                    b.s,
                    b.generators.ncols()
                ),
            ));
        }
        // (2) A^s W̃ ⊆ α W̃, and the sum F_s
        let mut power = DMatrix::<f64>::identity(nb, nb);
        let mut gens = DMatrix::<f64>::zeros(nb, expected);
        for i in 0..b.s {
            gens.columns_mut(i * wc, wc)
                .copy_from(&(&power * b.w_tilde));
            power = &a * power;
        }
        let alpha_s = containment_factor(&f, &(&power * b.w_tilde));
        if !(b.alpha >= 0.0 && b.alpha < 1.0 && alpha_s * (1.0 + CERT_MARGIN) <= b.alpha) {
            return Err(CertificateError::inequality(
                field("alpha"),
                format!(
                    "{} block: A_K^s W̃ ⊆ α W̃ fails (α_s = {alpha_s:.6e}, stored α = {:.6e}, \
                     s = {})",
                    b.name, b.alpha, b.s
                ),
            ));
        }
        alpha_slack = alpha_slack.min(1.0 - b.alpha);
        // (3) the stored Z is (1 − α)⁻¹ F_s
        gens /= 1.0 - b.alpha;
        let scale = gens.amax().max(f64::MIN_POSITIVE);
        let diff = (b.generators - &gens).amax();
        if !(diff <= GENERATOR_AGREEMENT * scale) {
            return Err(CertificateError::inequality(
                field("generators"),
                format!(
                    "{} block: the stored Z is not (1−α)⁻¹ ⊕_{{i<s}} A_K^i W̃ for the stored s = {} \
                     and α = {:.6e} (largest difference {:.2e} relative)",
                    b.name,
                    b.s,
                    b.alpha,
                    diff / scale
                ),
            ));
        }
        if b.center.iter().any(|c| *c != 0.0) {
            return Err(CertificateError::inequality(
                field("center"),
                format!("{} block: the centre of Z must be 0", b.name),
            ));
        }
        // (4) box(Z) inside r̄
        let r = interval_radius(&gens);
        for (i, &st) in b.states.iter().enumerate() {
            if !(r[i] * (1.0 + CERT_MARGIN) <= r_bar[st]) {
                return Err(CertificateError::inequality(
                    format!("tube.r_bar[{st}]"),
                    format!(
                        "the tube's half-width in {} is {:.6e}, above r̄ = {:.6e}",
                        STATE_NAMES.get(st).unwrap_or(&"?"),
                        r[i],
                        r_bar[st]
                    ),
                ));
            }
        }
        z.blocks.push((b.states.to_vec(), gens));
    }
    let radii = z.radii();
    let radius_slack = (0..n)
        .filter(|&i| r_bar[i] > 0.0)
        .map(|i| (r_bar[i] - radii[i]) / r_bar[i])
        .fold(f64::INFINITY, f64::min);
    Ok(CheckedTube {
        certificate: Certificate {
            radius_slack,
            alpha_slack,
            disturbance_slack,
        },
        z,
    })
}
