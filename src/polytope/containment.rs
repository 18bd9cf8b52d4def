//! Membership, inclusion, approximate equality and the Hausdorff distance.
//!
//! Inclusion of polytopes is decided on vertices against facets: P ⊆ Q iff every vertex of P
//! satisfies every row of Q (convexity). The Euclidean Hausdorff distance between convex
//! polytopes is attained at a vertex of one of them, because the distance to a convex set is
//! a convex function: d_H(P, Q) = max( max_{v ∈ V(P)} d(v, Q), max_{w ∈ V(Q)} d(w, P) ), each
//! d(v, Q) a small QP.

use super::error::{PolytopeError, Result};
use super::lp::{solve, LpStatus};
use super::polytope::Polytope;
use super::tolerance::SET_TOL;
use nalgebra::{DMatrix, DVector};

impl Polytope {
    /// Is x in P, up to `tol` (absolute) in the H-rows?
    pub fn contains_point_tol(&self, x: &DVector<f64>, tol: f64) -> Result<bool> {
        self.check_dim(x.len(), "point")?;
        let c = self.canonical()?;
        if c.is_empty() {
            return Ok(false);
        }
        Ok(c.h.violation(x) <= tol)
    }

    /// Is x in P, up to [`SET_TOL`] relative to the scale of P and x?
    pub fn contains_point(&self, x: &DVector<f64>) -> Result<bool> {
        let tol = SET_TOL * self.scale_with(x.amax())?;
        self.contains_point_tol(x, tol)
    }

    /// Is `other` ⊆ `self` up to `tol` (absolute)?
    pub fn contains_tol(&self, other: &Polytope, tol: f64) -> Result<bool> {
        self.check_dim(other.dim(), "second operand")?;
        let vo = other.vertices()?;
        if vo.ncols() == 0 {
            return Ok(true);
        }
        let c = self.canonical()?;
        if c.is_empty() {
            return Ok(false);
        }
        Ok(vo
            .column_iter()
            .all(|v| c.h.violation(&v.into_owned()) <= tol))
    }

    /// Is `other` ⊆ `self` up to [`SET_TOL`] relative to the scale of both?
    pub fn contains(&self, other: &Polytope) -> Result<bool> {
        let tol = SET_TOL * self.scale_with(other.scale_or_zero()?)?;
        self.contains_tol(other, tol)
    }

    /// Mutual inclusion up to `tol` (absolute): the sets differ by less than about `tol`.
    pub fn approx_eq_tol(&self, other: &Polytope, tol: f64) -> Result<bool> {
        Ok(self.contains_tol(other, tol)? && other.contains_tol(self, tol)?)
    }

    /// Mutual inclusion up to [`SET_TOL`] relative to the scale of both.
    pub fn approx_eq(&self, other: &Polytope) -> Result<bool> {
        let tol = SET_TOL * self.scale_with(other.scale_or_zero()?)?;
        self.approx_eq_tol(other, tol)
    }

    /// Euclidean distance from x to P (0 inside); `Err(Empty)` for ∅.
    pub fn distance_to_point(&self, x: &DVector<f64>) -> Result<f64> {
        self.check_dim(x.len(), "point")?;
        let c = self.canonical()?;
        if c.is_empty() {
            return Err(PolytopeError::Empty);
        }
        let scale = self.scale_with(x.amax())?;
        if c.h.violation(x) <= SET_TOL * scale * 1e-3 {
            return Ok(0.0);
        }
        let n = self.dim();
        let p = DMatrix::identity(n, n) * 2.0;
        let q: Vec<f64> = x.iter().map(|v| -2.0 * v).collect();
        match solve(
            Some(&p),
            &q,
            &c.h.a,
            c.h.b.as_slice(),
            &c.h.ae,
            c.h.be.as_slice(),
        )? {
            // from the minimiser, not from the optimal value: √(value + ‖x‖²) cancels badly
            LpStatus::Optimal { x: y, .. } => Ok((DVector::from_vec(y) - x).norm()),
            other => Err(PolytopeError::Solver(format!("distance QP: {other:?}"))),
        }
    }

    /// Euclidean Hausdorff distance between two non-empty polytopes.
    pub fn hausdorff(&self, other: &Polytope) -> Result<f64> {
        self.check_dim(other.dim(), "second operand")?;
        let mut d: f64 = 0.0;
        for (from, to) in [(self, other), (other, self)] {
            for v in from.vertices()?.column_iter() {
                d = d.max(to.distance_to_point(&v.into_owned())?);
            }
        }
        if self.vertices()?.ncols() == 0 || other.vertices()?.ncols() == 0 {
            return Err(PolytopeError::Empty);
        }
        Ok(d)
    }

    fn scale_or_zero(&self) -> Result<f64> {
        if self.is_empty()? {
            Ok(0.0)
        } else {
            self.scale()
        }
    }

    fn scale_with(&self, other: f64) -> Result<f64> {
        Ok(self.scale_or_zero()?.max(other).max(1e-12))
    }
}
