//! The QP of one SQP iteration in multiple-shooting form,
//! w = (z, u_0, …, u_{Hp−1}, x_1, …, x_Hp) with z = (Δv_0, …, Δv_{nb−1}, ε).
//!
//! Equality rows: u_k − u_{k−1} − D_k z = 0 (u_{−1} = u(t−1); D_k picks the block of step k
//! while k < Hc, else 0), and the dynamics linearised along the trajectory ξ̂ simulated from
//! the iterate: x_{k+1} − A_k x_k − Bd u_k = ξ̂_{k+1} − A_k ξ̂_k − Bd û_k with
//! A_k = Ad + Γ ∂g/∂ξ(ξ̂_k) and x_0 = ξ(t). Every row then touches O(1) variables and the KKT
//! system is block banded, so an interior-point iteration costs O(Hp). Eliminating the
//! states and inputs (condensing) gives a dense constraint block instead, whose LDL fill
//! costs far more per iteration than the extra variables. Every entry has a fixed place
//! (explicit zeros included), so the solver is updated in place.

use super::obstacle::Obstacle;
use super::settings::MpcSettings;
use crate::model::{Discrete, Input, State};
use crate::tube_set::TubeSet;
use clarabel::algebra::CscMatrix;
use nalgebra::DVector;

/// Sizes and row offsets of the QP.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Hp.
    pub hp: usize,
    /// Δu blocks.
    pub nb: usize,
    /// Input variables: 3 nb + 1 (with ε).
    pub nz: usize,
    /// All variables: nz + 3 Hp + 6 Hp.
    pub nw: usize,
    /// Tightened state rows per step.
    pub ns: usize,
    /// Obstacle slots.
    pub no: usize,
    /// Equality rows (input recursion and dynamics): 9 Hp.
    pub eq: usize,
    /// Inequality rows.
    pub ineq: usize,
}

impl Layout {
    /// The layout for a set and settings.
    pub fn new(set: &TubeSet, st: &MpcSettings) -> Self {
        let (hp, nb, ns, no) = (st.hp, st.blocks(), set.state_b.len(), st.max_obstacles);
        let nz = 3 * nb + 1;
        Self {
            hp,
            nb,
            nz,
            nw: nz + 9 * hp,
            ns,
            no,
            eq: 9 * hp,
            ineq: hp * (ns + no) + 6 * hp + 6 * nb + 1,
        }
    }

    /// Index of ε in w.
    pub fn eps(&self) -> usize {
        self.nz - 1
    }

    /// Index of input component i of u_k (k = 0..Hp−1) in w.
    pub fn u(&self, k: usize, i: usize) -> usize {
        self.nz + 3 * k + i
    }

    /// Index of state component i of x_k (k = 1..Hp) in w.
    pub fn x(&self, k: usize, i: usize) -> usize {
        self.nz + 3 * self.hp + 6 * (k - 1) + i
    }
}

/// Steps of block j among 0..=min(k, Hc − 1): ∂u_k/∂Δv_j.
pub fn count(st: &MpcSettings, k: usize, j: usize) -> f64 {
    let last = k.min(st.hc - 1);
    let (lo, hi) = (j * st.hi, ((j + 1) * st.hi).min(st.hc));
    if last < lo {
        0.0
    } else {
        (last.min(hi - 1) + 1 - lo) as f64
    }
}

/// u_k for the input part z of w.
pub fn inputs(st: &MpcSettings, lay: &Layout, z: &DVector<f64>, u_prev: &Input) -> Vec<Input> {
    (0..lay.hp)
        .map(|k| {
            let mut u = *u_prev;
            for j in 0..lay.nb {
                let c = count(st, k, j);
                for i in 0..3 {
                    u[i] += c * z[3 * j + i];
                }
            }
            u
        })
        .collect()
}

/// ξ_0 … ξ_Hp under f_d.
pub fn simulate(model: &Discrete, xi0: &State, u: &[Input], preview: &[f64]) -> Vec<State> {
    let mut xs = Vec::with_capacity(u.len() + 1);
    xs.push(*xi0);
    for (k, uk) in u.iter().enumerate() {
        let r = preview.get(k).copied().unwrap_or(0.0);
        let next = model.step(xs.last().expect("non-empty"), uk, r);
        xs.push(next);
    }
    xs
}

/// Normalisation of each soft state row: the half-width of its interval (opposite rows), or
/// its own offset for an unpaired row.
pub fn row_scales(set: &TubeSet) -> Vec<f64> {
    let (a, b) = (&set.state_a, &set.state_b);
    (0..b.len())
        .map(|i| {
            let opposite = (0..b.len()).find(|&j| (0..6).all(|c| a[(j, c)] == -a[(i, c)]));
            let w = match opposite {
                Some(j) => 0.5 * (b[i] + b[j]),
                None => b[i].abs(),
            };
            w.max(1e-6)
        })
        .collect()
}

/// Entries of a sparse matrix in a fixed order.
struct Triplets {
    rows: usize,
    cols: usize,
    t: Vec<(usize, usize, f64)>,
}

impl Triplets {
    fn new(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            t: Vec::new(),
        }
    }
    fn push(&mut self, r: usize, c: usize, v: f64) {
        self.t.push((r, c, v));
    }
    /// CSC with duplicates summed; the pattern depends only on the positions pushed.
    fn csc(mut self) -> CscMatrix<f64> {
        self.t.sort_by_key(|&(r, c, _)| (c, r));
        let mut colptr = vec![0; self.cols + 1];
        let (mut rowval, mut nzval): (Vec<usize>, Vec<f64>) = (Vec::new(), Vec::new());
        let mut last: Option<(usize, usize)> = None;
        for &(r, c, v) in &self.t {
            if last == Some((r, c)) {
                *nzval.last_mut().expect("an entry") += v;
                continue;
            }
            rowval.push(r);
            nzval.push(v);
            colptr[c + 1] += 1;
            last = Some((r, c));
        }
        for c in 0..self.cols {
            colptr[c + 1] += colptr[c];
        }
        CscMatrix::new(self.rows, self.cols, colptr, rowval, nzval)
    }
}

/// Sparse QP data: min ½ wᵀPw + qᵀw s.t. A_eq w = b_eq, A_in w ≤ b_in (stacked).
#[derive(Debug, Clone, PartialEq)]
pub struct QpData {
    /// Upper triangle of P.
    pub p: CscMatrix<f64>,
    /// Linear term.
    pub q: Vec<f64>,
    /// Equality rows, then inequality rows.
    pub a: CscMatrix<f64>,
    /// Right-hand sides.
    pub b: Vec<f64>,
    /// Number of equality rows.
    pub eq: usize,
}

/// Assemble the QP linearised along the inputs û and the trajectory ξ̂ they give
/// (from [`inputs`] and [`simulate`]).
#[allow(clippy::too_many_arguments)]
pub fn assemble(
    set: &TubeSet,
    st: &MpcSettings,
    lay: &Layout,
    scales: &[f64],
    u_hat: &[Input],
    traj: &[State],
    u_prev: &Input,
    obstacles: &[Obstacle],
) -> QpData {
    let (hp, nb) = (lay.hp, lay.nb);
    let m = &set.model;
    let reference = st
        .reference
        .unwrap_or([0.0, set.v_nominal(), 0.0, 0.0, 0.0, 0.0]);
    // cost: states k = 1..Hp−1 (x_0 is fixed, x_Hp is constrained but not weighted)
    let mut p = Triplets::new(lay.nw, lay.nw);
    let mut q = vec![0.0; lay.nw];
    for k in 1..hp {
        for i in 0..6 {
            p.push(lay.x(k, i), lay.x(k, i), 2.0 * st.q[i]);
            q[lay.x(k, i)] = -2.0 * st.q[i] * reference[i];
        }
    }
    // inputs Σ_k u_kᵀ R u_k, and rates Σ_{k<Hc} Δu_kᵀ S Δu_k = Σ_j (steps of block j) Δv_jᵀ S Δv_j
    for k in 0..hp {
        for i in 0..3 {
            p.push(lay.u(k, i), lay.u(k, i), 2.0 * st.r[i]);
        }
    }
    for j in 0..nb {
        let steps = (((j + 1) * st.hi).min(st.hc) - j * st.hi) as f64;
        for i in 0..3 {
            p.push(3 * j + i, 3 * j + i, 2.0 * st.s[i] * steps);
        }
    }
    q[lay.eps()] = st.lambda;
    let rows = lay.eq + lay.ineq;
    let mut a = Triplets::new(rows, lay.nw);
    let mut b = vec![0.0; rows];
    let mut row = 0;
    // input recursion: u_k − u_{k−1} − D_k z = 0 (u_{−1} = u(t−1) moves to the right side)
    for k in 0..hp {
        for i in 0..3 {
            a.push(row + i, lay.u(k, i), 1.0);
            if k > 0 {
                a.push(row + i, lay.u(k - 1, i), -1.0);
            }
            if k < st.hc {
                a.push(row + i, 3 * (k / st.hi) + i, -1.0);
            }
            b[row + i] = if k == 0 { u_prev[i] } else { 0.0 };
        }
        row += 3;
    }
    // dynamics: x_{k+1} − A_k x_k − Bd u_k = ξ̂_{k+1} − A_k ξ̂_k − Bd û_k
    for k in 0..hp {
        let jac = m.ad + m.gamma * m.model.jacobian_g(&traj[k]);
        for i in 0..6 {
            a.push(row + i, lay.x(k + 1, i), 1.0);
            let mut rhs = traj[k + 1][i];
            if k > 0 {
                for c in 0..6 {
                    a.push(row + i, lay.x(k, c), -jac[(i, c)]);
                    rhs -= jac[(i, c)] * traj[k][c];
                }
            }
            for (c, &uc) in u_hat[k].iter().enumerate() {
                if m.bd[(i, c)] != 0.0 {
                    a.push(row + i, lay.u(k, c), -m.bd[(i, c)]);
                    rhs -= m.bd[(i, c)] * uc;
                }
            }
            b[row + i] = rhs;
        }
        row += 6;
    }
    // soft state rows on x_k, k = 1..Hp: a_iᵀ x_k − σ_i ε ≤ b_i
    for k in 1..=hp {
        for (i, scale) in scales.iter().enumerate().take(lay.ns) {
            for c in 0..6 {
                let v = set.state_a[(i, c)];
                if v != 0.0 {
                    a.push(row, lay.x(k, c), v);
                }
            }
            a.push(row, lay.eps(), -scale);
            b[row] = set.state_b[i];
            row += 1;
        }
    }
    // obstacle slots: −∇φ·(s_k, e_y,k) − ε ≤ φ(ξ̂_k) − 1 − ∇φ·(ŝ_k, ê_y,k)
    for (k, xk) in traj.iter().enumerate().take(hp + 1).skip(1) {
        for o in 0..lay.no {
            let (g, rhs) = match obstacles.get(o) {
                Some(ob) => {
                    let (phi, g) = ob.phi(xk[5], xk[4], set.s_z, set.y_z);
                    (g, phi - 1.0 - g[0] * xk[5] - g[1] * xk[4])
                }
                None => ([0.0, 0.0], 1.0), // an empty slot: 0 ≤ 1
            };
            a.push(row, lay.x(k, 5), -g[0]);
            a.push(row, lay.x(k, 4), -g[1]);
            a.push(
                row,
                lay.eps(),
                if obstacles.get(o).is_some() {
                    -1.0
                } else {
                    0.0
                },
            );
            b[row] = rhs;
            row += 1;
        }
    }
    // inputs, k = 0..Hp−1: lo ≤ u_k ≤ hi
    for k in 0..hp {
        for i in 0..3 {
            a.push(row, lay.u(k, i), 1.0);
            a.push(row + 1, lay.u(k, i), -1.0);
            b[row] = set.input_hi[i];
            b[row + 1] = -set.input_lo[i];
            row += 2;
        }
    }
    // rates, once per block
    for j in 0..nb {
        for i in 0..3 {
            a.push(row, 3 * j + i, 1.0);
            a.push(row + 1, 3 * j + i, -1.0);
            b[row] = set.rate[i];
            b[row + 1] = set.rate[i];
            row += 2;
        }
    }
    // ε ≥ 0
    a.push(row, lay.eps(), -1.0);
    row += 1;
    debug_assert_eq!(row, rows);
    QpData {
        p: p.csc(),
        q,
        a: a.csc(),
        b,
        eq: lay.eq,
    }
}
