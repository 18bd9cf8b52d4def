//! A dense strictly convex QP solver: the dual active-set method of Goldfarb & Idnani,
//! "A numerically stable dual method for solving strictly convex quadratic programs",
//! Math. Programming 27 (1983).
//!
//! ```text
//!     min ½ xᵀHx + gᵀx   s.t.   c_iᵀx ≤ d_i  (i = 1..m),   H ≻ 0.
//! ```
//!
//! It starts at the unconstrained minimum x = −H⁻¹g, which is dual feasible, and adds the
//! most violated constraint at a time, moving primal and dual variables so that every
//! active constraint stays tight and every multiplier non-negative, dropping a constraint
//! when its multiplier would turn negative. The dual objective rises strictly, so it ends —
//! at the exact optimum, not within a tolerance of it — after a number of steps close to
//! the number of constraints active there. The factorisation it carries is J = L⁻ᵀQ with
//! H = LLᵀ and JᵀN_A = [R; 0] (N_A the active normals), updated by Givens rotations when a
//! constraint enters or leaves: O(n²) per change, plus the search for the row to add. That
//! search is partial pricing: the most violated row of the first window of rows (an eighth of
//! them, at least 64, taken cyclically) that has a violated one, rather than of all m rows.
//! The method is the same for any choice of violated row; the most violated overall saves a
//! few steps, but on the obstacle QPs at Hp = 32 the full O(mn) scan at every step cost more
//! than those steps (measured: 2.86 → 2.03 ms per converged SQP solve).
//!
//! For the MPC's condensed QP (25 variables, about 370 rows at Hp = 16) only a dozen or two
//! rows are active at the optimum, so a solve costs a few dozen such steps — far less than
//! the sparse interior-point solve of the multiple-shooting QP, which cannot be warm-started
//! and pays ~10 factorisations of the full KKT system.

use super::kernels::{axpy, dot, dot_and_norm2};
use super::wide::twin;
use nalgebra::{DMatrix, DVector};

/// Relative feasibility tolerance: row i counts as violated when
/// c_iᵀx − d_i > FEAS_TOL·(1 + |d_i| + ‖c_i‖·‖x‖).
pub const FEAS_TOL: f64 = 1e-10;

/// A new normal whose component outside the span of the active normals is below this
/// (relative to its norm) is treated as dependent on them.
const DEPENDENCE_TOL: f64 = 1e-12;

/// The outcome of a solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DasStatus {
    /// Optimal.
    Solved,
    /// The constraints admit no point (the violated row cannot be reached).
    Infeasible,
    /// H is not positive definite.
    NotConvex,
    /// The step limit was reached.
    MaxIterations,
}

/// The solution and the work done.
#[derive(Debug, Clone, PartialEq)]
pub struct DasSolution {
    /// Status.
    pub status: DasStatus,
    /// The last primal iterate (optimal when solved).
    pub x: DVector<f64>,
    /// Rows active at the end, with their multipliers (≥ 0).
    pub active: Vec<(usize, f64)>,
    /// Active-set changes, the warm start's included.
    pub iterations: u32,
}

/// The state of the method: an "S-pair" — x minimises the objective on the manifold where
/// the active rows hold with equality, and their multipliers are ≥ 0 — with its factors.
struct State<'a> {
    ct: &'a DMatrix<f64>,
    d: &'a DVector<f64>,
    norms: Vec<f64>,
    /// Row i touches only variables 0..support[i].
    support: Vec<usize>,
    /// L⁻ᵀ, the factor J of the unconstrained start.
    j0: DMatrix<f64>,
    /// Jᵀg, rotated with J's columns (so that a refresh need not form it again).
    jg: Vec<f64>,
    g: &'a DVector<f64>,
    x: DVector<f64>,
    j: DMatrix<f64>,
    r: DMatrix<f64>,
    active: Vec<usize>,
    u: Vec<f64>,
    is_active: Vec<bool>,
    dvec: DVector<f64>,
    z: DVector<f64>,
    rr: Vec<f64>,
    /// x in J's coordinates (x = Jy), a refresh's scratch.
    y: Vec<f64>,
    iterations: u32,
    /// Where the next most-violated scan starts.
    price_from: usize,
}

/// What one attempt to make a row active did.
enum Added {
    /// It is active.
    Yes,
    /// Its normal lies in the span of the active ones.
    Dependent,
}

impl<'a> State<'a> {
    #[inline(always)]
    fn new(
        h: &DMatrix<f64>,
        g: &'a DVector<f64>,
        ct: &'a DMatrix<f64>,
        d: &'a DVector<f64>,
        support: Option<&[usize]>,
    ) -> Option<Self> {
        let n = g.len();
        let support: Vec<usize> = match support {
            Some(s) => s.iter().map(|&l| l.min(n)).collect(),
            None => vec![n; d.len()],
        };
        let chol = h.clone().cholesky()?;
        let j0 = inverse_transpose_lower(chol.l_dirty())?;
        // rows are zero beyond their support (the caller's promise), so the norms skip it too
        let norms = (0..d.len())
            .map(|i| ct.column(i).rows(0, support[i]).norm())
            .collect();
        let mut s = Self {
            ct,
            d,
            norms,
            support,
            jg: vec![0.0; n],
            j0,
            g,
            x: DVector::zeros(n),
            j: DMatrix::zeros(n, n),
            r: DMatrix::zeros(n, n),
            active: Vec::new(),
            u: Vec::new(),
            is_active: vec![false; d.len()],
            dvec: DVector::zeros(n),
            z: DVector::zeros(n),
            rr: vec![0.0; n],
            y: vec![0.0; n],
            iterations: 0,
            price_from: 0,
        };
        s.reset();
        Some(s)
    }

    /// The unconstrained minimum x = −H⁻¹g with no active row, J = L⁻ᵀ.
    #[inline(always)]
    fn reset(&mut self) {
        self.j.copy_from(&self.j0);
        // x = −H⁻¹g = −L⁻ᵀ(L⁻¹g) = −J₀(J₀ᵀg), from the products already at hand; J₀ = L⁻ᵀ is
        // upper triangular, so column c is zero below row c
        let (n, j0, g) = (self.x.len(), self.j0.as_slice(), self.g.as_slice());
        let x = self.x.as_mut_slice();
        x.fill(0.0);
        for (c, jgc) in self.jg.iter_mut().enumerate() {
            let column = &j0[c * n..=c * n + c];
            *jgc = dot(column, &g[..=c]);
            axpy(-*jgc, column, &mut x[..=c]);
        }
        self.r.fill(0.0);
        for &i in &self.active {
            self.is_active[i] = false;
        }
        self.active.clear();
        self.u.clear();
    }

    /// The primal direction z = J₂d₂ and dual direction r = R⁻¹d₁ for row p (d = Jᵀn_p,
    /// n_p = −c_p); returns ‖d₂‖ > 0 (whether z moves row p at all).
    #[inline(always)]
    fn directions(&mut self, p: usize) -> bool {
        let (n, q) = (self.x.len(), self.active.len());
        self.normal_in_j(p);
        self.project();
        // R r = d₁ by columns (R is column-major, so each column is one contiguous slice)
        self.rr[..q].copy_from_slice(&self.dvec.as_slice()[..q]);
        upper_solve_in_place(&self.r, &mut self.rr[..q]);
        // ‖d₂‖² = zᵀn_p: the part of the normal outside the active span, in H's metric
        self.dvec.rows(q, n - q).norm() > DEPENDENCE_TOL * self.dvec.norm()
    }

    /// z = J₂d₂: the part of the normal in `dvec` outside the active span, back in x's space.
    #[inline(always)]
    fn project(&mut self) {
        let (n, q) = (self.x.len(), self.active.len());
        let (js, z) = (self.j.as_slice(), self.z.as_mut_slice());
        z.fill(0.0);
        for c in q..n {
            axpy(self.dvec[c], &js[c * n..(c + 1) * n], z);
        }
    }

    /// d = Jᵀn_p (n_p = −c_p) into `dvec`.
    #[inline(always)]
    fn normal_in_j(&mut self, p: usize) {
        let (n, len) = (self.x.len(), self.support[p]);
        // over the row's support only: the columns of J are contiguous, so each entry is one dot
        let row = &self.ct.as_slice()[p * n..p * n + len];
        let js = self.j.as_slice();
        for (c, dc) in self.dvec.iter_mut().enumerate() {
            *dc = -dot(&js[c * n..c * n + len], row);
        }
    }

    /// Add row p to the factors only (J and R), leaving x and the multipliers to a
    /// [`State::refresh`]: what a warm start needs, without the primal and dual directions of
    /// a step (z = J₂d₂, r = R⁻¹d₁) that it would discard.
    #[inline(always)]
    fn factor_in(&mut self, p: usize) -> Added {
        self.iterations += 1;
        self.normal_in_j(p);
        let (n, q) = (self.x.len(), self.active.len());
        if self.dvec.rows(q, n - q).norm() <= DEPENDENCE_TOL * self.dvec.norm() {
            return Added::Dependent;
        }
        self.push_active(p, 0.0);
        Added::Yes
    }

    /// s_p = d_p − c_pᵀx (negative: violated).
    #[inline(always)]
    fn slack(&self, p: usize) -> f64 {
        self.d[p] - self.row_dot(p, &self.x)
    }

    /// c_pᵀv over the row's support.
    #[inline(always)]
    fn row_dot(&self, p: usize, v: &DVector<f64>) -> f64 {
        let (len, n) = (self.support[p], v.len());
        dot(
            &self.ct.as_slice()[p * n..p * n + len],
            &v.as_slice()[..len],
        )
    }

    /// Make row p active with multiplier `up`; `dvec` must hold d = Jᵀn_p for the current
    /// factors.
    #[inline(always)]
    fn push_active(&mut self, p: usize, up: f64) {
        let q = self.active.len();
        add_constraint((&mut self.j, &mut self.jg), &mut self.r, &mut self.dvec, q);
        self.active.push(p);
        self.u.push(up);
        self.is_active[p] = true;
    }

    #[inline(always)]
    fn remove_active(&mut self, l: usize) {
        let q = self.active.len();
        self.is_active[self.active[l]] = false;
        drop_constraint((&mut self.j, &mut self.jg), &mut self.r, l, q);
        self.active.remove(l);
        self.u.remove(l);
    }

    /// The method's step for a violated row p: full steps that make it active, partial steps
    /// that drop a row whose multiplier reaches zero first.
    #[inline(always)]
    fn add(&mut self, p: usize, max_iter: u32) -> Result<(), DasStatus> {
        let mut up = 0.0;
        loop {
            self.iterations += 1;
            if self.iterations > max_iter {
                return Err(DasStatus::MaxIterations);
            }
            let moves = self.directions(p);
            let (mut t1, mut l) = (f64::INFINITY, None);
            for (k, &uk) in self.u.iter().enumerate() {
                if self.rr[k] > 0.0 {
                    let t = uk / self.rr[k];
                    if t < t1 {
                        t1 = t;
                        l = Some(k);
                    }
                }
            }
            let zn = -self.row_dot(p, &self.z);
            let t2 = if moves && zn > 0.0 {
                -self.slack(p) / zn
            } else {
                f64::INFINITY
            };
            let t = t1.min(t2);
            if t.is_infinite() {
                return Err(DasStatus::Infeasible);
            }
            for (k, uk) in self.u.iter_mut().enumerate() {
                *uk -= t * self.rr[k];
            }
            up += t;
            if t2.is_finite() {
                self.x.axpy(t, &self.z, 1.0);
            }
            if t == t2 {
                self.push_active(p, up);
                return Ok(());
            }
            let l = l.expect("a finite partial step has a blocking row");
            self.remove_active(l);
        }
    }

    /// The most violated inactive row (violation over its norm) of the first window of rows
    /// that has one, the windows taken cyclically from where the last choice was found
    /// (partial pricing); None when no row is violated.
    #[inline(always)]
    fn most_violated(&mut self) -> Option<usize> {
        let m = self.d.len();
        let xn = self.x.norm();
        let window = PRICING_WINDOW.max(m / 8);
        let mut start = self.price_from.min(m);
        let mut scanned = 0;
        let (ct, x) = (self.ct.as_slice(), self.x.as_slice());
        let n = x.len();
        while scanned < m {
            let len = window.min(m - scanned);
            let (mut p, mut worst) = (None, 0.0);
            // the window wraps at most once: two plain ranges, no index arithmetic per row
            let first = start..(start + len).min(m);
            let second = 0..(start + len).saturating_sub(m);
            for i in first.chain(second) {
                if self.is_active[i] || self.norms[i] == 0.0 {
                    continue;
                }
                let len = self.support[i];
                let v = dot(&ct[i * n..i * n + len], &x[..len]) - self.d[i];
                if v > FEAS_TOL * (1.0 + self.d[i].abs() + self.norms[i] * xn) {
                    let scaled = v / self.norms[i];
                    if scaled > worst {
                        worst = scaled;
                        p = Some(i);
                    }
                }
            }
            scanned += len;
            start = (start + len) % m;
            if p.is_some() {
                self.price_from = start;
                return p;
            }
        }
        None
    }

    /// Start from the rows `guess` (a previous active set): make them hold with equality; drop
    /// those whose multipliers come out negative and repeat, so that the result is an S-pair.
    /// Falls back to the cold start if that does not settle in a few rounds.
    ///
    /// The rows dropped leave by the same rotations as a drop in [`State::add`], so the rows
    /// that stay keep their factors: rebuilding the remaining set from the unconstrained start,
    /// as this once did, re-added about 30 rows to drop 2 on the obstacle QPs at Hp = 32.
    #[inline(always)]
    fn warm_start(&mut self, guess: &[usize]) {
        for &p in guess {
            if p < self.d.len() && !self.is_active[p] && self.norms[p] > 0.0 {
                let _ = self.factor_in(p);
            }
        }
        for _ in 0..WARM_ROUNDS {
            self.refresh();
            // from the last position down, so that the positions still to drop do not move
            let negative: Vec<usize> = (0..self.active.len())
                .filter(|&k| self.u[k] < 0.0)
                .collect();
            if negative.is_empty() {
                return;
            }
            for &k in negative.iter().rev() {
                self.iterations += 1;
                self.remove_active(k);
            }
        }
        self.reset();
    }

    /// Recompute x and the multipliers of the current active set from the factors alone.
    /// With x = Jy the problem becomes min ½‖y‖² + (Jᵀg)ᵀy s.t. Rᵀy₁ = b_A (b_i = −d_i in the
    /// ≥ form), so y₁ = R⁻ᵀb_A, y₂ = −(Jᵀg)₂ and u = R⁻¹(y₁ + (Jᵀg)₁). The steps that built
    /// the state accumulate rounding in proportion to their lengths, while J and R come from
    /// orthogonal rotations and stay accurate. A warm start builds only J and R
    /// ([`State::factor_in`]) and takes x and u from here: stepping to each guessed row from
    /// the unconstrained minimum, as it once did, made long steps (ε sits at −λ/ρ there) and
    /// computed directions it then discarded. Jᵀg is not formed here: it is rotated with J.
    #[inline(always)]
    fn refresh(&mut self) {
        let (n, q) = (self.x.len(), self.active.len());
        let jg = &self.jg;
        let y = &mut self.y;
        let rs = self.r.as_slice();
        for k in 0..q {
            // Rᵀy₁ = b_A row k: column k of R, contiguous
            let rk = &rs[k * n..k * n + k];
            y[k] = (-self.d[self.active[k]] - dot(rk, &y[..k])) / rs[k * n + k];
        }
        for k in q..n {
            y[k] = -jg[k];
        }
        let (js, x) = (self.j.as_slice(), self.x.as_mut_slice());
        x.fill(0.0);
        for (c, &yc) in y.iter().enumerate() {
            axpy(yc, &js[c * n..(c + 1) * n], x);
        }
        for i in 0..q {
            self.u[i] = y[i] + jg[i];
        }
        upper_solve_in_place(&self.r, &mut self.u[..q]);
    }

    #[inline(always)]
    fn finish(self, status: DasStatus) -> DasSolution {
        DasSolution {
            status,
            x: self.x,
            active: self.active.into_iter().zip(self.u).collect(),
            iterations: self.iterations,
        }
    }
}

/// The safety net's tolerance on [`KktResiduals::worst`]: a solve the controller accepts meets
/// its KKT conditions to this, each residual relative to the data's scale. The method itself
/// ends at about 1e-14; anything near this bound means rounding has taken over.
pub const KKT_TOL: f64 = 1e-7;

/// How well a solution meets the KKT conditions of min ½xᵀHx + gᵀx s.t. Cᵀx ≤ d, each part
/// relative to the data's scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KktResiduals {
    /// ‖Hx + g + Σ u_i c_i‖∞ / (1 + ‖g‖∞ + ‖H‖∞‖x‖∞).
    pub stationarity: f64,
    /// max_i (c_iᵀx − d_i)⁺ / (1 + |d_i| + ‖c_i‖‖x‖).
    pub primal: f64,
    /// The most negative multiplier, relative to the largest (0 when none is negative).
    pub dual: f64,
    /// max over the active rows of |c_iᵀx − d_i| / (1 + |d_i| + ‖c_i‖‖x‖).
    pub complementarity: f64,
}

impl KktResiduals {
    /// The largest of the four.
    pub fn worst(&self) -> f64 {
        self.stationarity
            .max(self.primal)
            .max(self.dual)
            .max(self.complementarity)
    }
}

/// The KKT residuals of `sol` for the QP (H, g, ct, d) (one row normal per column of `ct`).
pub fn kkt_residuals(
    h: &DMatrix<f64>,
    g: &DVector<f64>,
    ct: &DMatrix<f64>,
    d: &DVector<f64>,
    sol: &DasSolution,
) -> KktResiduals {
    let x = &sol.x;
    let xn = x.norm();
    let mut grad = h * x + g;
    let umax = sol.active.iter().map(|a| a.1.abs()).fold(0.0, f64::max);
    let (mut dual, mut complementarity) = (0.0f64, 0.0f64);
    for &(i, ui) in &sol.active {
        grad.axpy(ui, &ct.column(i), 1.0);
        dual = dual.max(-ui / (1.0 + umax));
        let gap = (ct.column(i).dot(x) - d[i]).abs();
        complementarity = complementarity.max(gap / (1.0 + d[i].abs() + ct.column(i).norm() * xn));
    }
    // one pass over each row for c_iᵀx and ‖c_i‖ (the check reads every row, so it does
    // not rely on the solver's support hint)
    let n = x.len();
    let primal = (0..d.len())
        .map(|i| {
            let (cx, cc) = dot_and_norm2(&ct.as_slice()[i * n..(i + 1) * n], x.as_slice());
            (cx - d[i]).max(0.0) / (1.0 + d[i].abs() + cc.sqrt() * xn)
        })
        .fold(0.0, f64::max);
    let scale = 1.0 + g.amax() + h.amax() * h.nrows() as f64 * x.amax();
    KktResiduals {
        stationarity: grad.amax() / scale,
        primal,
        dual,
        complementarity,
    }
}

/// The fewest rows a partial-pricing window holds (an eighth of the rows when that is more).
const PRICING_WINDOW: usize = 64;

/// Rounds of dropping negative multipliers in a warm start before it gives up.
const WARM_ROUNDS: usize = 4;

/// Solve min ½xᵀHx + gᵀx s.t. `ct.column(i)ᵀ x ≤ d[i]`, from the unconstrained minimum.
/// `ct` is n × m (one constraint normal per column, so each is contiguous).
pub fn solve(
    h: &DMatrix<f64>,
    g: &DVector<f64>,
    ct: &DMatrix<f64>,
    d: &DVector<f64>,
    max_iter: u32,
) -> DasSolution {
    solve_from(h, g, ct, d, None, &[], max_iter)
}

twin! {
    /// As [`solve`], with two aids. `support[i]`, if given, says that row i touches only the
    /// variables `0..support[i]` (zeros beyond are then never read). `guess` is a set of rows to
    /// start from as active (e.g. the previous SQP iteration's active set); a wrong guess costs
    /// time, never the result: the start is turned into a valid state of the method (or abandoned
    /// for the cold one) before it proceeds.
    /// (Compiled for AVX2 when the processor has it: [`super::wide`].)
    pub fn solve_from(
        h: &DMatrix<f64>,
        g: &DVector<f64>,
        ct: &DMatrix<f64>,
        d: &DVector<f64>,
        support: Option<&[usize]>,
        guess: &[usize],
        max_iter: u32,
    ) -> DasSolution = solve_from_portable;
}

#[inline(always)]
fn solve_from_portable(
    h: &DMatrix<f64>,
    g: &DVector<f64>,
    ct: &DMatrix<f64>,
    d: &DVector<f64>,
    support: Option<&[usize]>,
    guess: &[usize],
    max_iter: u32,
) -> DasSolution {
    let Some(mut s) = State::new(h, g, ct, d, support) else {
        return DasSolution {
            status: DasStatus::NotConvex,
            x: DVector::zeros(g.len()),
            active: vec![],
            iterations: 0,
        };
    };
    if !guess.is_empty() {
        s.warm_start(guess);
    }
    loop {
        let Some(p) = s.most_violated() else {
            s.refresh();
            return s.finish(DasStatus::Solved);
        };
        if let Err(status) = s.add(p, max_iter) {
            return s.finish(status);
        }
        // keep the next choice of row and step exact (O(n²), against O(mn) for the choice).
        // Measured without it (one refresh at the end): 10–15 % faster, but on the stress
        // suite's QPs whose ε has almost no curvature the multipliers drifted until the end's
        // refresh found one negative
        s.refresh();
    }
}

/// L⁻ᵀ for a lower-triangular L with a nonzero diagonal (only L's lower triangle is read).
/// Column i of U = L⁻ᵀ is row i of L⁻¹, and the rows of LX = I give
/// X[i, :] = (e_iᵀ − Σ_{k<i} L[i, k]·X[k, :]) / L[i, i], where X[k, :] is zero beyond k: so each
/// column of U is a sum of the earlier ones, axpys over contiguous prefixes, and one scaling.
/// That is n³/6 flops, against n³/2 for a general triangular solve with n right-hand sides,
/// with n divisions rather than one per entry.
#[inline(always)]
fn inverse_transpose_lower(l: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = l.nrows();
    let ls = l.as_slice();
    if (0..n).any(|k| ls[k * n + k] == 0.0 || !ls[k * n + k].is_finite()) {
        return None;
    }
    let mut u = DMatrix::zeros(n, n);
    let us = u.as_mut_slice();
    for i in 0..n {
        let (done, rest) = us.split_at_mut(i * n);
        let col = &mut rest[..=i];
        col[i] = 1.0;
        for k in 0..i {
            let lik = ls[k * n + i];
            if lik != 0.0 {
                axpy(-lik, &done[k * n..=k * n + k], &mut col[..=k]);
            }
        }
        let inv = 1.0 / ls[i * n + i];
        for v in col.iter_mut() {
            *v *= inv;
        }
    }
    Some(u)
}

/// Givens rotation (c, s) with c·a + s·b = hypot(a, b), −s·a + c·b = 0.
#[inline(always)]
fn givens(a: f64, b: f64) -> (f64, f64, f64) {
    // no overflow is possible at the magnitudes of a QP's factors; sqrt is 3× faster than hypot
    let h = (a * a + b * b).sqrt();
    if h == 0.0 {
        (1.0, 0.0, 0.0)
    } else {
        (a / h, b / h, h)
    }
}

/// Rotate columns a, b of J: J ← J·[[c, −s], [s, c]], and entries a, b of Jᵀg with them.
#[inline(always)]
fn rotate_columns((j, jg): (&mut DMatrix<f64>, &mut [f64]), a: usize, b: usize, c: f64, s: f64) {
    debug_assert!(a < b);
    let (ga, gb) = (jg[a], jg[b]);
    jg[a] = c * ga + s * gb;
    jg[b] = -s * ga + c * gb;
    let n = j.nrows();
    // columns are contiguous: two disjoint slices, so the loop has no bounds checks
    let (left, right) = j.as_mut_slice().split_at_mut(b * n);
    let (ca, cb) = (&mut left[a * n..(a + 1) * n], &mut right[..n]);
    for (ja, jb) in ca.iter_mut().zip(cb.iter_mut()) {
        let (x, y) = (*ja, *jb);
        *ja = c * x + s * y;
        *jb = -s * x + c * y;
    }
}

/// Solve R₁₁w = b in place for the leading q × q upper triangle of R (q = b.len()), by columns:
/// w_c = b_c / R_cc, then b₀..c ← b₀..c − w_c·R₀..c,c, each column one contiguous slice.
#[inline(always)]
fn upper_solve_in_place(r: &DMatrix<f64>, b: &mut [f64]) {
    let n = r.nrows();
    let rs = r.as_slice();
    for c in (0..b.len()).rev() {
        let wc = b[c] / rs[c * n + c];
        b[c] = wc;
        axpy(-wc, &rs[c * n..c * n + c], &mut b[..c]);
    }
}

/// Make d = Jᵀn_p zero below position q by rotations of J's columns, and append d[0..=q] to R.
#[inline(always)]
fn add_constraint(
    (j, jg): (&mut DMatrix<f64>, &mut [f64]),
    r: &mut DMatrix<f64>,
    d: &mut DVector<f64>,
    q: usize,
) {
    let n = d.len();
    for k in (q + 1..n).rev() {
        let (c, s, h) = givens(d[k - 1], d[k]);
        if s == 0.0 {
            continue;
        }
        d[k - 1] = h;
        d[k] = 0.0;
        rotate_columns((j, jg), k - 1, k, c, s);
    }
    for i in 0..=q {
        r[(i, q)] = d[i];
    }
}

/// Remove active column l from R (q columns) and restore its triangle by rotations of rows,
/// mirrored on J's columns.
#[inline(always)]
fn drop_constraint(
    (j, jg): (&mut DMatrix<f64>, &mut [f64]),
    r: &mut DMatrix<f64>,
    l: usize,
    q: usize,
) {
    for c in l..q - 1 {
        for i in 0..q {
            r[(i, c)] = r[(i, c + 1)];
        }
    }
    for i in 0..q {
        r[(i, q - 1)] = 0.0;
    }
    for k in l..q - 1 {
        let (c, s, h) = givens(r[(k, k)], r[(k + 1, k)]);
        if s == 0.0 {
            continue;
        }
        r[(k, k)] = h;
        r[(k + 1, k)] = 0.0;
        for col in k + 1..q - 1 {
            let (a, b) = (r[(k, col)], r[(k + 1, col)]);
            r[(k, col)] = c * a + s * b;
            r[(k + 1, col)] = -s * a + c * b;
        }
        rotate_columns((j, jg), k, k + 1, c, s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inverse_transpose_of_a_lower_triangle() {
        let n = 7;
        let l = DMatrix::from_fn(n, n, |i, j| {
            if i < j {
                0.0
            } else if i == j {
                1.0 + i as f64
            } else {
                ((3 * i + 5 * j) % 7) as f64 - 3.0
            }
        });
        let j0 = inverse_transpose_lower(&l).unwrap();
        let eye = &j0 * l.transpose();
        assert!((eye - DMatrix::<f64>::identity(n, n)).amax() < 1e-12);
        let mut singular = l.clone();
        singular[(3, 3)] = 0.0;
        assert!(inverse_transpose_lower(&singular).is_none());
    }

    /// KKT conditions of the ≤ form: Hx + g + Σ u_i c_i = 0, u ≥ 0, feasibility, and
    /// complementarity on the active rows.
    fn kkt_residual(
        h: &DMatrix<f64>,
        g: &DVector<f64>,
        ct: &DMatrix<f64>,
        d: &DVector<f64>,
        s: &DasSolution,
    ) -> f64 {
        let mut grad = h * &s.x + g;
        for &(i, ui) in &s.active {
            assert!(ui >= -1e-12, "negative multiplier {ui}");
            grad.axpy(ui, &ct.column(i), 1.0);
            assert!(
                (ct.column(i).dot(&s.x) - d[i]).abs() < 1e-8,
                "active row not tight"
            );
        }
        let viol = (0..d.len())
            .map(|i| (ct.column(i).dot(&s.x) - d[i]).max(0.0))
            .fold(0.0, f64::max);
        grad.amax().max(viol)
    }

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    #[test]
    fn a_box_projection_is_exact() {
        // min ½‖x − (2, −3)‖² s.t. |x_i| ≤ 1  →  x = (1, −1)
        let h = DMatrix::identity(2, 2);
        let g = DVector::from_vec(vec![-2.0, 3.0]);
        let ct = DMatrix::from_row_slice(2, 4, &[1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0]);
        let d = DVector::from_element(4, 1.0);
        let s = solve(&h, &g, &ct, &d, 100);
        assert_eq!(s.status, DasStatus::Solved);
        assert!(
            (s.x[0] - 1.0).abs() < 1e-14 && (s.x[1] + 1.0).abs() < 1e-14,
            "{}",
            s.x
        );
        assert_eq!(s.active.len(), 2);
    }

    #[test]
    fn random_problems_meet_their_kkt_conditions() {
        let mut st = 7u64;
        for trial in 0..200 {
            let n = 2 + trial % 9;
            let m = 3 * n + trial % 7;
            let (h, g, ct, d) = feasible_problem(&mut st, n, m);
            let s = solve(&h, &g, &ct, &d, 1000);
            assert_eq!(s.status, DasStatus::Solved, "trial {trial}");
            let res = kkt_residual(&h, &g, &ct, &d, &s);
            assert!(res < 1e-8, "trial {trial}: KKT residual {res}");
        }
    }

    /// A random strictly convex QP with n variables and m rows that the origin satisfies.
    fn feasible_problem(
        st: &mut u64,
        n: usize,
        m: usize,
    ) -> (DMatrix<f64>, DVector<f64>, DMatrix<f64>, DVector<f64>) {
        let a = DMatrix::from_fn(n, n, |_, _| lcg(st));
        let h = &a * a.transpose() + DMatrix::identity(n, n) * 0.1;
        let g = DVector::from_fn(n, |_, _| 5.0 * lcg(st));
        let ct = DMatrix::from_fn(n, m, |_, _| lcg(st));
        let d = DVector::from_fn(m, |_, _| 0.1 + lcg(st).abs());
        (h, g, ct, d)
    }

    #[test]
    fn warm_starts_from_right_and_wrong_guesses_reach_the_same_optimum() {
        let mut st = 11u64;
        let mut saved = 0i64;
        for trial in 0..200 {
            let n = 3 + trial % 8;
            let m = 4 * n;
            let (h, g, ct, d) = feasible_problem(&mut st, n, m);
            let cold = solve(&h, &g, &ct, &d, 1000);
            assert_eq!(cold.status, DasStatus::Solved);
            let right: Vec<usize> = cold.active.iter().map(|a| a.0).collect();
            let warm = solve_from(&h, &g, &ct, &d, None, &right, 1000);
            assert_eq!(warm.status, DasStatus::Solved, "trial {trial}");
            assert!((&warm.x - &cold.x).amax() < 1e-9, "trial {trial}");
            assert!(kkt_residual(&h, &g, &ct, &d, &warm) < 1e-8);
            saved += i64::from(cold.iterations) - i64::from(warm.iterations);
            // a wrong guess: every third row, plus some of the right ones
            let wrong: Vec<usize> = (0..m)
                .step_by(3)
                .chain(right.iter().copied().take(1))
                .collect();
            let w = solve_from(&h, &g, &ct, &d, None, &wrong, 1000);
            assert_eq!(w.status, DasStatus::Solved, "trial {trial}");
            let res = kkt_residual(&h, &g, &ct, &d, &w);
            assert!(res < 1e-8, "trial {trial}: wrong guess, KKT residual {res}");
        }
        // replaying the right active set costs one change per row, the cold solve at least that
        assert!(saved > 100, "the right guess should save changes: {saved}");
    }

    #[test]
    fn the_copy_compiled_for_avx2_gives_the_same_bits() {
        // the dispatching entry point runs the AVX2 copy where the processor has it; the
        // portable body must agree with it exactly (no fused multiply-adds, same order)
        let mut st = 5u64;
        for trial in 0..100 {
            let n = 3 + trial % 30;
            let m = 5 * n;
            let (h, g, ct, d) = feasible_problem(&mut st, n, m);
            let guess: Vec<usize> = (0..m).step_by(7).collect();
            for start in [&[][..], &guess[..]] {
                let dispatched = solve_from(&h, &g, &ct, &d, None, start, 1000);
                let portable = solve_from_portable(&h, &g, &ct, &d, None, start, 1000);
                assert_eq!(dispatched.status, DasStatus::Solved, "trial {trial}");
                assert_eq!(dispatched, portable, "trial {trial}");
            }
        }
    }

    #[test]
    fn contradicting_rows_are_infeasible_and_an_indefinite_h_is_refused() {
        let h = DMatrix::identity(1, 1);
        let g = DVector::from_vec(vec![0.0]);
        let ct = DMatrix::from_row_slice(1, 2, &[1.0, -1.0]);
        let d = DVector::from_vec(vec![-1.0, -1.0]); // x ≤ −1 and x ≥ 1
        assert_eq!(solve(&h, &g, &ct, &d, 100).status, DasStatus::Infeasible);
        let h = DMatrix::from_row_slice(1, 1, &[-1.0]);
        assert_eq!(solve(&h, &g, &ct, &d, 100).status, DasStatus::NotConvex);
    }
}
