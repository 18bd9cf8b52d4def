//! Volume of a zonotope, exactly from its generators, and sound two-sided bounds when the
//! exact sum is too long.
//!
//! A zonotope Z = c + G [−1, 1]^m in Rⁿ tiles into parallelotopes, one per n-subset S of the
//! generators (Shephard 1974; McMullen 1971), so vol Z = 2ⁿ Σ_S |det G_S|. The sum has C(m, n)
//! terms: 4.8·10⁹ for the 584 generators of the paper car's lateral tube, too many. Two
//! zonotopes that are cheap to measure then bracket it:
//!
//! * an inner one, Z's centre and the k longest generators: dropping a generator g from
//!   c + Σ [−1, 1] gⱼ removes the segment [−g, g] from the Minkowski sum, and a sum with a
//!   segment containing 0 contains the sum without it;
//! * an outer one, Girard's box reduction to at most k generators (it contains Z).
//!
//! The bracket is sound; how tight it is depends on how much of Z the long generators carry.

use super::error::{PolytopeError, Result};
use super::zonotope::Zonotope;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// Lower and upper bound on a zonotope's volume (equal when the sum was exact).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeBracket {
    /// vol of an inner zonotope (the exact volume when `exact`).
    pub lower: f64,
    /// vol of an outer zonotope (the exact volume when `exact`).
    pub upper: f64,
    /// Whether the full sum over n-subsets was taken.
    pub exact: bool,
    /// Generators of the inner and outer zonotopes (after merging parallel ones).
    pub generators: usize,
}

/// C(m, k), saturating at u128::MAX.
pub(super) fn binomial(m: usize, k: usize) -> u128 {
    if k > m {
        return 0;
    }
    let mut r: u128 = 1;
    for i in 0..k.min(m - k) {
        // after step i, r = C(m, i + 1): every division is exact
        match r.checked_mul((m - i) as u128) {
            Some(x) => r = x / (i + 1) as u128,
            None => return u128::MAX,
        }
    }
    r
}

/// The cofactor vector c of n − 1 columns in Rⁿ: cᵀx = det[cols, x] for every x.
fn cofactor(cols: &[&[f64]], n: usize) -> Vec<f64> {
    let mut c = vec![0.0; n];
    let mut minor = DMatrix::zeros(n - 1, n - 1);
    for (r, cr) in c.iter_mut().enumerate() {
        for (j, col) in cols.iter().enumerate() {
            let mut i2 = 0;
            for (i, &x) in col.iter().enumerate() {
                if i != r {
                    minor[(i2, j)] = x;
                    i2 += 1;
                }
            }
        }
        // expansion of det[cols, x] along its last column: x_r at row r, column n − 1
        let sign = if (r + n - 1).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        *cr = sign * minor.determinant();
    }
    c
}

/// 2ⁿ Σ_S |det G_S| over the n-subsets S of the columns of `g` (n × m). For each choice of the
/// first n − 1 columns the determinants with every later column are one cofactor vector's dot
/// products, so the cost is C(m, n) dot products of length n.
fn subset_sum(g: &DMatrix<f64>) -> f64 {
    let (n, m) = g.shape();
    if m < n {
        return 0.0;
    }
    let col = |j: usize| g.column(j).as_slice().to_vec();
    let cols: Vec<Vec<f64>> = (0..m).map(col).collect();
    if n == 1 {
        return 2.0 * cols.iter().map(|c| c[0].abs()).sum::<f64>();
    }
    // the first index in parallel; the next n − 2 by a lexicographic walk
    let sum: f64 = (0..=m - n)
        .into_par_iter()
        .map(|first| {
            let k = n - 1;
            let mut idx: Vec<usize> = (first..first + k).collect();
            let mut acc = 0.0;
            loop {
                let chosen: Vec<&[f64]> = idx.iter().map(|&j| cols[j].as_slice()).collect();
                let c = cofactor(&chosen, n);
                for x in &cols[idx[k - 1] + 1..] {
                    acc += c.iter().zip(x).map(|(a, b)| a * b).sum::<f64>().abs();
                }
                // advance positions 1..k (position 0 stays at `first`); the last of the k
                // must leave room for one more column
                let mut p = k;
                loop {
                    if p == 1 {
                        return acc;
                    }
                    p -= 1;
                    if idx[p] < m - 1 - (k - p) {
                        idx[p] += 1;
                        for q in p + 1..k {
                            idx[q] = idx[q - 1] + 1;
                        }
                        break;
                    }
                }
            }
        })
        .sum();
    sum * 2f64.powi(n as i32)
}

impl Zonotope {
    /// Exact volume when the generators (merged where parallel) have at most `max_subsets`
    /// n-subsets; `Err(TooLarge)` otherwise. A zonotope of fewer than n independent
    /// generators has volume 0.
    pub fn volume(&self, max_subsets: u128) -> Result<f64> {
        let z = self.compact();
        let (n, m) = (z.dim(), z.n_generators());
        let count = binomial(m, n);
        if count > max_subsets {
            return Err(PolytopeError::TooLarge {
                what: format!("the volume of a zonotope of {m} generators in {n}-D (C({m}, {n}) determinants)"),
                needed: usize::try_from(count).unwrap_or(usize::MAX),
                limit: usize::try_from(max_subsets).unwrap_or(usize::MAX),
            });
        }
        Ok(subset_sum(z.generators()))
    }

    /// The exact volume if it costs at most `max_subsets` determinants, else the bracket of
    /// an inner and an outer zonotope of as many generators as that budget allows.
    pub fn volume_bracket(&self, max_subsets: u128) -> Result<VolumeBracket> {
        let z = self.compact();
        let (n, m) = (z.dim(), z.n_generators());
        if let Ok(v) = z.volume(max_subsets) {
            return Ok(VolumeBracket {
                lower: v,
                upper: v,
                exact: true,
                generators: m,
            });
        }
        // the largest k with C(k, n) within the budget, a multiple of n for Girard's order
        let mut k = n;
        while binomial(k + n, n) <= max_subsets && k + n < m {
            k += n;
        }
        let g = z.generators();
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| g.column(b).norm().total_cmp(&g.column(a).norm()));
        let inner = DMatrix::from_fn(n, k, |i, j| g[(i, order[j])]);
        let outer = z.reduce_girard(k / n)?.zonotope;
        Ok(VolumeBracket {
            lower: subset_sum(&inner),
            upper: subset_sum(outer.generators()),
            exact: false,
            generators: k,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polytope::ZonotopeLimits;
    use nalgebra::DVector;

    fn zono(cols: &[&[f64]]) -> Zonotope {
        let n = cols[0].len();
        let g = DMatrix::from_fn(n, cols.len(), |i, j| cols[j][i]);
        Zonotope::new(DVector::zeros(n), g).unwrap()
    }

    #[test]
    fn a_box_and_a_parallelogram() {
        let b = Zonotope::from_box(&[1.0, 2.0, 3.0], &[0.5, 1.0, 2.0]).unwrap();
        assert!((b.volume(1000).unwrap() - 8.0).abs() < 1e-12);
        let p = zono(&[&[2.0, 0.0], &[1.0, 1.0]]);
        assert!((p.volume(1000).unwrap() - 4.0 * 2.0).abs() < 1e-12);
    }

    #[test]
    fn agrees_with_the_exact_polytope_in_3d() {
        let z = zono(&[
            &[1.0, 0.2, 0.0],
            &[0.3, 1.0, 0.1],
            &[0.0, 0.4, 1.0],
            &[0.5, -0.5, 0.5],
            &[-0.2, 0.7, 0.3],
            &[0.9, 0.1, -0.4],
        ]);
        let v = z.volume(1000).unwrap();
        let p = z.to_polytope(&ZonotopeLimits::default()).unwrap();
        let exact = p.volume().unwrap();
        assert!((v - exact).abs() <= 1e-9 * exact, "{v} vs {exact}");
    }

    #[test]
    fn the_bracket_contains_the_exact_volume() {
        let cols: Vec<Vec<f64>> = (0..14)
            .map(|j| {
                let t = j as f64 * 0.7;
                vec![
                    t.cos(),
                    t.sin() * 0.6,
                    (1.3 * t).cos() * 0.3,
                    0.2 + 0.01 * j as f64,
                ]
            })
            .collect();
        let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        let z = zono(&refs);
        let exact = z.volume(10_000).unwrap();
        let p = z.to_polytope(&ZonotopeLimits::default()).unwrap();
        let reference = p.volume().unwrap();
        assert!(
            (exact - reference).abs() <= 1e-9 * reference,
            "{exact} vs {reference}"
        );
        let b = z.volume_bracket(300).unwrap();
        assert!(!b.exact);
        assert!(b.lower <= exact && exact <= b.upper, "{b:?} vs {exact}");
        assert!(b.lower < b.upper);
        assert!(z.volume(300).is_err());
    }
}
