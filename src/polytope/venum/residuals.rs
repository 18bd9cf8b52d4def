//! The polar path's definitional check of a vertex candidate: the residual aᵢ·y − bᵢ of every
//! row at y, which gives at once the rows active there and the worst violation.
//!
//! A polar facet only *names* a candidate c + ν/β; rounding in the dual cannot fool a check
//! made on the primal rows themselves, so each candidate is tested against all m rows. That is
//! O(m·q) per candidate and, with hundreds of rows and thousands of candidates, the largest
//! single cost of the polar path (38 % of a 4-D conversion of 400 rows when each row was a
//! separate vector). The rows are therefore stored column by column, and blocks of
//! [`BLOCK`] rows are summed over the q columns in registers, a loop the compiler vectorises
//! (in an AVX2 copy when the processor has it, [`super::wide`]). The sum runs over the columns
//! in order, as a dot product of one row would, so the residuals are those of the row-by-row
//! scan.

use super::wide::twin;
use nalgebra::DVector;

/// Rows summed together in registers: eight f64 are two AVX2 or four SSE2 registers.
const BLOCK: usize = 8;

/// The rows `A y ≤ b` (unit rows, rescaled to max |bᵢ| = 1), stored for the residual pass.
pub(super) struct Residuals {
    /// A column by column, each column padded to a whole number of blocks: column k is
    /// `a_cm[k·mp .. (k + 1)·mp]`. The padding rows are 0 with bᵢ = +∞, so their residual
    /// is −∞: never active, never the largest.
    a_cm: Vec<f64>,
    b: Vec<f64>,
    q: usize,
    /// A row is active when its residual is at least −`active_tol`.
    active_tol: f64,
}

impl Residuals {
    pub(super) fn new(rows: &[(&DVector<f64>, f64)], q: usize, active_tol: f64) -> Self {
        let mp = rows.len().div_ceil(BLOCK).max(1) * BLOCK;
        let mut a_cm = vec![0.0; mp * q];
        let mut b = vec![f64::INFINITY; mp];
        for (i, (r, rhs)) in rows.iter().enumerate() {
            for k in 0..q {
                a_cm[k * mp + i] = r[k];
            }
            b[i] = *rhs;
        }
        Self {
            a_cm,
            b,
            q,
            active_tol,
        }
    }

    twin! {
        Residuals;
        /// The rows active at y (residual ≥ −`active_tol`), in order, and the largest
        /// residual.
        pub(super) fn scan(&self, y: &[f64]) -> (Vec<usize>, f64) = scan_portable;
    }

    #[inline(always)]
    fn scan_portable(&self, y: &[f64]) -> (Vec<usize>, f64) {
        let mp = self.b.len();
        let y = &y[..self.q];
        let mut active = Vec::with_capacity(2 * self.q);
        let tol = self.active_tol;
        // the largest residual lane by lane: one serial chain of maxima through all m rows
        // would cost more than the products themselves
        let mut lanes = [f64::NEG_INFINITY; BLOCK];
        for first in (0..mp).step_by(BLOCK) {
            let mut acc = [0.0; BLOCK];
            for (a_k, &yk) in self.a_cm.chunks_exact(mp).zip(y) {
                let a_k: &[f64; BLOCK] = a_k[first..first + BLOCK].try_into().expect("a block");
                for (s, &aik) in acc.iter_mut().zip(a_k) {
                    *s += aik * yk;
                }
            }
            let b: &[f64; BLOCK] = self.b[first..first + BLOCK].try_into().expect("a block");
            for (s, &bi) in acc.iter_mut().zip(b) {
                *s -= bi;
            }
            // most blocks hold no active row: one vectorised test passes them over
            let any_active = acc.iter().fold(false, |any, &r| any | (r >= -tol));
            for (w, &r) in lanes.iter_mut().zip(&acc) {
                *w = if r > *w { r } else { *w };
            }
            if any_active {
                active.extend((0..BLOCK).filter(|&l| acc[l] >= -tol).map(|l| first + l));
            }
        }
        // the maximum does not depend on the order it is taken in
        let worst = lanes.iter().fold(f64::NEG_INFINITY, |w, &l| w.max(l));
        (active, worst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polytope::venum::dual::ACTIVE_TOL;

    /// The row-by-row scan the blocked one replaces.
    fn by_rows(rows: &[(&DVector<f64>, f64)], y: &DVector<f64>) -> (Vec<usize>, f64) {
        let mut active = Vec::new();
        let mut worst = f64::NEG_INFINITY;
        for (i, (r, rhs)) in rows.iter().enumerate() {
            let res = r.iter().zip(y.iter()).fold(0.0, |s, (a, x)| s + a * x) - rhs;
            worst = worst.max(res);
            if res >= -ACTIVE_TOL {
                active.push(i);
            }
        }
        (active, worst)
    }

    #[test]
    fn blocked_scan_matches_the_row_by_row_scan() {
        // m from 1 to 27 crosses every remainder of the blocks; rows through y at chosen
        // indices make active sets that straddle block boundaries
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for q in [1, 2, 4, 6] {
            for m in 1..28 {
                let y = DVector::from_fn(q, |_, _| next());
                let a: Vec<DVector<f64>> = (0..m)
                    .map(|_| DVector::from_fn(q, |_, _| next()).normalize())
                    .collect();
                let b: Vec<f64> = a
                    .iter()
                    .enumerate()
                    .map(|(i, r)| {
                        let through = r.dot(&y);
                        match i % 5 {
                            0 => through,                      // active
                            1 => through - 0.5 * ACTIVE_TOL,   // active, slightly violated
                            2 => through - 3.0,                // violated
                            _ => through + 0.1 + next().abs(), // inactive
                        }
                    })
                    .collect();
                let rows: Vec<(&DVector<f64>, f64)> = a.iter().zip(b.iter().copied()).collect();
                let blocked = Residuals::new(&rows, q, ACTIVE_TOL);
                let (act, worst) = blocked.scan(y.as_slice());
                let (act0, worst0) = by_rows(&rows, &y);
                assert_eq!(act, act0, "q {q}, m {m}");
                assert_eq!(worst.to_bits(), worst0.to_bits(), "q {q}, m {m}");
                assert_eq!((act.clone(), worst.to_bits()), {
                    let (a1, w1) = blocked.scan_portable(y.as_slice());
                    (a1, w1.to_bits())
                });
            }
        }
    }
}
