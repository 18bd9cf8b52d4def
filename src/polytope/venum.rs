//! Vertex enumeration and redundancy removal of `{x : A x ≤ b, E x = f}` by polar duality.
//!
//! 1. Equalities: x = x₀ + N y with N an orthonormal basis of ker E (SVD); inconsistent
//!    equalities give the empty set.
//! 2. One LP, the Chebyshev ball of the reduced rows with a free radius t, classifies the set:
//!    t* < −tol → empty; |t*| ≤ tol → lower-dimensional: the rows that no point satisfies
//!    strictly (a second LP) become equalities and we start again; the LP unbounded → the set
//!    is unbounded; otherwise y* = c is an interior point.
//! 3. With sᵢ = bᵢ − aᵢ·c > 0 the polar points wᵢ = aᵢ / sᵢ have the convex hull whose facets
//!    `ν · w ≤ β` are the vertices `c + ν / β` of the polytope and whose extreme points are its
//!    irredundant rows. The polytope is bounded iff 0 lies strictly inside that hull.
//! 4. Each vertex is refined by least squares on the rows active at it (QR is backward stable),
//!    which restores full accuracy at vertices of nearly parallel facets.
//!
//! A primal violation relates to a dual distance by `sᵢ/β · (ν·wᵢ − β)`, i.e. roughly R² times
//! it, R the distance from c to the farthest vertex; the rows are rescaled to max |bᵢ| = 1
//! first, so R is of order 1 unless the set is very thin.

use super::affine::{affine_frame, orthonormal_complement, AffineFrame};
use super::canonical::Canonical;
use super::error::{PolytopeError, Result};
use super::facets::{full_rank, rank_at_least};
use super::hrep::HRep;
use super::hull::{full_hull, lift_rows};
use super::lp::{solve, LpStatus};
use super::tolerance::{DIST_TOL, DUP_TOL, FLAT_TOL, LP_TOL, MIN_SCALE};
use nalgebra::{DMatrix, DVector};

/// Refined vertices closer than this (relative to the rescaled set, whose rows have
/// max |bᵢ| = 1) are one vertex.
const VERTEX_MERGE_TOL: f64 = 1e-9;

/// A row is active at a vertex when its residual is within this (relative to the rescaled
/// set, max |bᵢ| = 1).
const ACTIVE_TOL: f64 = 1e-10;

/// Least-squares solution of the rows `idx` taken as equalities, accepted when it moves y by
/// little and satisfies those rows to rounding (so inconsistent systems leave y unchanged).
fn refine(rows: &[(&DVector<f64>, f64)], idx: &[usize], q: usize, y: &mut DVector<f64>) -> bool {
    if idx.len() < q {
        return false;
    }
    let a = DMatrix::from_fn(idx.len(), q, |i, j| rows[idx[i]].0[j]);
    let b = DVector::from_fn(idx.len(), |i, _| rows[idx[i]].1);
    match a.clone().svd(true, true).solve(&b, 1e-14) {
        Ok(sol) if (&sol - &*y).amax() <= 1e-6 && (&a * &sol - &b).amax() <= 1e-3 * ACTIVE_TOL => {
            *y = sol;
            true
        }
        _ => false,
    }
}

/// Rows active at y.
fn active_rows(rows: &[(&DVector<f64>, f64)], y: &DVector<f64>) -> Vec<usize> {
    (0..rows.len())
        .filter(|&i| rows[i].0.dot(y) - rows[i].1 >= -ACTIVE_TOL)
        .collect()
}

/// Indices of the points that have no earlier point within `tol` (∞-norm), in order: a sweep
/// over the points sorted by their first coordinate, O(k log k) for well-separated points.
pub(crate) fn first_of_duplicates(points: &[DVector<f64>], tol: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a][0].total_cmp(&points[b][0]).then(a.cmp(&b)));
    let mut dup = vec![false; points.len()];
    for (pos, &i) in order.iter().enumerate() {
        for &j in &order[pos + 1..] {
            if points[j][0] - points[i][0] > tol {
                break;
            }
            let close = points[i]
                .iter()
                .zip(points[j].iter())
                .all(|(a, b)| (a - b).abs() <= tol);
            if close {
                // the later one (in the original order) is the duplicate
                dup[i.max(j)] = true;
            }
        }
    }
    (0..points.len()).filter(|&i| !dup[i]).collect()
}

/// Largest residual aᵢ·y − bᵢ over the rows.
fn worst_residual(rows: &[(&DVector<f64>, f64)], y: &DVector<f64>) -> f64 {
    rows.iter()
        .map(|(r, rhs)| r.dot(y) - rhs)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Do the vertices `idx` span an affine flat of dimension q − 1?
fn spans_flat(idx: &[usize], verts: &[DVector<f64>], q: usize) -> bool {
    if idx.len() < q {
        return false;
    }
    if q == 1 {
        return true;
    }
    let base = &verts[idx[0]];
    let mut diff = vec![0.0; q];
    let mut diffs: Vec<f64> = Vec::with_capacity((idx.len() - 1) * q);
    for &i in &idx[1..] {
        for j in 0..q {
            diff[j] = verts[i][j] - base[j];
        }
        if diff.iter().map(|x| x * x).sum::<f64>().sqrt() > VERTEX_MERGE_TOL {
            diffs.extend_from_slice(&diff);
        }
    }
    rank_at_least(diffs.chunks_exact(q), q, q - 1)
}

/// Canonical form of an H-set, or `Err(Unbounded)`.
pub fn canonical_from_h(h: &HRep) -> Result<Canonical> {
    canonical_inner(h, true)
}

fn canonical_inner(h: &HRep, may_rescale: bool) -> Result<Canonical> {
    let mut h = normalise(h)?;
    let n = h.dim();
    for _ in 0..=n + 1 {
        let outcome = match step(&h) {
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

enum Step {
    Done(Box<Canonical>),
    Empty,
    MoveToEqualities(Vec<usize>),
    /// Thin relative to its largest extent; these rows would be its implicit equalities.
    Thin(Vec<usize>),
}

/// Box widths below this fraction of the largest one are zero (LP accuracy is about 1e-11).
const ZERO_WIDTH: f64 = 1e-10;

/// A set that looks flat may only be thin along some axes (an ellipse of semi-axes 1e4 and
/// 1e-4): rescale every axis to the box hull's width (2n LPs, on this slow path only) and
/// convert in those coordinates. Returns `None` when the set is already round along the axes
/// (then it is genuinely flat, and its implicit equalities are taken instead).
fn rescaled(h: &HRep) -> Result<Option<Canonical>> {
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
    let cz = canonical_inner(&hz, false)?;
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

/// Unit rows; zero rows are dropped when satisfied (and make the set empty otherwise).
fn normalise(h: &HRep) -> Result<HRep> {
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

fn move_rows(h: &HRep, rows: &[usize]) -> HRep {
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
fn solve_equalities(ae: &DMatrix<f64>, be: &DVector<f64>, scale: f64) -> Option<AffineFrame> {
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

fn step(h: &HRep) -> Result<Step> {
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
    let m = rows.len();
    // Chebyshev LP: max t s.t. aᵢ·y + t ≤ bᵢ (t free)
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
    let (y, t) = match solve(None, &c, &a, &b, &DMatrix::zeros(0, q + 1), &[])? {
        LpStatus::Optimal { x, .. } => (DVector::from_column_slice(&x[..q]), x[q]),
        LpStatus::Unbounded => return Err(PolytopeError::Unbounded),
        LpStatus::Infeasible => return Ok(Step::Empty),
    };
    if t < -LP_TOL {
        return Ok(Step::Empty);
    }
    if t <= FLAT_TOL {
        return implicit_equalities(&rows, q).map(Step::Thin);
    }
    dual_hull(h, &frame, &rows, &y, q, scale).map(|c| Step::Done(Box::new(c)))
}

/// Rows that hold with equality on the whole set: max Σ σᵢ s.t. aᵢ·y + σᵢ ≤ bᵢ + τ, 0 ≤ σ ≤ 1;
/// the rows whose σᵢ stays below 2τ.
fn implicit_equalities(rows: &[(usize, DVector<f64>, f64)], q: usize) -> Result<Vec<usize>> {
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
fn unbounded_or_degenerate(rows: &[(usize, DVector<f64>, f64)], q: usize) -> Result<PolytopeError> {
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
fn cone_is_origin(rows: &[(usize, DVector<f64>, f64)], q: usize) -> Result<bool> {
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

fn point(n: usize, frame: AffineFrame) -> Canonical {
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

fn dual_hull(
    h: &HRep,
    frame: &AffineFrame,
    rows: &[(usize, DVector<f64>, f64)],
    c: &DVector<f64>,
    q: usize,
    scale: f64,
) -> Result<Canonical> {
    // dual points, with duplicate rows removed (keep the first of each)
    let mut order: Vec<usize> = (0..rows.len()).collect();
    let key = |k: usize| {
        let (_, r, rhs) = &rows[k];
        let mut v: Vec<f64> = r.iter().copied().collect();
        v.push(*rhs);
        v
    };
    let keys: Vec<Vec<f64>> = (0..rows.len()).map(key).collect();
    order.sort_by(|&i, &j| {
        keys[i]
            .iter()
            .zip(&keys[j])
            .map(|(a, b)| a.total_cmp(b))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(i.cmp(&j))
    });
    let scale_b = 1.0; // rhs are rescaled to max |bᵢ| = 1
    let mut uniq: Vec<usize> = Vec::new();
    for &k in &order {
        if let Some(&last) = uniq.last() {
            if keys[k]
                .iter()
                .zip(&keys[last])
                .all(|(a, b)| (a - b).abs() <= DUP_TOL * scale_b)
            {
                continue;
            }
        }
        uniq.push(k);
    }
    uniq.sort_unstable();
    let mut s = Vec::with_capacity(uniq.len());
    let mut w = DMatrix::zeros(q, uniq.len());
    for (col, &k) in uniq.iter().enumerate() {
        let (_, r, rhs) = &rows[k];
        let sk = rhs - r.dot(c);
        s.push(sk);
        w.set_column(col, &(r / sk));
    }
    let wscale = w.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(MIN_SCALE);
    let dframe = affine_frame(&w, DIST_TOL * wscale);
    if dframe.rank() < q {
        return Err(unbounded_or_degenerate(rows, q)?);
    }
    let wflat: Vec<f64> = w.as_slice().to_vec(); // columns are points: row-major k × q
                                                 // Tolerance relative to the dual scale. (A tighter one, matched to the primal scale, was
                                                 // tried and breaks on the heavily coplanar facets of duals of simplicial polytopes.)
                                                 //
                                                 // Rounding in sliver simplices of heavily coplanar duals (the dual of a simplicial polytope
                                                 // in 7-D has facets with hundreds of coplanar points) can still corrupt the dual hull; the
                                                 // checks below detect it, and the hull is rebuilt with a larger tolerance, which treats the
                                                 // near-coplanar points as coplanar before slivers form. The refinement on the true rows
                                                 // restores full accuracy of the vertices.
    let mut last = None;
    for boost in DUAL_TOL_BOOSTS {
        match dual_vertices(
            rows,
            &uniq,
            &wflat,
            &dframe,
            c,
            q,
            DIST_TOL * wscale * boost,
        ) {
            Err(e @ PolytopeError::Numerical(_)) => last = Some(e),
            other => {
                return other
                    .map(|(h_rows, vertices)| finish(h, frame, rows, h_rows, vertices, scale))
            }
        }
    }
    Err(last.expect("at least one attempt"))
}

/// Tolerance multipliers of the successive dual-hull attempts.
const DUAL_TOL_BOOSTS: [f64; 3] = [1.0, 1e2, 1e4];

/// Vertices (reduced, rescaled coordinates) and irredundant row indices from one dual hull.
#[allow(clippy::too_many_arguments)]
fn dual_vertices(
    rows: &[(usize, DVector<f64>, f64)],
    uniq: &[usize],
    wflat: &[f64],
    dframe: &AffineFrame,
    c: &DVector<f64>,
    q: usize,
    dtol: f64,
) -> Result<(Vec<usize>, Vec<DVector<f64>>)> {
    let (_, merged) = if q == 1 {
        one_d_dual(wflat)
    } else {
        full_hull(wflat, q, &dframe.simplex, dtol)?
    };
    if merged.offsets.iter().any(|&beta| beta <= dtol) {
        return Err(unbounded_or_degenerate(rows, q)?);
    }
    // Candidates c + ν/β from the dual facets, then checked against the definitions, which
    // rounding in the dual cannot fool: a vertex is a feasible point whose active rows have rank
    // q (this drops points inside an edge that a sliver dual facet can produce), and a row is a
    // facet iff the vertices on it span a (q − 1)-flat (this drops duplicate and weakly
    // redundant rows). Each vertex is refined by least squares on all its active rows.
    let urows: Vec<(&DVector<f64>, f64)> = uniq.iter().map(|&k| (&rows[k].1, rows[k].2)).collect();
    let mut verts_red: Vec<DVector<f64>> = Vec::with_capacity(merged.offsets.len());
    let mut active_of: Vec<Vec<usize>> = Vec::with_capacity(merged.offsets.len());
    for (nu, (&beta, members)) in merged
        .normals
        .iter()
        .zip(merged.offsets.iter().zip(&merged.members))
    {
        let mut y = c + DVector::from_column_slice(nu) / beta;
        // refine on the rows the dual hull puts through this vertex, then on the rows that are
        // active at the refined point (if that system is consistent)
        let members: Vec<usize> = members.iter().map(|&m| m as usize).collect();
        refine(&urows, &members, q, &mut y);
        let mut active = active_rows(&urows, &y);
        if active != members && refine(&urows, &active, q, &mut y) {
            active = active_rows(&urows, &y);
        }
        let worst = worst_residual(&urows, &y);
        if worst > ACTIVE_TOL {
            return Err(PolytopeError::Numerical(format!(
                "vertex enumeration produced a point violating a row by {worst:.1e} (relative)"
            )));
        }
        if !full_rank(active.iter().map(|&i| urows[i].0.as_slice()), q) {
            continue; // not a vertex: a point inside a face
        }
        verts_red.push(y);
        active_of.push(active);
    }
    // a dual facet split in two by rounding yields two copies of one vertex: keep the first
    let keep = first_of_duplicates(&verts_red, VERTEX_MERGE_TOL);
    let verts_red: Vec<DVector<f64>> = keep.iter().map(|&i| verts_red[i].clone()).collect();
    let active_of: Vec<Vec<usize>> = keep
        .iter()
        .map(|&i| std::mem::take(&mut active_of[i]))
        .collect();
    let mut on_row: Vec<Vec<usize>> = vec![Vec::new(); urows.len()];
    for (vi, act) in active_of.iter().enumerate() {
        for &r in act {
            on_row[r].push(vi);
        }
    }
    let irredundant: Vec<usize> = (0..urows.len())
        .filter(|&r| spans_flat(&on_row[r], &verts_red, q))
        .map(|r| uniq[r])
        .collect();
    if irredundant.len() < q + 1 || verts_red.len() < q + 1 {
        return Err(PolytopeError::Numerical(format!(
            "vertex enumeration found {} facets and {} vertices of a {q}-D polytope",
            irredundant.len(),
            verts_red.len()
        )));
    }
    Ok((irredundant, verts_red))
}

fn finish(
    h: &HRep,
    frame: &AffineFrame,
    rows: &[(usize, DVector<f64>, f64)],
    irredundant: Vec<usize>,
    verts_red: Vec<DVector<f64>>,
    scale: f64,
) -> Canonical {
    let n = h.dim();
    let normals: Vec<Vec<f64>> = irredundant
        .iter()
        .map(|&k| rows[k].1.iter().copied().collect())
        .collect();
    let offsets: Vec<f64> = irredundant.iter().map(|&k| rows[k].2 * scale).collect();
    let (a, b) = lift_rows(frame, &normals, &offsets);
    let (ae, be) = Canonical::equalities_of(frame);
    let mut vertices = DMatrix::zeros(n, verts_red.len());
    for (j, y) in verts_red.iter().enumerate() {
        vertices.set_column(j, &(&frame.origin + &frame.basis * (y * scale)));
    }
    let origin = vertices.column(0).into_owned();
    Canonical {
        h: HRep { a, b, ae, be },
        vertices,
        frame: Some(AffineFrame {
            origin,
            basis: frame.basis.clone(),
            complement: frame.complement.clone(),
            simplex: vec![],
        }),
    }
}

/// The 1-D dual: the extreme points are the smallest and largest wᵢ.
fn one_d_dual(
    w: &[f64],
) -> (
    super::quickhull::SimplicialHull,
    super::facets::MergedFacets,
) {
    let (mut lo, mut hi) = (0usize, 0usize);
    for (i, &x) in w.iter().enumerate() {
        if x < w[lo] {
            lo = i;
        }
        if x > w[hi] {
            hi = i;
        }
    }
    let hull = super::quickhull::SimplicialHull {
        dim: 1,
        verts: vec![],
        nbrs: vec![],
        normals: vec![],
        offsets: vec![],
        interior: vec![],
    };
    let mut vertices = vec![lo as u32, hi as u32];
    vertices.sort_unstable();
    vertices.dedup();
    let merged = super::facets::MergedFacets {
        normals: vec![vec![1.0], vec![-1.0]],
        offsets: vec![w[hi], -w[lo]],
        members: vec![vec![hi as u32], vec![lo as u32]],
        vertices,
    };
    (hull, merged)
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
