//! A small vertex set for an H-polytope, with a guaranteed two-sided Hausdorff distance.
//!
//! Rounded facets of a hull (9 digits, say) describe a polytope P whose exact vertices are
//! the original ones split into clusters and spread along edges: 550 000 of them for 3650
//! rounded rows in 6-D, where the user wanted the ≈ 120 they started from. [`simplify`]
//! returns points V ⊆ P whose hull Q is within `tol · scale` of P, and never enumerates P's
//! vertices.
//!
//! # The method (inner polytope, support-function bound)
//!
//! * V starts with P's maximisers in ±e_i (LPs). Q = conv V is built by quickhull.
//! * For each facet cⱼᵀx ≤ dⱼ of Q the LP h_P(cⱼ) = max cⱼᵀx over P gives the facet's
//!   gap gⱼ = h_P(cⱼ) − dⱼ and a point of P beyond it. Facets with a gap above `tol · scale`
//!   get their point added (the farthest point of P in that direction), and Q is rebuilt.
//! * The bound. Q ⊆ P, so d_H(P, Q) = max_{‖u‖=1} h_P(u) − h_Q(u). Every u lies in the cone
//!   of the facet normals J(q) at some vertex q of Q; writing u = Σ λⱼcⱼ with λ ≥ 0,
//!   sublinearity gives h_P(u) ≤ Σ λⱼ h_P(cⱼ), and h_Q(u) ≥ qᵀu = Σ λⱼ cⱼᵀq. So
//!
//!   ```text
//!   d_H(P, Q) ≤ max_q  max { Σ λⱼ (h_P(cⱼ) − cⱼᵀq) : λ ≥ 0, ‖Σ λⱼ cⱼ‖₂ ≤ 1 },
//!   ```
//!
//!   one small second-order cone program per vertex of Q. J(q) is read off quickhull's
//!   triangulation (the simplices that contain q), so no incidence tolerance decides which
//!   cones cover the sphere; the bound is loose where many simplices meet at q. Where it
//!   exceeds the target, the direction Σ λⱼ cⱼ of its maximiser is the next LP: P's farthest
//!   point there is added.
//! * V ⊆ P exactly: every LP maximiser is pulled toward the Chebyshev centre until every row
//!   holds in floating point.
//! * h_P(cⱼ) is bounded above by weak duality, not by the LP's value: the solver's multipliers
//!   z ≥ 0 give cᵀy = zᵀAy + rᵀy ≤ zᵀb + ‖r‖₁ ‖y‖_∞ for every y ∈ P, with r = c − Aᵀz, and
//!   the rounding of both sums charged in the worst case. ‖y‖_∞ is bounded from the 2n box
//!   LPs' own certificates (a fixed point: ±yᵢ ≤ baseᵢ + residᵢ ‖y‖_∞), so nothing rests on
//!   the solver's accuracy, only on z ≥ 0. An interior-point LP's value is not an upper bound:
//!   on rounded fixtures it fell 2.3e-9·scale below the exact h_P.
//!
//! This is the inner half of the sandwich methods of polyhedral approximation (Kamenev;
//! Lotov, Bushenkov & Kamenev 2004), with the outer half replaced by the cone bound, which
//! needs no vertex enumeration of an outer polytope. Qhull's `QJ` (joggle) and `Qt`
//! (triangulate) change how it resolves degeneracy, not how many vertices the rounded rows
//! have, and cdd is exact: both return P's full vertex set. `docs/polytope.md` compares.
//!
//! The LPs are solved on a working subset of rows (those most parallel to the direction, plus
//! the bounding box) and checked against every row; violated rows join the subset until the
//! solution is feasible, which makes it optimal for P.

use super::affine::affine_frame;
use super::error::{PolytopeError, Result};
use super::hrep::HRep;
use super::hull::simplicial_hull;
use super::lp::{solve, solve_with_dual, LpStatus};
use super::quickhull::Check;
use super::tolerance::{point_scale, DIST_TOL, FLAT_TOL, MIN_SCALE};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use std::collections::HashMap;

/// The smallest tolerance [`SimplifySettings::validate`] accepts, relative to the scale:
/// 1000 × the LP solver's gap tolerance of 1e-11, near which the certified support values
/// (weak duality, see `Rows::certificate`) stop closing the facet gaps.
pub const MIN_TOL: f64 = 1e-8;

/// The floating-point charge per term of a certificate's sums: f64's machine epsilon, twice
/// the unit roundoff, so that n terms are charged at least the worst-case γₙ = n·u/(1 − n·u).
const ROUNDING: f64 = f64::EPSILON;

/// A row is feasible for the working-set LP when its residual is at most this (relative).
const ROW_FEAS: f64 = 1e-10;

/// Two points closer than this (relative) are one.
const SAME_POINT: f64 = 1e-10;

/// Settings of [`simplify`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimplifySettings {
    /// Target two-sided Hausdorff distance, relative to the scale (≥ [`MIN_TOL`]).
    pub tol: f64,
    /// Largest number of refinement rounds.
    pub max_rounds: usize,
    /// Largest number of points.
    pub max_vertices: usize,
}

impl Default for SimplifySettings {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            max_rounds: 100,
            max_vertices: 100_000,
        }
    }
}

impl SimplifySettings {
    /// Refuse settings no run could meet.
    pub fn validate(&self) -> Result<()> {
        if !(self.tol.is_finite() && self.tol >= MIN_TOL && self.tol < 1.0) {
            return Err(PolytopeError::InvalidArgument(format!(
                "simplify tolerance {:e} must lie in [{:e}, 1): below that the LPs' own accuracy \
                 dominates the bound",
                self.tol, MIN_TOL
            )));
        }
        if self.max_rounds == 0 || self.max_vertices == 0 {
            return Err(PolytopeError::InvalidArgument(
                "simplify limits must be positive".into(),
            ));
        }
        Ok(())
    }
}

/// What [`simplify`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Simplified {
    /// The points (n × k), each inside P; their hull is within `distance` of P.
    pub vertices: DMatrix<f64>,
    /// The guaranteed two-sided Hausdorff distance d_H(P, conv V) (absolute).
    pub distance: f64,
    /// The scale the tolerance is relative to: the largest coordinate of P's box hull and
    /// of its Chebyshev centre.
    pub scale: f64,
    /// Whether `distance ≤ tol · scale`.
    pub met: bool,
    /// Refinement rounds taken.
    pub rounds: usize,
    /// LPs solved.
    pub lps: usize,
}

/// Unit rows (zero rows checked and dropped).
fn unit_rows(h: &HRep) -> Result<(DMatrix<f64>, DVector<f64>)> {
    if h.n_eq() > 0 {
        return Err(PolytopeError::InvalidArgument(
            "simplify takes a full-dimensional H-set without equalities".into(),
        ));
    }
    let mut rows = Vec::new();
    let mut rhs = Vec::new();
    for i in 0..h.n_ineq() {
        let r = h.a.row(i);
        let nr = r.norm();
        if nr <= 1e-14 * (1.0 + h.b[i].abs()) {
            if h.b[i] < 0.0 {
                return Err(PolytopeError::Empty);
            }
            continue;
        }
        rows.push(r / nr);
        rhs.push(h.b[i] / nr);
    }
    if rows.is_empty() {
        return Err(PolytopeError::Unbounded);
    }
    Ok((DMatrix::from_rows(&rows), DVector::from_vec(rhs)))
}

/// One support LP's answer: the value dᵀx at the solver's point x, and an upper bound of
/// h_P(d) certified by weak duality.
#[derive(Debug, Clone)]
struct Support {
    value: f64,
    bound: f64,
    x: DVector<f64>,
}

/// A weak-duality certificate before the residual is charged: for every y in P,
/// dᵀy ≤ `base` + `resid` · ‖y‖_∞.
struct Certificate {
    base: f64,
    resid: f64,
}

/// The rows, their Chebyshev centre, and the working-set LP.
struct Rows {
    a: DMatrix<f64>,
    b: DVector<f64>,
    /// ‖aᵢ‖₁ of every row (for the rounding charge of the certificates).
    a_l1: DVector<f64>,
    centre: DVector<f64>,
    slack: DVector<f64>,
    /// Bounding box rows lo ≤ x ≤ hi, certified (keeps working-set LPs bounded).
    boxed: Option<(DVector<f64>, DVector<f64>)>,
    /// A certified bound of ‖y‖_∞ over P (infinite before the box is known).
    inf_norm: f64,
    scale: f64,
}

impl Rows {
    fn dim(&self) -> usize {
        self.a.ncols()
    }

    /// The certificate of multipliers z ≥ 0 on the given rows (and on the box rows
    /// x_j ≤ hi_j, −x_j ≤ −lo_j, interleaved, when `z_box` is given): for y ∈ P,
    /// dᵀy = zᵀ(Ay) + rᵀy ≤ zᵀb + ‖r‖₁‖y‖_∞ with r = d − Aᵀz. Negative multipliers (the
    /// solver's rounding) are set to zero, which keeps the inequality; the floating-point
    /// error of zᵀb and of r is charged at `ROUNDING` per term, in the worst case.
    fn certificate(
        &self,
        d: &DVector<f64>,
        rows: &[usize],
        z: &[f64],
        z_box: Option<&[f64]>,
    ) -> Certificate {
        let n = self.dim();
        let mut r = d.clone();
        let (mut base, mut abs_b, mut abs_a) = (0.0, 0.0, d.iter().map(|x| x.abs()).sum::<f64>());
        for (&i, &zi) in rows.iter().zip(z) {
            let zi = zi.max(0.0);
            if zi == 0.0 {
                continue;
            }
            for j in 0..n {
                r[j] -= zi * self.a[(i, j)];
            }
            base += zi * self.b[i];
            abs_b += (zi * self.b[i]).abs();
            abs_a += zi * self.a_l1[i];
        }
        let mut terms = rows.len();
        if let (Some(zb), Some((lo, hi))) = (z_box, &self.boxed) {
            for j in 0..n {
                let (up, down) = (zb[2 * j].max(0.0), zb[2 * j + 1].max(0.0));
                r[j] -= up - down;
                base += up * hi[j] - down * lo[j];
                abs_b += (up * hi[j]).abs() + (down * lo[j]).abs();
                abs_a += up + down;
            }
            terms += 2 * n;
        }
        let gamma = ROUNDING * (terms + n + 2) as f64;
        Certificate {
            base: base + gamma * abs_b,
            resid: r.iter().map(|x| x.abs()).sum::<f64>() + gamma * abs_a,
        }
    }

    /// The certified bound: the certificate's residual charged on ‖y‖_∞ ≤ `inf_norm`.
    fn charged(&self, c: &Certificate) -> f64 {
        if c.resid == 0.0 {
            return c.base;
        }
        let bound = c.base + c.resid * self.inf_norm;
        // a bound that is not finite is still a (useless) bound
        if bound.is_nan() {
            f64::INFINITY
        } else {
            bound
        }
    }

    /// max dᵀx over P on a working set of rows, grown until every row holds.
    fn support(&self, d: &DVector<f64>) -> Result<Support> {
        let (m, n) = self.a.shape();
        let Some((lo, hi)) = &self.boxed else {
            let (s, _) = self.support_all(d)?;
            return Ok(s);
        };
        let score: Vec<f64> = (0..m).map(|i| self.a.row(i).dot(&d.transpose())).collect();
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&i, &j| score[j].total_cmp(&score[i]));
        let mut work: Vec<usize> = order.into_iter().take((8 * n).min(m)).collect();
        let mut in_work = vec![false; m];
        for &i in &work {
            in_work[i] = true;
        }
        let feas = ROW_FEAS * self.scale;
        for _ in 0..m {
            let k = work.len();
            let mut a = DMatrix::zeros(k + 2 * n, n);
            let mut b = Vec::with_capacity(k + 2 * n);
            for (r, &i) in work.iter().enumerate() {
                a.set_row(r, &self.a.row(i));
                b.push(self.b[i]);
            }
            for j in 0..n {
                a[(k + 2 * j, j)] = 1.0;
                b.push(hi[j]);
                a[(k + 2 * j + 1, j)] = -1.0;
                b.push(-lo[j]);
            }
            let c: Vec<f64> = d.iter().map(|x| -x).collect();
            // a working-set LP the solver cannot finish is solved on every row instead
            let (x, z) = match solve_with_dual(&c, &a, &b) {
                Ok((LpStatus::Optimal { x, .. }, z)) => (DVector::from_vec(x), z),
                _ => return Ok(self.support_all(d)?.0),
            };
            let res = &self.a * &x - &self.b;
            let mut viol: Vec<(f64, usize)> = (0..m)
                .filter(|&i| !in_work[i] && res[i] > feas)
                .map(|i| (res[i], i))
                .collect();
            if viol.is_empty() {
                // every row of the working set and the box is a valid inequality of P, so the
                // multipliers certify a bound of h_P(d) whatever the solver's accuracy
                let cert = self.certificate(d, &work, &z[..k], Some(&z[k..]));
                return Ok(Support {
                    value: d.dot(&x),
                    bound: self.charged(&cert),
                    x,
                });
            }
            viol.sort_by(|p, q| q.0.total_cmp(&p.0));
            for &(_, i) in viol.iter().take(4 * n) {
                in_work[i] = true;
                work.push(i);
            }
        }
        Ok(self.support_all(d)?.0)
    }

    /// max dᵀx over P on every row, with its certificate (charged on `inf_norm`).
    fn support_all(&self, d: &DVector<f64>) -> Result<(Support, Certificate)> {
        let c: Vec<f64> = d.iter().map(|x| -x).collect();
        match solve_with_dual(&c, &self.a, self.b.as_slice())? {
            (LpStatus::Optimal { x, .. }, z) => {
                let x = DVector::from_vec(x);
                let all: Vec<usize> = (0..self.a.nrows()).collect();
                let cert = self.certificate(d, &all, &z, None);
                let s = Support {
                    value: d.dot(&x),
                    bound: self.charged(&cert),
                    x,
                };
                Ok((s, cert))
            }
            (LpStatus::Unbounded, _) => Err(PolytopeError::Unbounded),
            (LpStatus::Infeasible, _) => Err(PolytopeError::Empty),
        }
    }

    /// x moved toward the Chebyshev centre until every row holds in floating point.
    fn pull_inside(&self, x: &DVector<f64>) -> DVector<f64> {
        let res = &self.a * x - &self.b;
        let mut t: f64 = 0.0;
        for i in 0..res.len() {
            if res[i] > 0.0 {
                t = t.max(res[i] / (res[i] + self.slack[i]));
            }
        }
        if t == 0.0 {
            return x.clone();
        }
        let mut t = (t * (1.0 + 1e-6)).min(1.0);
        loop {
            let y = &self.centre + (x - &self.centre) * (1.0 - t);
            if (&self.a * &y - &self.b).max() <= 0.0 || t >= 1.0 {
                return y;
            }
            t = (2.0 * t).min(1.0);
        }
    }
}

/// The Chebyshev centre of unit rows: max r s.t. aᵢᵀx + r ≤ bᵢ.
fn chebyshev(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<(DVector<f64>, f64)> {
    let (m, n) = a.shape();
    let mut aa = DMatrix::zeros(m, n + 1);
    aa.columns_mut(0, n).copy_from(a);
    aa.column_mut(n).fill(1.0);
    let mut c = vec![0.0; n + 1];
    c[n] = -1.0;
    match solve(None, &c, &aa, b.as_slice(), &DMatrix::zeros(0, n + 1), &[])? {
        LpStatus::Optimal { x, .. } => Ok((DVector::from_column_slice(&x[..n]), x[n])),
        LpStatus::Infeasible => Err(PolytopeError::Empty),
        // an unbounded radius means an unbounded set
        LpStatus::Unbounded => Err(PolytopeError::Unbounded),
    }
}

/// An upper bound of max { gᵀλ : λ ≥ 0, ‖C λ‖₂ ≤ 1 } (C: n × k, the facet normals at a
/// vertex), certified by its dual: for any y with Cᵀy ≥ g, gᵀλ ≤ yᵀCλ ≤ ‖y‖ ‖Cλ‖ ≤ ‖y‖. The y
/// of least norm (a small QP, equal to the maximum by strong duality) is computed with the
/// constraints raised a little, then checked in floating point; the bound is its norm, and
/// y/‖y‖ the direction in which P reaches farthest beyond this vertex. Infinite when no y is
/// found (the cone is not pointed, or the solver fails).
fn cone_bound(c: &DMatrix<f64>, g: &[f64]) -> Result<(f64, DVector<f64>)> {
    let (n, k) = c.shape();
    let gmax = g
        .iter()
        .fold(0.0_f64, |m, x| m.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    let p = DMatrix::<f64>::identity(n, n) * 2.0;
    let a = -c.transpose();
    for raise in [1e-9, 1e-7, 1e-5] {
        // in units of the largest gⱼ, so that the solver's absolute tolerances mean something
        let b: Vec<f64> = g.iter().map(|x| -(x / gmax + raise)).collect();
        let y = match solve(Some(&p), &vec![0.0; n], &a, &b, &DMatrix::zeros(0, n), &[]) {
            Ok(LpStatus::Optimal { x, .. }) => DVector::from_vec(x) * gmax,
            _ => continue,
        };
        let slack = (0..k)
            .map(|j| c.column(j).dot(&y) - g[j])
            .fold(f64::INFINITY, f64::min);
        if slack >= 0.0 {
            return Ok((y.norm(), y));
        }
    }
    Ok((f64::INFINITY, DVector::zeros(n)))
}

/// Quickhull's simplicial boundary of the points: unit normals, offsets, the facets at every
/// point (from the triangulation itself, no tolerance), and the points that are vertices.
struct Boundary {
    dirs: Vec<DVector<f64>>,
    offs: Vec<f64>,
    at: Vec<Vec<usize>>,
    vertices: Vec<usize>,
}

fn boundary(points: &[DVector<f64>], scale: f64) -> Result<Boundary> {
    let n = points[0].len();
    let pm = DMatrix::from_columns(points);
    let tol = DIST_TOL * scale.max(point_scale(pm.iter()));
    let frame = affine_frame(&pm, tol);
    if frame.rank() < n {
        return Err(PolytopeError::Numerical(format!(
            "simplify: the inner points became flat ({} points, rank {})",
            points.len(),
            frame.rank()
        )));
    }
    let pts: Vec<f64> = points.iter().flat_map(|p| p.iter().copied()).collect();
    let (hull, _) = simplicial_hull(&pts, n, &frame.simplex, tol, Check::AllPoints)?;
    let mut at = vec![Vec::new(); points.len()];
    let mut dirs = Vec::with_capacity(hull.len());
    let mut offs = Vec::with_capacity(hull.len());
    for f in 0..hull.len() {
        dirs.push(DVector::from_column_slice(hull.normal(f)));
        offs.push(hull.offsets[f]);
        for &v in hull.facet_verts(f) {
            at[v as usize].push(f);
        }
    }
    let vertices = (0..points.len()).filter(|&k| !at[k].is_empty()).collect();
    Ok(Boundary {
        dirs,
        offs,
        at,
        vertices,
    })
}

/// How far the farthest point lies outside the boundary's facets.
fn outside(bd: &Boundary, points: &[DVector<f64>]) -> f64 {
    points
        .iter()
        .flat_map(|p| (0..bd.dirs.len()).map(move |j| bd.dirs[j].dot(p) - bd.offs[j]))
        .fold(0.0, f64::max)
}

/// A small vertex set of {x : A x ≤ b} whose hull is within `settings.tol · scale` of it
/// (two-sided Hausdorff), with the distance it guarantees; see the module documentation.
pub fn simplify(h: &HRep, settings: &SimplifySettings) -> Result<Simplified> {
    settings.validate()?;
    if h.a.iter().chain(h.b.iter()).any(|x| !x.is_finite()) {
        return Err(PolytopeError::NonFinite("H-set rows".into()));
    }
    let (a, b) = unit_rows(h)?;
    let n = a.ncols();
    let (centre, radius) = chebyshev(&a, &b)?;
    let rough = point_scale(centre.iter().chain(b.iter())).max(MIN_SCALE);
    if radius < -FLAT_TOL * rough {
        return Err(PolytopeError::Empty);
    }
    if radius <= FLAT_TOL * rough {
        return Err(PolytopeError::InvalidArgument(format!(
            "simplify needs a full-dimensional set; its inscribed ball has radius {radius:.3e}"
        )));
    }
    let slack = &b - &a * &centre;
    let a_l1 = DVector::from_fn(a.nrows(), |i, _| a.row(i).abs().sum());
    let mut rows = Rows {
        a,
        b,
        a_l1,
        centre,
        slack,
        boxed: None,
        inf_norm: f64::INFINITY,
        scale: rough,
    };
    let mut lps = 0usize;
    // the box: 2n LPs on all rows. Their certificates say ±y_i ≤ base + resid·‖y‖_∞ on P, so
    // ‖y‖_∞ ≤ max base / (1 − max resid) whenever the residuals are below 1: a bound of P's
    // extent that assumes none
    let mut points: Vec<DVector<f64>> = Vec::new();
    let mut certs = Vec::with_capacity(2 * n);
    for i in 0..n {
        for s in [1.0, -1.0] {
            let d = DVector::from_fn(n, |j, _| if i == j { s } else { 0.0 });
            let (sup, cert) = rows.support_all(&d)?;
            lps += 1;
            certs.push(cert);
            points.push(rows.pull_inside(&sup.x));
        }
    }
    let resid = certs.iter().map(|c| c.resid).fold(0.0, f64::max);
    let base = certs.iter().map(|c| c.base).fold(0.0, f64::max);
    if resid.is_nan() || resid >= 0.5 {
        return Err(PolytopeError::Numerical(format!(
            "simplify: the box LPs' multipliers leave a residual of {resid:.3e}; no bound of \
             the set's extent follows"
        )));
    }
    // the division's own rounding, charged generously
    rows.inf_norm = base / (1.0 - resid) * (1.0 + 1e-12);
    let hi = DVector::from_fn(n, |i, _| rows.charged(&certs[2 * i]));
    let lo = DVector::from_fn(n, |i, _| -rows.charged(&certs[2 * i + 1]));
    rows.inf_norm = rows.inf_norm.min(
        lo.iter()
            .chain(hi.iter())
            .fold(0.0, |m: f64, x| m.max(x.abs())),
    );
    let scale = point_scale(lo.iter().chain(hi.iter()).chain(rows.centre.iter())).max(MIN_SCALE);
    rows.scale = scale;
    let target = settings.tol * scale;
    rows.boxed = Some((lo, hi));
    let mut rounds = 0;
    loop {
        // full-dimensional start: add supports orthogonal to the points' affine hull
        let pm = DMatrix::from_columns(&points);
        let frame = affine_frame(&pm, DIST_TOL * scale.max(point_scale(pm.iter())));
        if frame.rank() == n {
            break;
        }
        let comp = frame.complement.clone();
        for j in 0..comp.ncols() {
            for s in [1.0, -1.0] {
                let d = comp.column(j) * s;
                let sup = rows.support(&d)?;
                lps += 1;
                points.push(rows.pull_inside(&sup.x));
            }
        }
        rounds += 1;
        if rounds > n + 1 {
            return Err(PolytopeError::InvalidArgument(
                "simplify: the support points stay flat; the set is too thin for the tolerance"
                    .into(),
            ));
        }
    }
    // facet supports survive the rebuilds of Q that leave the facet alone
    let mut cache: HashMap<Vec<i64>, Support> = HashMap::new();
    let key = |d: &DVector<f64>, off: f64| -> Vec<i64> {
        d.iter()
            .chain(std::iter::once(&(off / scale)))
            .map(|x| (x * 1e11).round() as i64)
            .collect()
    };
    let same = SAME_POINT * scale;
    let mut distance;
    let mut force_bound = false;
    let mut lost: Vec<DVector<f64>> = Vec::new();
    let mut bd = boundary(&points, scale)?;
    loop {
        rounds += 1;
        let nf = bd.dirs.len();
        let (dirs, offs) = (&bd.dirs, &bd.offs);
        let todo: Vec<usize> = (0..nf)
            .filter(|&j| !cache.contains_key(&key(&dirs[j], offs[j])))
            .collect();
        // one LP per distinct facet plane (simplices of one merged facet share it)
        let mut distinct: Vec<usize> = Vec::new();
        {
            let mut seen = std::collections::HashSet::new();
            for &j in &todo {
                if seen.insert(key(&dirs[j], offs[j])) {
                    distinct.push(j);
                }
            }
        }
        let solved: Vec<Result<Support>> = distinct
            .par_iter()
            .map(|&j| rows.support(&dirs[j]))
            .collect();
        lps += distinct.len();
        for (&j, r) in distinct.iter().zip(solved) {
            cache.insert(key(&dirs[j], offs[j]), r?);
        }
        let facet: Vec<&Support> = (0..nf).map(|j| &cache[&key(&dirs[j], offs[j])]).collect();
        let hp: Vec<f64> = facet.iter().map(|f| f.bound).collect();
        // the farthest points beyond Q's facets, largest gap first; a candidate within half its
        // own gap of one already taken this round waits for the next round (neighbouring facets
        // find the same vertex cluster of P, and one point of it changes all their gaps)
        let mut beyond: Vec<(f64, usize)> = (0..nf)
            .map(|j| (facet[j].value - offs[j], j))
            .filter(|&(g, _)| g > target)
            .collect();
        beyond.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut new_points: Vec<DVector<f64>> = Vec::new();
        for (g, j) in beyond {
            let x = &facet[j].x;
            let r = (0.5 * g).max(target);
            if new_points.iter().all(|p| (p - x).norm() > r) {
                new_points.push(x.clone());
            }
        }
        let last = rounds >= settings.max_rounds || points.len() >= settings.max_vertices;
        distance = f64::INFINITY;
        if new_points.is_empty() || last || force_bound {
            // the cone bound at every vertex of Q, over the simplices at it
            let bounds: Vec<Result<(f64, DVector<f64>)>> = bd
                .vertices
                .par_iter()
                .map(|&k| {
                    let v = &points[k];
                    let at = &bd.at[k];
                    let c = DMatrix::from_fn(n, at.len(), |i, c| dirs[at[c]][i]);
                    let g: Vec<f64> = at.iter().map(|&j| hp[j] - dirs[j].dot(v)).collect();
                    cone_bound(&c, &g)
                })
                .collect();
            distance = 0.0;
            let mut far = Vec::new();
            for r in bounds {
                let (bound, u) = r?;
                distance = distance.max(bound);
                if bound > target && u.norm() > 0.0 {
                    far.push(u.normalize());
                }
            }
            if distance <= target || last {
                break;
            }
            let found: Vec<Result<Support>> = far.par_iter().map(|d| rows.support(d)).collect();
            lps += far.len();
            for r in found {
                new_points.push(r?.x);
            }
        }
        let mut kept: Vec<DVector<f64>> = bd.vertices.iter().map(|&k| points[k].clone()).collect();
        let mut added = 0;
        for x in new_points {
            let x = rows.pull_inside(&x);
            if kept.iter().all(|p| (p - &x).amax() > same)
                && lost.iter().all(|p| (p - &x).amax() > target)
            {
                kept.push(x);
                added += 1;
            }
        }
        if added == 0 {
            // nothing new to add: the bound stands as computed (or is computed now)
            if distance.is_infinite() {
                force_bound = true;
                continue;
            }
            break;
        }
        points = kept;
        bd = boundary(&points, scale)?;
        // a point quickhull left outside is moved inward by a hair (1e-7 of its distance to
        // the centre, far below the target) and the hull rebuilt: that breaks the degeneracy
        // that lost it more often than not
        for _ in 0..3 {
            if outside(&bd, &points) <= target {
                break;
            }
            for p in points.iter_mut() {
                let out = (0..bd.dirs.len())
                    .map(|j| bd.dirs[j].dot(p) - bd.offs[j])
                    .fold(0.0, f64::max);
                if out > target {
                    *p = &rows.centre + (&*p - &rows.centre) * (1.0 - 1e-7);
                }
            }
            bd = boundary(&points, scale)?;
        }
        if outside(&bd, &points) > target {
            // quickhull left a point outside its hull (a known defect on near-degenerate
            // points, see docs/polytope.md). Q is then the hull of the triangulation's own
            // vertices, which is consistent, and the lost point is not offered again
            for (k, p) in points.iter().enumerate() {
                if bd.at[k].is_empty()
                    && bd
                        .dirs
                        .iter()
                        .zip(&bd.offs)
                        .any(|(d, o)| d.dot(p) - o > target)
                {
                    lost.push(p.clone());
                }
            }
        }
    }
    let vertices = DMatrix::from_fn(n, bd.vertices.len(), |i, c| points[bd.vertices[c]][i]);
    Ok(Simplified {
        vertices,
        distance,
        scale,
        met: distance <= target,
        rounds,
        lps,
    })
}
