//! Outer order reduction (Girard 2005, "box method") and Hausdorff bounds between zonotopes.
//!
//! To reach order o (at most o·n generators) the m − n(o − 1) generators with the smallest
//! ‖g‖₁ − ‖g‖∞ (the most box-like) are replaced by the n axis-aligned generators of their box
//! hull diag(Σ|g|). The result contains Z, and since the replaced segment sum S and its box B
//! both contain 0 and B ⊇ S, d_H(Z, Z_red) ≤ d_H(S, B) ≤ max_{b ∈ B} ‖b‖₂ = ‖Σ|g|‖₂.

use super::error::{PolytopeError, Result};
use super::zonotope::Zonotope;
use nalgebra::{DMatrix, DVector};

/// A reduced zonotope with the sound bound on its Hausdorff distance to the original.
#[derive(Debug, Clone, PartialEq)]
pub struct Reduced {
    /// The outer approximation (contains the original).
    pub zonotope: Zonotope,
    /// Upper bound on d_H(original, reduced) in the Euclidean norm.
    pub hausdorff_bound: f64,
}

impl Zonotope {
    /// Girard's box reduction to at most `order · n` generators (`order ≥ 1`).
    pub fn reduce_girard(&self, order: usize) -> Result<Reduced> {
        if order == 0 {
            return Err(PolytopeError::InvalidArgument(
                "reduction order must be ≥ 1".into(),
            ));
        }
        let n = self.dim();
        let z = self.compact();
        let m = z.n_generators();
        if m <= order * n {
            return Ok(Reduced {
                zonotope: z,
                hausdorff_bound: 0.0,
            });
        }
        let g = z.generators();
        let mut idx: Vec<usize> = (0..m).collect();
        let score = |j: usize| {
            let c = g.column(j);
            c.iter().map(|x| x.abs()).sum::<f64>() - c.amax()
        };
        idx.sort_by(|&a, &b| score(a).total_cmp(&score(b)).then(a.cmp(&b)));
        let n_box = m - n * (order - 1);
        let mut boxed = DVector::<f64>::zeros(n);
        for &j in &idx[..n_box] {
            boxed += g.column(j).abs();
        }
        let keep: Vec<usize> = {
            let mut k = idx[n_box..].to_vec();
            k.sort_unstable();
            k
        };
        let mut out = DMatrix::zeros(n, keep.len() + n);
        for (c, &j) in keep.iter().enumerate() {
            out.set_column(c, &g.column(j));
        }
        for i in 0..n {
            out[(i, keep.len() + i)] = boxed[i];
        }
        let zr = Zonotope::new(z.center().clone(), out)?.compact();
        Ok(Reduced {
            zonotope: zr,
            hausdorff_bound: boxed.norm(),
        })
    }

    /// A sound upper bound on the Euclidean Hausdorff distance to `other`:
    /// ‖c₁ − c₂‖ + Σⱼ min(‖gⱼ − g′ⱼ‖, ‖gⱼ + g′ⱼ‖), pairing generators in order (missing ones
    /// are zero), since d_H is subadditive under ⊕ and two centred segments are that close.
    pub fn hausdorff_bound(&self, other: &Zonotope) -> Result<f64> {
        if self.dim() != other.dim() {
            return Err(PolytopeError::DimensionMismatch {
                what: "second zonotope".into(),
                expected: self.dim(),
                got: other.dim(),
            });
        }
        let (g1, g2) = (self.generators(), other.generators());
        let n = self.dim();
        let zero = DVector::zeros(n);
        let mut total = (self.center() - other.center()).norm();
        for j in 0..g1.ncols().max(g2.ncols()) {
            let a = if j < g1.ncols() {
                g1.column(j).into_owned()
            } else {
                zero.clone()
            };
            let b = if j < g2.ncols() {
                g2.column(j).into_owned()
            } else {
                zero.clone()
            };
            total += (&a - &b).norm().min((&a + &b).norm());
        }
        Ok(total)
    }
}
