//! Volume by triangulation: the hull of the vertices is cut into the simplices
//! conv(c, F) of an interior point c and each simplicial boundary facet F, and
//! vol = Σ |det(F − c)| / n!. Exact up to rounding (no sampling); 0 for lower-dimensional sets.

use super::error::Result;
use super::hull::full_hull;
use super::polytope::Polytope;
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
        let frame = super::affine::affine_frame(v, DIST_TOL * point_scale(v.iter()));
        let pts: Vec<f64> = v.as_slice().to_vec(); // columns are points: row-major
        let (hull, _) = full_hull(&pts, n, &frame.simplex, DIST_TOL * point_scale(v.iter()))?;
        let mut fact = 1.0;
        for k in 2..=n {
            fact *= k as f64;
        }
        let mut m = DMatrix::zeros(n, n);
        let mut total = 0.0;
        for f in 0..hull.len() {
            for (r, &p) in hull.facet_verts(f).iter().enumerate() {
                for j in 0..n {
                    m[(r, j)] = pts[p as usize * n + j] - hull.interior[j];
                }
            }
            total += m.determinant().abs();
        }
        Ok(total / fact)
    }
}
