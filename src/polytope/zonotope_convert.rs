//! Exact conversions of a zonotope: facets, vertices, and the 2-D projection polygon.
//!
//! Facets: in its generators' span (dimension r) every facet normal of a zonotope is
//! orthogonal to r − 1 linearly independent generators, and ±ν gives the facets
//! νᵀx ≤ νᵀc + Σⱼ |νᵀgⱼ|. After merging parallel generators there are at most C(m, r − 1)
//! normals, which is checked against [`ZonotopeLimits::max_facets`] before any work; the
//! vertices then come from the exact H-form by the polar hull of `super::venum`.
//!
//! 2-D projection: the projected generators, turned into the upper half-plane and sorted by
//! angle, are the edges of the polygon in counter-clockwise order (exact, O(m log m)).

use super::affine::AffineFrame;
use super::canonical::Canonical;
use super::error::{PolytopeError, Result};
use super::hrep::HRep;
use super::hull::lift_rows;
use super::polytope::Polytope;
use super::venum::canonical_from_h;
use super::zonotope::Zonotope;
use super::zonotope_volume::binomial;
use nalgebra::{DMatrix, DVector};

/// Size limits of exact zonotope conversion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZonotopeLimits {
    /// Largest number of candidate facet normals, C(m, r − 1), that will be enumerated.
    pub max_facets: usize,
}

impl Default for ZonotopeLimits {
    fn default() -> Self {
        Self {
            max_facets: 200_000,
        }
    }
}

impl Zonotope {
    /// Exact polytope (minimal H and V), or `Err(TooLarge)` past the limit.
    pub fn to_polytope(&self, limits: &ZonotopeLimits) -> Result<Polytope> {
        let n = self.dim();
        let z = self.compact();
        let g = z.generators();
        let m = g.ncols();
        // span of the generators: orthonormal U (n × r)
        let frame = generator_frame(&z);
        let r = frame.rank();
        if r == 0 {
            return Polytope::point(z.center().as_slice());
        }
        let needed = usize::try_from(binomial(m, r - 1)).unwrap_or(usize::MAX);
        if needed > limits.max_facets {
            return Err(PolytopeError::TooLarge {
                what: format!("exact H-form of a {n}-D zonotope with {m} generators"),
                needed,
                limit: limits.max_facets,
            });
        }
        let gr = frame.basis.transpose() * g; // r × m
        let normals = facet_normals(&gr, r);
        let mut rows: Vec<Vec<f64>> = Vec::with_capacity(2 * normals.len());
        let mut offs = Vec::with_capacity(2 * normals.len());
        for nu in &normals {
            let half: f64 = (0..m)
                .map(|j| (0..r).map(|i| nu[i] * gr[(i, j)]).sum::<f64>().abs())
                .sum();
            rows.push(nu.clone());
            offs.push(half);
            rows.push(nu.iter().map(|x| -x).collect());
            offs.push(half);
        }
        let (a, b) = lift_rows(&frame, &rows, &offs);
        let (ae, be) = Canonical::equalities_of(&frame);
        let h = HRep::with_equalities(a, b, ae, be)?;
        let c = canonical_from_h(&h)?;
        Ok(Polytope::from_canonical(n, c))
    }

    /// Exact polygon of the projection onto coordinates (i, j), counter-clockwise, as the
    /// columns of a 2 × k matrix (k = 1 for a point, 2 for a segment).
    pub fn projection_polygon(&self, i: usize, j: usize) -> Result<DMatrix<f64>> {
        let n = self.dim();
        if i >= n || j >= n || i == j {
            return Err(PolytopeError::InvalidArgument(format!(
                "projection axes ({i}, {j}) for dimension {n}"
            )));
        }
        let mut p = DMatrix::zeros(2, self.n_generators());
        for (k, g) in self.generators().column_iter().enumerate() {
            p[(0, k)] = g[i];
            p[(1, k)] = g[j];
        }
        let c = [self.center()[i], self.center()[j]];
        let z2 = Zonotope::new(DVector::from_column_slice(&c), p)?.compact();
        let g = z2.generators();
        let mut edges: Vec<[f64; 2]> = g
            .column_iter()
            .map(|v| {
                let (x, y) = (v[0], v[1]);
                if y < 0.0 || (y == 0.0 && x < 0.0) {
                    [-x, -y]
                } else {
                    [x, y]
                }
            })
            .collect();
        edges.sort_by(|a, b| a[1].atan2(a[0]).total_cmp(&b[1].atan2(b[0])));
        let mut start = [c[0], c[1]];
        for e in &edges {
            start[0] -= e[0];
            start[1] -= e[1];
        }
        let k = edges.len();
        if k == 0 {
            return Ok(DMatrix::from_column_slice(2, 1, &c));
        }
        let mut out = DMatrix::zeros(2, 2 * k);
        let mut cur = start;
        for (s, e) in edges.iter().chain(edges.iter()).enumerate() {
            out[(0, s)] = cur[0];
            out[(1, s)] = cur[1];
            let sign = if s < k { 2.0 } else { -2.0 };
            cur[0] += sign * e[0];
            cur[1] += sign * e[1];
        }
        if k == 1 {
            return Ok(out.columns(0, 2).into_owned());
        }
        Ok(out)
    }
}

/// Orthonormal frame of the generators' span, with the zonotope's centre as origin.
fn generator_frame(z: &Zonotope) -> AffineFrame {
    let n = z.dim();
    let g = z.generators();
    let mut pts = DMatrix::zeros(n, g.ncols() + 1);
    pts.set_column(0, &DVector::zeros(n));
    for j in 0..g.ncols() {
        pts.set_column(j + 1, &g.column(j));
    }
    let scale = g.amax().max(1e-300);
    let mut f = super::affine::affine_frame(&pts, 1e-12 * scale);
    f.origin = z.center().clone();
    f
}

/// Unit normals (one per ± pair) orthogonal to r − 1 independent columns of `g` (r × m).
fn facet_normals(g: &DMatrix<f64>, r: usize) -> Vec<Vec<f64>> {
    let m = g.ncols();
    if r == 1 {
        return vec![vec![1.0]];
    }
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut idx: Vec<usize> = (0..r - 1).collect();
    loop {
        // normal: null vector of the (r−1) × r matrix of the chosen generators (SVD)
        let sub = DMatrix::from_fn(r, r - 1, |i, k| g[(i, idx[k])]);
        let svd = sub.transpose().svd(false, true);
        let sv = &svd.singular_values;
        let smax = sv.max();
        if sv.min() > 1e-10 * smax {
            let vt = svd.v_t.expect("requested");
            // the null vector is the last right singular vector: complete via the cross-product
            // generalisation: it is orthogonal to all r−1 rows of vt
            let nu = null_vector(&vt, r);
            let mut nu: Vec<f64> = nu.iter().copied().collect();
            // canonical sign: first non-negligible entry positive
            if let Some(&f) = nu.iter().find(|x| x.abs() > 1e-12) {
                if f < 0.0 {
                    nu.iter_mut().for_each(|x| *x = -*x);
                }
            }
            out.push(nu);
        }
        // next combination
        let mut k = r - 1;
        loop {
            if k == 0 {
                return dedupe(out);
            }
            k -= 1;
            if idx[k] < m - (r - 1 - k) {
                idx[k] += 1;
                for t in k + 1..r - 1 {
                    idx[t] = idx[t - 1] + 1;
                }
                break;
            }
        }
        if idx[r - 2] >= m {
            return dedupe(out);
        }
    }
}

fn null_vector(vt: &DMatrix<f64>, r: usize) -> DVector<f64> {
    let basis = DMatrix::from_fn(r, vt.nrows(), |i, k| vt[(k, i)]);
    let comp = super::affine::orthonormal_complement(&basis);
    comp.column(0).into_owned()
}

fn dedupe(mut v: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
    v.sort_by(|a, b| {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut out: Vec<Vec<f64>> = Vec::new();
    for x in v {
        if let Some(last) = out.last() {
            if last.iter().zip(&x).all(|(a, b)| (a - b).abs() <= 1e-12) {
                continue;
            }
        }
        out.push(x);
    }
    out
}
