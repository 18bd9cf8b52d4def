//! From the simplicial boundary of quickhull to the facets and vertices of the polytope.
//!
//! Two adjacent simplices lie in one facet when each one's vertex opposite their shared ridge
//! lies within `tol` of the other's hyperplane; connected groups of such simplices (union–find)
//! are the polytope's facets. A merged facet's normal is the normalised sum of its members'
//! normals and its offset is the largest `normal · v` over its points, so every input point
//! satisfies every facet to within `tol`. A hull point is a **vertex** iff the normals of the
//! facets through it span R^d (test with [`RANK_TOL`]): a face centre lies on one facet, an
//! edge midpoint of a cube on two, and neither is returned.
//!
//! The merge rule is strict (both opposite vertices on the other plane), so a sliver simplex's
//! inaccurate normal cannot merge different facets; looser rules were tried and lose vertices
//! in the degenerate duals of vertex enumeration. A facet that a sliver splits in two is
//! repaired where the H-form of a point set is built ([`super::hull`]).

use super::quickhull::SimplicialHull;
use super::tolerance::RANK_TOL;

/// The facets of a full-dimensional hull, in the hull's own coordinates. (Stored flat, not a
/// vector per facet: a hull of thousands of simplicial facets made two allocations each.)
#[derive(Debug, Clone)]
pub struct MergedFacets {
    /// The dimension d.
    pub dim: usize,
    /// Unit outward normals, d per facet: facet g's is `normals[g·d .. (g + 1)·d]`.
    pub normals: Vec<f64>,
    /// Offsets: facet g is normal(g) · x ≤ offsets[g].
    pub offsets: Vec<f64>,
    /// Point indices lying on each facet (vertices of its simplices), sorted: facet g's are
    /// `members[starts[g] .. starts[g + 1]]`.
    pub members: Vec<u32>,
    /// Where each facet's members start, and their end (one more entry than facets).
    pub starts: Vec<usize>,
}

impl MergedFacets {
    /// Number of facets.
    pub fn len(&self) -> usize {
        self.offsets.len()
    }
    /// True when there are no facets.
    pub fn is_empty(&self) -> bool {
        self.offsets.is_empty()
    }
    /// Unit normal of facet g.
    pub fn normal(&self, g: usize) -> &[f64] {
        &self.normals[g * self.dim..(g + 1) * self.dim]
    }
    /// Sorted point indices on facet g.
    pub fn members(&self, g: usize) -> &[u32] {
        &self.members[self.starts[g]..self.starts[g + 1]]
    }
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[x as usize];
        parent[x as usize] = parent[p as usize];
        x = p;
    }
    x
}

#[inline(always)]
fn dist(pts: &[f64], d: usize, normal: &[f64], offset: f64, p: u32) -> f64 {
    super::quickhull::dot(normal, &pts[p as usize * d..(p as usize + 1) * d]) - offset
}

/// Merge coplanar simplices of `hull` (whose points are `pts`, row-major) into facets.
pub fn merge(hull: &SimplicialHull, pts: &[f64], tol: f64) -> MergedFacets {
    // the dimension as a constant for 2–6-D, as in quickhull's facet construction (the same
    // operations, so the same bits)
    match hull.dim {
        2 => merge_in::<2>(hull, pts, tol),
        3 => merge_in::<3>(hull, pts, tol),
        4 => merge_in::<4>(hull, pts, tol),
        5 => merge_in::<5>(hull, pts, tol),
        6 => merge_in::<6>(hull, pts, tol),
        _ => merge_in::<0>(hull, pts, tol),
    }
}

/// [`merge`] in `D` dimensions, or `hull.dim` of them when `D` is 0.
#[inline(always)]
fn merge_in<const D: usize>(hull: &SimplicialHull, pts: &[f64], tol: f64) -> MergedFacets {
    let d = if D == 0 { hull.dim } else { D };
    let nf = hull.len();
    let mut parent: Vec<u32> = (0..nf as u32).collect();
    for f in 0..nf {
        for j in 0..d {
            let g = hull.nbrs[f * d + j] as usize;
            if g <= f {
                continue;
            }
            let pf = hull.facet_verts(f)[j];
            let slot = (0..d).find(|&s| hull.nbrs[g * d + s] as usize == f);
            let Some(slot) = slot else { continue };
            let pg = hull.facet_verts(g)[slot];
            let coplanar = dist(pts, d, hull.normal(f), hull.offsets[f], pg).abs() <= tol
                && dist(pts, d, hull.normal(g), hull.offsets[g], pf).abs() <= tol;
            if coplanar {
                let (rf, rg) = (find(&mut parent, f as u32), find(&mut parent, g as u32));
                if rf != rg {
                    parent[rf.max(rg) as usize] = rf.min(rg);
                }
            }
        }
    }
    // groups in order of their smallest simplex: deterministic
    let mut group_of = vec![u32::MAX; nf];
    let mut ng = 0usize;
    for f in 0..nf {
        let r = find(&mut parent, f as u32) as usize;
        if group_of[r] == u32::MAX {
            group_of[r] = ng as u32;
            ng += 1;
        }
        group_of[f] = group_of[r];
    }
    // each group's simplices' normals summed, and their vertices (with repeats) side by side
    let mut normals = vec![0.0; ng * d];
    let mut starts = vec![0usize; ng + 1];
    for &gi in &group_of {
        starts[gi as usize + 1] += d;
    }
    for g in 0..ng {
        starts[g + 1] += starts[g];
    }
    let mut members = vec![0u32; starts[ng]];
    let mut fill = starts.clone();
    for (f, &gi) in group_of.iter().enumerate() {
        let gi = gi as usize;
        for (s, &x) in normals[gi * d..(gi + 1) * d].iter_mut().zip(hull.normal(f)) {
            *s += x;
        }
        members[fill[gi]..fill[gi] + d].copy_from_slice(hull.facet_verts(f));
        fill[gi] += d;
    }
    // sorted and deduplicated in place, each group moved down over the repeats before it
    let mut kept = 0usize;
    let mut offsets = Vec::with_capacity(ng);
    for g in 0..ng {
        let (lo, hi) = (starts[g], starts[g + 1]);
        members[lo..hi].sort_unstable();
        let first = kept;
        for i in lo..hi {
            if i == lo || members[i] != members[i - 1] {
                members[kept] = members[i];
                kept += 1;
            }
        }
        starts[g] = first;
        let m = &members[first..kept];
        let n = &mut normals[g * d..(g + 1) * d];
        let nr = n.iter().map(|x| x * x).sum::<f64>().sqrt();
        n.iter_mut().for_each(|x| *x /= nr);
        if m.len() > d {
            // a merged facet: fit its plane to all its points (smallest singular direction of
            // the centred points), as accurate as the facet is wide, not as its thinnest simplex
            if let Some(fit) = fit_normal(pts, d, m) {
                let s: f64 = fit.iter().zip(n.iter()).map(|(a, b)| a * b).sum();
                n.iter_mut().zip(fit).for_each(|(x, y)| *x = y * s.signum());
            }
        }
        let off = m
            .iter()
            .map(|&p| dist(pts, d, n, 0.0, p))
            .fold(f64::NEG_INFINITY, f64::max);
        offsets.push(off);
    }
    starts[ng] = kept;
    members.truncate(kept);
    MergedFacets {
        dim: d,
        normals,
        offsets,
        members,
        starts,
    }
}

/// The extreme points among the `npts` points of a merged hull, sorted: those
/// whose facets' normals span R^d. (Vertex enumeration needs only the facets, so this is not
/// part of [`merge`].)
pub fn extreme_points(m: &MergedFacets, npts: usize) -> Vec<u32> {
    let d = m.dim;
    let mut incident: Vec<Vec<u32>> = vec![Vec::new(); npts];
    for gi in 0..m.len() {
        for &p in m.members(gi) {
            incident[p as usize].push(gi as u32);
        }
    }
    let mut vertices = Vec::new();
    for (p, inc) in incident.iter().enumerate() {
        if inc.len() >= d && full_rank(inc.iter().map(|&g| m.normal(g as usize)), d) {
            vertices.push(p as u32);
        }
    }
    vertices
}

/// Unit normal of the hyperplane best fitting the points `idx` (None if the SVD fails).
fn fit_normal(pts: &[f64], d: usize, idx: &[u32]) -> Option<Vec<f64>> {
    let k = idx.len();
    let mut mean = vec![0.0; d];
    for &p in idx {
        for j in 0..d {
            mean[j] += pts[p as usize * d + j] / k as f64;
        }
    }
    let m = nalgebra::DMatrix::from_fn(k, d, |i, j| pts[idx[i] as usize * d + j] - mean[j]);
    let svd = m.svd(false, true);
    let vt = svd.v_t?;
    let (jmin, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    Some(vt.row(jmin).iter().copied().collect())
}

/// Do the vectors span R^d? Modified Gram–Schmidt (twice) on stack buffers, stopping as soon
/// as rank d is reached; a vector counts when its residual exceeds [`RANK_TOL`] times its norm.
pub fn full_rank<V: AsRef<[f64]>>(vectors: impl Iterator<Item = V>, d: usize) -> bool {
    rank_at_least(vectors, d, d)
}

/// Do the vectors of R^d span a subspace of dimension at least `k`?
pub fn rank_at_least<V: AsRef<[f64]>>(
    vectors: impl Iterator<Item = V>,
    d: usize,
    k: usize,
) -> bool {
    const M: usize = super::quickhull::MAX_DIM;
    assert!(d <= M, "dimension above {M}");
    if k == 0 {
        return true;
    }
    // the small dimensions with their loops unrolled (this test runs once per vertex
    // candidate); the same operations in the same order, so the same decisions
    match d {
        2 => rank_in::<V, 2>(vectors, 2, k),
        3 => rank_in::<V, 3>(vectors, 3, k),
        4 => rank_in::<V, 4>(vectors, 4, k),
        5 => rank_in::<V, 5>(vectors, 5, k),
        6 => rank_in::<V, 6>(vectors, 6, k),
        _ => rank_in::<V, M>(vectors, d, k),
    }
}

/// Modified Gram–Schmidt, twice, in buffers of `M ≥ d` coordinates.
#[inline(always)]
fn rank_in<V: AsRef<[f64]>, const M: usize>(
    vectors: impl Iterator<Item = V>,
    d: usize,
    k: usize,
) -> bool {
    let mut basis = [[0.0f64; M]; M];
    let mut rank = 0;
    for v in vectors {
        let mut r = [0.0f64; M];
        r[..d].copy_from_slice(&v.as_ref()[..d]);
        let n0 = r[..d].iter().map(|x| x * x).sum::<f64>().sqrt();
        if n0 == 0.0 {
            continue;
        }
        for _ in 0..2 {
            for b in &basis[..rank] {
                let c: f64 = b[..d].iter().zip(&r[..d]).map(|(x, y)| x * y).sum();
                r[..d]
                    .iter_mut()
                    .zip(&b[..d])
                    .for_each(|(x, y)| *x -= c * y);
            }
        }
        let nr = r[..d].iter().map(|x| x * x).sum::<f64>().sqrt();
        if nr > RANK_TOL * n0 {
            r[..d].iter_mut().for_each(|x| *x /= nr);
            basis[rank] = r;
            rank += 1;
            if rank == k {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_tests() {
        let e = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        assert!(full_rank(e.iter().map(|v| v.as_slice()), 3));
        assert!(!full_rank(e[..3].iter().map(|v| v.as_slice()), 3));
        assert!(rank_at_least(e[..3].iter().map(|v| v.as_slice()), 3, 2));
        // an angle of 1e-9 rad still counts; one of 1e-12 does not
        let t: f64 = 1e-9;
        let near = [[1.0, 0.0], [t.cos(), t.sin()]];
        assert!(full_rank(near.iter().map(|v| v.as_slice()), 2));
        let t: f64 = 1e-12;
        let same = [[1.0, 0.0], [t.cos(), t.sin()]];
        assert!(!full_rank(same.iter().map(|v| v.as_slice()), 2));
    }
}
