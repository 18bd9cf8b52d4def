//! The canonical form of a polytope: minimal H and V together, and its affine hull.
//!
//! Both conversions ([`super::hull`] from points, [`super::venum`] from half-spaces) end here,
//! so every polytope that has been converted once holds the same kind of answer: unit
//! inequality rows that are all facets, orthonormal equality rows for the affine hull, and
//! exactly the extreme points.

use super::affine::{affine_frame, AffineFrame};
use super::hrep::HRep;
use super::tolerance::{point_scale, DIST_TOL};
use nalgebra::{DMatrix, DVector};

/// Boxes up to this dimension get their canonical form in closed form (2¹² = 4096 corners);
/// above it the corners are too many to hold and the general conversion is asked instead.
pub const BOX_MAX_DIM: usize = 12;

/// Minimal H and V of a polytope (possibly empty or lower-dimensional).
#[derive(Debug, Clone)]
pub struct Canonical {
    /// Minimal H-representation.
    pub h: HRep,
    /// Extreme points as columns (n × nv).
    pub vertices: DMatrix<f64>,
    /// Affine hull (None for the empty set).
    pub frame: Option<AffineFrame>,
}

impl Canonical {
    /// The empty set in R^n: no vertices, the single infeasible row 0ᵀx ≤ −1.
    pub fn empty(n: usize) -> Self {
        Self {
            h: HRep {
                a: DMatrix::zeros(1, n),
                b: DVector::from_element(1, -1.0),
                ae: DMatrix::zeros(0, n),
                be: DVector::zeros(0),
            },
            vertices: DMatrix::zeros(n, 0),
            frame: None,
        }
    }

    /// The box `lo ≤ x ≤ hi` in closed form: its 2n rows are its facets and its 2ⁿ corners its
    /// vertices, so no conversion is needed. `None` when the closed form does not apply and the
    /// general conversion must decide: a dimension above [`BOX_MAX_DIM`], a non-finite bound,
    /// or a box that is empty or flat at the data's scale (its frame would lose a direction).
    pub fn of_box(lo: &[f64], hi: &[f64]) -> Option<Self> {
        let n = lo.len();
        if n == 0 || n != hi.len() || n > BOX_MAX_DIM {
            return None;
        }
        if lo.iter().chain(hi).any(|x| !x.is_finite()) || lo.iter().zip(hi).any(|(l, h)| l >= h) {
            return None;
        }
        // corner k takes hi in the coordinates whose bit is set in k
        let vertices = DMatrix::from_fn(
            n,
            1 << n,
            |j, k| if k >> j & 1 == 1 { hi[j] } else { lo[j] },
        );
        let frame = affine_frame(&vertices, DIST_TOL * point_scale(vertices.iter()));
        if frame.rank() < n {
            return None;
        }
        Some(Self {
            // the box's rows are already unit normals, each a facet
            h: HRep::boxed(lo, hi).ok()?,
            vertices,
            frame: Some(frame),
        })
    }

    /// True for the empty set.
    pub fn is_empty(&self) -> bool {
        self.frame.is_none()
    }

    /// Dimension of the affine hull (−1 is not representable: 0 for empty too, check `is_empty`).
    pub fn affine_dim(&self) -> usize {
        self.frame.as_ref().map_or(0, |f| f.rank())
    }

    /// Equality rows `Nᵀ x = Nᵀ o` of an affine frame.
    pub fn equalities_of(frame: &AffineFrame) -> (DMatrix<f64>, DVector<f64>) {
        let ae = frame.complement.transpose();
        let be = &ae * &frame.origin;
        (ae, be)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polytope::venum::canonical_from_h;

    /// Columns sorted lexicographically, for comparing vertex sets.
    fn sorted_columns(v: &DMatrix<f64>) -> Vec<Vec<f64>> {
        let mut cols: Vec<Vec<f64>> = v
            .column_iter()
            .map(|c| c.iter().copied().collect())
            .collect();
        cols.sort_by(|a, b| {
            a.iter()
                .zip(b)
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        cols
    }

    #[test]
    fn closed_form_box_matches_the_general_conversion() {
        let lo = [-0.05, -2.0, 1e3, -1e-3];
        let hi = [0.05, 0.5, 1e3 + 7.0, 2e-3];
        let c = Canonical::of_box(&lo, &hi).expect("a full-dimensional box");
        let g = canonical_from_h(&HRep::boxed(&lo, &hi).unwrap()).unwrap();
        assert_eq!(c.vertices.ncols(), 16);
        assert_eq!(
            (c.h.n_ineq(), c.h.n_eq(), c.affine_dim()),
            (g.h.n_ineq(), g.h.n_eq(), 4)
        );
        let scale = point_scale(g.vertices.iter());
        for (x, y) in sorted_columns(&c.vertices)
            .iter()
            .zip(&sorted_columns(&g.vertices))
        {
            for (a, b) in x.iter().zip(y) {
                assert!((a - b).abs() <= 1e-12 * scale, "corner {x:?} against {y:?}");
            }
        }
        // every row is a facet of the general answer: the same unit normal and offset
        for i in 0..c.h.n_ineq() {
            let found = (0..g.h.n_ineq()).any(|k| {
                (c.h.a.row(i) - g.h.a.row(k)).amax() < 1e-12
                    && (c.h.b[i] - g.h.b[k]).abs() < 1e-9 * scale
            });
            assert!(
                found,
                "row {i} of the closed form is not a facet of the conversion"
            );
        }
    }

    #[test]
    fn closed_form_box_declines_what_it_cannot_decide() {
        // empty, flat (exactly and at the data's scale), non-finite, too many corners
        assert!(Canonical::of_box(&[0.0, 1.0], &[1.0, 0.5]).is_none());
        assert!(Canonical::of_box(&[0.0, 1.0], &[1.0, 1.0]).is_none());
        assert!(Canonical::of_box(&[1e9, 0.0], &[1e9 + 1e-3, 1.0]).is_none());
        assert!(Canonical::of_box(&[f64::NAN, 0.0], &[1.0, 1.0]).is_none());
        let n = BOX_MAX_DIM + 1;
        assert!(Canonical::of_box(&vec![-1.0; n], &vec![1.0; n]).is_none());
        assert!(Canonical::of_box(&[-1.0; BOX_MAX_DIM], &[1.0; BOX_MAX_DIM]).is_some());
    }
}
