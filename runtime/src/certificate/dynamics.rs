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
use crate::schema::Reading;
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
    /// Generators of W_d (n × m; Γ diag(w_max) for `Rate`, diag(w_max) for `PerStep`, the
    /// block-split generators for `Zonotope`).
    pub w_generators: DMatrix<f64>,
    /// w_max (`Zonotope`: the box-hull half-widths of W).
    pub w_max: DVector<f64>,
    /// How W was given.
    pub reading: Reading,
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
        let w_b = self.block_w_generators(states);
        let stack = |a: &DMatrix<f64>, b: DMatrix<f64>| {
            let mut g = DMatrix::zeros(nb, a.ncols() + b.ncols());
            g.columns_mut(0, a.ncols()).copy_from(a);
            g.columns_mut(a.ncols(), b.ncols()).copy_from(&b);
            g
        };
        match self.mode {
            BoundMode::Componentwise => {
                let q = &self.jbar * r;
                let qb = DVector::from_fn(nb, |i, _| q[states[i]]);
                if self.reading == Reading::Rate {
                    // w and the nonlinear term enter through the same Γ: one parallelotope
                    let wb = DVector::from_fn(nb, |i, _| self.w_max[states[i]]);
                    &gamma_b * DMatrix::from_diagonal(&(wb + qb))
                } else {
                    stack(&w_b, &gamma_b * DMatrix::from_diagonal(&qb))
                }
            }
            BoundMode::Paper => {
                let t = self.lipschitz_d * r.norm();
                if self.reading == Reading::PerStep {
                    let wb = DVector::from_fn(nb, |i, _| self.w_max[states[i]] + t);
                    DMatrix::from_diagonal(&wb)
                } else {
                    stack(&w_b, DMatrix::<f64>::identity(nb, nb) * t)
                }
            }
        }
    }

    /// The generators of W_d restricted to the block `states`: its rows there, and the columns
    /// that are not zero on them (every column of a `PerStep` or `Rate` W, zero ones included:
    /// the set files' W̃ have always kept them).
    pub fn block_w_generators(&self, states: &[usize]) -> DMatrix<f64> {
        let g = &self.w_generators;
        let cols: Vec<usize> = (0..g.ncols())
            .filter(|&j| match self.reading {
                Reading::PerStep | Reading::Rate => states.contains(&j),
                Reading::Zonotope => states.iter().any(|&s| g[(s, j)] != 0.0),
            })
            .collect();
        DMatrix::from_fn(states.len(), cols.len(), |i, j| g[(states[i], cols[j])])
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
        for (name, m) in [("A_K", &self.ak), ("Γ", &self.gamma)] {
            for i in 0..n {
                for j in 0..n {
                    if owner[i] != owner[j] && m[(i, j)] != 0.0 {
                        return Err(couples(name, i, j));
                    }
                }
            }
        }
        // each generator of W_d lies in one block
        let g = &self.w_generators;
        for j in 0..g.ncols() {
            let nz: Vec<usize> = (0..n).filter(|&i| g[(i, j)] != 0.0).collect();
            if let Some(&i) = nz.iter().find(|&&i| owner[i] != owner[nz[0]]) {
                return Err(couples("W_d", nz[0], i));
            }
        }
        Ok(())
    }
}

fn couples(name: &str, i: usize, j: usize) -> CertificateError {
    CertificateError::record(
        "tube.blocks",
        format!(
            "{name} couples {} and {} across the blocks; use one full design",
            STATE_NAMES.get(i).unwrap_or(&"?"),
            STATE_NAMES.get(j).unwrap_or(&"?")
        ),
    )
}
