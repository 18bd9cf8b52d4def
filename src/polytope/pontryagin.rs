//! Pontryagin difference P ⊖ Q = {x : x + Q ⊆ P} (the tightening of the paper's constraints).
//!
//! Exact from any H-form of P (the given half-spaces when P was built from them: redundant
//! rows do no harm, so P is not converted first): {x : A x ≤ b − h_Q(Aᵀ), E x = f − E q} — one support value
//! of Q per facet of P — followed by the redundancy removal of the canonical conversion. If
//! P is flat, x + Q ⊆ P needs E q to be constant over Q (Q parallel to P's affine hull);
//! otherwise the difference is empty. P ⊖ P = {0}: the rows become 0-offset, the conversion
//! recognises them as implicit equalities and returns the point, not the empty set.

use super::error::{PolytopeError, Result};
use super::hrep::HRep;
use super::polytope::Polytope;
use super::tolerance::LP_TOL;

/// Offsets bᵢ − h_Q(aᵢ) within this many ulps of |bᵢ| + |h_Q(aᵢ)| are rounding noise and set
/// to 0: the facets of P and the support of Q = P are computed along different paths.
const SNAP_ULPS: f64 = 64.0;

impl Polytope {
    /// P ⊖ Q. `Err(Empty)` when Q is empty (the difference would be all of R^n).
    pub fn pontryagin_diff(&self, q: &Polytope) -> Result<Polytope> {
        self.check_dim(q.dim(), "subtrahend")?;
        if q.is_empty()? {
            return Err(PolytopeError::Empty);
        }
        // any H-form of P will do: the formula is exact for redundant rows too, and the
        // redundancy is removed when the result is converted
        let h = self.any_hrep()?;
        let mut b = h.b.clone();
        if h.n_ineq() > 0 {
            let hq = q.support_rows(&h.a)?;
            for (bi, &hi) in b.iter_mut().zip(hq.iter()) {
                // a difference within rounding of its operands is 0 (so that P ⊖ P = {0})
                let d = *bi - hi;
                *bi = if d.abs() <= SNAP_ULPS * f64::EPSILON * (bi.abs() + hi.abs()) {
                    0.0
                } else {
                    d
                };
            }
        }
        let mut be = h.be.clone();
        if h.n_eq() > 0 {
            let hi = q.support_rows(&h.ae)?;
            let lo = -q.support_rows(&(-&h.ae))?;
            let spread = (&hi - &lo).amax();
            if spread > LP_TOL * self.scale()?.max(q.scale()?) {
                return Ok(Polytope::empty(self.dim()));
            }
            be -= (hi + lo) * 0.5;
        }
        Ok(Polytope::from_hrep(HRep::with_equalities(
            h.a.clone(),
            b,
            h.ae.clone(),
            be,
        )?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_minus_box_and_self_difference() {
        let p = Polytope::boxed(&[-1., -1.], &[1., 1.]).unwrap();
        let q = Polytope::boxed(&[-0.5, 0.], &[0.5, 0.25]).unwrap();
        let d = p.pontryagin_diff(&q).unwrap();
        let (lo, hi) = d.box_hull().unwrap();
        assert!((lo[0] + 0.5).abs() < 1e-9 && (hi[0] - 0.5).abs() < 1e-9);
        assert!((lo[1] + 1.0).abs() < 1e-9 && (hi[1] - 0.75).abs() < 1e-9);
        let z = p.pontryagin_diff(&p).unwrap();
        assert_eq!(z.affine_dim().unwrap(), Some(0));
    }
}
