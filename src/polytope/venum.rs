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
//! it, R the distance from c to the farthest vertex; the dual tolerance is scaled accordingly.

use super::affine::{affine_frame, orthonormal_complement, AffineFrame};
use super::canonical::Canonical;
use super::error::{PolytopeError, Result};
use super::hrep::HRep;
use super::hull::{full_hull, lift_rows};
use super::lp::{solve, LpStatus};
use super::tolerance::{DIST_TOL, DUP_TOL, FLAT_TOL, LP_TOL, MIN_SCALE};
use nalgebra::{DMatrix, DVector};

/// Canonical form of an H-set, or `Err(Unbounded)`.
pub fn canonical_from_h(h: &HRep) -> Result<Canonical> {
    let mut h = normalise(h)?;
    let n = h.dim();
    for _ in 0..=n + 1 {
        match step(&h)? {
            Step::Done(c) => return Ok(c),
            Step::Empty => return Ok(Canonical::empty(n)),
            Step::MoveToEqualities(rows) => h = move_rows(&h, &rows),
        }
    }
    Err(PolytopeError::Numerical("implicit-equality detection did not settle".into()))
}

enum Step {
    Done(Canonical),
    Empty,
    MoveToEqualities(Vec<usize>),
}

/// Unit rows; zero rows are dropped when satisfied (and make the set empty otherwise).
fn normalise(h: &HRep) -> Result<HRep> {
    let n = h.dim();
    let scale = h.b.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(MIN_SCALE);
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
    let scale0 = h.b.iter().chain(h.be.iter()).fold(0.0_f64, |m, x| m.max(x.abs())).max(MIN_SCALE);
    let Some(frame) = solve_equalities(&h.ae, &h.be, scale0) else {
        return Ok(Step::Empty);
    };
    let q = frame.rank();
    // reduced rows: (A N) y ≤ b − A x₀, renormalised
    let ar = &h.a * &frame.basis;
    let br = &h.b - &h.a * &frame.origin;
    let scale = br.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(MIN_SCALE);
    let mut rows: Vec<(usize, DVector<f64>, f64)> = Vec::new(); // (original index, unit row, rhs)
    for i in 0..ar.nrows() {
        let r = ar.row(i).transpose();
        let nr = r.norm();
        if nr <= 1e-12 {
            if br[i] < -LP_TOL * scale {
                return Ok(Step::Empty);
            }
            continue;
        }
        rows.push((i, r / nr, br[i] / nr));
    }
    if q == 0 {
        return Ok(Step::Done(point(n, frame)));
    }
    if rows.is_empty() {
        return Err(PolytopeError::Unbounded);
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
    if t < -LP_TOL * scale {
        return Ok(Step::Empty);
    }
    if t <= FLAT_TOL * scale {
        return implicit_equalities(&rows, q, scale).map(Step::MoveToEqualities);
    }
    dual_hull(h, &frame, &rows, &y, q).map(Step::Done)
}

/// Rows that hold with equality on the whole set: max Σ σᵢ s.t. aᵢ·y + σᵢ ≤ bᵢ + τ, 0 ≤ σ ≤ 1;
/// the rows whose σᵢ stays below 2τ.
fn implicit_equalities(rows: &[(usize, DVector<f64>, f64)], q: usize, scale: f64) -> Result<Vec<usize>> {
    let m = rows.len();
    let tau = LP_TOL * scale;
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
        b[2 * m + k] = scale;
    }
    let mut c = vec![0.0; nv];
    c[q..].iter_mut().for_each(|x| *x = -1.0);
    match solve(None, &c, &a, &b, &DMatrix::zeros(0, nv), &[])? {
        LpStatus::Optimal { x, .. } => {
            let rows_eq: Vec<usize> = (0..m).filter(|&k| x[q + k] < 2.0 * tau).map(|k| rows[k].0).collect();
            if rows_eq.is_empty() {
                Err(PolytopeError::Numerical("thin set without implicit equalities".into()))
            } else {
                Ok(rows_eq)
            }
        }
        other => Err(PolytopeError::Solver(format!("implicit-equality LP: {other:?}"))),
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
        h: HRep { a: DMatrix::zeros(0, n), b: DVector::zeros(0), ae, be },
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
) -> Result<Canonical> {
    let n = h.dim();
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
    let scale_b = rows.iter().fold(0.0_f64, |m, r| m.max(r.2.abs())).max(MIN_SCALE);
    let mut uniq: Vec<usize> = Vec::new();
    for &k in &order {
        if let Some(&last) = uniq.last() {
            if keys[k].iter().zip(&keys[last]).all(|(a, b)| (a - b).abs() <= DUP_TOL * scale_b.max(1.0)) {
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
        return Err(PolytopeError::Unbounded);
    }
    let wflat: Vec<f64> = w.as_slice().to_vec(); // columns are points: row-major k × q
    // first pass: tolerance relative to the dual scale; second pass if the primal radius
    // shows that it was too loose (primal error ≈ 2R² · dual tolerance)
    let mut dtol = DIST_TOL * wscale;
    let mut result = None;
    for pass in 0..2 {
        let (_, merged) = if q == 1 {
            one_d_dual(&wflat)
        } else {
            let simplex = simplex_in(&dframe);
            full_hull(&wflat, q, &simplex, dtol)?
        };
        if merged.offsets.iter().any(|&beta| beta <= dtol) {
            return Err(PolytopeError::Unbounded);
        }
        let rmax = merged
            .offsets
            .iter()
            .fold(0.0_f64, |m, &beta| m.max(1.0 / beta));
        let needed = (DIST_TOL * rmax.max(MIN_SCALE) / (2.0 * rmax * rmax)).max(64.0 * f64::EPSILON * wscale);
        result = Some(merged);
        if pass == 0 && dtol > 4.0 * needed {
            dtol = needed;
        } else {
            break;
        }
    }
    let merged = result.expect("one pass ran");
    // vertices: c + ν/β refined on the active rows
    let mut verts_red: Vec<DVector<f64>> = Vec::with_capacity(merged.offsets.len());
    for (nu, (&beta, members)) in merged.normals.iter().zip(merged.offsets.iter().zip(&merged.members)) {
        let mut y = c + DVector::from_column_slice(nu) / beta;
        if members.len() >= q {
            let a_act = DMatrix::from_fn(members.len(), q, |i, j| rows[uniq[members[i] as usize]].1[j]);
            let b_act = DVector::from_fn(members.len(), |i, _| rows[uniq[members[i] as usize]].2);
            if let Ok(sol) = a_act.clone().svd(true, true).solve(&b_act, 1e-14) {
                if (&sol - &y).amax() <= 1e-6 * (1.0 + y.amax()) {
                    y = sol;
                }
            }
        }
        verts_red.push(y);
    }
    let irredundant: Vec<usize> = merged.vertices.iter().map(|&i| uniq[i as usize]).collect();
    let normals: Vec<Vec<f64>> = irredundant.iter().map(|&k| rows[k].1.iter().copied().collect()).collect();
    let offsets: Vec<f64> = irredundant.iter().map(|&k| rows[k].2).collect();
    let (a, b) = lift_rows(frame, &normals, &offsets);
    let (ae, be) = Canonical::equalities_of(frame);
    let mut vertices = DMatrix::zeros(n, verts_red.len());
    for (j, y) in verts_red.iter().enumerate() {
        vertices.set_column(j, &(&frame.origin + &frame.basis * y));
    }
    let origin = vertices.column(0).into_owned();
    Ok(Canonical {
        h: HRep::with_equalities(a, b, ae, be)?,
        vertices,
        frame: Some(AffineFrame {
            origin,
            basis: frame.basis.clone(),
            complement: frame.complement.clone(),
            simplex: vec![],
        }),
    })
}

/// Simplex indices of the dual frame (all q + 1 of them exist when rank = q).
fn simplex_in(f: &AffineFrame) -> Vec<usize> {
    f.simplex.clone()
}

/// The 1-D dual: the extreme points are the smallest and largest wᵢ.
fn one_d_dual(w: &[f64]) -> (super::quickhull::SimplicialHull, super::facets::MergedFacets) {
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
