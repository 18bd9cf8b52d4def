//! Quickhull (Barber, Dobkin & Huhdanpaa 1996) for full-dimensional point sets in R^d, d ≥ 2.
//!
//! Produces the *simplicial* boundary: every facet has exactly d vertices, its outward unit
//! normal and offset, and its d neighbours (neighbour j lies across the ridge opposite vertex
//! j). Merging coplanar simplices into the facets of the polytope is done by
//! [`super::facets`]. Points within `tol` of a facet's hyperplane are never outside it, so
//! duplicate and coplanar points do not create facets; the visible region from a new apex
//! is grown by breadth-first search over neighbours with the same test, so it is always
//! connected and its horizon is a closed ridge cycle. If numerical trouble still breaks the
//! ridge matching, [`quickhull`] reports it and the caller retries with a larger tolerance.

use super::error::{PolytopeError, Result};
use super::ridges::{RidgeKey, RidgeTable, LONG_IDS};

/// Largest dimension the kernel supports (ridge keys are fixed-size arrays).
pub const MAX_DIM: usize = 12;
const _: () = assert!(LONG_IDS + 2 >= MAX_DIM, "a ridge name holds d − 2 ids");

/// The simplicial hull: `nf` facets, each with `dim` vertices, neighbours and a normal.
#[derive(Debug, Clone)]
pub struct SimplicialHull {
    /// Dimension d.
    pub dim: usize,
    /// Vertex indices, `dim` per facet.
    pub verts: Vec<u32>,
    /// Neighbour facet indices, `dim` per facet; neighbour j is opposite vertex j.
    pub nbrs: Vec<u32>,
    /// Outward unit normals, `dim` per facet.
    pub normals: Vec<f64>,
    /// Offsets: the facet's hyperplane is normal · x = offset.
    pub offsets: Vec<f64>,
    /// A point strictly inside the hull (centroid of the start simplex).
    pub interior: Vec<f64>,
}

impl SimplicialHull {
    /// Number of facets.
    pub fn len(&self) -> usize {
        self.offsets.len()
    }
    /// True when there are no facets.
    pub fn is_empty(&self) -> bool {
        self.offsets.is_empty()
    }
    /// Vertices of facet f.
    pub fn facet_verts(&self, f: usize) -> &[u32] {
        &self.verts[f * self.dim..(f + 1) * self.dim]
    }
    /// Normal of facet f.
    pub fn normal(&self, f: usize) -> &[f64] {
        &self.normals[f * self.dim..(f + 1) * self.dim]
    }
}

const DEAD: u32 = u32::MAX;

struct Work<'a> {
    d: usize,
    pts: &'a [f64],

    verts: Vec<u32>,
    nbrs: Vec<u32>,
    normals: Vec<f64>,
    offsets: Vec<f64>,
    alive: Vec<bool>,
    outside: Vec<Vec<u32>>,
    mark: Vec<u32>,
    free: Vec<u32>,
    interior: Vec<f64>,
}

/// Rounds of re-inserting points lost to the tolerance of the visibility test (each round
/// follows a full pass of the queue; one was enough where it helped at all).
const MAX_RECOVERY_ROUNDS: usize = 1;
/// The same with [`Check::AllPoints`], whose callers pay for a right answer.
const MAX_RECOVERY_ROUNDS_ALL: usize = 8;

/// A point counts as lost only this many tolerances outside the finished hull: nearer ones
/// are the visibility test's own rounding (re-inserting them makes degenerate simplices on
/// rounded data), while a lost point was seen 2e10 tolerances out.
const RECOVERY_FACTOR: f64 = 1e4;

/// With [`Check::AllPoints`], up to this many point–facet distances are evaluated; larger
/// hulls check the dropped orphans only.
const FULL_CHECK_BUDGET: usize = 20_000_000;

/// Below this many point–facet distances every point is checked whatever the [`Check`] (a
/// budget, not a measured time). A 3-D hull of 37 points with near-duplicates (LP maximisers at a
/// rounded polytope's vertex clusters) lost a point 3.6e-3 outside a facet by a path the
/// dropped-orphan check does not see (`tests/fixtures/regress/hull_lost_point_3d.json`).
const CHEAP_FULL_CHECK: usize = 200_000;

/// Which points the recovery pass checks against the finished hull.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// The orphans no new facet took (cheap; the default of every conversion).
    DroppedOrphans,
    /// Every point (points are lost by other paths too when the visibility test is near its
    /// tolerance): about 1.5× the cost of a rounded conversion, so only where a lost point
    /// would make a wrong answer downstream (the pre-set of `crate::invariant`).
    AllPoints,
    /// The dropped orphans only, even when checking every point would be cheap: for a caller
    /// that checks the hull's answer on its own data (vertex enumeration tests every vertex
    /// candidate against every row, which finds a lost polar point as a violated row, and then
    /// takes another path).
    OrphansOnly,
}

/// Convex hull of the `k = pts.len() / d` points (row-major) whose affine hull is all of R^d;
/// `simplex` names d + 1 affinely independent points to start from.
pub fn quickhull(
    pts: &[f64],
    d: usize,
    simplex: &[usize],
    tol: f64,
    check: Check,
) -> Result<SimplicialHull> {
    if !(2..=MAX_DIM).contains(&d) {
        return Err(PolytopeError::InvalidArgument(format!(
            "quickhull supports dimensions 2..={MAX_DIM}, got {d}"
        )));
    }
    // the dimension as a constant for 2–6-D: the point–facet distances in the loops below
    // are then unrolled, without bounds checks or a dispatch on the length (the same sums, so
    // the same bits)
    match d {
        2 => quickhull_in::<2>(pts, d, simplex, tol, check),
        3 => quickhull_in::<3>(pts, d, simplex, tol, check),
        4 => quickhull_in::<4>(pts, d, simplex, tol, check),
        5 => quickhull_in::<5>(pts, d, simplex, tol, check),
        6 => quickhull_in::<6>(pts, d, simplex, tol, check),
        _ => quickhull_in::<0>(pts, d, simplex, tol, check),
    }
}

/// [`quickhull`] in `D` dimensions (`D` = `d`), or in `d` of them when `D` is 0.
fn quickhull_in<const D: usize>(
    pts: &[f64],
    d: usize,
    simplex: &[usize],
    tol: f64,
    check: Check,
) -> Result<SimplicialHull> {
    debug_assert!(D == 0 || D == d);
    let d = if D == 0 { d } else { D };
    assert_eq!(simplex.len(), d + 1, "start simplex must have d + 1 points");
    let k = pts.len() / d;
    let mut w = Work {
        d,
        pts,

        verts: Vec::new(),
        nbrs: Vec::new(),
        normals: Vec::new(),
        offsets: Vec::new(),
        alive: Vec::new(),
        outside: Vec::new(),
        mark: Vec::new(),
        free: Vec::new(),
        interior: vec![0.0; d],
    };
    for &s in simplex {
        for j in 0..d {
            w.interior[j] += pts[s * d + j] / (d + 1) as f64;
        }
    }
    // Facet i of the simplex omits vertex i; across its ridge opposite s_j lies facet j.
    for i in 0..=d {
        let vs: Vec<u32> = (0..=d)
            .filter(|&j| j != i)
            .map(|j| simplex[j] as u32)
            .collect();
        let ns: Vec<u32> = (0..=d).filter(|&j| j != i).map(|j| j as u32).collect();
        w.new_facet_in::<D>(&vs, &ns)?;
    }
    let mut in_simplex = vec![false; k];
    for &s in simplex {
        in_simplex[s] = true;
    }
    for (p, &skip) in in_simplex.iter().enumerate() {
        if skip {
            continue;
        }
        for f in 0..=d {
            if w.dist_in::<D>(f, p) > tol {
                w.outside[f].push(p as u32);
                break;
            }
        }
    }
    let mut pending: Vec<u32> = (0..=d as u32).collect();
    let mut stamp: u32 = 0;
    let mut visible: Vec<u32> = Vec::new();
    let mut horizon: Vec<(u32, u32)> = Vec::new();
    let mut created: Vec<u32> = Vec::new();
    let mut ridges = RidgeTable::new();
    let mut orphans: Vec<u32> = Vec::new();
    // orphans that were outside a visible facet but are outside no new facet: in exact
    // arithmetic they are inside the new hull; with tolerances in the visibility test one can
    // still be outside an old facet, so they are checked again once the queue is empty
    let mut dropped: Vec<u32> = Vec::new();
    let rounds = match check {
        Check::DroppedOrphans | Check::OrphansOnly => MAX_RECOVERY_ROUNDS,
        Check::AllPoints => MAX_RECOVERY_ROUNDS_ALL,
    };
    for _round in 0..=rounds {
        while let Some(f) = pending.pop() {
            let f = f as usize;
            if !w.alive[f] || w.outside[f].is_empty() {
                continue;
            }
            // the apex: the outside point farthest from f
            let apex = *w.outside[f]
                .iter()
                .max_by(|&&a, &&b| {
                    w.dist_in::<D>(f, a as usize)
                        .total_cmp(&w.dist_in::<D>(f, b as usize))
                })
                .expect("non-empty") as usize;
            stamp = stamp.wrapping_add(2);
            if stamp == 0 || stamp == 1 {
                w.mark.iter_mut().for_each(|m| *m = u32::MAX);
                stamp = 2;
            }
            let (vis, invis) = (stamp, stamp + 1);
            visible.clear();
            horizon.clear();
            visible.push(f as u32);
            w.mark[f] = vis;
            let mut i = 0;
            while i < visible.len() {
                let g = visible[i] as usize;
                i += 1;
                for j in 0..d {
                    let nb = w.nbrs[g * d + j] as usize;
                    if w.mark[nb] == vis {
                        continue;
                    }
                    if w.mark[nb] != invis && w.dist_in::<D>(nb, apex) > tol {
                        w.mark[nb] = vis;
                        visible.push(nb as u32);
                    } else {
                        w.mark[nb] = invis;
                        horizon.push((g as u32, j as u32));
                    }
                }
            }
            // cone of new facets over the horizon ridges
            created.clear();
            ridges.start(horizon.len() * (d - 1));
            let mut vs = vec![0u32; d];
            let mut ns = vec![0u32; d];
            for &(g, j) in &horizon {
                let (g, j) = (g as usize, j as usize);
                vs.copy_from_slice(&w.verts[g * d..(g + 1) * d]);
                vs[j] = apex as u32;
                let nb = w.nbrs[g * d + j];
                ns.iter_mut().for_each(|x| *x = DEAD);
                ns[j] = nb;
                let nf = w.new_facet_in::<D>(&vs, &ns)?;
                // the invisible neighbour now faces the new facet
                let nbu = nb as usize;
                let slot = (0..d)
                    .find(|&s| w.nbrs[nbu * d + s] == g as u32)
                    .ok_or_else(|| PolytopeError::Numerical("broken adjacency".into()))?;
                w.nbrs[nbu * d + slot] = nf;
                // ridges through the apex: opposite each non-apex vertex
                for s in 0..d {
                    if s == j {
                        continue;
                    }
                    let mut key = [u32::MAX; MAX_DIM];
                    let mut c = 0;
                    for (t, &v) in vs.iter().enumerate() {
                        if t != s && t != j {
                            key[c] = v;
                            c += 1;
                        }
                    }
                    key[..c].sort_unstable();
                    let key = RidgeKey::new(&key[..c]);
                    if let Some((of, os)) = ridges.meet(key, nf, s as u32) {
                        w.nbrs[nf as usize * d + s] = of;
                        w.nbrs[of as usize * d + os as usize] = nf;
                    }
                }
                created.push(nf);
            }
            if ridges.unmatched() > 0 {
                return Err(PolytopeError::Numerical(format!(
                    "horizon of {} ridges is not closed ({} unmatched)",
                    horizon.len(),
                    ridges.unmatched()
                )));
            }
            // hand the visible facets' outside points to the new facets
            orphans.clear();
            for &g in &visible {
                let g = g as usize;
                orphans.append(&mut w.outside[g]);
                w.alive[g] = false;
            }
            for &q in &orphans {
                let q = q as usize;
                if q == apex {
                    continue;
                }
                // the best new facet (largest distance): the apex chosen later is then truly far
                let mut best = (tol, u32::MAX);
                for &nf in &created {
                    let dq = w.dist_in::<D>(nf as usize, q);
                    if dq > best.0 {
                        best = (dq, nf);
                    }
                }
                if best.1 != u32::MAX {
                    w.outside[best.1 as usize].push(q as u32);
                } else {
                    dropped.push(q as u32);
                }
            }
            for &g in &visible {
                w.free.push(g);
            }
            for &nf in &created {
                if !w.outside[nf as usize].is_empty() {
                    pending.push(nf);
                }
            }
        }
        // a dropped point still outside some facet of the finished hull was lost: hand it to the
        // facet it is farthest outside of, and go on
        let alive_count = w.alive.iter().filter(|&&a| a).count();
        let candidates: Vec<u32> = if (check == Check::AllPoints
            && k.saturating_mul(alive_count) <= FULL_CHECK_BUDGET)
            || (check != Check::OrphansOnly && k.saturating_mul(alive_count) <= CHEAP_FULL_CHECK)
        {
            dropped.clear();
            (0..k as u32).collect()
        } else {
            std::mem::take(&mut dropped)
        };
        // A point within the inscribed ball about the points' centroid c is inside every facet
        // (aᵀq − b ≤ aᵀc − b + ‖a‖‖q − c‖ ≤ ‖a‖(‖q − c‖ − r)), so it cannot be lost and needs
        // no pass over the facets: the candidates of a hull of points in a ball are mostly its
        // interior points, and this pass over all facets was 90 % of such a hull.
        let (centre, radius) = if candidates.len() > 64 {
            let mut c = vec![0.0; d];
            for x in w.pts.chunks_exact(d) {
                for (cj, xj) in c.iter_mut().zip(x) {
                    *cj += xj / k as f64;
                }
            }
            let mut r = f64::INFINITY;
            for f in 0..w.alive.len() {
                if w.alive[f] {
                    let nf = &w.normals[f * d..(f + 1) * d];
                    let nn = nf.iter().map(|x| x * x).sum::<f64>().sqrt();
                    let off = nf.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>() - w.offsets[f];
                    r = r.min(-off / nn);
                }
            }
            (c, r)
        } else {
            (Vec::new(), f64::NEG_INFINITY)
        };
        for q in candidates {
            let q = q as usize;
            if radius > 0.0 {
                let x = &w.pts[q * d..(q + 1) * d];
                let dq2: f64 = x.iter().zip(&centre).map(|(a, b)| (a - b) * (a - b)).sum();
                // the margin covers the rounding of these sums, far below the recovery threshold
                if dq2.sqrt() <= radius * (1.0 - 1e-12) {
                    continue;
                }
            }
            let mut best = (RECOVERY_FACTOR * tol, usize::MAX);
            for f in 0..w.alive.len() {
                if w.alive[f] {
                    let dq = w.dist_in::<D>(f, q);
                    if dq > best.0 {
                        best = (dq, f);
                    }
                }
            }
            if best.1 != usize::MAX {
                if w.outside[best.1].is_empty() {
                    pending.push(best.1 as u32);
                }
                w.outside[best.1].push(q as u32);
            }
        }
        if pending.is_empty() {
            return Ok(w.finish());
        }
    }
    // the recovery did not settle (seen on a rounded 6-D union, a point 8e6 tolerances out
    // that each re-insertion loses again): return the hull as quickhull left it, as before the
    // recovery existed; callers that need every point inside check it (the pre-set does)
    Ok(w.finish())
}

impl Work<'_> {
    // inlined into quickhull's loops: as a call it was 11 % of a 4-D polar hull's
    // instructions (callgrind), a third of them the call itself
    #[inline(always)]
    fn dist_in<const D: usize>(&self, f: usize, p: usize) -> f64 {
        let d = if D == 0 { self.d } else { D };
        dot(
            &self.normals[f * d..(f + 1) * d],
            &self.pts[p * d..(p + 1) * d],
        ) - self.offsets[f]
    }

    /// A new facet through the points `vs` with neighbours `ns`, oriented away from the
    /// interior point, in `D` dimensions (or `self.d` of them when `D` is 0): with the
    /// dimension a constant, the slices' bounds, the dispatch of `dot` and `plane_normal`'s
    /// branches fold away (the same operations, so the same bits).
    #[inline(always)]
    fn new_facet_in<const D: usize>(&mut self, vs: &[u32], ns: &[u32]) -> Result<u32> {
        let d = if D == 0 { self.d } else { D };
        let (vs, ns) = (&vs[..d], &ns[..d]);
        let mut normal = [0.0; MAX_DIM];
        plane_normal(self.pts, d, vs, &mut normal[..d])?;
        let v0 = &self.pts[vs[0] as usize * d..(vs[0] as usize + 1) * d];
        let side: f64 = (0..d).map(|j| normal[j] * (self.interior[j] - v0[j])).sum();
        if side > 0.0 {
            normal[..d].iter_mut().for_each(|x| *x = -*x);
        }
        // offset: mean over the vertices, so no vertex is favoured by rounding
        let mut off = 0.0;
        for &v in vs {
            let x = &self.pts[v as usize * d..(v as usize + 1) * d];
            off += dot(&normal[..d], x);
        }
        off /= d as f64;
        let id = match self.free.pop() {
            Some(id) => {
                let i = id as usize;
                self.verts[i * d..(i + 1) * d].copy_from_slice(vs);
                self.nbrs[i * d..(i + 1) * d].copy_from_slice(ns);
                self.normals[i * d..(i + 1) * d].copy_from_slice(&normal[..d]);
                self.offsets[i] = off;
                self.alive[i] = true;
                self.outside[i].clear();
                id
            }
            None => {
                self.verts.extend_from_slice(vs);
                self.nbrs.extend_from_slice(ns);
                self.normals.extend_from_slice(&normal[..d]);
                self.offsets.push(off);
                self.alive.push(true);
                self.outside.push(Vec::new());
                self.mark.push(0);
                (self.offsets.len() - 1) as u32
            }
        };
        Ok(id)
    }

    fn finish(self) -> SimplicialHull {
        let d = self.d;
        let mut remap = vec![DEAD; self.alive.len()];
        let mut n = 0;
        for (i, &a) in self.alive.iter().enumerate() {
            if a {
                remap[i] = n;
                n += 1;
            }
        }
        let mut out = SimplicialHull {
            dim: d,
            verts: Vec::with_capacity(n as usize * d),
            nbrs: Vec::with_capacity(n as usize * d),
            normals: Vec::with_capacity(n as usize * d),
            offsets: Vec::with_capacity(n as usize),
            interior: self.interior,
        };
        for (i, &a) in self.alive.iter().enumerate() {
            if !a {
                continue;
            }
            out.verts.extend_from_slice(&self.verts[i * d..(i + 1) * d]);
            out.nbrs.extend(
                self.nbrs[i * d..(i + 1) * d]
                    .iter()
                    .map(|&g| remap[g as usize]),
            );
            out.normals
                .extend_from_slice(&self.normals[i * d..(i + 1) * d]);
            out.offsets.push(self.offsets[i]);
        }
        out
    }
}

/// a · b, summed left to right (so bit for bit the plain iterator sum), with the loop unrolled
/// for the dimensions 2–6 of nearly every hull: the point–facet distance is the kernel's
/// innermost operation, and a loop over a run-time length of 4 is not unrolled.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    #[inline(always)]
    fn fixed<const D: usize>(a: &[f64], b: &[f64]) -> f64 {
        let (a, b): (&[f64; D], &[f64; D]) = (a.try_into().unwrap(), b.try_into().unwrap());
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }
    match a.len() {
        2 => fixed::<2>(a, b),
        3 => fixed::<3>(a, b),
        4 => fixed::<4>(a, b),
        5 => fixed::<5>(a, b),
        6 => fixed::<6>(a, b),
        _ => a.iter().zip(b).map(|(x, y)| x * y).sum(),
    }
}

/// Unit normal of the hyperplane through the d points `vs` (row-major coordinates in `pts`):
/// the last column of Q in the Householder QR of the d × (d − 1) matrix of edge vectors.
#[allow(clippy::needless_range_loop)] // Householder QR reads clearest with explicit indices
#[inline(always)] // into new_facet_in, where d is a constant
fn plane_normal(pts: &[f64], d: usize, vs: &[u32], out: &mut [f64]) -> Result<()> {
    let p = |v: u32, j: usize| pts[v as usize * d + j];
    if d == 2 {
        let (ex, ey) = (p(vs[1], 0) - p(vs[0], 0), p(vs[1], 1) - p(vs[0], 1));
        let nr = ex.hypot(ey);
        if nr == 0.0 {
            return Err(PolytopeError::Numerical("degenerate edge".into()));
        }
        out[0] = -ey / nr;
        out[1] = ex / nr;
        return Ok(());
    }
    if d == 3 {
        let e1: [f64; 3] = std::array::from_fn(|j| p(vs[1], j) - p(vs[0], j));
        let e2: [f64; 3] = std::array::from_fn(|j| p(vs[2], j) - p(vs[0], j));
        let c = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let nr = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        if nr == 0.0 || !nr.is_finite() {
            return Err(PolytopeError::Numerical("degenerate triangle".into()));
        }
        out.iter_mut().zip(c).for_each(|(o, x)| *o = x / nr);
        return Ok(());
    }
    if d == 4 {
        // generalised cross product: nᵢ = (−1)ⁱ det(E without column i), E the 3 × 4 edges
        // the points read once as arrays (through the closure, each entry was a bounds
        // check and the nested from_fn a call per row: 4 % of a 4-D polar hull)
        let x = |v: u32| -> &[f64; 4] {
            pts[v as usize * 4..v as usize * 4 + 4]
                .try_into()
                .expect("4 coordinates")
        };
        let x0 = x(vs[0]);
        let mut e = [[0.0; 4]; 3];
        for (er, &v) in e.iter_mut().zip(&vs[1..4]) {
            let xr = x(v);
            for j in 0..4 {
                er[j] = xr[j] - x0[j];
            }
        }
        let det3 = |c0: usize, c1: usize, c2: usize| {
            e[0][c0] * (e[1][c1] * e[2][c2] - e[1][c2] * e[2][c1])
                - e[0][c1] * (e[1][c0] * e[2][c2] - e[1][c2] * e[2][c0])
                + e[0][c2] * (e[1][c0] * e[2][c1] - e[1][c1] * e[2][c0])
        };
        let c = [det3(1, 2, 3), -det3(0, 2, 3), det3(0, 1, 3), -det3(0, 1, 2)];
        let nr = c.iter().map(|x| x * x).sum::<f64>().sqrt();
        if nr == 0.0 || !nr.is_finite() {
            return Err(PolytopeError::Numerical("degenerate simplex".into()));
        }
        out.iter_mut().zip(c).for_each(|(o, x)| *o = x / nr);
        return Ok(());
    }
    // buffers sized to the dimension, so the loops' bounds are known (the operations are the
    // same; 0.94–1.00 of the time on the clean 6-D fixtures)
    match d {
        5 => householder_normal::<5>(pts, d, vs, out),
        6 => householder_normal::<6>(pts, d, vs, out),
        7 => householder_normal::<7>(pts, d, vs, out),
        8 => householder_normal::<8>(pts, d, vs, out),
        _ => householder_normal::<MAX_DIM>(pts, d, vs, out),
    }
}

/// The unit normal through the d ≤ M points `vs` by Householder QR, in buffers of M.
#[allow(clippy::needless_range_loop)] // Householder QR reads clearest with explicit indices
fn householder_normal<const M: usize>(
    pts: &[f64],
    d: usize,
    vs: &[u32],
    out: &mut [f64],
) -> Result<()> {
    let p = |v: u32, j: usize| pts[v as usize * d + j];
    // a[r][c]: row r (coordinate), column c (edge)
    let m = d - 1;
    let mut a = [[0.0f64; M]; M];
    for c in 0..m {
        for r in 0..d {
            a[r][c] = p(vs[c + 1], r) - p(vs[0], r);
        }
    }
    let mut refl = [[0.0f64; M]; M];
    for c in 0..m {
        let norm: f64 = (c..d).map(|r| a[r][c] * a[r][c]).sum::<f64>().sqrt();
        if norm == 0.0 || !norm.is_finite() {
            return Err(PolytopeError::Numerical("degenerate simplex".into()));
        }
        let alpha = if a[c][c] > 0.0 { -norm } else { norm };
        let v = &mut refl[c];
        for r in c..d {
            v[r] = a[r][c];
        }
        v[c] -= alpha;
        let vn: f64 = (c..d).map(|r| v[r] * v[r]).sum::<f64>().sqrt();
        for x in v[c..d].iter_mut() {
            *x /= vn;
        }
        let v = refl[c];
        for cc in c + 1..m {
            let dot: f64 = (c..d).map(|r| v[r] * a[r][cc]).sum();
            for r in c..d {
                a[r][cc] -= 2.0 * dot * v[r];
            }
        }
    }
    // Q e_{d-1} = H_0 H_1 … H_{m-1} e_{d-1}
    let mut q = [0.0f64; M];
    q[d - 1] = 1.0;
    for c in (0..m).rev() {
        let v = &refl[c];
        let dot: f64 = (c..d).map(|r| v[r] * q[r]).sum();
        for r in c..d {
            q[r] -= 2.0 * dot * v[r];
        }
    }
    let nr: f64 = q[..d].iter().map(|x| x * x).sum::<f64>().sqrt();
    out.iter_mut().zip(&q[..d]).for_each(|(o, x)| *o = x / nr);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_centre() {
        let pts = [0., 0., 1., 0., 1., 1., 0., 1., 0.5, 0.5];
        let h = quickhull(&pts, 2, &[0, 1, 2], 1e-12, Check::DroppedOrphans).unwrap();
        assert_eq!(h.len(), 4);
        for f in 0..h.len() {
            for p in 0..5 {
                let x = &pts[p * 2..p * 2 + 2];
                let dist: f64 =
                    h.normal(f).iter().zip(x).map(|(a, b)| a * b).sum::<f64>() - h.offsets[f];
                assert!(dist <= 1e-12);
            }
        }
    }

    #[test]
    fn normal_general_dim_matches_cross_product() {
        // the 4-D routine on a hyperplane x3 = 0 through 4 points
        let pts = [
            0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0.,
        ];
        let mut n = [0.0; 4];
        plane_normal(&pts, 4, &[0, 1, 2, 3], &mut n).unwrap();
        assert!((n[3].abs() - 1.0).abs() < 1e-15 && n[0].abs() + n[1].abs() + n[2].abs() < 1e-15);
    }
}
