//! The error dynamics the certificate is about (SPEC §7, §9).
//!
//! With the ancillary law u = ū + K e, the error e = ξ − ξ̄ obeys
//!
//! ```text
//! e⁺ = A_K e + Γ (g(ξ) − g(ξ̄)) + w,     A_K = Ad + Bd K,  w ∈ W_d,
//! ```
//!
//! and while e lies in a set whose box hull has half-widths ≤ r, the nonlinear term lies in
//! B(r):
//! * componentwise: |g(ξ) − g(ξ̄)| ≤ J̄ |e| (mean-value theorem on the convex Ξ), so
//!   Γ(g(ξ) − g(ξ̄)) ∈ Γ · box(J̄ r), a parallelotope;
//! * paper (18): ‖Γ(g(ξ) − g(ξ̄))‖∞ ≤ L_d ‖e‖₂ ≤ L_d ‖r‖₂, a cube.
//!
//! [`ErrorDynamics::step_disturbance`] gives the generators of W_d,b ⊕ B_b(r) restricted to a
//! block b. The blocks are independent only if A_K, Γ and W_d have no entry coupling two of
//! them ([`ErrorDynamics::check_blocks`]).

use super::CertificateError;
use crate::model::STATE_NAMES;
use nalgebra::{DMatrix, DVector};

/// How the nonlinearity is bounded (SPEC §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoundMode {
    /// |Γ(g(ξ) − g(ξ̄))| ≤ |Γ| J̄ |e|, held as the parallelotope Γ · box(J̄ r).
    Componentwise,
    /// The paper's (18): a cube of half-width L_d · ‖e‖₂.
    Paper,
}

impl BoundMode {
    /// `componentwise` or `paper`, as in set files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Componentwise => "componentwise",
            Self::Paper => "paper",
        }
    }

    /// The mode of a set file's `bound.mode`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "componentwise" => Some(Self::Componentwise),
            "paper" => Some(Self::Paper),
            _ => None,
        }
    }
}

/// A_K, Γ, W_d and the bound of the nonlinearity: everything the closing is checked against.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorDynamics {
    /// Bounding mode.
    pub mode: BoundMode,
    /// A_K = Ad + Bd K (n × n).
    pub ak: DMatrix<f64>,
    /// Γ (n × n).
    pub gamma: DMatrix<f64>,
    /// Generators of W_d (n × n; Γ diag(w_max) for `Rate`, diag(w_max) for `PerStep`).
    pub w_generators: DMatrix<f64>,
    /// w_max.
    pub w_max: DVector<f64>,
    /// `Rate` rather than `PerStep`.
    pub w_is_rate: bool,
    /// J̄ ≥ sup_Ξ |∂g/∂ξ| (componentwise mode).
    pub jbar: DMatrix<f64>,
    /// L_d ≥ Lip(Γ g) (paper mode).
    pub lipschitz_d: f64,
}

impl ErrorDynamics {
    /// Generators of W_d,b ⊕ B_b(r) for the block `states`, at box radii `r`.
    pub fn step_disturbance(&self, states: &[usize], r: &DVector<f64>) -> DMatrix<f64> {
        let nb = states.len();
        let sub = |m: &DMatrix<f64>| DMatrix::from_fn(nb, nb, |i, j| m[(states[i], states[j])]);
        let gamma_b = sub(&self.gamma);
        match self.mode {
            BoundMode::Componentwise => {
                let q = &self.jbar * r;
                let qb = DVector::from_fn(nb, |i, _| q[states[i]]);
                if self.w_is_rate {
                    let wb = DVector::from_fn(nb, |i, _| self.w_max[states[i]]);
                    &gamma_b * DMatrix::from_diagonal(&(wb + qb))
                } else {
                    let mut g = DMatrix::zeros(nb, 2 * nb);
                    g.columns_mut(0, nb).copy_from(&sub(&self.w_generators));
                    g.columns_mut(nb, nb)
                        .copy_from(&(&gamma_b * DMatrix::from_diagonal(&qb)));
                    g
                }
            }
            BoundMode::Paper => {
                let t = self.lipschitz_d * r.norm();
                if self.w_is_rate {
                    let mut g = DMatrix::zeros(nb, 2 * nb);
                    g.columns_mut(0, nb).copy_from(&sub(&self.w_generators));
                    g.columns_mut(nb, nb)
                        .copy_from(&(DMatrix::<f64>::identity(nb, nb) * t));
                    g
                } else {
                    let wb = DVector::from_fn(nb, |i, _| self.w_max[states[i]] + t);
                    DMatrix::from_diagonal(&wb)
                }
            }
        }
    }

    /// The blocks partition the states, and A_K, Γ and W_d have no entry coupling two of them.
    /// (Errors name the field `tube.blocks`.)
    pub fn check_blocks(&self, blocks: &[&[usize]]) -> Result<(), CertificateError> {
        let n = self.ak.nrows();
        let field = "tube.blocks";
        let mut owner = vec![usize::MAX; n];
        for (k, states) in blocks.iter().enumerate() {
            for &s in *states {
                if s >= n || owner[s] != usize::MAX {
                    return Err(CertificateError::record(
                        field,
                        format!("state {s} is out of range or in two blocks"),
                    ));
                }
                owner[s] = k;
            }
        }
        if owner.contains(&usize::MAX) {
            return Err(CertificateError::record(
                field,
                "the blocks do not cover every state",
            ));
        }
        for (name, m) in [
            ("A_K", &self.ak),
            ("Γ", &self.gamma),
            ("W_d", &self.w_generators),
        ] {
            for i in 0..n {
                for j in 0..n {
                    if owner[i] != owner[j] && m[(i, j)] != 0.0 {
                        return Err(CertificateError::record(
                            field,
                            format!(
                                "{name} couples {} and {} across the blocks; use one full design",
                                STATE_NAMES.get(i).unwrap_or(&"?"),
                                STATE_NAMES.get(j).unwrap_or(&"?")
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
