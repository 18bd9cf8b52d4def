//! The polar path's definitional check of a vertex candidate: the residual aᵢ·y − bᵢ of every
//! row at y, which gives at once the rows active there and the worst violation.
//!
//! A polar facet only *names* a candidate c + ν/β; rounding in the dual cannot fool a check
//! made on the primal rows themselves, so each candidate is tested against all m rows. That is
//! O(m·q) per candidate and, with hundreds of rows and thousands of candidates, the largest
//! single cost of the polar path (38 % of a 4-D conversion of 400 rows when each row was a
//! separate vector). The rows are therefore stored in blocks of [`BLOCK`], each block's
//! columns and offsets side by side in one run of memory, and a block is summed over the q
//! columns in registers, a loop the compiler vectorises (in an AVX2 copy when the processor
//! has it, [`super::wide`]); for 2–6 columns the loop is unrolled and y's entries stay in
//! registers. The sum runs over the columns in order, as a dot product of one row would, so
//! the residuals are those of the row-by-row scan.
//!
//! The largest residual is only needed when it is a violation (above `active_tol`), and such
//! a row is active too; so it is taken over the active rows alone, in the rare blocks that
//! have one, rather than lane by lane through every block. With the block layout this halved
//! the scan's instructions (callgrind, 4-D, 400 rows: 32.2 M → 16.2 M for 7575 scans).

use super::wide::twin;
use nalgebra::DVector;

/// Rows summed together in registers: eight f64 are two AVX2 or four SSE2 registers.
const BLOCK: usize = 8;

/// The rows `A y ≤ b` (unit rows, rescaled to max |bᵢ| = 1), stored for the residual pass.
pub(super) struct Residuals {
    /// Blocks of [`BLOCK`] rows, each q + 1 lanes long: the block's entries of column 0, …,
    /// column q − 1, then of b, so that one block is one contiguous run of memory. The last
    /// block is padded with rows 0 and bᵢ = +∞, whose residual is −∞: never active.
    blocks: Vec<[f64; BLOCK]>,
    q: usize,
    /// A row is active when its residual is at least −`active_tol`.
    active_tol: f64,
}

impl Residuals {
    pub(super) fn new(rows: &[(&DVector<f64>, f64)], q: usize, active_tol: f64) -> Self {
        let nb = rows.len().div_ceil(BLOCK).max(1);
        let mut blocks = vec![[0.0; BLOCK]; nb * (q + 1)];
        for blk in 0..nb {
            blocks[blk * (q + 1) + q] = [f64::INFINITY; BLOCK];
        }
        for (i, (r, rhs)) in rows.iter().enumerate() {
            let (blk, lane) = (i / BLOCK, i % BLOCK);
            for k in 0..q {
                blocks[blk * (q + 1) + k][lane] = r[k];
            }
            blocks[blk * (q + 1) + q][lane] = *rhs;
        }
        Self {
            blocks,
            q,
            active_tol,
        }
    }

    twin! {
        Residuals;
        /// The rows active at y (residual ≥ −`active_tol`), in order, written to `active`,
        /// and the largest residual when it is at least −`active_tol` (−∞ when no row is
        /// active).
        pub(super) fn scan(&self, y: &[f64], active: &mut Vec<usize>) -> f64 = scan_portable;
    }

    /// The scan, with the column loop unrolled for 2–6 columns (the same sums in the same
    /// order, with y's entries held in registers across the blocks).
    #[inline(always)]
    fn scan_portable(&self, y: &[f64], active: &mut Vec<usize>) -> f64 {
        active.clear();
        match self.q {
            2 => self.scan_in::<2>(y, active),
            3 => self.scan_in::<3>(y, active),
            4 => self.scan_in::<4>(y, active),
            5 => self.scan_in::<5>(y, active),
            6 => self.scan_in::<6>(y, active),
            _ => self.scan_in::<0>(y, active),
        }
    }

    /// `Q` columns, or `self.q` of them when `Q` is 0.
    #[inline(always)]
    fn scan_in<const Q: usize>(&self, y: &[f64], active: &mut Vec<usize>) -> f64 {
        let q = if Q == 0 { self.q } else { Q };
        let y = &y[..q];
        let tol = self.active_tol;
        // a violated row (residual > tol) is above −tol too, so the largest residual, when it
        // matters, is that of an active row: only blocks with one need a closer look
        let mut worst = f64::NEG_INFINITY;
        for (blk, lanes) in self.blocks.chunks_exact(q + 1).enumerate() {
            let (cols, b) = lanes.split_at(q);
            let mut acc = [0.0; BLOCK];
            for (a_k, &yk) in cols.iter().zip(y) {
                for (s, &aik) in acc.iter_mut().zip(a_k) {
                    *s += aik * yk;
                }
            }
            for (s, &bi) in acc.iter_mut().zip(&b[0]) {
                *s -= bi;
            }
            // most blocks hold no active row: one vectorised test passes them over
            if acc.iter().fold(false, |any, &r| any | (r >= -tol)) {
                for (l, &r) in acc.iter().enumerate() {
                    if r >= -tol {
                        active.push(blk * BLOCK + l);
                        worst = worst.max(r);
                    }
                }
            }
        }
        worst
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
                // the buffer starts dirty: the scan must clear it
                let mut act = vec![usize::MAX; 3];
                let worst = blocked.scan(y.as_slice(), &mut act);
                let (act0, worst0) = by_rows(&rows, &y);
                assert_eq!(act, act0, "q {q}, m {m}");
                assert_eq!(worst.to_bits(), worst0.to_bits(), "q {q}, m {m}");
                // deep inside every row: nothing active, and no largest residual reported
                let inside = DVector::from_fn(q, |k, _| y[k] + 10.0 * (k as f64 + 1.0));
                let far = Residuals::new(
                    &a.iter()
                        .map(|r| (r, r.dot(&inside) + 1.0))
                        .collect::<Vec<_>>(),
                    q,
                    ACTIVE_TOL,
                );
                let mut none = vec![0];
                let far_worst = far.scan(inside.as_slice(), &mut none);
                assert_eq!((none, far_worst), (vec![], f64::NEG_INFINITY));
                let mut a1 = vec![7];
                let w1 = blocked.scan_portable(y.as_slice(), &mut a1);
                assert_eq!((act.clone(), worst.to_bits()), (a1, w1.to_bits()));
            }
        }
    }
}
