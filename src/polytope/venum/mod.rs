//! Vertex enumeration and redundancy removal of `{x : A x ≤ b, E x = f}` by polar duality.
//!
//! 1. Equalities: x = x₀ + N y with N an orthonormal basis of ker E (SVD); inconsistent
//!    equalities give the empty set.
//! 2. One LP, the Chebyshev ball of the reduced rows with a free radius t, classifies the set:
//!    t* < −tol → empty; |t*| ≤ tol → lower-dimensional: the rows that no point satisfies
//!    strictly (a second LP) become equalities and we start again; the LP unbounded → the set
//!    is unbounded; otherwise y* = c is an interior point. The LP is first solved by the
//!    active-set method of [`centre`], in f64 on q + 1 variables; only when its radius, checked
//!    on the rows, is not clearly positive (empty, thin or unclear sets) does Clarabel's
//!    interior-point method decide. The polar hull then starts from the analytic centre
//!    (Newton steps from the Chebyshev point), where the polar points have mean 0.
//! 3. With sᵢ = bᵢ − aᵢ·c > 0 the polar points wᵢ = aᵢ / sᵢ have the convex hull whose facets
//!    `ν · w ≤ β` are the vertices `c + ν / β` of the polytope and whose extreme points are its
//!    irredundant rows. The polytope is bounded iff 0 lies strictly inside that hull.
//! 4. Each vertex is refined by least squares on the rows active at it (QR is backward stable),
//!    which restores full accuracy at vertices of nearly parallel facets.
//!
//! A primal violation relates to a dual distance by `sᵢ/β · (ν·wᵢ − β)`, i.e. roughly R² times
//! it, R the distance from c to the farthest vertex; the rows are rescaled to max |bᵢ| = 1
//! first, so R is of order 1 unless the set is very thin.

mod centre;
mod dd;
mod dual;
mod implicit;
mod incidence;
mod pivot;
mod rescale;
mod residuals;
mod rounded;
mod wide;

use super::affine::{orthonormal_complement, AffineFrame};
use super::canonical::Canonical;
use super::error::{PolytopeError, Result};
use super::hrep::HRep;
use super::lp::{solve, LpStatus};
use super::tolerance::{FLAT_TOL, LP_TOL, MIN_SCALE};
use dual::*;
use implicit::*;
use incidence::Incidence;
use nalgebra::{DMatrix, DVector};
use rescale::*;

/// Canonical form of an H-set, or `Err(Unbounded)`.
pub fn canonical_from_h(h: &HRep) -> Result<Canonical> {
    canonical_inner(h, true, Some(h))
}

/// `exact`: the rows exactly as the user gave them, when they describe the same set as `h` row
/// for row (the fallback of [`pivot`] then works on them rather than on their rounded
/// normalisation).
pub(super) fn canonical_inner(
    h: &HRep,
    may_rescale: bool,
    exact: Option<&HRep>,
) -> Result<Canonical> {
    let mut h = normalise(h)?;
    let mut exact = exact.filter(|e| e.n_eq() == 0 && e.n_ineq() == h.n_ineq() && h.n_eq() == 0);
    let n = h.dim();
    for _ in 0..=n + 1 {
        let outcome = match step(&h, exact.take()) {
            // badly scaled sets (nearly parallel rows whose vertices lie far beyond the rows'
            // offsets) defeat the dual's tolerances: convert them in box-scaled coordinates
            Err(e @ PolytopeError::Numerical(_)) if may_rescale => {
                return rescaled(&h)?.ok_or(e);
            }
            other => other?,
        };
        match outcome {
            Step::Done(c) => return Ok(*c),
            Step::Empty => return Ok(Canonical::empty(n)),
            Step::MoveToEqualities(rows) => h = move_rows(&h, &rows),
            Step::Thin(rows) => {
                if may_rescale {
                    if let Some(c) = rescaled(&h)? {
                        return Ok(c);
                    }
                }
                h = move_rows(&h, &rows);
            }
        }
    }
    Err(PolytopeError::Numerical(
        "implicit-equality detection did not settle".into(),
    ))
}

pub(super) enum Step {
    Done(Box<Canonical>),
    Empty,
    MoveToEqualities(Vec<usize>),
    /// Thin relative to its largest extent; these rows would be its implicit equalities.
    Thin(Vec<usize>),
}

/// Unit rows; zero rows are dropped when satisfied (and make the set empty otherwise).
pub(super) fn normalise(h: &HRep) -> Result<HRep> {
    let n = h.dim();
    let scale =
        h.b.iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()))
            .max(MIN_SCALE);
    let mut rows = Vec::new();
    let mut rhs = Vec::new();
    let mut infeasible = false;
    for i in 0..h.n_ineq() {
        let r = h.a.row(i);
        let nr = r.norm();
        if nr <= 1e-14 * (1.0 + h.b[i].abs()) {
            if h.b[i] < -LP_TOL * scale {
                infeasible = true;
            }
            continue;
        }
        rows.push(r / nr);
        rhs.push(h.b[i] / nr);
    }
    if infeasible {
        let e = Canonical::empty(n).h;
        return Ok(e);
    }
    let a = if rows.is_empty() {
        DMatrix::zeros(0, n)
    } else {
        DMatrix::from_rows(&rows)
    };
    HRep::with_equalities(a, DVector::from_vec(rhs), h.ae.clone(), h.be.clone())
}

pub(super) fn move_rows(h: &HRep, rows: &[usize]) -> HRep {
    let n = h.dim();
    let keep: Vec<usize> = (0..h.n_ineq()).filter(|i| !rows.contains(i)).collect();
    let a = DMatrix::from_fn(keep.len(), n, |i, j| h.a[(keep[i], j)]);
    let b = DVector::from_fn(keep.len(), |i, _| h.b[keep[i]]);
    let mut ae = DMatrix::zeros(h.n_eq() + rows.len(), n);
    let mut be = DVector::zeros(h.n_eq() + rows.len());
    for i in 0..h.n_eq() {
        ae.set_row(i, &h.ae.row(i));
        be[i] = h.be[i];
    }
    for (k, &r) in rows.iter().enumerate() {
        ae.set_row(h.n_eq() + k, &h.a.row(r));
        be[h.n_eq() + k] = h.b[r];
    }
    HRep { a, b, ae, be }
}

/// Particular solution and orthonormal null-space basis of `E x = f` (None if inconsistent).
pub(super) fn solve_equalities(
    ae: &DMatrix<f64>,
    be: &DVector<f64>,
    scale: f64,
) -> Option<AffineFrame> {
    let n = ae.ncols();
    if ae.nrows() == 0 {
        return Some(AffineFrame {
            origin: DVector::zeros(n),
            basis: DMatrix::identity(n, n),
            complement: DMatrix::zeros(n, 0),
            simplex: vec![],
        });
    }
    let svd = ae.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let vt = svd.v_t.as_ref().expect("requested");
    let u = svd.u.as_ref().expect("requested");
    let mut row_space = Vec::new();
    let mut x0 = DVector::zeros(n);
    for (i, &s) in svd.singular_values.iter().enumerate() {
        if s > 1e-12 * smax.max(1.0) {
            let v = vt.row(i).transpose();
            x0 += &v * (u.column(i).dot(be) / s);
            row_space.push(v);
        }
    }
    if (ae * &x0 - be).amax() > LP_TOL * scale.max(x0.amax()) {
        return None;
    }
    let mut rs = DMatrix::zeros(n, row_space.len());
    for (j, v) in row_space.iter().enumerate() {
        rs.set_column(j, v);
    }
    let basis = orthonormal_complement(&rs);
    Some(AffineFrame {
        origin: x0,
        basis,
        complement: rs,
        simplex: vec![],
    })
}

pub(super) fn step(h: &HRep, exact: Option<&HRep>) -> Result<Step> {
    let n = h.dim();
    let scale0 =
        h.b.iter()
            .chain(h.be.iter())
            .fold(0.0_f64, |m, x| m.max(x.abs()))
            .max(MIN_SCALE);
    let Some(frame) = solve_equalities(&h.ae, &h.be, scale0) else {
        return Ok(Step::Empty);
    };
    let q = frame.rank();
    // reduced rows: (A N) y ≤ b − A x₀, renormalised, and rescaled so that max |bᵢ| = 1: the
    // LP tolerances are then relative to the size of the set as seen from x₀
    let ar = &h.a * &frame.basis;
    let br = &h.b - &h.a * &frame.origin;
    let raw_scale = br.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let scale = if raw_scale > 0.0 { raw_scale } else { 1.0 };
    let mut rows: Vec<(usize, DVector<f64>, f64)> = Vec::new(); // (original index, unit row, rhs / scale)
    for i in 0..ar.nrows() {
        let r = ar.row(i).transpose();
        let nr = r.norm();
        if nr <= 1e-12 {
            if br[i] < -LP_TOL * scale {
                return Ok(Step::Empty);
            }
            continue;
        }
        rows.push((i, r / nr, br[i] / nr / scale));
    }
    if q == 0 {
        return Ok(Step::Done(Box::new(point(n, frame))));
    }
    if rows.is_empty() {
        return Err(PolytopeError::Unbounded);
    }
    if raw_scale == 0.0 {
        // the cone {A y ≤ 0}: the point x₀ if it is pointed and has no recession direction
        return if cone_is_origin(&rows, q)? {
            Ok(Step::MoveToEqualities(rows.iter().map(|r| r.0).collect()))
        } else {
            Err(PolytopeError::Unbounded)
        };
    }
    // visibly rounded rows go to the walk, which needs only a point well inside the set: the
    // active-set method of `centre` gives one, and its radius, computed from the rows, shows
    // the set neither empty nor thin; anything less clear is left to the LP. The radius it
    // reports is a lower bound of the Chebyshev radius, so a set it calls full is full
    let walked = h.n_eq() == 0 && exact.is_some_and(|e| e.dim() == q && rounded::looks_rounded(e));
    // the polar hull instead wants a central point: the analytic centre, reached from the
    // Chebyshev point by Newton steps (`centre`); if they fail, the LP answers
    let fast = centre::interior_point(&rows, q)
        .filter(|&(_, r)| r > CENTRE_RADIUS)
        .and_then(|(y, r)| {
            if walked {
                Some((y, r))
            } else {
                centre::analytic_centre(&rows, q, &y).map(|y| (y, r))
            }
        });
    let (y, t) = match fast {
        Some(found) => found,
        None => match chebyshev_lp(&rows, q)? {
            LpStatus::Optimal { x, .. } => (DVector::from_column_slice(&x[..q]), x[q]),
            LpStatus::Unbounded => return Err(PolytopeError::Unbounded),
            LpStatus::Infeasible => return Ok(Step::Empty),
        },
    };
    if t < -LP_TOL {
        return Ok(Step::Empty);
    }
    if t <= FLAT_TOL {
        return implicit_equalities(&rows, q).map(Step::Thin);
    }
    let exact = exact.filter(|_| h.n_eq() == 0);
    dual_hull(h, &frame, &rows, &y, q, scale, exact, walked).map(|c| Step::Done(Box::new(c)))
}

/// The Chebyshev LP, max t s.t. aᵢ·y + t ≤ bᵢ (t free), by Clarabel: built only when the
/// active-set method of `centre` leaves the question open.
fn chebyshev_lp(rows: &[(usize, DVector<f64>, f64)], q: usize) -> Result<LpStatus> {
    let m = rows.len();
    let mut a = DMatrix::zeros(m, q + 1);
    let mut b = vec![0.0; m];
    for (k, (_, r, rhs)) in rows.iter().enumerate() {
        for j in 0..q {
            a[(k, j)] = r[j];
        }
        a[(k, q)] = 1.0;
        b[k] = *rhs;
    }
    let mut c = vec![0.0; q + 1];
    c[q] = -1.0;
    solve(None, &c, &a, &b, &DMatrix::zeros(0, q + 1), &[])
}

/// The radius (relative to the set's scale) above which the active-set interior point is
/// taken without the Chebyshev LP: a hundred times [`FLAT_TOL`], so the set is certainly
/// neither empty nor thin.
const CENTRE_RADIUS: f64 = 100.0 * FLAT_TOL;

pub(super) fn point(n: usize, frame: AffineFrame) -> Canonical {
    let x0 = frame.origin.clone();
    let pframe = AffineFrame {
        origin: x0.clone(),
        basis: DMatrix::zeros(n, 0),
        complement: DMatrix::identity(n, n),
        simplex: vec![0],
    };
    let (ae, be) = Canonical::equalities_of(&pframe);
    Canonical {
        h: HRep {
            a: DMatrix::zeros(0, n),
            b: DVector::zeros(0),
            ae,
            be,
        },
        vertices: DMatrix::from_column_slice(n, 1, x0.as_slice()),
        frame: Some(pframe),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(rows: &[&[f64]], b: &[f64]) -> HRep {
        let n = rows[0].len();
        HRep::new(
            DMatrix::from_fn(rows.len(), n, |i, j| rows[i][j]),
            DVector::from_column_slice(b),
        )
        .unwrap()
    }

    #[test]
    fn triangle_with_a_redundant_and_a_duplicate_row() {
        let t = h(
            &[&[-1., 0.], &[0., -1.], &[1., 1.], &[2., 2.], &[1., 0.]],
            &[0., 0., 1., 2., 5.],
        );
        let c = canonical_from_h(&t).unwrap();
        assert_eq!((c.h.n_ineq(), c.vertices.ncols()), (3, 3));
    }

    #[test]
    fn cones_points_and_infeasible_systems() {
        // {x ≥ 0, y ≥ 0, x + y ≤ 0} is the single point 0 (b = 0 after rescaling: the cone path)
        let p = canonical_from_h(&h(&[&[-1., 0.], &[0., -1.], &[1., 1.]], &[0., 0., 0.])).unwrap();
        assert_eq!((p.affine_dim(), p.vertices.ncols()), (0, 1));
        assert!(p.vertices.amax() < 1e-12);
        // the quadrant is an unbounded cone
        let q = canonical_from_h(&h(&[&[-1., 0.], &[0., -1.]], &[0., 0.]));
        assert_eq!(q.unwrap_err(), PolytopeError::Unbounded);
        // infeasible
        let e = canonical_from_h(&h(&[&[1.], &[-1.]], &[0., -1.])).unwrap();
        assert!(e.is_empty());
        // a zero row that is violated
        let z = canonical_from_h(&h(&[&[0., 0.], &[1., 0.]], &[-1., 1.])).unwrap();
        assert!(z.is_empty());
    }

    #[test]
    fn equalities_restrict_to_a_flat() {
        let sq = HRep::with_equalities(
            DMatrix::from_row_slice(4, 3, &[1., 0., 0., -1., 0., 0., 0., 1., 0., 0., -1., 0.]),
            DVector::from_vec(vec![1., 1., 1., 1.]),
            DMatrix::from_row_slice(1, 3, &[0., 0., 1.]),
            DVector::from_vec(vec![2.]),
        )
        .unwrap();
        let c = canonical_from_h(&sq).unwrap();
        assert_eq!(
            (c.affine_dim(), c.vertices.ncols(), c.h.n_ineq(), c.h.n_eq()),
            (2, 4, 4, 1)
        );
        assert!(c.vertices.row(2).iter().all(|&z| (z - 2.0).abs() < 1e-12));
        let inconsistent = HRep::with_equalities(
            DMatrix::from_row_slice(1, 2, &[1., 0.]),
            DVector::from_vec(vec![1.]),
            DMatrix::from_row_slice(2, 2, &[0., 1., 0., 1.]),
            DVector::from_vec(vec![0., 1.]),
        )
        .unwrap();
        assert!(canonical_from_h(&inconsistent).unwrap().is_empty());
    }

    #[test]
    fn duplicates_are_found_in_one_sweep() {
        let pts: Vec<DVector<f64>> = [[0., 0.], [1., 0.], [0., 1e-12], [1., 1.], [1. + 1e-12, 0.]]
            .iter()
            .map(|p| DVector::from_column_slice(p))
            .collect();
        assert_eq!(first_of_duplicates(&pts, 1e-9), vec![0, 1, 3]);
    }
}
