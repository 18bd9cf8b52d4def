//! Vertex enumeration by adjacency search in double-double arithmetic: the path that answers
//! when the polar hull cannot.
//!
//! The polar method of [`super::dual`] decides every vertex through orientation tests on the
//! points aᵢ/sᵢ. Rows given with 9 significant digits (H-forms from MPT3, CSV files, other
//! tools) defeat it. A vertex of a simplicial polytope's H-form lies on many facets; rounding
//! splits it into a cluster of exact vertices 1e-11 to 1e-5 apart, and every edge that lies on
//! more than q − 1 facets into a sliver whose exact vertices sit anywhere along the edge, each
//! the meeting point of rows that are independent only by 1e-10. The polar points of such
//! data are coplanar to within the rounding, and f64 cannot decide their orientation. This
//! module decides everything on the rows as given, in double-double arithmetic (about 32
//! digits, [`super::dd`]), where a feature of 1e-10 in rows of condition 1e10 is still resolved
//! by twelve digits.
//!
//! **The walk**, in the coordinates of the rows it is given (the input coordinates when the
//! set is full-dimensional, so the rows are the user's exact binary numbers):
//!
//! 1. *First vertex.* From the interior point c, move along a direction in the null space of
//!    the rows hit so far until a row stops the move; after q moves the q rows hit are
//!    independent, and their exact intersection is a vertex.
//! 2. *Edges.* A row is active at a vertex v when its slack bᵢ − aᵢ·v is at most
//!    [`PIVOT_ACTIVE_TOL`] (relative). At a simple vertex (q active rows B) the edges leave
//!    along the columns of −B⁻¹. At a degenerate one (more active rows) the edges are the
//!    extreme rays of the cone K = {d : aᵢ·d ≤ 0, i active}: the vertices of its section
//!    {d ∈ K : g·d = −1}, g = Σ aᵢ/‖aᵢ‖ (bounded, since K is pointed), found by the ordinary
//!    conversion one dimension lower. Each ray names q − 1 independent rows that stay tight
//!    along it; their exact common line is the edge.
//! 3. *Ratio test.* Along the edge's line, the first row that stops the move; the far end
//!    is the next vertex, the exact solution of the edge's rows and the entering row. Every
//!    vertex returned is a basic solution of the rows (to double-double rounding), verified
//!    feasible in double-double.
//! 4. *Identity.* A simple vertex is named by its q active rows. Otherwise two vertices
//!    closer than [`PIVOT_MERGE_TOL`] (∞-norm, relative) are one. Every edge leaves a vertex
//!    over at least the active tolerance (a row that is not active has a slack above it), so
//!    a walk never merges a vertex with its own neighbour.
//!
//! The vertex graph of a polytope is connected, so the walk reaches every vertex.
//!
//! **Cost.** Every decision is first taken in f64 with a rigorous error bound (a dot product
//! of q terms is within (q + 3)·ε·(|bᵢ| + Σ|aᵢⱼxⱼ|) of its exact value); only the rows the
//! bound cannot decide, the near-ties of a ratio test and the near-active rows, are
//! evaluated in double-double. The walk does one ratio test per vertex it finds, not one per
//! edge end:
//! - *Edges to known vertices are not walked.* A line meets the set in one segment, so a
//!   known simple vertex on all q − 1 rows of an edge is its far end ([`known::Ridges`]). Without
//!   this, four in five ratio tests of a rounded 6-D set only found a known vertex again.
//! - *A walk that ends at a known vertex* is recognised by the rows that stop it, before any
//!   double-double work.
//! - *The products A·d* for every edge walked from a vertex are formed at once, and shared
//!   with the slacks found when the vertex was (one pass over the rows each).
//! - *Pivots.* At a simple vertex reached from a simple one, the edge directions come from
//!   the neighbour's by the simplex method's update in O(q²), formed only when the vertex
//!   has an edge left to walk (two in five have none), and the point x0 + t·d is the
//!   vertex's coordinates when exactly the walk's rows are active there; a fresh
//!   factorisation and basic solution at least every [`PIVOTS_PER_FACTORISATION`] pivots
//!   bound the rounding a chain accumulates.
//!
//! - *Memory.* A vertex's edges are stored flat ([`edges::Edges`]), the products A·d go into one
//!   buffer per walker, and the m slacks of a vertex walked are handed to the next vertex
//!   found: allocation was a fifth of a rounded 4-D conversion's instructions, and the 6-D
//!   walk of 1513 rows takes 0.85 of the time without those allocations. What the walk
//!   knows (coordinates, active rows, and the indices that recognise a vertex found again) is
//!   a few flat arrays ([`known`]), and the slacks kept for queued vertices are bounded by
//!   [`SLACK_BUDGET`]: a fresh process pays a page fault for every page it first touches.
//!
//! - *Batches.* On large inputs the queued vertices are walked in parallel, in batches whose
//!   new vertices a serial commit names in queue order, so the answer is the serial walk's
//!   bit for bit ([`walk`]). The threads wait for the commit, so what it does not need (the
//!   ridges of the vertices it names) is added after it, one shard of the table per thread.
//!
//! The polar hull is near-linear in f64 and still faster, which is why the walk comes first
//! only for visibly rounded rows (`super::rounded`).

use super::canonical_inner;
use super::dd::Dd;
use super::incidence::Incidence;
use super::wide::twin;
use crate::polytope::error::{PolytopeError, Result};
use crate::polytope::hrep::HRep;
use nalgebra::{DMatrix, DVector};
use rustc_hash::{FxHashMap, FxHasher};
use std::collections::VecDeque;
use std::hash::Hasher;

mod edges;
mod known;
mod walk;
use edges::{edge_line, edges_at, Pivot, PIVOTS_PER_FACTORISATION};
pub(super) use walk::pivot_vertices;

/// A row is active at a point when its slack is at most this, relative to the row's norm and
/// the set's scale. Exact vertices closer than about this are merged. Double-double rounding
/// in a basic solution of condition κ is about 1e-32·κ, far below it for any κ < 1e12.
pub const PIVOT_ACTIVE_TOL: f64 = 1e-18;

/// Two vertices closer than this (∞-norm, relative to the scale) are one: half the active
/// tolerance, so an edge, at least the active tolerance long, never ends where it started.
pub const PIVOT_MERGE_TOL: f64 = 0.5 * PIVOT_ACTIVE_TOL;

/// A row whose exact aᵢ·d is within this (relative to ‖aᵢ‖‖d‖) of zero is parallel to the edge:
/// exactly degenerate rows, whose double-double residue is about 1e-32.
const PARALLEL_DD: f64 = 1e-24;

/// A unit ray of a degenerate cone (found in f64) keeps the rows with |âᵢ·d| at most this as
/// tight along it.
const RAY_TIGHT: f64 = 1e-11;

/// Rows are read in blocks of this many by the passes over all rows (products, ratio tests,
/// active rows): a block is decided by one test, or summed in registers, that vectorises.
const ROW_BLOCK: usize = 8;

/// The walk stops with [`PolytopeError::TooLarge`] beyond this many vertices.
pub const MAX_PIVOT_VERTICES: usize = 2_000_000;

/// The rows, row-major, with right-hand sides and norms.
pub(super) struct Rows {
    q: usize,
    a: Vec<f64>,
    /// The rows as a column-major m × q matrix: A·v for all rows at once is q axpys down its
    /// columns, with independent lanes instead of a reduction chain per row.
    a_cm: DMatrix<f64>,
    /// ‖aᵢ‖₁ of every row.
    l1: Vec<f64>,
    b: Vec<f64>,
    norm: Vec<f64>,
    /// Absolute slack tolerance per row: `PIVOT_ACTIVE_TOL · ‖aᵢ‖ · scale`.
    tol: Vec<f64>,
    scale: f64,
    /// (q + 3)·ε: the relative error bound of an f64 dot product with q terms, with margin.
    gamma: f64,
}

/// The rows active at a point, and every row's f64 slack there with its error bound.
type ActiveAndSlacks = (Vec<usize>, Vec<(f64, f64)>);

/// How a row stands at a point.
enum Standing {
    Inactive,
    Active,
    Violated,
}

impl Rows {
    /// Rows `aᵢ·x ≤ bᵢ` (`a` row-major, m × q) of a set of size `scale`.
    pub(super) fn new(a: Vec<f64>, b: Vec<f64>, q: usize, scale: f64) -> Self {
        let norm: Vec<f64> = a
            .chunks_exact(q)
            .map(|r| r.iter().map(|x| x * x).sum::<f64>().sqrt())
            .collect();
        let tol = norm.iter().map(|n| PIVOT_ACTIVE_TOL * n * scale).collect();
        let m = b.len();
        let a_cm = DMatrix::from_row_slice(m, q, &a);
        let l1 = a
            .chunks_exact(q)
            .map(|r| r.iter().map(|x| x.abs()).sum())
            .collect();
        Self {
            q,
            a,
            a_cm,
            l1,
            b,
            norm,
            tol,
            scale,
            gamma: (q as f64 + 3.0) * f64::EPSILON,
        }
    }
    fn len(&self) -> usize {
        self.b.len()
    }
    fn row(&self, i: usize) -> &[f64] {
        &self.a[i * self.q..(i + 1) * self.q]
    }
    /// Exact (double-double) aᵢ·x.
    fn dot(&self, i: usize, x: &[Dd]) -> Dd {
        let mut s = Dd::ZERO;
        for (a, xj) in self.row(i).iter().zip(x) {
            s += xj.mul_f64(*a);
        }
        s
    }
    fn slack(&self, i: usize, x: &[Dd]) -> Dd {
        Dd::from(self.b[i]) - self.dot(i, x)
    }
    twin! {
        Rows;
        /// A·V in f64 for the columns of V (q × k), with error bounds gamma·‖aᵢ‖₁·‖vⱼ‖_∞: any
        /// summation order is within γ_q = q·u/(1 − q·u) of Σ|aᵢₖvₖ| ≤ ‖aᵢ‖₁‖v‖_∞, and gamma is
        /// more than twice γ_q (the margin also holds V's own rounding, |v.lo| ≤ ε|v.hi|). The
        /// looser bound (against |A|·|V|) costs a second product nothing, and only decides which
        /// rows, already within rounding of zero, are looked at exactly.
        fn products(&self, v: &[f64], out: &mut Vec<f64>, err: &mut Vec<f64>) -> () = products_portable;
    }
    /// A·V into `out` (m × k, column-major) for V given column-major (q × k), and the columns'
    /// error factors into `err`; the walk reuses the buffers from vertex to vertex.
    #[inline(always)]
    fn products_portable(&self, v: &[f64], out: &mut Vec<f64>, err: &mut Vec<f64>) {
        err.clear();
        err.extend(
            v.chunks_exact(self.q)
                .map(|c| c.iter().fold(0.0_f64, |m, x| m.max(x.abs())) * self.gamma),
        );
        out.clear();
        out.reserve(self.len() * err.len());
        for col in v.chunks_exact(self.q) {
            self.row_sums(col, |sums| out.extend_from_slice(sums));
        }
    }
    /// aᵢ·x for every row, block after block of [`ROW_BLOCK`] rows (the last one shorter), each
    /// summed over A's columns in registers: axpys down the columns of A, independent lanes
    /// instead of a reduction chain per row. Every sum starts at 0 and adds the columns in
    /// order, as a dot product of one row would.
    #[inline(always)]
    fn row_sums(&self, x: &[f64], mut sink: impl FnMut(&[f64])) {
        let m = self.len();
        if m == 0 {
            return;
        }
        let a = self.a_cm.as_slice();
        let full = m - m % ROW_BLOCK;
        for first in (0..full).step_by(ROW_BLOCK) {
            let mut acc = [0.0; ROW_BLOCK];
            for (a_k, &xk) in a.chunks_exact(m).zip(x) {
                let a_k: &[f64; ROW_BLOCK] =
                    a_k[first..first + ROW_BLOCK].try_into().expect("a block");
                for (s, &aik) in acc.iter_mut().zip(a_k) {
                    *s += aik * xk;
                }
            }
            sink(&acc);
        }
        if full < m {
            let rest = &mut [0.0; ROW_BLOCK][..m - full];
            for (a_k, &xk) in a.chunks_exact(m).zip(x) {
                for (s, &aik) in rest.iter_mut().zip(&a_k[full..]) {
                    *s += aik * xk;
                }
            }
            sink(rest);
        }
    }
    twin! {
        Rows;
        /// The f64 slack bᵢ − aᵢ·x of every row at x (given by its leading parts) and a bound of
        /// its error, written over `out` (a spare buffer, returned).
        fn slacks_f64(&self, x: &[Dd], out: Vec<(f64, f64)>) -> Vec<(f64, f64)> = slacks_f64_portable;
    }
    #[inline(always)]
    fn slacks_f64_portable(&self, x: &[Dd], mut out: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
        let xf = DMatrix::from_iterator(self.q, 1, x.iter().map(|v| v.hi));
        let g = xf.amax() * self.gamma;
        out.clear();
        out.reserve(self.len());
        // a block's slacks appended at once from slices of its length (pushed one by one, with
        // a capacity test each, this was 2.5 times the products' cost on 2753 rows)
        self.row_sums(xf.as_slice(), |sums| {
            let at = out.len();
            let (b, l1) = (&self.b[at..at + sums.len()], &self.l1[at..at + sums.len()]);
            out.extend(
                sums.iter()
                    .zip(b)
                    .zip(l1)
                    .map(|((&ax, &b), &l1)| (b - ax, g * l1 + self.gamma * b.abs())),
            );
        });
        out
    }
    /// Row i at x, from its f64 slack s (error bound e) and, when that cannot decide, exactly.
    fn standing(&self, i: usize, x: &[Dd], s: f64, e: f64) -> Standing {
        let tol = self.tol[i];
        if s - e > tol {
            return Standing::Inactive;
        }
        if s + e < -tol {
            return Standing::Violated;
        }
        let exact = self.slack(i, x);
        if exact.gt(tol) {
            Standing::Inactive
        } else if exact.lt(-tol) {
            Standing::Violated
        } else {
            Standing::Active
        }
    }
    /// The active rows at x and the f64 slacks there (which the edges leaving x share), or
    /// None if x violates a row.
    fn active_if_feasible(&self, x: &[Dd]) -> Option<ActiveAndSlacks> {
        self.active_if_feasible_on(x, &[], Vec::new())
    }
    /// [`Rows::active_if_feasible`] at a basic solution x of the rows `on` (sorted): those
    /// are active by construction, so f64 not deciding them costs no exact slack. `spare` is a
    /// buffer for the slacks.
    fn active_if_feasible_on(
        &self,
        x: &[Dd],
        on: &[usize],
        spare: Vec<(f64, f64)>,
    ) -> Option<ActiveAndSlacks> {
        self.active_given(x, self.slacks_f64(x, spare), on)
    }
    twin! {
        Rows;
        /// [`Rows::active_if_feasible_on`] with the f64 slacks at x (and their error bounds)
        /// given.
        fn active_given(
            &self,
            x: &[Dd],
            slacks: Vec<(f64, f64)>,
            on: &[usize]
        ) -> Option<ActiveAndSlacks> = active_given_portable;
    }
    #[inline(always)]
    fn active_given_portable(
        &self,
        x: &[Dd],
        slacks: Vec<(f64, f64)>,
        on: &[usize],
    ) -> Option<ActiveAndSlacks> {
        let mut act = Vec::with_capacity(self.q);
        let mut next = on.iter().peekable();
        let tols = &self.tol[..slacks.len()];
        // most rows are certainly inactive: blocks of them are passed over by one test each,
        // which vectorises
        for (block, (sl, tl)) in slacks
            .chunks(ROW_BLOCK)
            .zip(tols.chunks(ROW_BLOCK))
            .enumerate()
        {
            let first = block * ROW_BLOCK;
            let next_on = next.peek().is_some_and(|&&r| r < first + sl.len());
            let inactive = |&(s, e): &(f64, f64), &tol: &f64| s - e > tol;
            // (a full block as arrays: one straight run of vector operations, no loop)
            let all_inactive = match (
                <&[(f64, f64); ROW_BLOCK]>::try_from(sl),
                <&[f64; ROW_BLOCK]>::try_from(tl),
            ) {
                (Ok(sl), Ok(tl)) => {
                    (0..ROW_BLOCK).fold(true, |all, k| all & inactive(&sl[k], &tl[k]))
                }
                _ => sl
                    .iter()
                    .zip(tl)
                    .fold(true, |all, (v, t)| all & inactive(v, t)),
            };
            if all_inactive && !next_on {
                continue;
            }
            for (k, (&(s, e), &tol)) in sl.iter().zip(tl).enumerate() {
                let i = first + k;
                let basic = next.next_if(|&&r| r == i).is_some();
                if s - e > tol {
                    continue;
                }
                if basic && s + e >= -tol {
                    act.push(i);
                    continue;
                }
                match self.standing(i, x, s, e) {
                    Standing::Inactive => {}
                    Standing::Active => act.push(i),
                    Standing::Violated => return None,
                }
            }
        }
        Some((act, slacks))
    }
    twin! {
        Rows;
        /// The f64 slacks at y = x + t·d from those at x (`at_x`, with error bounds) and aᵢ·d
        /// (`along`, error bound `g`·‖aᵢ‖₁), in O(m) instead of the O(q·m) of a fresh product.
        /// The bound adds to x's: t times aᵢ·d's error and the rounding of t to f64 (ε|t·aᵢ·d|),
        /// the rounding of the update itself (a product and a difference, 3ε of its terms), and
        /// the double-double rounding of y's coordinates (4ε²·‖aᵢ‖₁(‖x‖_∞ + |t|‖d‖_∞)).
        fn slacks_moved(
            &self,
            at_x: &[(f64, f64)],
            along: &[f64],
            g: f64,
            t: Dd,
            x: &[Dd],
            out: Vec<(f64, f64)>
        ) -> Vec<(f64, f64)> = slacks_moved_portable;
    }
    #[inline(always)]
    fn slacks_moved_portable(
        &self,
        at_x: &[(f64, f64)],
        along: &[f64],
        g: f64,
        t: Dd,
        x: &[Dd],
        mut out: Vec<(f64, f64)>,
    ) -> Vec<(f64, f64)> {
        let eps = f64::EPSILON;
        let tf = t.hi;
        let ta = tf.abs() * (1.0 + 2.0 * eps);
        let xmax = x.iter().fold(0.0_f64, |m, v| m.max(v.hi.abs()));
        let coords = 4.0 * eps * eps * (xmax + ta * g / self.gamma);
        out.clear();
        out.extend(
            at_x.iter()
                .zip(along)
                .zip(&self.l1)
                .map(|((&(s, e), &rd), &l1)| {
                    let sy = s - tf * rd;
                    let ey = e
                        + ta * (g * l1 + 4.0 * eps * rd.abs())
                        + 3.0 * eps * sy.abs()
                        + coords * l1;
                    (sy, ey)
                }),
        );
        out
    }
    twin! {
        Rows;
        /// The scan of [`first_hit`]: into `cands`, the rows that may stop the move (with
        /// whether f64 decided them).
        fn stopping_rows(
            &self,
            along: &[f64],
            g: f64,
            slacks: &[(f64, f64)],
            skip: &[usize],
            cands: &mut Vec<(usize, bool)>
        ) -> () = stopping_rows_portable;
    }
    #[inline(always)]
    fn stopping_rows_portable(
        &self,
        along: &[f64],
        g: f64,
        slacks: &[(f64, f64)],
        skip: &[usize],
        cands: &mut Vec<(usize, bool)>,
    ) {
        let lo_f = 1.0 - 4.0 * f64::EPSILON;
        let hi_f = 1.0 + 4.0 * f64::EPSILON;
        let widen = 1.0 + 8.0 * f64::EPSILON;
        // one pass: a running upper bound of t (the smallest (s + es)/(rd − erd) so far, each a
        // bound of the exact smallest t), and the rows whose lower bound reaches it when they are
        // read, filtered again by the final bound. Most rows are certainly beyond the bound or
        // moving away, which one well-predicted branch decides by multiplications.
        let m = along.len();
        let (l1, slacks) = (&self.l1[..m], &slacks[..m]);
        let mut upper = f64::INFINITY;
        cands.clear();
        let passed = |rd: f64, l1: f64, (s, es): (f64, f64), upper: f64| {
            let erd = g * l1;
            let decided = (rd > erd) & (s > es);
            let away = rd < -erd;
            let beyond = decided & ((s - es) * lo_f > upper * (rd + erd) * widen);
            away | beyond
        };
        for first in (0..m).step_by(ROW_BLOCK) {
            let end = (first + ROW_BLOCK).min(m);
            // a block of rows all beyond the bound or moving away is passed over by one test,
            // which vectorises; the others are read one by one, updating the bound
            let block = along[first..end]
                .iter()
                .zip(&l1[first..end])
                .zip(&slacks[first..end]);
            if block.fold(true, |all, ((&rd, &l1), &sl)| {
                all & passed(rd, l1, sl, upper)
            }) {
                continue;
            }
            for i in first..end {
                if passed(along[i], l1[i], slacks[i], upper) || skip.contains(&i) {
                    continue;
                }
                let (rd, erd, (s, es)) = (along[i], g * l1[i], slacks[i]);
                let decided = (rd > erd) & (s > es);
                if decided {
                    upper = upper.min((s + es) / (rd - erd) * hi_f);
                }
                // sign of aᵢ·d or of the slack undecided in f64: always looked at exactly
                cands.push((i, decided));
            }
        }
        cands.retain(|&(i, decided)| {
            let (rd, erd, (s, es)) = (along[i], g * l1[i], slacks[i]);
            !decided || (s - es) / (rd + erd) * lo_f <= upper
        });
    }
    /// The exact solution of `M x = r`, M made of the rows `idx` and the extra f64 rows.
    fn solve(&self, idx: &[usize], extra: &[&[f64]], rhs: &[Dd]) -> Option<Vec<Dd>> {
        let mut m: Vec<Dd> = Vec::with_capacity(self.q * self.q);
        for &i in idx {
            m.extend(self.row(i).iter().map(|&x| Dd::from(x)));
        }
        for r in extra {
            m.extend(r.iter().map(|&x| Dd::from(x)));
        }
        let lu = LuDd::new(m, self.q)?;
        lu.solve(rhs.to_vec())
    }
    fn basic_solution(&self, idx: &[usize]) -> Option<Vec<Dd>> {
        let rhs: Vec<Dd> = idx.iter().map(|&i| Dd::from(self.b[i])).collect();
        self.solve(idx, &[], &rhs)
    }
}

/// LU factors with partial pivoting in double-double (q × q, row-major).
struct LuDd {
    q: usize,
    m: Vec<Dd>,
    perm: Vec<usize>,
    /// 1 / U's diagonal.
    inv_diag: Vec<Dd>,
}

impl LuDd {
    fn new(mut m: Vec<Dd>, q: usize) -> Option<Self> {
        let big = m.iter().fold(0.0_f64, |b, x| b.max(x.hi.abs()));
        let mut perm: Vec<usize> = (0..q).collect();
        let mut inv_diag = Vec::with_capacity(q);
        for col in 0..q {
            let p = (col..q)
                .max_by(|&i, &j| m[i * q + col].hi.abs().total_cmp(&m[j * q + col].hi.abs()))?;
            if m[p * q + col].hi.abs() <= f64::MIN_POSITIVE.max(big * 1e-30) {
                return None;
            }
            if p != col {
                for j in 0..q {
                    m.swap(p * q + j, col * q + j);
                }
                perm.swap(p, col);
            }
            // one division per column: the multipliers and the back substitution use the
            // reciprocal (a few units of 2⁻¹⁰⁶ either way; divisions dominated the cost)
            let inv = Dd::from(1.0).div(m[col * q + col]);
            inv_diag.push(inv);
            for i in col + 1..q {
                let f = m[i * q + col] * inv;
                m[i * q + col] = f;
                if f.hi == 0.0 {
                    continue;
                }
                for j in col + 1..q {
                    let v = m[col * q + j];
                    m[i * q + j] -= f * v;
                }
            }
        }
        Some(Self {
            q,
            m,
            perm,
            inv_diag,
        })
    }
    fn solve(&self, rhs: Vec<Dd>) -> Option<Vec<Dd>> {
        let q = self.q;
        let mut x: Vec<Dd> = self.perm.iter().map(|&p| rhs[p]).collect();
        for i in 0..q {
            for j in 0..i {
                let v = x[j];
                x[i] -= self.m[i * q + j] * v;
            }
        }
        for i in (0..q).rev() {
            let mut s = x[i];
            for (j, xj) in x.iter().enumerate().skip(i + 1) {
                s -= self.m[i * q + j] * *xj;
            }
            x[i] = s * self.inv_diag[i];
        }
        x.iter().all(|v| v.hi.is_finite()).then_some(x)
    }
}

/// Vertices in f64 (in the rows' coordinates, q numbers each, vertex after vertex) and, for
/// each, the rows active at it.
pub(super) type VerticesAndRows = (Vec<f64>, Incidence);

/// The f64 slacks (a pair of numbers per row) kept for queued vertices, at most this many
/// pairs in all (1 MiB): a vertex whose slacks are not kept computes them again (one product
/// with the rows). It was 2²³ pairs (128 MiB), then 2¹⁹. A fresh process pays a page fault per
/// 4 KiB it first touches, and the 40-point 6-D rounded hull (1076 rows) touched 254 MiB in all,
/// most of it slacks; at 2¹⁹ it converted in 0.82 of the time as a process (pair by pair). A
/// queued vertex's kept slacks are long out of the cache when it is walked, and the slacks are
/// computed a block of rows at a time, so computing them again is cheap: 2¹⁶ against 2¹⁹ is
/// 0.96–1.01 of the time as a process on the 6-D hulls of 15 to 40 points (3440 → 2755 page
/// faults on 15), 0.87 and 0.96 in-process on 15 and 25 points, and 0.99–1.00 on the rounded
/// 3-D and 4-D 60-point fixtures. (2¹⁶ was 1.01–1.05 in-process before that block-wise pass.)
const SLACK_BUDGET: usize = 1 << 16;

/// Ray shooting from the interior point: q moves, each exactly in the null space of the rows
/// hit so far (a q × q double-double solve), each stopped by the exact first row hit, so the
/// vertex reached is feasible to double-double rounding.
fn first_vertex(rows: &Rows, c: &[f64]) -> Result<Vec<Dd>> {
    let q = rows.q;
    let mut y: Vec<Dd> = c.iter().map(|&x| Dd::from(x)).collect();
    let mut tight: Vec<usize> = Vec::new();
    let mut basis: Vec<Vec<f64>> = Vec::new(); // orthonormal basis of the tight rows' span
    for step in 0..q {
        // the complement of the tight rows' span, in f64: any basis of it will do, since only
        // the tight rows must be met exactly
        let mut comp: Vec<Vec<f64>> = Vec::new();
        let mut span = basis.clone();
        for k in 0..(q - step) {
            let g = free_direction(&span, q, step * q + k);
            span.push(g.clone());
            comp.push(g);
        }
        let extra: Vec<&[f64]> = comp.iter().map(|v| v.as_slice()).collect();
        let mut rhs = vec![Dd::ZERO; q];
        rhs[step] = Dd::from(1.0);
        let Some(d) = rows.solve(&tight, &extra, &rhs) else {
            return Err(PolytopeError::Numerical(
                "ray shooting lost its rank".into(),
            ));
        };
        let neg: Vec<Dd> = d.iter().map(|x| -*x).collect();
        let hit = ratio_test(rows, &y, &d, &tight)
            .map(|h| (h, d.clone()))
            .or_else(|| ratio_test(rows, &y, &neg, &tight).map(|h| (h, neg.clone())));
        let Some(((k, t), d)) = hit else {
            return Err(PolytopeError::Unbounded);
        };
        for (yj, dj) in y.iter_mut().zip(&d) {
            *yj += t * *dj;
        }
        tight.push(k);
        let mut r: Vec<f64> = rows.row(k).iter().map(|x| x / rows.norm[k]).collect();
        orthogonalise(&mut r, &basis);
        let nr = norm(&r);
        r.iter_mut().for_each(|x| *x /= nr);
        basis.push(r);
    }
    rows.basic_solution(&tight)
        .ok_or_else(|| PolytopeError::Numerical("the first vertex's rows are dependent".into()))
}

fn orthogonalise(r: &mut [f64], basis: &[Vec<f64>]) {
    for _ in 0..2 {
        for b in basis {
            let s: f64 = b.iter().zip(r.iter()).map(|(x, y)| x * y).sum();
            r.iter_mut().zip(b).for_each(|(x, y)| *x -= s * y);
        }
    }
}

/// A unit direction orthogonal to `basis`: the first of a fixed sequence of generic vectors
/// whose projection keeps at least a third of its length.
fn free_direction(basis: &[Vec<f64>], q: usize, step: usize) -> Vec<f64> {
    let mut best: Option<(f64, Vec<f64>)> = None;
    for k in 0..(q + 8) {
        // a deterministic, generic sequence (fractional parts of multiples of √2 and √3)
        let g: Vec<f64> = (0..q)
            .map(|j| {
                let x = ((step * 31 + k * 7 + j + 1) as f64) * std::f64::consts::SQRT_2
                    + (j as f64) * 1.732_050_807_568_877_2;
                x.fract() - 0.5
            })
            .collect();
        let mut r = g.clone();
        orthogonalise(&mut r, basis);
        let ratio = norm(&r) / norm(&g);
        if best.as_ref().is_none_or(|(b, _)| ratio > *b) {
            best = Some((ratio, r));
        }
        if ratio > 1.0 / 3.0 {
            break;
        }
    }
    let (_, mut r) = best.expect("at least one candidate");
    let nr = norm(&r);
    r.iter_mut().for_each(|x| *x /= nr);
    r
}

/// x0 + t·d.
fn along_line(x0: &[Dd], d: &[Dd], t: Dd) -> Vec<Dd> {
    x0.iter().zip(d).map(|(&x, &di)| x + t * di).collect()
}

/// The row that stops a move first, and its exact slack and aᵢ·d when a near-tie made the
/// test compute them.
struct Hit {
    row: usize,
    exact: Option<(Dd, Dd)>,
}

impl Hit {
    /// The exact step t = sᵢ / aᵢ·d to the row (0 from a point just outside it) and aᵢ·d,
    /// from the test's numbers or else from `exact(i)` (row i's slack and aᵢ·d).
    fn step(&self, exact: impl Fn(usize) -> (Dd, Dd)) -> (Dd, Dd) {
        let (s, rd) = self.exact.unwrap_or_else(|| exact(self.row));
        let s = if s.lt(0.0) { Dd::ZERO } else { s };
        (s.div(rd), rd)
    }
}

/// The row that stops a move x0 + t·d first (t ≥ 0), from aᵢ·d in f64 (`along`, error bound
/// `g`·‖aᵢ‖₁) and the f64 slacks at x0, both computed beforehand (for all the edges at a
/// vertex at once). When only one row remains and f64 decided it, it is the row, and no
/// double-double work is done here; otherwise the remaining rows are compared exactly
/// (`exact(i)` gives row i's slack and aᵢ·d in double-double). `cands` is scratch space.
fn first_hit(
    rows: &Rows,
    along: &[f64],
    g: f64,
    slacks: &[(f64, f64)],
    skip: &[usize],
    cands: &mut Vec<(usize, bool)>,
    exact: impl Fn(usize) -> (Dd, Dd),
) -> Option<Hit> {
    rows.stopping_rows(along, g, slacks, skip, cands);
    if let [(row, true)] = cands.as_slice() {
        return Some(Hit {
            row: *row,
            exact: None,
        });
    }
    // the smallest t = sᵢ / aᵢ·d, compared as sᵢ·(a·d)_best < s_best·aᵢ·d (both aᵢ·d > 0)
    let dnorm_tiny = PARALLEL_DD * g / rows.gamma;
    let mut best: Option<(Dd, Dd, usize)> = None;
    for &(i, _) in cands.iter() {
        let (s, rd) = exact(i);
        if !rd.gt(dnorm_tiny * rows.norm[i]) {
            continue; // parallel to the line or moving away
        }
        let s = if s.lt(0.0) { Dd::ZERO } else { s };
        if best.is_none_or(|(bs, brd, _)| (s * brd).cmp(bs * rd).is_lt()) {
            best = Some((s, rd, i));
        }
    }
    best.map(|(s, rd, row)| Hit {
        row,
        exact: Some((s, rd)),
    })
}

/// The row that stops x0 + t·d first (t ≥ 0) and that t, decided exactly ([`first_hit`] on
/// the f64 slacks at x0 and the f64 products A·d).
fn ratio_test(rows: &Rows, x0: &[Dd], d: &[Dd], skip: &[usize]) -> Option<(usize, Dd)> {
    let slacks = rows.slacks_f64(x0, Vec::new());
    let (mut along, mut g) = (Vec::new(), Vec::new());
    let dir: Vec<f64> = d.iter().map(|v| v.hi).collect();
    rows.products(&dir, &mut along, &mut g);
    let exact = |i| (rows.slack(i, x0), rows.dot(i, d));
    let hit = first_hit(
        rows,
        along.as_slice(),
        g[0],
        &slacks,
        skip,
        &mut Vec::new(),
        exact,
    )?;
    Some((hit.row, hit.step(exact).0))
}

/// `k` independent rows among `idx` (greedy Gram–Schmidt on the unit rows, in order).
fn independent_subset(rows: &Rows, idx: &[usize], k: usize) -> Vec<usize> {
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut out = Vec::new();
    for &i in idx {
        let mut r: Vec<f64> = rows.row(i).iter().map(|x| x / rows.norm[i]).collect();
        orthogonalise(&mut r, &basis);
        let nr = norm(&r);
        if nr > 1e-9 {
            r.iter_mut().for_each(|x| *x /= nr);
            basis.push(r);
            out.push(i);
            if out.len() == k {
                break;
            }
        }
    }
    out
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_avx2_twins_compute_the_same_numbers_within_their_error_bounds() {
        // 37 rows (four full blocks and a remainder) in 5-D, and three directions
        let (m, q) = (37, 5);
        let a: Vec<f64> = (0..m * q)
            .map(|k| ((k as f64) * 0.731).sin() * 10f64.powi((k % 5) as i32 - 2))
            .collect();
        let b: Vec<f64> = (0..m).map(|i| 1.0 + (i as f64 * 0.37).cos()).collect();
        let rows = Rows::new(a, b, q, 1.0);
        let v = DMatrix::from_fn(q, 3, |i, j| ((i * 3 + j) as f64 * 1.9).cos());
        let (mut p, mut pp, mut g, mut gp) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        rows.products(v.as_slice(), &mut p, &mut g);
        rows.products_portable(v.as_slice(), &mut pp, &mut gp);
        assert_eq!(p.len(), m * 3);
        assert!(p
            .iter()
            .zip(pp.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        assert_eq!(g, gp);
        let x: Vec<Dd> = (0..q).map(|j| Dd::from(0.1 * j as f64)).collect();
        let s = rows.slacks_f64(&x, Vec::new());
        assert_eq!(s, rows.slacks_f64_portable(&x, Vec::new()));
        // a long step, so the moved slacks' bound is mostly the step's error, not x's
        let t = Dd::from(1000.0).div(Dd::from(3.0));
        let along = &p[..m];
        assert_eq!(
            rows.slacks_moved(&s, along, g[0], t, &x, Vec::new()),
            rows.slacks_moved_portable(&s, along, g[0], t, &x, vec![(1.0, 1.0); 3])
        );
        let (mut c1, mut c2) = (Vec::new(), Vec::new());
        rows.stopping_rows(along, g[0], &s, &[], &mut c1);
        rows.stopping_rows_portable(along, g[0], &s, &[], &mut c2);
        assert_eq!(c1, c2);
        assert!(!c1.is_empty(), "a direction meets some row");
        // the error bounds hold against double-double: the products, the slacks at x, and
        // the slacks moved to y = x + t·d
        let d: Vec<Dd> = v.column(0).iter().map(|&x| Dd::from(x)).collect();
        let y: Vec<Dd> = x.iter().zip(&d).map(|(&a, &b)| a + t * b).collect();
        let moved = rows.slacks_moved(&s, along, g[0], t, &x, Vec::new());
        for i in 0..m {
            let ad = rows.dot(i, &d);
            assert!(
                (Dd::from(along[i]) - ad).hi.abs() <= g[0] * rows.l1[i],
                "row {i}"
            );
            let sx = rows.slack(i, &x);
            assert!((Dd::from(s[i].0) - sx).hi.abs() <= s[i].1, "row {i}");
            let sy = rows.slack(i, &y);
            assert!(
                (Dd::from(moved[i].0) - sy).hi.abs() <= moved[i].1,
                "row {i}"
            );
        }
    }

    #[test]
    fn basic_solutions_are_double_double_accurate() {
        let a: Vec<f64> = (0..16)
            .map(|k| (k as f64 * 1.37).sin() * 3.0 + if k % 5 == 0 { 4.0 } else { 0.0 })
            .collect();
        let b: Vec<f64> = (0..4).map(|k| (k as f64 * 0.7).cos()).collect();
        let rows = Rows::new(a, b, 4, 1.0);
        let x = rows.basic_solution(&[0, 1, 2, 3]).unwrap();
        for i in 0..4 {
            let s = rows.slack(i, &x);
            assert!(s.hi.abs() < 1e-30, "slack {i}: {s:?}");
        }
    }
}
