//! Affine hull of a point set: its dimension, an orthonormal frame and a start simplex.
//!
//! A greedy farthest-point sweep with modified Gram–Schmidt picks affinely independent
//! points one at a time; it stops when every point lies within `tol` of the affine span of
//! those chosen. The chosen points are both the initial simplex of quickhull and the witness
//! of the dimension: a segment in R⁴ gets a 1-D frame, and its H-form gets three equality rows
//! from the orthonormal complement.

use nalgebra::{DMatrix, DVector};

/// An affine subspace `{origin + basis · y}` with an orthonormal `basis` (n × r) and its
/// orthonormal `complement` (n × (n − r)).
#[derive(Debug, Clone, PartialEq)]
pub struct AffineFrame {
    /// A point of the subspace (one of the input points).
    pub origin: DVector<f64>,
    /// Orthonormal basis of the direction space, as columns.
    pub basis: DMatrix<f64>,
    /// Orthonormal basis of the orthogonal complement, as columns.
    pub complement: DMatrix<f64>,
    /// Indices of r + 1 affinely independent input points (a start simplex).
    pub simplex: Vec<usize>,
}

impl AffineFrame {
    /// Dimension of the affine hull.
    pub fn rank(&self) -> usize {
        self.basis.ncols()
    }

    /// Coordinates y = basisᵀ (x − origin) of the columns of `points` (returned row-major, k × r).
    pub fn reduce(&self, points: &DMatrix<f64>) -> Vec<f64> {
        let r = self.rank();
        let mut out = Vec::with_capacity(points.ncols() * r);
        let mut diff = DVector::zeros(points.nrows());
        for col in points.column_iter() {
            diff.copy_from(&col);
            diff -= &self.origin;
            for j in 0..r {
                out.push(self.basis.column(j).dot(&diff));
            }
        }
        out
    }
}

/// Affine frame of the columns of `points` (n × k, k ≥ 1); points within `tol` of the span
/// count as on it.
pub fn affine_frame(points: &DMatrix<f64>, tol: f64) -> AffineFrame {
    let (n, k) = points.shape();
    assert!(k > 0, "affine_frame needs at least one point");
    // Start at the lexicographically smallest point: deterministic and extreme.
    let mut first = 0;
    for j in 1..k {
        if lex_less(points.column(j).as_slice(), points.column(first).as_slice()) {
            first = j;
        }
    }
    let origin = points.column(first).into_owned();
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut simplex = vec![first];
    // residual[j] = component of (p_j − origin) orthogonal to the current basis
    let mut residual = points.clone();
    for mut col in residual.column_iter_mut() {
        col -= &origin;
    }
    while basis.len() < n {
        let mut best = (0.0, usize::MAX);
        for (j, col) in residual.column_iter().enumerate() {
            let d = col.norm();
            if d > best.0 {
                best = (d, j);
            }
        }
        if best.0 <= tol || best.1 == usize::MAX {
            break;
        }
        let mut q = residual.column(best.1).into_owned();
        // re-orthogonalise once more (twice is enough) for a basis orthonormal to ~1 ulp
        for b in &basis {
            let c = b.dot(&q);
            q.axpy(-c, b, 1.0);
        }
        q /= q.norm();
        for mut col in residual.column_iter_mut() {
            let c = q.dot(&col);
            col.axpy(-c, &q, 1.0);
        }
        basis.push(q);
        simplex.push(best.1);
    }
    let basis_m = columns(n, &basis);
    let complement = orthonormal_complement(&basis_m);
    AffineFrame {
        origin,
        basis: basis_m,
        complement,
        simplex,
    }
}

/// Orthonormal basis (columns) of the orthogonal complement of the span of the orthonormal
/// columns of `basis`, built by Gram–Schmidt on the unit vectors in a fixed order.
pub fn orthonormal_complement(basis: &DMatrix<f64>) -> DMatrix<f64> {
    let n = basis.nrows();
    let mut all: Vec<DVector<f64>> = basis.column_iter().map(|c| c.into_owned()).collect();
    let mut out = Vec::new();
    // Pick, at each round, the unit vector with the largest residual: well conditioned.
    while all.len() < n {
        let mut best: Option<(f64, DVector<f64>)> = None;
        for i in 0..n {
            let mut e = DVector::zeros(n);
            e[i] = 1.0;
            for _ in 0..2 {
                for b in &all {
                    let c = b.dot(&e);
                    e.axpy(-c, b, 1.0);
                }
            }
            let nr = e.norm();
            if best.as_ref().is_none_or(|(bn, _)| nr > *bn + 1e-12) {
                best = Some((nr, e));
            }
        }
        let (nr, e) = best.expect("n ≥ 1");
        let e = e / nr;
        all.push(e.clone());
        out.push(e);
    }
    columns(n, &out)
}

fn columns(n: usize, cols: &[DVector<f64>]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, cols.len());
    for (j, c) in cols.iter().enumerate() {
        m.set_column(j, c);
    }
    m
}

/// Lexicographic order on coordinates (NaN-free input).
pub fn lex_less(a: &[f64], b: &[f64]) -> bool {
    for (x, y) in a.iter().zip(b) {
        if x < y {
            return true;
        }
        if x > y {
            return false;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_in_r4_is_one_dimensional() {
        let p =
            DMatrix::from_column_slice(4, 3, &[0., 0., 0., 0., 1., 1., 0., 0., 0.5, 0.5, 0., 0.]);
        let f = affine_frame(&p, 1e-12);
        assert_eq!(f.rank(), 1);
        assert_eq!(f.complement.ncols(), 3);
        let g = f.basis.transpose() * &f.complement;
        assert!(g.norm() < 1e-14);
        assert_eq!(f.simplex.len(), 2);
    }

    #[test]
    fn simplex_is_full_rank() {
        let p = DMatrix::from_column_slice(
            3,
            5,
            &[
                0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1., 0.2, 0.2, 0.2,
            ],
        );
        let f = affine_frame(&p, 1e-12);
        assert_eq!(f.rank(), 3);
        assert_eq!(f.complement.ncols(), 0);
        let i = f.basis.transpose() * &f.basis;
        assert!((i - DMatrix::identity(3, 3)).norm() < 1e-14);
    }
}
