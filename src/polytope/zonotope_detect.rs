//! Is a polytope a zonotope? Boxes, parallelotopes and every other zonotope given by its
//! vertices or its facets are recognised, so that the operations that are cheap on zonotopes
//! (the long Minkowski sums of an mRPI set) take that path whatever form the user chose.
//!
//! A full-dimensional polytope P is a zonotope c ⊕ Σⱼ[−gⱼ, gⱼ] iff its edges fall into parallel
//! classes of equal vectors ±2gⱼ. The test: edges from the vertex–facet incidence (two vertices
//! whose common facets have rank n − 1), classes by direction, one length per class. The
//! candidate Z is then **verified**, not trusted:
//!
//! * Z ⊆ P: h_Z(aᵢ) = aᵢ·c + Σⱼ|aᵢ·gⱼ| ≤ bᵢ for every facet of P (exact support function);
//! * P ⊆ Z: every vertex v of P equals the vertex c + Σⱼ σⱼgⱼ of Z in a direction d inside v's
//!   normal cone (the sum of its facet normals), σⱼ = sign(d·gⱼ).
//!
//! Both within [`DETECT_TOL`]·scale. The zonotope returned adds an axis box of that radius,
//! so it contains P for certain, and lies within √n·[`DETECT_TOL`]·scale of it (Hausdorff).

use super::error::Result;
use super::facets::rank_at_least;
use super::polytope::Polytope;
use super::tolerance::point_scale;
use super::zonotope::Zonotope;
use nalgebra::{DMatrix, DVector};

/// Relative tolerance of the recognition (facet offsets and vertex positions). Looser than
/// the conversion's accuracy (about 1e-12), far tighter than any disturbance description.
pub const DETECT_TOL: f64 = 1e-9;

/// Polytopes with more vertices than this are not examined (the edge test is quadratic).
pub const DETECT_MAX_VERTICES: usize = 20_000;

impl Polytope {
    /// The zonotope this polytope is, within [`DETECT_TOL`], enlarged to contain it: `None` if
    /// it is not one (or is flat, empty or too large to examine).
    pub fn as_zonotope(&self) -> Result<Option<Zonotope>> {
        let n = self.dim();
        if self.is_empty()? || self.affine_dim()? != Some(n) {
            return Ok(None);
        }
        let c = self.canonical()?;
        let v = &c.vertices;
        let k = v.ncols();
        if !(2..=DETECT_MAX_VERTICES).contains(&k) {
            return Ok(None);
        }
        let scale = point_scale(v.iter());
        let tol = DETECT_TOL * scale;
        let (a, b) = (&c.h.a, &c.h.b);
        // central symmetry about the vertex centroid
        let centre = v.column_sum() / k as f64;
        let verts: Vec<DVector<f64>> = v.column_iter().map(|x| x.into_owned()).collect();
        for x in &verts {
            let mirror = 2.0 * &centre - x;
            if !verts.iter().any(|y| (y - &mirror).amax() <= tol) {
                return Ok(None);
            }
        }
        // facets through each vertex
        let on: Vec<Vec<usize>> = verts
            .iter()
            .map(|x| {
                (0..a.nrows())
                    .filter(|&i| (a.row(i).dot(&x.transpose()) - b[i]).abs() <= tol)
                    .collect()
            })
            .collect();
        // edges and their parallel classes
        let mut gens: Vec<DVector<f64>> = Vec::new();
        for i in 0..k {
            for j in i + 1..k {
                let common: Vec<Vec<f64>> = on[i]
                    .iter()
                    .filter(|f| on[j].contains(f))
                    .map(|&f| a.row(f).iter().copied().collect())
                    .collect();
                if common.len() + 1 < n
                    || !rank_at_least(common.iter().map(|r| r.as_slice()), n, n - 1)
                {
                    continue;
                }
                let mut e = (&verts[j] - &verts[i]) * 0.5;
                // one sign per class: the first clearly non-zero coordinate positive
                if let Some(s) = e.iter().find(|x| x.abs() > tol) {
                    if *s < 0.0 {
                        e = -e;
                    }
                }
                let en = e.norm();
                match gens.iter().find(|g| {
                    let cos = g.dot(&e) / (g.norm() * en);
                    cos > 1.0 - 1e-12
                }) {
                    Some(g) if (g - &e).amax() <= tol => {}
                    Some(_) => return Ok(None), // parallel edges of different lengths
                    None => gens.push(e),
                }
            }
        }
        if gens.len() < n {
            return Ok(None);
        }
        let g = DMatrix::from_fn(n, gens.len(), |i, j| gens[j][i]);
        // Z ⊆ P
        for i in 0..a.nrows() {
            let r = a.row(i).transpose();
            let h = r.dot(&centre) + (g.transpose() * &r).abs().sum();
            if h > b[i] + tol * r.norm() {
                return Ok(None);
            }
        }
        // P ⊆ Z: each vertex is Z's vertex in a direction inside its normal cone
        for (x, facets) in verts.iter().zip(&on) {
            let d: DVector<f64> = facets
                .iter()
                .fold(DVector::zeros(n), |s, &f| s + a.row(f).transpose());
            let proj = g.transpose() * &d;
            if proj.iter().any(|p| p.abs() <= 1e-12 * d.norm() * scale) {
                return Ok(None);
            }
            let corner = &centre + &g * proj.map(f64::signum);
            if (&corner - x).amax() > tol {
                return Ok(None);
            }
        }
        // contain P for certain: add the box of the recognition tolerance
        let mut full = DMatrix::zeros(n, gens.len() + n);
        full.view_mut((0, 0), (n, gens.len())).copy_from(&g);
        for i in 0..n {
            full[(i, gens.len() + i)] = tol;
        }
        // the box's generators merge with parallel ones (all of them, for a box)
        Ok(Some(Zonotope::new(centre, full)?.compact()))
    }
}

/// The number of distinct edge directions of a full-dimensional polytope (0 if flat or empty):
/// what the size bound of a Minkowski sum of its linear images counts.
pub(crate) fn edge_directions(p: &Polytope) -> Result<usize> {
    let n = p.dim();
    if p.is_empty()? || p.affine_dim()? != Some(n) {
        return Ok(0);
    }
    let c = p.canonical()?;
    let v = &c.vertices;
    let tol = DETECT_TOL * point_scale(v.iter());
    let on: Vec<Vec<usize>> = v
        .column_iter()
        .map(|x| {
            (0..c.h.a.nrows())
                .filter(|&i| (c.h.a.row(i).dot(&x.transpose()) - c.h.b[i]).abs() <= tol)
                .collect()
        })
        .collect();
    let mut dirs: Vec<DVector<f64>> = Vec::new();
    for i in 0..v.ncols() {
        for j in i + 1..v.ncols() {
            let common: Vec<Vec<f64>> = on[i]
                .iter()
                .filter(|f| on[j].contains(f))
                .map(|&f| c.h.a.row(f).iter().copied().collect())
                .collect();
            if common.len() + 1 < n || !rank_at_least(common.iter().map(|r| r.as_slice()), n, n - 1)
            {
                continue;
            }
            let e = (v.column(j) - v.column(i)).normalize();
            if !dirs.iter().any(|d| d.dot(&e).abs() > 1.0 - 1e-12) {
                dirs.push(e);
            }
        }
    }
    Ok(dirs.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_parallelotopes_and_zonotopes_are_recognised_and_others_are_not() {
        let bx = Polytope::boxed(&[-0.1, -0.2, -0.05], &[0.1, 0.2, 0.05]).unwrap();
        let z = bx.as_zonotope().unwrap().expect("a box");
        assert_eq!(z.n_generators(), 3);
        assert!((z.interval_radius()[1] - 0.2).abs() < 1e-8);
        // a hexagon (a 2-D zonotope with 3 generators), given by its vertices
        let g = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.5, 0.0, 1.0, 0.7]);
        let hex = Zonotope::new(DVector::from_vec(vec![0.3, -0.2]), g).unwrap();
        let p = Polytope::from_points(
            hex.to_polytope(&Default::default())
                .unwrap()
                .vertices()
                .unwrap()
                .clone(),
        )
        .unwrap();
        let found = p.as_zonotope().unwrap().expect("a hexagon");
        let d = DVector::from_vec(vec![0.3, 0.9]);
        assert!((found.support(&d).unwrap().0 - hex.support(&d).unwrap().0).abs() < 1e-8);
        // a triangle and a non-zonotope symmetric octagon are not
        let tri =
            Polytope::from_rows(2, &[vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 1.0]]).unwrap();
        assert!(tri.as_zonotope().unwrap().is_none());
        let oct: Vec<Vec<f64>> = (0..8)
            .map(|k| {
                let t = k as f64 * std::f64::consts::PI / 4.0;
                let r = if k % 2 == 0 { 1.0 } else { 1.3 };
                vec![r * t.cos(), r * t.sin()]
            })
            .collect();
        // symmetric, and in 2-D every symmetric polygon is a zonotope: recognised
        assert!(Polytope::from_rows(2, &oct)
            .unwrap()
            .as_zonotope()
            .unwrap()
            .is_some());
        // a symmetric 3-D octahedron is not a zonotope
        let octa = Polytope::from_rows(
            3,
            &[
                vec![1.0, 0.0, 0.0],
                vec![-1.0, 0.0, 0.0],
                vec![0.0, 1.0, 0.0],
                vec![0.0, -1.0, 0.0],
                vec![0.0, 0.0, 1.0],
                vec![0.0, 0.0, -1.0],
            ],
        )
        .unwrap();
        assert!(octa.as_zonotope().unwrap().is_none());
    }
}
