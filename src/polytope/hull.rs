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
use super::facets::{extreme_points, full_rank, merge, MergedFacets};
use super::hrep::HRep;
use super::quickhull::{quickhull, Check, SimplicialHull};
use super::tolerance::{point_scale, DIST_TOL};
use nalgebra::{DMatrix, DVector};

/// Two facet normals closer than this (componentwise) with offsets within the distance
/// tolerance are one facet split by a sliver simplex (facets 1e-9 rad apart stay distinct).
const SAME_NORMAL: f64 = 1e-10;

/// How many times quickhull is retried with a 10× larger tolerance after a numerical failure.
const RETRIES: usize = 3;

/// Quickhull plus merging on full-dimensional reduced points (row-major, dimension r ≥ 2),
/// retrying with larger tolerances if the ridge matching breaks.
pub fn full_hull(
    pts: &[f64],
    r: usize,
    simplex: &[usize],
    tol: f64,
    check: Check,
) -> Result<(SimplicialHull, MergedFacets)> {
    let (h, t) = simplicial_hull(pts, r, simplex, tol, check)?;
    let m = merge(&h, pts, t);
    Ok((h, m))
}

/// Quickhull alone (for callers that use its simplices, not the facets), with the retries of
/// [`full_hull`]; also gives the tolerance that succeeded.
pub fn simplicial_hull(
    pts: &[f64],
    r: usize,
    simplex: &[usize],
    tol: f64,
    check: Check,
) -> Result<(SimplicialHull, f64)> {
    let mut t = tol;
    let mut last = None;
    for _ in 0..=RETRIES {
        match quickhull(pts, r, simplex, t, check) {
            Ok(h) => return Ok((h, t)),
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
    hull_with(points, Check::DroppedOrphans)
}

/// [`hull_of_points`] whose quickhull checks every point against the finished hull and
/// re-inserts lost ones ([`Check::AllPoints`]).
pub fn hull_of_points_checked(points: &DMatrix<f64>) -> Result<Canonical> {
    hull_with(points, Check::AllPoints)
}

fn hull_with(points: &DMatrix<f64>, check: Check) -> Result<Canonical> {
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
            let (_, m) = full_hull(&reduced, r, &frame.simplex, tol, check)?;
            let rows = facet_rows(&m, &reduced, r, tol);
            // vertices from the kept facets: a point is one iff their normals through it span R^r
            let mut incident: Vec<Vec<usize>> = vec![Vec::new(); k];
            for (i, (_, mem)) in rows.iter().enumerate() {
                for &p in mem {
                    incident[p as usize].push(i);
                }
            }
            let v: Vec<usize> = extreme_points(&m, k)
                .iter()
                .map(|&p| p as usize)
                .filter(|&p| {
                    let normals_at = incident[p].iter().map(|&i| m.normal(rows[i].0));
                    full_rank(normals_at, r)
                })
                .collect();
            let normals: Vec<Vec<f64>> = rows.iter().map(|(g, _)| m.normal(*g).to_vec()).collect();
            // offsets over all points of the facet, absorbed ones included (all inside)
            let offsets: Vec<f64> = rows
                .iter()
                .zip(&normals)
                .map(|((_, mem), nr)| {
                    mem.iter()
                        .map(|&p| {
                            let x = &reduced[p as usize * r..(p as usize + 1) * r];
                            nr.iter().zip(x).map(|(a, b)| a * b).sum::<f64>()
                        })
                        .fold(f64::NEG_INFINITY, f64::max)
                })
                .collect();
            (normals, offsets, v)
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

/// The merged facets that are facets of the polytope: a group that is a degenerate simplex
/// (points in a ridge) is dropped, and so is a lone sliver simplex lying in the plane of a
/// larger facet it shares points with (that facet, split by the sliver's inaccurate normal),
/// as well as a second group with the same fitted plane.
/// Returns each kept group with its points, including those of the groups it absorbed.
fn facet_rows(m: &MergedFacets, pts: &[f64], r: usize, tol: f64) -> Vec<(usize, Vec<u32>)> {
    let k = pts.len() / r;
    let mut groups_of: Vec<Vec<usize>> = vec![Vec::new(); k];
    // only merged groups (more than r points) can host a sliver or be a split facet's twin
    for g in 0..m.len() {
        let mem = m.members(g);
        if mem.len() > r {
            for &p in mem {
                groups_of[p as usize].push(g);
            }
        }
    }
    let on_plane = |big: usize, small: usize| {
        m.members(small).iter().all(|&p| {
            let x = &pts[p as usize * r..(p as usize + 1) * r];
            let d: f64 =
                m.normal(big).iter().zip(x).map(|(a, b)| a * b).sum::<f64>() - m.offsets[big];
            d.abs() <= tol
        })
    };
    // into[g]: the group that takes g's points (g itself when kept, None when dropped)
    let ng = m.len();
    let mut into: Vec<Option<usize>> = vec![None; ng];
    for g in 0..ng {
        if m.members(g).len() <= r {
            let host = m
                .members(g)
                .iter()
                .flat_map(|&p| groups_of[p as usize].iter())
                .copied()
                .find(|&big| big != g && m.members(big).len() > r && on_plane(big, g));
            if let Some(big) = host {
                into[g] = Some(big);
                continue;
            }
            if !spans_hyperplane(pts, r, m.members(g)) {
                continue; // a degenerate simplex in a ridge: its points are on other facets
            }
        }
        // twins from a split facet share points: look among the merged groups through g's points
        let twin = (m.members(g).len() > r)
            .then(|| {
                m.members(g)
                    .iter()
                    .flat_map(|&p| groups_of[p as usize].iter())
                    .copied()
                    .filter(|&o| o < g && into[o] == Some(o))
                    .find(|&o| {
                        (m.offsets[o] - m.offsets[g]).abs() <= tol
                            && m.normal(o)
                                .iter()
                                .zip(m.normal(g))
                                .all(|(a, b)| (a - b).abs() <= SAME_NORMAL)
                    })
            })
            .flatten();
        into[g] = Some(twin.unwrap_or(g));
    }
    let mut points: Vec<Vec<u32>> = vec![Vec::new(); ng];
    for g in 0..ng {
        if let Some(h) = into[g] {
            // a host is a big group, which is always kept as itself or merged into a twin
            let h = into[h].unwrap_or(h);
            points[h].extend_from_slice(m.members(g));
        }
    }
    (0..ng)
        .filter(|&g| into[g] == Some(g))
        .map(|g| {
            let mut p = std::mem::take(&mut points[g]);
            p.sort_unstable();
            p.dedup();
            (g, p)
        })
        .collect()
}

/// Do the d points `idx` (a simplex of the hull) span a (d − 1)-flat?
fn spans_hyperplane(pts: &[f64], d: usize, idx: &[u32]) -> bool {
    let p = |i: u32| &pts[i as usize * d..(i as usize + 1) * d];
    let base = p(idx[0]);
    let diffs: Vec<Vec<f64>> = idx[1..]
        .iter()
        .map(|&i| {
            let v: Vec<f64> = p(i).iter().zip(base).map(|(a, b)| a - b).collect();
            let nr = v
                .iter()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt()
                .max(f64::MIN_POSITIVE);
            v.iter().map(|x| x / nr).collect()
        })
        .collect();
    super::facets::rank_at_least(diffs.iter().map(|v| v.as_slice()), d, d - 1)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_segments_and_squares_in_any_ambient_dimension() {
        let p = DMatrix::from_column_slice(3, 2, &[1., 2., 3., 1., 2., 3.]);
        let c = hull_of_points(&p).unwrap();
        assert_eq!(
            (c.affine_dim(), c.vertices.ncols(), c.h.n_ineq(), c.h.n_eq()),
            (0, 1, 0, 3)
        );
        let s = DMatrix::from_column_slice(3, 3, &[0., 0., 0., 0.5, 0.5, 0.5, 1., 1., 1.]);
        let c = hull_of_points(&s).unwrap();
        assert_eq!(
            (c.affine_dim(), c.vertices.ncols(), c.h.n_ineq(), c.h.n_eq()),
            (1, 2, 2, 2)
        );
        for i in 0..2 {
            assert!((c.h.a.row(i).norm() - 1.0).abs() < 1e-15);
        }
        assert!(hull_of_points(&DMatrix::zeros(4, 0)).unwrap().is_empty());
        let bad = DMatrix::from_column_slice(2, 1, &[f64::NAN, 0.]);
        assert!(matches!(
            hull_of_points(&bad),
            Err(PolytopeError::NonFinite(_))
        ));
    }
}
