//! The polar hull, its vertex candidates and the definitional checks that accept them.

use super::residuals::Residuals;
use super::*;
use crate::polytope::affine::{affine_frame, AffineFrame};
use crate::polytope::canonical::Canonical;
use crate::polytope::error::{PolytopeError, Result};
use crate::polytope::facets::{full_rank, rank_at_least};
use crate::polytope::hrep::HRep;
use crate::polytope::hull::{full_hull, lift_rows};
use crate::polytope::quickhull::Check;
use crate::polytope::tolerance::{DIST_TOL, DUP_TOL, MIN_SCALE};
use nalgebra::allocator::Allocator;
use nalgebra::{
    DMatrix, DVector, DefaultAllocator, DimMin, DimName, OMatrix, OVector, U2, U3, U4, U5, U6,
};
use rustc_hash::FxHashMap;

/// Refined vertices closer than this (relative to the rescaled set, whose rows have
/// max |bᵢ| = 1) are one vertex.
pub(super) const VERTEX_MERGE_TOL: f64 = 1e-9;

/// A row is active at a vertex when its residual is within this (relative to the rescaled
/// set, max |bᵢ| = 1).
pub(super) const ACTIVE_TOL: f64 = 1e-10;

/// What [`refine`] did: whether it moved y, and for a square system of 2–6 rows the
/// determinant of their matrix (its LU's, which the solve made anyway).
pub(super) struct Refined {
    pub(super) accepted: bool,
    pub(super) det: Option<f64>,
}

/// Least-squares solution of the rows `idx` taken as equalities, accepted when it moves y by
/// little and satisfies those rows to rounding (so inconsistent systems leave y unchanged).
pub(super) fn refine(
    rows: &[(&DVector<f64>, f64)],
    idx: &[usize],
    q: usize,
    y: &mut DVector<f64>,
) -> Refined {
    if idx.len() < q {
        return Refined {
            accepted: false,
            det: None,
        };
    }
    // a simple vertex of a small dimension: the same LU on the stack (nalgebra's algorithm
    // is generic in the dimension, so the answer is the heap version's, bit for bit)
    if idx.len() == q {
        match q {
            2 => return refine_square::<U2>(rows, idx, y),
            3 => return refine_square::<U3>(rows, idx, y),
            4 => return refine_square::<U4>(rows, idx, y),
            5 => return refine_square::<U5>(rows, idx, y),
            6 => return refine_square::<U6>(rows, idx, y),
            _ => {}
        }
    }
    let a = DMatrix::from_fn(idx.len(), q, |i, j| rows[idx[i]].0[j]);
    let b = DVector::from_fn(idx.len(), |i, _| rows[idx[i]].1);
    // a simple vertex (exactly q rows) is a square solve; a degenerate one, least squares
    let sol = if idx.len() == q {
        a.clone().lu().solve(&b).ok_or(())
    } else {
        a.clone().svd(true, true).solve(&b, 1e-14).map_err(|_| ())
    };
    let accepted = match sol {
        Ok(sol) if accept((&sol - &*y).amax(), (&a * &sol - &b).amax()) => {
            *y = sol;
            true
        }
        _ => false,
    };
    Refined {
        accepted,
        det: None,
    }
}

/// A refined point is taken when it moved by little and meets its rows to rounding.
fn accept(moved: f64, residual: f64) -> bool {
    moved <= 1e-6 && residual <= 1e-3 * ACTIVE_TOL
}

/// [`refine`] of exactly `Q` rows, with the matrices on the stack.
fn refine_square<Q>(rows: &[(&DVector<f64>, f64)], idx: &[usize], y: &mut DVector<f64>) -> Refined
where
    Q: DimName + DimMin<Q, Output = Q>,
    DefaultAllocator: Allocator<Q, Q> + Allocator<Q>,
{
    let a = OMatrix::<f64, Q, Q>::from_fn(|i, j| rows[idx[i]].0[j]);
    let b = OVector::<f64, Q>::from_fn(|i, _| rows[idx[i]].1);
    let lu = a.clone().lu();
    let det = Some(lu.determinant());
    let Some(sol) = lu.solve(&b) else {
        return Refined {
            accepted: false,
            det,
        };
    };
    let moved = sol
        .iter()
        .zip(y.iter())
        .fold(0.0_f64, |m, (s, x)| m.max((s - x).abs()));
    let accepted = accept(moved, (&a * &sol - &b).amax());
    if accepted {
        y.copy_from_slice(sol.as_slice());
    }
    Refined { accepted, det }
}

/// A square system of q unit rows whose determinant is at least this in magnitude has full
/// rank by [`full_rank`]'s own test, which then need not run. The smallest singular value of
/// such a matrix A is at least |det A| / ‖A‖_F^(q−1) ≥ |det A| / q^((q−1)/2), above 1.1e-8
/// for q ≤ 6; every Gram–Schmidt residual (the distance of a row to the span of the others) is
/// at least that, a hundred times `RANK_TOL` (1e-10). The LU's determinant is that of A up to
/// its backward error (about 1e-15 here), and the residuals' rounding is as small.
const FULL_RANK_BY_DET: f64 = 1e-6;

/// Indices of the points that have no earlier point within `tol` (∞-norm), in order: a sweep
/// over the points sorted by their first coordinate, O(k log k) for well-separated points.
pub(super) fn first_of_duplicates(points: &[DVector<f64>], tol: f64) -> Vec<usize> {
    first_of_duplicates_in(points, &by_first(points), tol)
}

/// The points' first coordinates with their indices, sorted (ties by index): the sweep's
/// order, made once when several tolerances sweep the same points.
pub(super) fn by_first(points: &[DVector<f64>]) -> Vec<(f64, usize)> {
    // keys copied out of the vectors: sorting indices that read them through two
    // indirections was 7 % of a 4-D conversion of 400 rows (callgrind)
    let mut keyed: Vec<(f64, usize)> = points.iter().map(|p| p[0]).zip(0..).collect();
    keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    keyed
}

/// [`first_of_duplicates`] over the order [`by_first`] gave.
pub(super) fn first_of_duplicates_in(
    points: &[DVector<f64>],
    sorted: &[(f64, usize)],
    tol: f64,
) -> Vec<usize> {
    let mut dup = vec![false; points.len()];
    for (pos, &(xi, i)) in sorted.iter().enumerate() {
        for &(xj, j) in &sorted[pos + 1..] {
            if xj - xi > tol {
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

/// For every point, the slot in `keep` (indices of kept points) of the kept point nearest to
/// it in the ∞-norm, the first such slot on ties. A kept point within `tol` lies in the
/// window of first coordinates ±tol, which is searched first (kept points sorted by it);
/// only a point with no kept point that close (the end of a chain of duplicates) needs a
/// scan of them all.
fn nearest_kept(points: &[DVector<f64>], keep: &[usize], tol: f64) -> Vec<usize> {
    let dist = |a: &DVector<f64>, b: &DVector<f64>| {
        a.iter()
            .zip(b.iter())
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
    };
    let mut slot_of = vec![usize::MAX; points.len()];
    for (slot, &i) in keep.iter().enumerate() {
        slot_of[i] = slot;
    }
    let mut by_first: Vec<(f64, usize)> = keep
        .iter()
        .enumerate()
        .map(|(slot, &i)| (points[i][0], slot))
        .collect();
    by_first.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let nearest = |cands: &mut dyn Iterator<Item = usize>, p: &DVector<f64>| {
        cands
            .map(|slot| (dist(&points[keep[slot]], p), slot))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
    };
    (0..points.len())
        .map(|i| {
            if slot_of[i] != usize::MAX {
                return slot_of[i];
            }
            let p = &points[i];
            let lo = by_first.partition_point(|&(x, _)| x < p[0] - tol);
            let hi = by_first.partition_point(|&(x, _)| x <= p[0] + tol);
            match nearest(&mut by_first[lo..hi].iter().map(|&(_, s)| s), p) {
                Some((d, slot)) if d <= tol => slot,
                _ => nearest(&mut (0..keep.len()), p).expect("a kept point").1,
            }
        })
        .collect()
}

/// Do the vertices `idx` span an affine flat of dimension q − 1?
pub(super) fn spans_flat(idx: &[usize], verts: &[DVector<f64>], q: usize) -> bool {
    if idx.len() < q {
        return false;
    }
    if q == 1 {
        return true;
    }
    const M: usize = crate::polytope::quickhull::MAX_DIM;
    assert!(q <= M, "dimension above {M}");
    let base = &verts[idx[0]];
    // the differences made as the rank test asks for them: it stops at rank q − 1, mostly
    // after q − 1 of the row's vertices
    let diffs = idx[1..].iter().filter_map(|&i| {
        let mut diff = [0.0; M];
        for j in 0..q {
            diff[j] = verts[i][j] - base[j];
        }
        (diff[..q].iter().map(|x| x * x).sum::<f64>().sqrt() > VERTEX_MERGE_TOL).then_some(diff)
    });
    rank_at_least(diffs, q, q - 1)
}

#[allow(clippy::too_many_arguments)]
pub(super) fn dual_hull(
    h: &HRep,
    frame: &AffineFrame,
    rows: &[(usize, DVector<f64>, f64)],
    c: &DVector<f64>,
    q: usize,
    scale: f64,
    exact: Option<&HRep>,
    rounded: bool,
) -> Result<Canonical> {
    // dual points, with duplicate rows removed (keep the first of each)
    let mut order: Vec<usize> = (0..rows.len()).collect();
    // row k's key (its coefficients, then its rhs) is `flat[k·(q + 1) ..][.. q + 1]`
    let flat: Vec<f64> = rows
        .iter()
        .flat_map(|(_, r, rhs)| r.iter().copied().chain(std::iter::once(*rhs)))
        .collect();
    let keys: Vec<&[f64]> = flat.chunks_exact(q + 1).collect();
    order.sort_unstable_by(|&i, &j| {
        keys[i]
            .iter()
            .zip(keys[j])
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
                .zip(keys[last])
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
        // the polar points do not span: unbounded, or too degenerate for the polar hull
        return match unbounded_or_degenerate(rows, q)? {
            PolytopeError::Unbounded => Err(PolytopeError::Unbounded),
            _ => pivot_fallback(rows, &uniq, c, q, scale, exact)
                .map(|(r, v)| finish(h, frame, rows, r, v, scale)),
        };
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
    let attempt = |boost: f64| {
        dual_vertices(
            rows,
            &uniq,
            &wflat,
            &dframe,
            c,
            q,
            DIST_TOL * wscale * boost,
        )
    };
    // The polar hull first (fast); if rounding defeats it, the walk over the vertex graph on
    // the rows themselves; if even that fails, the polar hull with coarser tolerances (and
    // the first one, when visibly rounded rows skipped it).
    let done = |r: (Vec<usize>, Vec<DVector<f64>>)| finish(h, frame, rows, r.0, r.1, scale);
    // rows that are visibly rounded (`rounded`, with the user's rows in `exact`) go to the
    // walk first: the polar attempt would fail there
    if !rounded {
        match attempt(DUAL_TOL_BOOSTS[0]) {
            Err(PolytopeError::Numerical(_)) => {}
            other => return other.map(done),
        }
    }
    let mut last = match pivot_fallback(rows, &uniq, c, q, scale, exact) {
        Err(e @ PolytopeError::Numerical(_)) => e,
        other => return other.map(done),
    };
    for &boost in &DUAL_TOL_BOOSTS[usize::from(!rounded)..] {
        match attempt(boost) {
            Err(e @ PolytopeError::Numerical(_)) => last = e,
            other => return other.map(done),
        }
    }
    Err(last)
}

/// The vertices by adjacency search ([`super::pivot`]), and the facets among the rows. With
/// the user's rows (`exact`, full-dimensional sets) the walk runs in the input coordinates on
/// those very numbers; otherwise on the reduced, normalised rows.
fn pivot_fallback(
    rows: &[(usize, DVector<f64>, f64)],
    uniq: &[usize],
    c: &DVector<f64>,
    q: usize,
    scale: f64,
    exact: Option<&HRep>,
) -> Result<(Vec<usize>, Vec<DVector<f64>>)> {
    let urows: Vec<(&DVector<f64>, f64)> = uniq.iter().map(|&k| (&rows[k].1, rows[k].2)).collect();
    let (verts, active) = match exact.filter(|e| e.dim() == q) {
        Some(e) => {
            let a: Vec<f64> = uniq
                .iter()
                .flat_map(|&k| e.a.row(rows[k].0).iter().copied().collect::<Vec<_>>())
                .collect();
            let b: Vec<f64> = uniq.iter().map(|&k| e.b[rows[k].0]).collect();
            let walk_rows = super::pivot::Rows::new(a, b, q, scale);
            let cx: Vec<f64> = c.iter().map(|x| x * scale).collect();
            let (v, act) = super::pivot::pivot_vertices(&walk_rows, &cx)?;
            let v = v
                .chunks_exact(q)
                .map(|x| DVector::from_iterator(q, x.iter().map(|xi| xi / scale)))
                .collect::<Vec<_>>();
            (v, act)
        }
        None => {
            let a: Vec<f64> = urows.iter().flat_map(|(r, _)| r.iter().copied()).collect();
            let b: Vec<f64> = urows.iter().map(|(_, rhs)| *rhs).collect();
            let walk_rows = super::pivot::Rows::new(a, b, q, 1.0);
            let (v, act) = super::pivot::pivot_vertices(&walk_rows, c.as_slice())?;
            (
                v.chunks_exact(q).map(DVector::from_column_slice).collect(),
                act,
            )
        }
    };
    // vertices closer than the output's resolution are one; their rows are merged
    let keep = first_of_duplicates(&verts, DUP_TOL);
    if keep.len() == verts.len() {
        // none merged: the walk's rows (sorted, each once) are the incidence
        return facets_from_incidence(&urows, uniq, verts, &active, q);
    }
    let owner = nearest_kept(&verts, &keep, DUP_TOL);
    // the rows of the merged vertices, by the slot of the vertex kept for them: few slots
    // have any, and the others keep the walk's rows as they are
    let mut merged: FxHashMap<usize, Vec<usize>> = FxHashMap::default();
    for i in 0..verts.len() {
        if keep[owner[i]] != i {
            merged
                .entry(owner[i])
                .or_insert_with(|| active.of(keep[owner[i]]).to_vec())
                .extend_from_slice(active.of(i));
        }
    }
    let mut incidence = Incidence::with_capacity(keep.len(), active.all_rows().len());
    for (slot, &i) in keep.iter().enumerate() {
        match merged.get_mut(&slot) {
            Some(m) => {
                m.sort_unstable();
                m.dedup();
                incidence.push(m);
            }
            None => incidence.push(active.of(i)),
        }
    }
    // (keep is increasing: the kept vertices are moved out in order, not copied)
    let mut kept = keep.iter().peekable();
    let verts: Vec<DVector<f64>> = verts
        .into_iter()
        .enumerate()
        .filter_map(|(i, v)| kept.next_if_eq(&&i).map(|_| v))
        .collect();
    facets_from_incidence(&urows, uniq, verts, &incidence, q)
}

/// The rows whose vertices span a (q − 1)-flat are the facets; fewer than q + 1 of either is a
/// failure.
fn facets_from_incidence(
    urows: &[(&DVector<f64>, f64)],
    uniq: &[usize],
    verts_red: Vec<DVector<f64>>,
    active_of: &Incidence,
    q: usize,
) -> Result<(Vec<usize>, Vec<DVector<f64>>)> {
    // the vertices on each row, all rows in one array (row r's are `on[start[r]..start[r + 1]]`)
    let mut start = vec![0usize; urows.len() + 1];
    for &r in active_of.all_rows() {
        start[r + 1] += 1;
    }
    for r in 0..urows.len() {
        start[r + 1] += start[r];
    }
    let mut on = vec![0usize; start[urows.len()]];
    let mut fill = start.clone();
    for vi in 0..active_of.len() {
        for &r in active_of.of(vi) {
            on[fill[r]] = vi;
            fill[r] += 1;
        }
    }
    let irredundant: Vec<usize> = (0..urows.len())
        .filter(|&r| spans_flat(&on[start[r]..start[r + 1]], &verts_red, q))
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

/// Tolerance multipliers of the successive dual-hull attempts.
pub(super) const DUAL_TOL_BOOSTS: [f64; 3] = [1.0, 1e2, 1e4];

/// Vertices (reduced, rescaled coordinates) and irredundant row indices from one dual hull.
#[allow(clippy::too_many_arguments)]
pub(super) fn dual_vertices(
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
        full_hull(wflat, q, &dframe.simplex, dtol, Check::OrphansOnly)?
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
    let residuals = Residuals::new(&urows, q, ACTIVE_TOL);
    let nc = merged.len();
    let mut verts_red: Vec<DVector<f64>> = Vec::with_capacity(nc);
    let mut active_of = Incidence::with_capacity(nc, nc * q);
    let mut scratch = Scratch::default();
    for g in 0..nc {
        let (nu, beta, members) = (merged.normal(g), merged.offsets[g], merged.members(g));
        if let Some(y) = judge_candidate(&urows, &residuals, c, nu, beta, members, &mut scratch)? {
            verts_red.push(y);
            active_of.push(&scratch.active);
        }
    }
    // a dual facet split in two by rounding yields two copies of one vertex: keep the first;
    // copies further apart than the distance tolerance are distinct vertices of a cluster
    let sorted = by_first(&verts_red);
    let keep = first_of_duplicates_in(&verts_red, &sorted, VERTEX_MERGE_TOL);
    if first_of_duplicates_in(&verts_red, &sorted, DIST_TOL).len() != keep.len() {
        return Err(PolytopeError::Numerical(
            "distinct vertices closer than the merge tolerance: a cluster of vertices".into(),
        ));
    }
    let verts_red: Vec<DVector<f64>> = keep
        .iter()
        .map(|&i| std::mem::replace(&mut verts_red[i], DVector::zeros(0)))
        .collect();
    let active_of = active_of.kept(&keep);
    facets_from_incidence(&urows, uniq, verts_red, &active_of, q)
}

/// Buffers of [`judge_candidate`], reused from candidate to candidate: the member rows, and
/// the rows active at the vertex.
#[derive(Default)]
struct Scratch {
    members: Vec<usize>,
    active: Vec<usize>,
}

/// The vertex of the polar facet (ν, β) with the dual points `members` on it: refined on the
/// rows the dual hull puts through it, then on the rows active at the refined point (if that
/// system is consistent), and judged by the definitions. `Some(y)` for a vertex, whose active
/// rows are then in `scratch.active`; `None` for a point inside a face; an error when rounding
/// defeated the polar hull.
fn judge_candidate(
    urows: &[(&DVector<f64>, f64)],
    residuals: &Residuals,
    c: &DVector<f64>,
    nu: &[f64],
    beta: f64,
    members: &[u32],
    scratch: &mut Scratch,
) -> Result<Option<DVector<f64>>> {
    let q = c.len();
    let mut y = c + DVector::from_column_slice(nu) / beta;
    let Scratch {
        members: buf,
        active,
    } = scratch;
    buf.clear();
    buf.extend(members.iter().map(|&m| m as usize));
    let members = &*buf;
    let first = refine(urows, members, q, &mut y);
    // one pass over the rows: residuals give both the active set and the worst violation
    let mut worst = residuals.scan(y.as_slice(), active);
    // the member rows' determinant speaks for the active rows when they are the same rows
    let mut det = first.det.filter(|_| *active == *members);
    if *active != *members && refine(urows, active, q, &mut y).accepted {
        worst = residuals.scan(y.as_slice(), active);
        det = None;
    }
    if worst > ACTIVE_TOL {
        return Err(PolytopeError::Numerical(format!(
            "vertex enumeration produced a point violating a row by {worst:.1e} (relative)"
        )));
    }
    let independent = det.is_some_and(|d| d.abs() >= FULL_RANK_BY_DET)
        || full_rank(active.iter().map(|&i| urows[i].0.as_slice()), q);
    if !independent {
        return Ok(None); // not a vertex: a point inside a face
    }
    if active.len() > q {
        // rows that only nearly meet are a cluster of exact vertices, which a polar facet
        // cannot resolve: the walk on the rows does
        let spread = active
            .iter()
            .map(|&i| (urows[i].0.dot(&y) - urows[i].1).abs())
            .fold(0.0_f64, f64::max);
        if spread > DIST_TOL {
            return Err(PolytopeError::Numerical(format!(
                "{} rows meet only within {spread:.1e} (relative): a cluster of vertices",
                active.len()
            )));
        }
    }
    Ok(Some(y))
}

pub(super) fn finish(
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
    // origin + basis·(y·scale) for each vertex, written in place: the products summed over
    // the basis columns in order (as nalgebra's matrix–vector product does), so the same bits
    // without three vectors per vertex
    let mut vertices = DMatrix::zeros(n, verts_red.len());
    let r = frame.basis.ncols();
    let mut ys = vec![0.0; r];
    for (j, y) in verts_red.iter().enumerate() {
        for (t, &yt) in ys.iter_mut().zip(y.iter()) {
            *t = yt * scale;
        }
        let mut col = vertices.column_mut(j);
        for i in 0..n {
            let mut acc = if r > 0 {
                ys[0] * frame.basis[(i, 0)]
            } else {
                0.0
            };
            for (t, &yt) in ys.iter().enumerate().skip(1) {
                acc += yt * frame.basis[(i, t)];
            }
            col[i] = frame.origin[i] + acc;
        }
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
pub(super) fn one_d_dual(
    w: &[f64],
) -> (
    crate::polytope::quickhull::SimplicialHull,
    crate::polytope::facets::MergedFacets,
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
    let hull = crate::polytope::quickhull::SimplicialHull {
        dim: 1,
        verts: vec![],
        nbrs: vec![],
        normals: vec![],
        offsets: vec![],
        interior: vec![],
    };
    let merged = crate::polytope::facets::MergedFacets {
        dim: 1,
        normals: vec![1.0, -1.0],
        offsets: vec![w[hi], -w[lo]],
        members: vec![hi as u32, lo as u32],
        starts: vec![0, 1, 2],
    };
    (hull, merged)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_determinant_above_the_bound_means_full_rank_by_gram_schmidt() {
        // unit rows in 2–6-D, the last a tilt of the first by angles from 1 down to 1e-13, so
        // that the determinants sweep through the bound; whenever the LU's determinant is at
        // least FULL_RANK_BY_DET, the rank test must say full rank (and below 1e-10 it does
        // not, so the sweep reaches the test's own threshold)
        let mut seed = 0x853c_49e6_748f_ea9b_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut above, mut rejected) = (0, 0);
        for q in 2..=6 {
            for trial in 0..40 {
                let tilt = 10f64.powf(-(trial as f64) / 3.0);
                let mut rows: Vec<DVector<f64>> = (0..q)
                    .map(|_| DVector::from_fn(q, |_, _| next()).normalize())
                    .collect();
                let wobble = DVector::from_fn(q, |_, _| next());
                rows[q - 1] = (&rows[0] + wobble * tilt).normalize();
                let with_rhs: Vec<(&DVector<f64>, f64)> = rows.iter().map(|r| (r, 1.0)).collect();
                let idx: Vec<usize> = (0..q).collect();
                let mut y = DVector::zeros(q);
                let det = refine(&with_rhs, &idx, q, &mut y)
                    .det
                    .expect("a square system");
                let full = full_rank(rows.iter().map(|r| r.as_slice()), q);
                if det.abs() >= FULL_RANK_BY_DET {
                    above += 1;
                    assert!(
                        full,
                        "q {q}, tilt {tilt:.1e}: det {det:.2e} but not full rank"
                    );
                }
                rejected += usize::from(!full);
            }
        }
        assert!(
            above > 50 && rejected > 10,
            "{above} above the bound, {rejected} rank-deficient"
        );
    }

    #[test]
    fn nearest_kept_matches_a_full_scan() {
        // clusters of near points, a chain (each within tol of the next, its end not within
        // tol of the first) and lone points, in a fixed pseudo-random order
        let tol = 1e-9;
        let mut pts: Vec<DVector<f64>> = Vec::new();
        for k in 0..60 {
            let base = [(k as f64 * 0.37).sin(), (k as f64 * 0.91).cos()];
            for j in 0..(k % 4) {
                let e = (j as f64) * 0.6e-9;
                pts.push(DVector::from_column_slice(&[base[0] + e, base[1] - e]));
            }
        }
        let keep = first_of_duplicates(&pts, tol);
        let owner = nearest_kept(&pts, &keep, tol);
        for (i, p) in pts.iter().enumerate() {
            let full = (0..keep.len())
                .min_by(|&a, &b| {
                    let da = (&pts[keep[a]] - p).amax();
                    let db = (&pts[keep[b]] - p).amax();
                    da.total_cmp(&db)
                })
                .unwrap();
            assert_eq!(owner[i], full, "point {i}");
        }
        assert!(keep.len() < pts.len() && keep.iter().all(|&k| keep[owner[k]] == k));
        // the chain's end is farther than tol from every kept point: the full scan is taken
        assert!((0..pts.len()).any(|i| (&pts[keep[owner[i]]] - &pts[i]).amax() > tol));
    }
}
