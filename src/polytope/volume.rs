//! Volume, exactly (no sampling) from the canonical form's vertex–facet incidence.
//!
//! For a k-dimensional face F with vertex set S and a point c in its relative interior,
//! vol_k(F) = (1/k) Σ_T dist(c, aff T) · vol_{k−1}(T) over its (k−1)-faces T, which are the
//! sets S ∩ V_j (V_j the vertices of facet j) of affine dimension k − 1; a face with k + 1
//! vertices is a simplex, vol = √det(Gram)/k!. The recursion is a triangulation of the
//! boundary that never re-decides coplanarity numerically: it uses the incidence the
//! conversion already established, so heavily degenerate sets (many vertices per facet)
//! are measured as accurately as simple ones. 0 for flat and empty sets.

use super::error::Result;
use super::polytope::Polytope;
use super::tolerance::RANK_TOL;
use nalgebra::{DMatrix, DVector};

/// A row is incident to a vertex when its residual is within this (relative to the scale).
const INCIDENCE_TOL: f64 = 1e-9;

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
        // work in box-normalised coordinates z = D⁻¹(x − m), so that a set of extents 1e4 × 1e-4
        // gets meaningful incidence tests; vol(P) = det(D) · vol(D⁻¹(P − m))
        let (lo, hi) = self.box_hull()?;
        let half = (&hi - &lo) / 2.0;
        let mid = (&hi + &lo) / 2.0;
        let det_d: f64 = half.iter().product();
        let verts: Vec<DVector<f64>> = v
            .column_iter()
            .map(|x| (x - &mid).component_div(&half))
            .collect();
        let scale = 1.0;
        let h = &c.h;
        let mut vert_facets: Vec<Vec<usize>> = vec![Vec::new(); verts.len()];
        for i in 0..h.n_ineq() {
            // aᵀx ≤ b  ⇔  (D a)ᵀ z ≤ b − aᵀm, renormalised
            let az = h.a.row(i).transpose().component_mul(&half);
            let bz = h.b[i] - h.a.row(i).dot(&mid.transpose());
            let nr = az.norm();
            for (k, z) in verts.iter().enumerate() {
                if ((az.dot(z) - bz) / nr).abs() <= INCIDENCE_TOL {
                    vert_facets[k].push(i);
                }
            }
        }
        let all: Vec<usize> = (0..verts.len()).collect();
        let ctx = Ctx {
            verts: &verts,
            vert_facets: &vert_facets,
            scale,
        };
        Ok(ctx.face_volume(&all, n) * det_d)
    }
}

struct Ctx<'a> {
    verts: &'a [DVector<f64>],
    vert_facets: &'a [Vec<usize>],
    scale: f64,
}

impl Ctx<'_> {
    /// k-volume of the face with vertices `s` (affine dimension k).
    fn face_volume(&self, s: &[usize], k: usize) -> f64 {
        if k == 0 {
            return 1.0;
        }
        let base = &self.verts[s[0]];
        if s.len() == k + 1 {
            let e = DMatrix::from_fn(base.len(), k, |i, j| self.verts[s[j + 1]][i] - base[i]);
            let gram = e.transpose() * &e;
            let fact: f64 = (1..=k).map(|x| x as f64).product();
            return gram.determinant().max(0.0).sqrt() / fact;
        }
        let mut c = DVector::zeros(base.len());
        for &i in s {
            c += &self.verts[i];
        }
        c /= s.len() as f64;
        // candidate sub-faces: facets sharing at least k vertices with s (and not all of them)
        let mut shared: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
        for &i in s {
            for &f in &self.vert_facets[i] {
                shared.entry(f).or_default().push(i);
            }
        }
        let mut seen: Vec<Vec<usize>> = Vec::new();
        let mut total = 0.0;
        for t in shared.into_values() {
            if t.len() < k || t.len() == s.len() || seen.contains(&t) {
                continue;
            }
            let Some((dist, dim)) = self.distance_to_flat(&c, &t) else {
                continue;
            };
            if dim != k - 1 {
                continue;
            }
            total += dist * self.face_volume(&t, k - 1) / k as f64;
            seen.push(t);
        }
        total
    }

    /// Distance from c to the affine hull of the vertices t, and that hull's dimension.
    fn distance_to_flat(&self, c: &DVector<f64>, t: &[usize]) -> Option<(f64, usize)> {
        let t0 = &self.verts[t[0]];
        let mut basis: Vec<DVector<f64>> = Vec::new();
        for &i in &t[1..] {
            let mut r = &self.verts[i] - t0;
            for _ in 0..2 {
                for b in &basis {
                    let p = b.dot(&r);
                    r.axpy(-p, b, 1.0);
                }
            }
            let nr = r.norm();
            if nr > RANK_TOL * self.scale {
                basis.push(r / nr);
            }
        }
        let mut r = c - t0;
        for _ in 0..2 {
            for b in &basis {
                let p = b.dot(&r);
                r.axpy(-p, b, 1.0);
            }
        }
        Some((r.norm(), basis.len()))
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
