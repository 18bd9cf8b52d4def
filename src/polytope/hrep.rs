//! H-representation: inequalities `A x ≤ b` and equalities `E x = f`.
//!
//! Flat (lower-dimensional) sets carry their affine hull as equality rows, as MPT3 does,
//! instead of pairs of opposite inequalities. A *minimal* H-representation, as produced by
//! the conversions, has unit-norm inequality rows orthogonal to the equality rows, no
//! redundant or duplicate rows, and orthonormal equality rows.

use super::error::{PolytopeError, Result};
use nalgebra::{DMatrix, DVector};

/// `{x : A x ≤ b, E x = f}`.
#[derive(Debug, Clone, PartialEq)]
pub struct HRep {
    /// Inequality matrix (m × n).
    pub a: DMatrix<f64>,
    /// Inequality right-hand side (m).
    pub b: DVector<f64>,
    /// Equality matrix (p × n).
    pub ae: DMatrix<f64>,
    /// Equality right-hand side (p).
    pub be: DVector<f64>,
}

impl HRep {
    /// `A x ≤ b`, checked for shape and finiteness.
    pub fn new(a: DMatrix<f64>, b: DVector<f64>) -> Result<Self> {
        let n = a.ncols();
        Self::with_equalities(a, b, DMatrix::zeros(0, n), DVector::zeros(0))
    }

    /// `A x ≤ b, E x = f`, checked for shape and finiteness.
    pub fn with_equalities(
        a: DMatrix<f64>,
        b: DVector<f64>,
        ae: DMatrix<f64>,
        be: DVector<f64>,
    ) -> Result<Self> {
        if a.nrows() != b.len() {
            return Err(PolytopeError::DimensionMismatch {
                what: "length of b (rows of A)".into(),
                expected: a.nrows(),
                got: b.len(),
            });
        }
        if ae.nrows() != be.len() {
            return Err(PolytopeError::DimensionMismatch {
                what: "length of f (rows of E)".into(),
                expected: ae.nrows(),
                got: be.len(),
            });
        }
        if ae.ncols() != a.ncols() {
            return Err(PolytopeError::DimensionMismatch {
                what: "columns of E".into(),
                expected: a.ncols(),
                got: ae.ncols(),
            });
        }
        let finite = |m: &[f64]| m.iter().all(|x| x.is_finite());
        if !finite(a.as_slice()) || !finite(b.as_slice()) {
            return Err(PolytopeError::NonFinite("inequality rows".into()));
        }
        if !finite(ae.as_slice()) || !finite(be.as_slice()) {
            return Err(PolytopeError::NonFinite("equality rows".into()));
        }
        Ok(Self { a, b, ae, be })
    }

    /// The box `lo ≤ x ≤ hi` (2n rows: +eᵢ first, then −eᵢ).
    pub fn boxed(lo: &[f64], hi: &[f64]) -> Result<Self> {
        if lo.len() != hi.len() {
            return Err(PolytopeError::DimensionMismatch {
                what: "upper corner of box".into(),
                expected: lo.len(),
                got: hi.len(),
            });
        }
        let n = lo.len();
        let mut a = DMatrix::zeros(2 * n, n);
        let mut b = DVector::zeros(2 * n);
        for i in 0..n {
            a[(i, i)] = 1.0;
            b[i] = hi[i];
            a[(n + i, i)] = -1.0;
            b[n + i] = -lo[i];
        }
        Self::new(a, b)
    }

    /// Ambient dimension n.
    pub fn dim(&self) -> usize {
        self.a.ncols()
    }

    /// Number of inequality rows.
    pub fn n_ineq(&self) -> usize {
        self.a.nrows()
    }

    /// Number of equality rows.
    pub fn n_eq(&self) -> usize {
        self.ae.nrows()
    }

    /// Largest violation of any row at `x` (≤ 0 inside; equalities count in absolute value).
    pub fn violation(&self, x: &DVector<f64>) -> f64 {
        let ineq = (&self.a * x - &self.b)
            .iter()
            .fold(f64::NEG_INFINITY, |m, &v| m.max(v));
        let eq = (&self.ae * x - &self.be)
            .iter()
            .fold(f64::NEG_INFINITY, |m, &v| m.max(v.abs()));
        ineq.max(eq)
    }

    /// Stack the rows of two H-representations (the intersection).
    pub fn stack(&self, other: &HRep) -> Result<HRep> {
        if self.dim() != other.dim() {
            return Err(PolytopeError::DimensionMismatch {
                what: "second operand".into(),
                expected: self.dim(),
                got: other.dim(),
            });
        }
        let n = self.dim();
        let a = vstack(&self.a, &other.a, n);
        let b = DVector::from_iterator(
            self.b.len() + other.b.len(),
            self.b.iter().chain(other.b.iter()).copied(),
        );
        let ae = vstack(&self.ae, &other.ae, n);
        let be = DVector::from_iterator(
            self.be.len() + other.be.len(),
            self.be.iter().chain(other.be.iter()).copied(),
        );
        HRep::with_equalities(a, b, ae, be)
    }
}

/// Vertical concatenation of two matrices with `n` columns.
pub fn vstack(top: &DMatrix<f64>, bottom: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(top.nrows() + bottom.nrows(), n);
    if top.nrows() > 0 {
        m.rows_mut(0, top.nrows()).copy_from(top);
    }
    if bottom.nrows() > 0 {
        m.rows_mut(top.nrows(), bottom.nrows()).copy_from(bottom);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_and_finiteness_are_checked() {
        let a = DMatrix::from_row_slice(2, 2, &[1., 0., 0., 1.]);
        assert!(HRep::new(a.clone(), DVector::from_vec(vec![1.])).is_err());
        assert!(matches!(
            HRep::new(a.clone(), DVector::from_vec(vec![1., f64::NAN])),
            Err(PolytopeError::NonFinite(_))
        ));
        let h = HRep::boxed(&[-1., -2.], &[1., 2.]).unwrap();
        assert_eq!(h.n_ineq(), 4);
        assert!(h.violation(&DVector::from_vec(vec![0.5, -1.5])) < 0.0);
        assert!(h.violation(&DVector::from_vec(vec![0.5, -2.5])) > 0.0);
    }
}
