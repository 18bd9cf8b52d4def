//! Chebyshev centre: the centre and radius of the largest ball inside the polytope,
//! max r s.t. aᵢᵀx + ‖aᵢ‖ r ≤ bᵢ (one LP through Clarabel, on the minimal H-form).
//!
//! For a lower-dimensional polytope the largest n-ball has radius 0; the LP, run with the
//! equality rows, then gives the centre of the largest ball *within the affine hull*, which
//! [`Polytope::chebyshev`] returns as the centre together with that relative radius.

use super::error::{PolytopeError, Result};
use super::lp::{solve, LpStatus};
use super::polytope::Polytope;
use nalgebra::{DMatrix, DVector};

/// Largest inscribed ball.
#[derive(Debug, Clone, PartialEq)]
pub struct ChebyshevBall {
    /// Centre.
    pub center: DVector<f64>,
    /// Radius in R^n (0 for a lower-dimensional polytope).
    pub radius: f64,
    /// Radius within the affine hull (equal to `radius` when full-dimensional).
    pub relative_radius: f64,
}

impl Polytope {
    /// Chebyshev ball; `Err(Empty)` for ∅.
    pub fn chebyshev(&self) -> Result<ChebyshevBall> {
        let c = self.canonical()?;
        if c.is_empty() {
            return Err(PolytopeError::Empty);
        }
        let n = self.dim();
        let h = &c.h;
        if h.n_ineq() == 0 {
            // a point
            return Ok(ChebyshevBall {
                center: c.vertices.column(0).into_owned(),
                radius: 0.0,
                relative_radius: 0.0,
            });
        }
        let mut a = DMatrix::zeros(h.n_ineq(), n + 1);
        for i in 0..h.n_ineq() {
            for j in 0..n {
                a[(i, j)] = h.a[(i, j)];
            }
            a[(i, n)] = h.a.row(i).norm();
        }
        let mut ae = DMatrix::zeros(h.n_eq(), n + 1);
        for i in 0..h.n_eq() {
            for j in 0..n {
                ae[(i, j)] = h.ae[(i, j)];
            }
        }
        let mut cost = vec![0.0; n + 1];
        cost[n] = -1.0;
        match solve(None, &cost, &a, h.b.as_slice(), &ae, h.be.as_slice())? {
            LpStatus::Optimal { x, .. } => {
                let rel = x[n].max(0.0);
                let full = c.affine_dim() == n;
                Ok(ChebyshevBall {
                    center: DVector::from_column_slice(&x[..n]),
                    radius: if full { rel } else { 0.0 },
                    relative_radius: rel,
                })
            }
            other => Err(PolytopeError::Solver(format!("Chebyshev LP: {other:?}"))),
        }
    }
}
