//! Volume, exactly (no sampling), from a simplicial triangulation of the boundary.
//!
//! Quickhull's boundary of the vertices is a set of (n − 1)-simplices F with outward normals
//! that partition the boundary; with c strictly inside, the cones conv(c, F) partition the
//! polytope, so vol P = Σ_F |det[v₁ − c, …, vₙ − c]| / n!. Coplanar vertices only split a
//! facet into more simplices, which changes no sum, so heavily degenerate sets (many
//! vertices per facet) are measured as accurately as simple ones. The sum is the volume of
//! quickhull's hull, which differs from the vertices' hull only by points within its
//! distance tolerance of a facet: a relative error of order `DIST_TOL`.
//!
//! An earlier version recursed over faces found by a vertex–facet incidence test with a
//! tolerance. On a polygon whose edges turn by tiny angles (the 2-D tube of the paper car,
//! 204 vertices), a vertex lay within that tolerance of its neighbour's edge line, the edge
//! looked two-dimensional and was skipped: the area came out 12 % low. A triangulation has no
//! incidence to decide. 0 for flat and empty sets.

use super::affine::affine_frame;
use super::error::Result;
use super::hull::simplicial_hull;
use super::polytope::Polytope;
use super::quickhull::Check;
use super::tolerance::{point_scale, DIST_TOL};
use nalgebra::DMatrix;

impl Polytope {
    /// n-dimensional volume (0 for the empty set and for flat sets).
    pub fn volume(&self) -> Result<f64> {
        let c = self.canonical()?;
        let n = self.dim();
        if c.is_empty() || c.affine_dim() < n {
            return Ok(0.0);
        }
        let v = &c.vertices;
        if n == 1 {
            return Ok(v.max() - v.min());
        }
        // box-normalised coordinates z = D⁻¹(x − m), so that a set of extents 1e4 × 1e-4 gets
        // a meaningful distance tolerance; vol(P) = det(D) · vol(D⁻¹(P − m))
        let (lo, hi) = self.box_hull()?;
        let half = (&hi - &lo) / 2.0;
        let mid = (&hi + &lo) / 2.0;
        let det_d: f64 = half.iter().product();
        let k = v.ncols();
        let z = DMatrix::from_fn(n, k, |i, j| (v[(i, j)] - mid[i]) / half[i]);
        let tol = DIST_TOL * point_scale(z.iter());
        let frame = affine_frame(&z, tol);
        if frame.rank() < n {
            return Ok(0.0);
        }
        let pts: Vec<f64> = (0..k)
            .flat_map(|j| z.column(j).iter().copied().collect::<Vec<_>>())
            .collect();
        let (hull, _) = simplicial_hull(&pts, n, &frame.simplex, tol, Check::AllPoints)?;
        let centre = &hull.interior;
        let fact: f64 = (1..=n).map(|x| x as f64).product();
        let mut m = DMatrix::zeros(n, n);
        let mut total = 0.0;
        for f in 0..hull.len() {
            for (col, &p) in hull.facet_verts(f).iter().enumerate() {
                for i in 0..n {
                    m[(i, col)] = pts[p as usize * n + i] - centre[i];
                }
            }
            total += m.determinant().abs();
        }
        Ok(total / fact * det_d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn volumes_of_simple_shapes() {
        let sq = Polytope::boxed(&[0., 0.], &[2., 3.]).unwrap();
        assert!((sq.volume().unwrap() - 6.0).abs() < 1e-12);
        // a triangle with its edge midpoints: the midpoints are not vertices, the area is 1/2
        let t =
            DMatrix::from_column_slice(2, 6, &[0., 0., 1., 0., 0., 1., 0.5, 0., 0.5, 0.5, 0., 0.5]);
        assert!((Polytope::from_points(t).unwrap().volume().unwrap() - 0.5).abs() < 1e-12);
        let flat = Polytope::boxed(&[0., 0., 1.], &[1., 1., 1.]).unwrap();
        assert_eq!(flat.volume().unwrap(), 0.0);
        assert_eq!(Polytope::empty(3).volume().unwrap(), 0.0);
    }
}
