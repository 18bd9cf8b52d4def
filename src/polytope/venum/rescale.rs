//! Conversion of badly scaled H-sets in box-normalised coordinates.

use super::*;
use crate::polytope::affine::affine_frame;
use crate::polytope::canonical::Canonical;
use crate::polytope::error::{PolytopeError, Result};
use crate::polytope::hrep::HRep;
use crate::polytope::lp::{solve, LpStatus};
use crate::polytope::tolerance::{DIST_TOL, MIN_SCALE};
use nalgebra::{DMatrix, DVector};

/// Box widths below this fraction of the largest one are zero (LP accuracy is about 1e-11).
pub(super) const ZERO_WIDTH: f64 = 1e-10;

/// A set that looks flat may only be thin along some axes (an ellipse of semi-axes 1e4 and
/// 1e-4): rescale every axis to the box hull's width (2n LPs, on this slow path only) and
/// convert in those coordinates. Returns `None` when the set is already round along the axes
/// (then it is genuinely flat, and its implicit equalities are taken instead).
pub(super) fn rescaled(h: &HRep) -> Result<Option<Canonical>> {
    let n = h.dim();
    let mut lo = DVector::zeros(n);
    let mut hi = DVector::zeros(n);
    for j in 0..n {
        for (sign, out) in [(1.0, &mut lo), (-1.0, &mut hi)] {
            let mut c = vec![0.0; n];
            c[j] = sign;
            match solve(None, &c, &h.a, h.b.as_slice(), &h.ae, h.be.as_slice())? {
                LpStatus::Optimal { x, .. } => out[j] = x[j],
                LpStatus::Unbounded => return Err(PolytopeError::Unbounded),
                LpStatus::Infeasible => return Ok(Some(Canonical::empty(n))),
            }
        }
    }
    let widths = &hi - &lo;
    let wmax = widths.amax();
    if wmax <= 0.0 {
        return Ok(None);
    }
    // axes of zero width (below what the LPs resolve) keep their unit: they are fixed
    // coordinates, i.e. equalities
    let d = DVector::from_fn(n, |j, _| {
        if widths[j] > ZERO_WIDTH * wmax {
            widths[j] / 2.0
        } else {
            1.0
        }
    });
    if d.iter().all(|&x| (x - wmax / 2.0).abs() <= 1e-3 * wmax) {
        return Ok(None);
    }
    let m = (&hi + &lo) / 2.0;
    // x = D z + m:  A x ≤ b  ⇔  (A D) z ≤ b − A m
    let scale_cols = |a: &DMatrix<f64>| DMatrix::from_fn(a.nrows(), n, |i, j| a[(i, j)] * d[j]);
    let hz = HRep {
        a: scale_cols(&h.a),
        b: &h.b - &h.a * &m,
        ae: scale_cols(&h.ae),
        be: &h.be - &h.ae * &m,
    };
    let cz = canonical_inner(&hz, false, None)?;
    if cz.is_empty() {
        return Ok(Some(Canonical::empty(n)));
    }
    let mut vertices = cz.vertices.clone();
    for mut col in vertices.column_iter_mut() {
        for j in 0..n {
            col[j] = col[j] * d[j] + m[j];
        }
    }
    let vscale = vertices.amax().max(MIN_SCALE);
    let frame = affine_frame(&vertices, DIST_TOL * vscale);
    let (ae, be) = Canonical::equalities_of(&frame);
    let proj = &frame.basis * frame.basis.transpose();
    let mut rows = Vec::new();
    let mut rhs = Vec::new();
    for i in 0..cz.h.n_ineq() {
        // aᶻ·z ≤ bᶻ with z = D⁻¹(x − m), then projected onto the affine hull's directions
        let ax = DVector::from_fn(n, |j, _| cz.h.a[(i, j)] / d[j]);
        let bx = cz.h.b[i] + ax.dot(&m);
        let ap = &proj * &ax;
        let bp = bx - (&ax - &ap).dot(&frame.origin);
        let nr = ap.norm();
        rows.push((ap / nr).transpose());
        rhs.push(bp / nr);
    }
    let a = if rows.is_empty() {
        DMatrix::zeros(0, n)
    } else {
        DMatrix::from_rows(&rows)
    };
    Ok(Some(Canonical {
        h: HRep {
            a,
            b: DVector::from_vec(rhs),
            ae,
            be,
        },
        vertices,
        frame: Some(frame),
    }))
}
