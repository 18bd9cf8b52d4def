//! What the check needs of zonotopes, exactly and without an LP.
//!
//! A zonotope with centre 0 is Z = G [−1, 1]^m = {G λ : ‖λ‖∞ ≤ 1}, G ∈ R^{n×m}.
//!
//! * **Support function.** h_Z(d) = max_{z∈Z} dᵀz = Σⱼ |dᵀgⱼ| = ‖Gᵀd‖₁, attained at
//!   λⱼ = sign(dᵀgⱼ). Exact in every direction; with a centre c it is dᵀc + ‖Gᵀd‖₁.
//! * **Box hull.** Its half-width in coordinate i is h_Z(eᵢ) = Σⱼ |Gᵢⱼ|.
//! * **Facets.** If Z is full-dimensional, every facet normal ν is orthogonal to n − 1
//!   linearly independent generators, and ±ν give the facets ±νᵀz ≤ h_Z(ν). The normal of
//!   the columns g₁ … g_{n−1} is their generalised cross product, νᵢ = (−1)ⁱ det(M₋ᵢ) where M₋ᵢ
//!   is the n × (n − 1) matrix [g₁ … g_{n−1}] without row i (Laplace: νᵀv = det[v M], which
//!   vanishes for v = gⱼ). Enumerating every (n − 1)-subset gives every facet; a dependent
//!   subset gives ν = 0 (skipped) or, through rounding, some other direction d — harmless,
//!   because a containment A Z ⊆ α Z implies h_{AZ}(d) ≤ α h_Z(d) in *every* direction, so an
//!   extra direction can only make the check stricter, never wrong.
//! * **Containment in a zonotope.** P ⊆ α Z, for P = P_G [−1, 1]^k, holds iff for every facet
//!   (aᵢ, bᵢ) of Z, h_P(aᵢ) = ‖aᵢᵀ P_G‖₁ ≤ α bᵢ; the smallest such α is maxᵢ ‖aᵢᵀ P_G‖₁ / bᵢ.

use super::tolerance::{FLAT_REL, MAX_FACET_SUBSETS};
use nalgebra::{DMatrix, DVector};
use thiserror::Error;

/// Why a zonotope's facets could not be listed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum FacetError {
    /// The zonotope has no interior.
    #[error(
        "flat (dimension below {0}): the Raković closing needs 0 in its interior — give every \
         component a positive bound"
    )]
    Flat(usize),
    /// Too many candidate normals.
    #[error("too large: {needed} candidate facet normals exceed the limit {limit}")]
    TooMany {
        /// C(m, n − 1).
        needed: usize,
        /// [`MAX_FACET_SUBSETS`].
        limit: usize,
    },
}

/// Facets aᵢᵀz ≤ bᵢ of a full-dimensional zonotope with centre 0 (unit normals, in ± pairs).
#[derive(Debug, Clone, PartialEq)]
pub struct Facets {
    /// Normals, one per row.
    pub a: DMatrix<f64>,
    /// Offsets bᵢ = h_Z(aᵢ) > 0.
    pub b: DVector<f64>,
}

/// h_Z(d) = ‖Gᵀd‖₁ of G [−1, 1]^m.
pub fn support(g: &DMatrix<f64>, d: &DVector<f64>) -> f64 {
    g.tr_mul(d).abs().sum()
}

/// Box-hull half-widths Σⱼ |Gᵢⱼ| of G [−1, 1]^m.
pub fn interval_radius(g: &DMatrix<f64>) -> DVector<f64> {
    g.abs().column_sum()
}

fn binomial(m: usize, k: usize) -> usize {
    if k > m {
        return 0;
    }
    let mut r: u128 = 1;
    for i in 0..k.min(m - k) {
        r = r * (m - i) as u128 / (i + 1) as u128;
        if r > usize::MAX as u128 {
            return usize::MAX;
        }
    }
    r as usize
}

/// The next k-subset of 0..m in lexicographic order, or `false` after the last.
fn next_subset(idx: &mut [usize], m: usize) -> bool {
    let k = idx.len();
    for t in (0..k).rev() {
        if idx[t] < m - (k - t) {
            idx[t] += 1;
            for u in t + 1..k {
                idx[u] = idx[u - 1] + 1;
            }
            return true;
        }
    }
    false
}

/// The facets of G [−1, 1]^m, which must be full-dimensional.
pub fn facets(g: &DMatrix<f64>) -> Result<Facets, FacetError> {
    let n = g.nrows();
    let keep: Vec<usize> = (0..g.ncols())
        .filter(|&j| g.column(j).iter().any(|x| *x != 0.0))
        .collect();
    let g = g.select_columns(&keep);
    let m = g.ncols();
    if n == 0 || m < n {
        return Err(FacetError::Flat(n));
    }
    let sv = g.clone().svd(false, false).singular_values;
    let (smax, smin) = (sv.max(), sv.min());
    if !(smax > 0.0 && smin > FLAT_REL * smax) {
        return Err(FacetError::Flat(n));
    }
    let offset = |nu: &DVector<f64>| support(&g, nu);
    let mut normals: Vec<DVector<f64>> = Vec::new();
    if n == 1 {
        normals.push(DVector::from_element(1, 1.0));
    } else {
        let needed = binomial(m, n - 1);
        if needed > MAX_FACET_SUBSETS {
            return Err(FacetError::TooMany {
                needed,
                limit: MAX_FACET_SUBSETS,
            });
        }
        // unit columns: the cofactors are then volumes ≤ 1, well scaled
        let mut u = g.clone();
        for mut c in u.column_iter_mut() {
            let norm = c.norm();
            c /= norm;
        }
        let mut idx: Vec<usize> = (0..n - 1).collect();
        loop {
            let sub = u.select_columns(&idx);
            let nu = DVector::from_fn(n, |i, _| {
                let minor = sub.clone().remove_row(i);
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                sign * minor.determinant()
            });
            let norm = nu.norm();
            if norm > 0.0 && norm.is_finite() {
                normals.push(nu / norm);
            }
            if !next_subset(&mut idx, m) {
                break;
            }
        }
    }
    let rows = 2 * normals.len();
    let mut a = DMatrix::zeros(rows, n);
    let mut b = DVector::zeros(rows);
    for (k, nu) in normals.iter().enumerate() {
        let h = offset(nu);
        a.row_mut(2 * k).copy_from(&nu.transpose());
        a.row_mut(2 * k + 1).copy_from(&(-nu).transpose());
        b[2 * k] = h;
        b[2 * k + 1] = h;
    }
    Ok(Facets { a, b })
}

/// α = maxᵢ h_P(aᵢ) / bᵢ for P = `p` [−1, 1]^k: the smallest α with P ⊆ α Z.
pub fn containment_factor(z: &Facets, p: &DMatrix<f64>) -> f64 {
    let h = (&z.a * p).abs().column_sum();
    (0..z.b.len()).map(|i| h[i] / z.b[i]).fold(0.0, f64::max)
}

/// Z = Π_b Z_b with centre 0: each block's generators on its own states.
#[derive(Debug, Clone, PartialEq)]
pub struct ZonotopeProduct {
    /// Dimension of the whole space.
    pub dim: usize,
    /// (states, generators) per block.
    pub blocks: Vec<(Vec<usize>, DMatrix<f64>)>,
}

impl ZonotopeProduct {
    /// h_Z(d) = Σ_b ‖G_bᵀ d_b‖₁.
    pub fn support(&self, d: &[f64]) -> f64 {
        self.blocks
            .iter()
            .map(|(states, g)| {
                let db = DVector::from_fn(states.len(), |i, _| d[states[i]]);
                support(g, &db)
            })
            .sum()
    }

    /// Box-hull half-widths of Z.
    pub fn radii(&self) -> DVector<f64> {
        let mut r = DVector::zeros(self.dim);
        for (states, g) in &self.blocks {
            let rb = interval_radius(g);
            for (i, &s) in states.iter().enumerate() {
                r[s] = rb[i];
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_facets_of_a_square_and_of_a_hexagon() {
        let sq = facets(&DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 1.0])).unwrap();
        assert_eq!(sq.a.nrows(), 4);
        // the square [−2, 2] × [−1, 1]: offsets 2 on ±e₀ and 1 on ±e₁
        for i in 0..4 {
            let (a, b) = (sq.a.row(i), sq.b[i]);
            let expect = if a[0].abs() > 0.5 { 2.0 } else { 1.0 };
            assert!((b - expect).abs() < 1e-15, "{a} {b}");
        }
        let hex = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 1.0]);
        let f = facets(&hex).unwrap();
        assert_eq!(f.a.nrows(), 6);
        // every vertex G·sign satisfies every facet, one of them with equality
        for signs in 0..8 {
            let l = DVector::from_fn(3, |j, _| if signs >> j & 1 == 1 { 1.0 } else { -1.0 });
            let v = &hex * l;
            let worst = (&f.a * &v - &f.b).max();
            assert!(worst <= 1e-12, "{worst}");
        }
    }

    #[test]
    fn facets_in_four_dimensions_support_every_vertex() {
        let g = DMatrix::from_fn(4, 6, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 2.0 + 0.1 * j as f64
        });
        let f = facets(&g).unwrap();
        let mut touched = vec![false; f.b.len()];
        for signs in 0..64 {
            let l = DVector::from_fn(6, |j, _| if signs >> j & 1 == 1 { 1.0 } else { -1.0 });
            let v = &g * l;
            let gap = &f.b - &f.a * &v;
            assert!(gap.min() >= -1e-12 * f.b.max());
            for (i, t) in touched.iter_mut().enumerate() {
                *t |= gap[i].abs() <= 1e-12 * f.b.max();
            }
        }
        assert!(
            touched.iter().all(|t| *t),
            "every listed facet is a face of Z"
        );
    }

    #[test]
    fn flat_and_oversized_sets_are_refused() {
        let flat = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 1.0, 2.0]);
        assert!(matches!(facets(&flat), Err(FacetError::Flat(2))));
        assert!(matches!(
            facets(&DMatrix::zeros(3, 4)),
            Err(FacetError::Flat(3))
        ));
        let big = DMatrix::from_fn(6, 60, |i, j| ((i + 1) * (j + 2) % 11) as f64 + 0.5);
        assert!(matches!(facets(&big), Err(FacetError::TooMany { .. })));
    }

    #[test]
    fn containment_factor_of_a_scaled_copy() {
        let g = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 1.0]);
        let f = facets(&g).unwrap();
        let alpha = containment_factor(&f, &(&g * 0.25));
        assert!((alpha - 0.25).abs() < 1e-15, "{alpha}");
    }
}
