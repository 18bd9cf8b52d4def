//! The canonical form of a polytope: minimal H and V together, and its affine hull.
//!
//! Both conversions ([`super::hull`] from points, [`super::venum`] from half-spaces) end here,
//! so every polytope that has been converted once holds the same kind of answer: unit
//! inequality rows that are all facets, orthonormal equality rows for the affine hull, and
//! exactly the extreme points.

use super::affine::AffineFrame;
use super::hrep::HRep;
use nalgebra::{DMatrix, DVector};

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
