//! Minkowski sum P ⊕ Q = {p + q}, and the convex hull of a union.
//!
//! Every vertex of P ⊕ Q is a sum of a vertex of P and a vertex of Q, so the hull of the
//! |V(P)|·|V(Q)| pairwise sums is exact; flat operands (a segment in R⁴) need nothing special.
//! Its support function is h_P + h_Q, which the property tests check.

use super::error::Result;
use super::polytope::Polytope;
use nalgebra::DMatrix;

impl Polytope {
    /// P ⊕ Q.
    pub fn minkowski_sum(&self, other: &Polytope) -> Result<Polytope> {
        self.check_dim(other.dim(), "second operand")?;
        let (vp, vq) = (self.vertices()?, other.vertices()?);
        if vp.ncols() == 0 || vq.ncols() == 0 {
            return Ok(Polytope::empty(self.dim()));
        }
        let n = self.dim();
        let mut sums = DMatrix::zeros(n, vp.ncols() * vq.ncols());
        let mut k = 0;
        for p in vp.column_iter() {
            for q in vq.column_iter() {
                sums.set_column(k, &(p + q));
                k += 1;
            }
        }
        Polytope::from_points(sums)
    }

    /// conv(P ∪ Q).
    pub fn hull_union(&self, other: &Polytope) -> Result<Polytope> {
        self.check_dim(other.dim(), "second operand")?;
        let (vp, vq) = (self.support_points()?, other.support_points()?);
        let n = self.dim();
        let mut all = DMatrix::zeros(n, vp.ncols() + vq.ncols());
        for (k, c) in vp.column_iter().chain(vq.column_iter()).enumerate() {
            all.set_column(k, &c);
        }
        Polytope::from_points(all)
    }
}
