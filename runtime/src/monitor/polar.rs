//! The gauge of a point in a low-dimensional zonotope with many generators, exactly and without
//! an interior-point LP: facets of the polar body generated on demand (Kelley's cutting planes),
//! with a dual simplex in n ≤ 6 variables.
//!
//! For Z = G [−1, 1]^m ⊂ Rⁿ (full-dimensional, centre 0), the support function is
//! h(y) = Σ_j |g_jᵀy| and the gauge is the support function of the polar Z° = {y : h(y) ≤ 1}:
//!
//! ```text
//! γ_Z(x) = max { xᵀy : h(y) ≤ 1 }.
//! ```
//!
//! On the cone where σ = sign(Gᵀy) is constant, h(y) = (Gσ)ᵀy, so every (Gσ)ᵀy ≤ 1 is valid for
//! Z° and is a facet of it where its cone is. Starting from a few such rows, the relaxation
//! max xᵀy s.t. (Gσ_k)ᵀy ≤ 1 is solved; its optimum y gives the bounds
//!
//! ```text
//! L = xᵀy / h(y)  ≤  γ_Z(x)  ≤  U = xᵀy
//! ```
//!
//! (y/h(y) ∈ Z°, and the relaxation contains Z°), and σ = sign(Gᵀy) the next row, which cuts y
//! off whenever h(y) > 1. A membership question stops as soon as U ≤ 1 + tol or L > 1 + tol, a
//! gauge when U − L ≤ tol·U. Each added row is one dual-simplex pivot (or a few) from the last
//! vertex. When the rows run out or the pivots stall, the caller falls back on the LP.

// dense n ≤ 6 linear algebra reads best with indices
#![allow(clippy::needless_range_loop)]

/// The most rows of the relaxation; beyond it, the caller falls back on the LP.
pub const MAX_ROWS: usize = 512;
/// The most dual-simplex pivots of one query.
pub const MAX_PIVOTS: usize = 4 * MAX_ROWS;
/// Relative tolerance of the pivots' ratio tests and of feasibility.
const PIVOT_TOL: f64 = 1e-12;

/// A preallocated workspace for one generator matrix (n × m, n ≤ 6).
#[derive(Debug, Clone)]
pub struct PolarGauge {
    n: usize,
    /// Generators, column-major: g[j][i].
    g: Vec<[f64; 6]>,
    rows: Vec<[f64; 6]>,
    basis: [usize; 6],
    /// The support points of Z in ±e_i: the initial rows (their matrix is inverted once).
    start: Vec<[f64; 6]>,
}

/// What a query found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PolarOutcome {
    /// The gauge lies in [lower, upper].
    Bounds {
        /// L.
        lower: f64,
        /// U.
        upper: f64,
    },
    /// The rows ran out, the pivots stalled, or the start basis was singular.
    GaveUp,
}

/// Solve M z = r (n × n, Gaussian elimination with partial pivoting); `None` when singular.
fn solve(n: usize, m: &[[f64; 6]; 6], r: &[f64; 6]) -> Option<[f64; 6]> {
    let mut a = *m;
    let mut b = *r;
    let scale = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .fold(0.0f64, |s, (i, j)| s.max(a[i][j].abs()));
    for col in 0..n {
        let p = (col..n).fold(col, |p, i| {
            if a[i][col].abs() > a[p][col].abs() {
                i
            } else {
                p
            }
        });
        let pivot = a[p][col].abs();
        if pivot.is_nan() || pivot <= 1e-13 * scale {
            return None;
        }
        a.swap(col, p);
        b.swap(col, p);
        for i in col + 1..n {
            let f = a[i][col] / a[col][col];
            for j in col..n {
                a[i][j] -= f * a[col][j];
            }
            b[i] -= f * b[col];
        }
    }
    let mut z = [0.0; 6];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| a[i][j] * z[j]).sum();
        z[i] = (b[i] - s) / a[i][i];
    }
    Some(z)
}

fn dot(n: usize, a: &[f64; 6], b: &[f64; 6]) -> f64 {
    (0..n).map(|i| a[i] * b[i]).sum()
}

impl PolarGauge {
    /// The workspace of G (n × m given as rows: `g[i][j]`), n ≤ 6.
    pub fn new(g: &nalgebra::DMatrix<f64>) -> Option<Self> {
        let (n, m) = g.shape();
        if n == 0 || n > 6 || m == 0 {
            return None;
        }
        let cols: Vec<[f64; 6]> = (0..m)
            .map(|j| std::array::from_fn(|i| if i < n { g[(i, j)] } else { 0.0 }))
            .collect();
        let mut w = Self {
            n,
            g: cols,
            rows: Vec::with_capacity(MAX_ROWS),
            basis: [0; 6],
            start: Vec::with_capacity(n),
        };
        for i in 0..n {
            let mut e = [0.0; 6];
            e[i] = 1.0;
            let v = w.cut(&e).0;
            w.start.push(v);
        }
        Some(w)
    }

    /// h(y) and the row Gσ with σ = sign(Gᵀy).
    fn cut(&self, y: &[f64; 6]) -> ([f64; 6], f64) {
        let n = self.n;
        let (mut row, mut h) = ([0.0; 6], 0.0);
        for gj in &self.g {
            let p = dot(n, gj, y);
            let s = if p >= 0.0 { 1.0 } else { -1.0 };
            h += p.abs();
            for i in 0..n {
                row[i] += s * gj[i];
            }
        }
        (row, h)
    }

    /// The basis matrix (rows of the basis) and the vertex y = A_B⁻¹ 𝟙.
    fn vertex(&self) -> Option<([[f64; 6]; 6], [f64; 6])> {
        let n = self.n;
        let mut m = [[0.0; 6]; 6];
        for (i, &k) in self.basis[..n].iter().enumerate() {
            m[i] = self.rows[k];
        }
        let ones = std::array::from_fn(|i| if i < n { 1.0 } else { 0.0 });
        solve(n, &m, &ones).map(|y| (m, y))
    }

    /// Bounds on γ_Z(x), refined until `done(L, U)` says so.
    pub fn query(&mut self, x: &[f64], done: &dyn Fn(f64, f64) -> bool) -> PolarOutcome {
        let n = self.n;
        let c: [f64; 6] = std::array::from_fn(|i| if i < n { x[i] } else { 0.0 });
        if c.iter().all(|v| *v == 0.0) {
            return PolarOutcome::Bounds {
                lower: 0.0,
                upper: 0.0,
            };
        }
        // start: the parallelotope |vᵢᵀy| ≤ 1 of the support points, at its optimal vertex
        self.rows.clear();
        let mut vt = [[0.0; 6]; 6];
        vt[..n].copy_from_slice(&self.start[..n]);
        // V⁻¹x: the coefficients of x in the support points (Vᵀ has the points as rows, so
        // solve with the transpose)
        let mut v = [[0.0; 6]; 6];
        for i in 0..n {
            for j in 0..n {
                v[i][j] = vt[j][i];
            }
        }
        let Some(coef) = solve(n, &v, &c) else {
            return PolarOutcome::GaveUp;
        };
        for i in 0..n {
            let s = if coef[i] >= 0.0 { 1.0 } else { -1.0 };
            self.rows.push(std::array::from_fn(|k| s * vt[i][k]));
            self.basis[i] = i;
        }
        let mut pivots = 0;
        loop {
            let Some((m, y)) = self.vertex() else {
                return PolarOutcome::GaveUp;
            };
            // the most violated row of the relaxation, if any: one dual-simplex pivot
            let worst = (0..self.rows.len())
                .filter(|k| !self.basis[..n].contains(k))
                .map(|k| (k, dot(n, &self.rows[k], &y) - 1.0))
                .fold(None, |b: Option<(usize, f64)>, (k, v)| match b {
                    Some((_, bv)) if bv >= v => b,
                    _ => Some((k, v)),
                });
            if let Some((r, viol)) = worst.filter(|&(_, v)| v > PIVOT_TOL) {
                let _ = viol;
                pivots += 1;
                if pivots > MAX_PIVOTS {
                    return PolarOutcome::GaveUp;
                }
                if !self.pivot(&m, &c, r) {
                    return PolarOutcome::GaveUp;
                }
                continue;
            }
            let upper = dot(n, &c, &y);
            let (row, h) = self.cut(&y);
            let lower = if h > 0.0 { upper / h } else { upper };
            if h <= 1.0 + PIVOT_TOL || done(lower, upper) {
                return PolarOutcome::Bounds {
                    lower: lower.min(upper),
                    upper,
                };
            }
            if self.rows.len() == MAX_ROWS {
                return PolarOutcome::GaveUp;
            }
            self.rows.push(row);
        }
    }

    /// Row `r` enters the basis; the basic row that leaves keeps the multipliers ≥ 0.
    fn pivot(&mut self, m: &[[f64; 6]; 6], c: &[f64; 6], r: usize) -> bool {
        let n = self.n;
        // multipliers μ = M⁻ᵀ c and ρ = M⁻ᵀ a_r (c and a_r in the basic rows)
        let mut mt = [[0.0; 6]; 6];
        for i in 0..n {
            for j in 0..n {
                mt[i][j] = m[j][i];
            }
        }
        let (Some(mu), Some(rho)) = (solve(n, &mt, c), solve(n, &mt, &self.rows[r])) else {
            return false;
        };
        let leave =
            (0..n)
                .filter(|&i| rho[i] > PIVOT_TOL)
                .fold(None, |b: Option<(usize, f64)>, i| {
                    let t = mu[i].max(0.0) / rho[i];
                    match b {
                        Some((_, bt)) if bt <= t => b,
                        _ => Some((i, t)),
                    }
                });
        match leave {
            Some((i, _)) => {
                self.basis[i] = r;
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn the_gauge_of_points_in_a_square_and_a_hexagon() {
        // the square [−2, 2]² as two generators (1,1), (1,−1) rotated: gauge of (2, 0) is 1
        let g = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, -1.0]);
        let mut p = PolarGauge::new(&g).unwrap();
        let tight = |l: f64, u: f64| u - l <= 1e-12 * u;
        match p.query(&[2.0, 0.0], &tight) {
            PolarOutcome::Bounds { lower, upper } => {
                assert!((lower - 1.0).abs() < 1e-12 && (upper - 1.0).abs() < 1e-12)
            }
            o => panic!("{o:?}"),
        }
        // a hexagon: three generators; (1, 0) + (0.5, 0.8) + (−0.5, 0.8) reach (1, 1.6)
        let g = DMatrix::from_row_slice(2, 3, &[1.0, 0.5, -0.5, 0.0, 0.8, 0.8]);
        let mut p = PolarGauge::new(&g).unwrap();
        for (x, want) in [([1.0, 1.6], 1.0), ([0.5, 0.8], 0.5), ([0.0, 1.6], 1.0)] {
            match p.query(&x, &tight) {
                PolarOutcome::Bounds { lower, upper } => {
                    assert!(lower <= want + 1e-12 && upper >= want - 1e-12, "{x:?}");
                    assert!((upper - want).abs() < 1e-9, "{x:?}: {upper} vs {want}");
                }
                o => panic!("{o:?}"),
            }
        }
    }
}
