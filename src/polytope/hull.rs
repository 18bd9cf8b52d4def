//! Facet enumeration: the minimal H-representation (and the extreme points) of the convex
//! hull of a finite point set, in any dimension and for any affine dimension.
//!
//! Steps: the affine frame of the points (so a square in R⁴ is handled as a square in its
//! plane, with two equality rows); quickhull in the frame's coordinates; facet merging and
//! vertex extraction; rows mapped back to R^n. Affine dimension 0 (a point) and 1 (a
//! segment) are solved directly.

use super::affine::{affine_frame, AffineFrame};
use super::canonical::Canonical;
use super::error::{PolytopeError, Result};
use super::facets::{merge, MergedFacets};
use super::hrep::HRep;
use super::quickhull::{quickhull, SimplicialHull};
use super::tolerance::{point_scale, DIST_TOL};
use nalgebra::{DMatrix, DVector};

/// How many times quickhull is retried with a 10× larger tolerance after a numerical failure.
const RETRIES: usize = 3;

/// Quickhull plus merging on full-dimensional reduced points (row-major, dimension r ≥ 2),
/// retrying with larger tolerances if the ridge matching breaks.
pub fn full_hull(
    pts: &[f64],
    r: usize,
    simplex: &[usize],
    tol: f64,
) -> Result<(SimplicialHull, MergedFacets)> {
    let mut t = tol;
    let mut last = None;
    for _ in 0..=RETRIES {
        match quickhull(pts, r, simplex, t) {
            Ok(h) => {
                let m = merge(&h, pts, t);
                return Ok((h, m));
            }
            Err(e @ PolytopeError::Numerical(_)) => {
                last = Some(e);
                t *= 10.0;
            }
            Err(e) => return Err(e),
        }
    }
    Err(last.expect("at least one attempt"))
}

/// Canonical form of the convex hull of the columns of `points` (n × k).
pub fn hull_of_points(points: &DMatrix<f64>) -> Result<Canonical> {
    let (n, k) = points.shape();
    if k == 0 {
        return Ok(Canonical::empty(n));
    }
    if points.iter().any(|x| !x.is_finite()) {
        return Err(PolytopeError::NonFinite("points".into()));
    }
    let scale = point_scale(points.iter());
    let tol = DIST_TOL * scale;
    let frame = affine_frame(points, tol);
    let r = frame.rank();
    let (ae, be) = Canonical::equalities_of(&frame);
    let reduced = frame.reduce(points);
    let (normals, offsets, vert_idx): (Vec<Vec<f64>>, Vec<f64>, Vec<usize>) = match r {
        0 => (vec![], vec![], vec![frame.simplex[0]]),
        1 => {
            let (mut lo, mut hi) = (0, 0);
            for j in 0..k {
                if reduced[j] < reduced[lo] {
                    lo = j;
                }
                if reduced[j] > reduced[hi] {
                    hi = j;
                }
            }
            (
                vec![vec![1.0], vec![-1.0]],
                vec![reduced[hi], -reduced[lo]],
                vec![lo, hi],
            )
        }
        _ => {
            let (_, m) = full_hull(&reduced, r, &frame.simplex, tol)?;
            let v = m.vertices.iter().map(|&i| i as usize).collect();
            (m.normals, m.offsets, v)
        }
    };
    let (a, b) = lift_rows(&frame, &normals, &offsets);
    let mut vertices = DMatrix::zeros(n, vert_idx.len());
    for (c, &i) in vert_idx.iter().enumerate() {
        vertices.set_column(c, &points.column(i));
    }
    Ok(Canonical {
        h: HRep::with_equalities(a, b, ae, be)?,
        vertices,
        frame: Some(frame),
    })
}

/// Map facet rows `n · y ≤ β` in frame coordinates y = Uᵀ(x − o) back to R^n:
/// `(U n) · x ≤ β + (U n) · o`.
pub fn lift_rows(
    frame: &AffineFrame,
    normals: &[Vec<f64>],
    offsets: &[f64],
) -> (DMatrix<f64>, DVector<f64>) {
    let n = frame.origin.len();
    let mut a = DMatrix::zeros(normals.len(), n);
    let mut b = DVector::zeros(normals.len());
    for (i, (nr, &off)) in normals.iter().zip(offsets).enumerate() {
        let row = &frame.basis * DVector::from_column_slice(nr);
        b[i] = off + row.dot(&frame.origin);
        a.set_row(i, &row.transpose());
    }
    (a, b)
}
