//! Implicit equalities and the recession-cone test of boundedness.

use crate::polytope::error::{PolytopeError, Result};
use crate::polytope::lp::{solve, LpStatus};
use crate::polytope::tolerance::LP_TOL;
use nalgebra::{DMatrix, DVector};

/// Rows that hold with equality on the whole set: max Σ σᵢ s.t. aᵢ·y + σᵢ ≤ bᵢ + τ, 0 ≤ σ ≤ 1;
/// the rows whose σᵢ stays below 2τ.
pub(super) fn implicit_equalities(
    rows: &[(usize, DVector<f64>, f64)],
    q: usize,
) -> Result<Vec<usize>> {
    let m = rows.len();
    let tau = LP_TOL;
    let nv = q + m;
    let mut a = DMatrix::zeros(3 * m, nv);
    let mut b = vec![0.0; 3 * m];
    for (k, (_, r, rhs)) in rows.iter().enumerate() {
        for j in 0..q {
            a[(k, j)] = r[j];
        }
        a[(k, q + k)] = 1.0;
        b[k] = rhs + tau;
        a[(m + k, q + k)] = -1.0;
        a[(2 * m + k, q + k)] = 1.0;
        b[2 * m + k] = 1.0;
    }
    let mut c = vec![0.0; nv];
    c[q..].iter_mut().for_each(|x| *x = -1.0);
    match solve(None, &c, &a, &b, &DMatrix::zeros(0, nv), &[])? {
        LpStatus::Optimal { x, .. } => {
            // σᵢ ≥ 2τ proves row i is not an equality (a point with that slack exists); a small
            // σᵢ may be the LP stopping early on a nearly degenerate face, so each such row is
            // confirmed by its own LP: min aᵢ·y over the (relaxed) set must reach bᵢ.
            let mut rows_eq = Vec::new();
            for k in (0..m).filter(|&k| x[q + k] < 2.0 * tau) {
                let (_, r, rhs) = &rows[k];
                let a_rel = DMatrix::from_fn(m, q, |i, j| rows[i].1[j]);
                let b_rel: Vec<f64> = rows.iter().map(|r| r.2 + tau).collect();
                let c: Vec<f64> = r.iter().copied().collect();
                let slack = match solve(None, &c, &a_rel, &b_rel, &DMatrix::zeros(0, q), &[])? {
                    LpStatus::Optimal { value, .. } => rhs - value,
                    LpStatus::Unbounded => f64::INFINITY,
                    LpStatus::Infeasible => 0.0,
                };
                if slack <= 10.0 * tau {
                    rows_eq.push(rows[k].0);
                }
            }
            if rows_eq.is_empty() {
                Err(PolytopeError::Numerical(
                    "thin set without implicit equalities".into(),
                ))
            } else {
                Ok(rows_eq)
            }
        }
        other => Err(PolytopeError::Solver(format!(
            "implicit-equality LP: {other:?}"
        ))),
    }
}

/// The polar test says "0 is not strictly inside the dual hull": either the set is unbounded or
/// the dual is too degenerate for its tolerance. The recession cone decides which.
pub(super) fn unbounded_or_degenerate(
    rows: &[(usize, DVector<f64>, f64)],
    q: usize,
) -> Result<PolytopeError> {
    if cone_is_origin(rows, q)? {
        Ok(PolytopeError::Numerical(
            "degenerate dual hull of a bounded set".into(),
        ))
    } else {
        Ok(PolytopeError::Unbounded)
    }
}

/// Is {y : A y ≤ 0} = {0}? Yes iff A has full column rank and no direction d with A d ≤ 0,
/// |d| ≤ 1 makes any row strictly negative (max Σ −aᵢ·d is then 0).
pub(super) fn cone_is_origin(rows: &[(usize, DVector<f64>, f64)], q: usize) -> Result<bool> {
    let a = DMatrix::from_fn(rows.len(), q, |i, j| rows[i].1[j]);
    let sv = a.clone().svd(false, false).singular_values;
    if sv.len() < q || sv.min() <= 1e-12 {
        return Ok(false);
    }
    let m = rows.len();
    let mut ab = DMatrix::zeros(m + 2 * q, q);
    let mut bb = vec![0.0; m + 2 * q];
    ab.view_mut((0, 0), (m, q)).copy_from(&a);
    for j in 0..q {
        ab[(m + j, j)] = 1.0;
        ab[(m + q + j, j)] = -1.0;
        bb[m + j] = 1.0;
        bb[m + q + j] = 1.0;
    }
    let c: Vec<f64> = (0..q).map(|j| (0..m).map(|i| a[(i, j)]).sum()).collect();
    match solve(None, &c, &ab, &bb, &DMatrix::zeros(0, q), &[])? {
        LpStatus::Optimal { value, .. } => Ok(-value <= LP_TOL),
        other => Err(PolytopeError::Solver(format!(
            "recession-cone LP: {other:?}"
        ))),
    }
}
