//! The same SQP subproblem as [`super::problem`], condensed onto the 3·nb + 1 input variables
//! and solved by the dual active-set method. They are ordered y = (ε, Δv_0, …, Δv_{nb−1}) —
//! ε first, then the blocks in time — so that every row touches a prefix of y: a row of
//! step k only reaches the blocks that start by k (causality), which halves the work of the
//! solver's row scans. [`CondensedQp::to_layout`] maps y back to the controller's
//! z = (Δv, ε).
//!
//! Inputs are linear in z exactly: u_k = u(t−1) + D_k z with D_k counting the steps of each
//! block up to k. The states are linearised along the trajectory ξ̂ of the current iterate ẑ:
//! x_k ≈ ξ̂_k + S_k (z − ẑ), with S_0 = 0 and S_{k+1} = A_k S_k + Bd D_k, A_k = Ad + Γ ∂g/∂ξ(ξ̂_k)
//! — the multiple-shooting QP with its equality rows eliminated, so both QPs have the same
//! solution. The cost (37) becomes ½zᵀHz + gᵀz with
//! H = 2 Σ_{k=1}^{Hp−1} S_kᵀQS_k + 2 Σ_k D_kᵀRD_k + 2·diag(S·steps per block), and every
//! soft, obstacle, input and rate row becomes a dense row in z. ε has no curvature in (37);
//! [`EPS_CURVATURE`] gives it just enough for H ≻ 0.

use super::kernels::{axpy, dot};
use super::obstacle::Obstacle;
use super::problem::{count, Layout};
use super::settings::MpcSettings;
use super::wide::twin;
use crate::model::{Input, State};
use crate::tube_set::TubeSet;
use nalgebra::{DMatrix, DVector};

/// The curvature ½ρε² added to the exact penalty λε so that the condensed Hessian is positive
/// definite. At the optimum it shifts ε by ρε/λ ≈ 10⁻¹¹ of itself (λ = 10⁴) and the cost by
/// less than 10⁻⁸ relative, far below the solver tolerances of the sparse path.
pub const EPS_CURVATURE: f64 = 1e-6;

/// The condensed QP: min ½zᵀHz + gᵀz s.t. ctᵀz ≤ d (one row normal per column of `ct`).
#[derive(Debug, Clone, PartialEq)]
pub struct CondensedQp {
    /// Hessian.
    pub h: DMatrix<f64>,
    /// Gradient.
    pub g: DVector<f64>,
    /// Row normals, one per column.
    pub ct: DMatrix<f64>,
    /// Right-hand sides.
    pub d: DVector<f64>,
    /// Row i touches only `y_0 … y_{support[i]−1}`.
    pub support: Vec<usize>,
}

/// Steps whose rows of the weighted states share one product in the Hessian's staircase
/// (their widest prefix): fewer makes more, smaller products.
const STAIRCASE_STEPS: usize = 4;

/// Index of ε in y.
const E: usize = 0;
/// Offset of the blocks Δv in y.
const V: usize = 1;

impl CondensedQp {
    /// The controller's z = (Δv, ε) for a solution y.
    pub fn to_layout(y: &DVector<f64>) -> Vec<f64> {
        let mut z: Vec<f64> = y.iter().skip(V).copied().collect();
        z.push(y[E]);
        z
    }

    /// y for the controller's z.
    fn from_layout(z: &DVector<f64>) -> DVector<f64> {
        let n = z.len();
        DVector::from_fn(n, |i, _| if i == E { z[n - 1] } else { z[i - V] })
    }
}

twin! {
    /// Build the condensed QP at the iterate `z_hat` (whose inputs are `u_hat` and trajectory
    /// `traj`). (Compiled for AVX2 when the processor has it: [`super::wide`].)
    #[allow(clippy::too_many_arguments)]
    pub fn condense(
        set: &TubeSet,
        st: &MpcSettings,
        lay: &Layout,
        scales: &[f64],
        z_hat: &DVector<f64>,
        traj: &[State],
        u_prev: &Input,
        obstacles: &[Obstacle],
    ) -> CondensedQp = condense_portable;
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn condense_portable(
    set: &TubeSet,
    st: &MpcSettings,
    lay: &Layout,
    scales: &[f64],
    z_hat: &DVector<f64>,
    traj: &[State],
    u_prev: &Input,
    obstacles: &[Obstacle],
) -> CondensedQp {
    let (hp, nb, nz) = (lay.hp, lay.nb, lay.nz);
    let y_hat = CondensedQp::from_layout(z_hat);
    let m = &set.model;
    let reference = st
        .reference
        .unwrap_or([0.0, set.v_nominal(), 0.0, 0.0, 0.0, 0.0]);
    // counts c[k][j] = ∂u_k/∂Δv_j (the same for every input component)
    let counts: Vec<Vec<f64>> = (0..hp)
        .map(|k| (0..nb).map(|j| count(st, k, j)).collect())
        .collect();
    // S_k (6 × nz) for k = 0..=Hp, and the affine parts e_k = ξ̂_k − S_k ẑ. S_k depends only
    // on the blocks that start before step k, so only its first `width[k]` columns are
    // non-zero; every product below is restricted to them.
    // the prefix of y that u_k reaches, and that x_k reaches (x_0 is fixed)
    let input_width = |k: usize| V + 3 * (k.min(st.hc - 1) / st.hi + 1);
    let width: Vec<usize> = (0..=hp)
        .map(|k| if k == 0 { 0 } else { input_width(k - 1) })
        .collect();
    // Sₖᵀ (nz × 6, column-major) for k = 0..=Hp, one block of 6·nz after the other: column r of
    // a block, ∂x_k[r]/∂y, is contiguous, so the recursion, the rows and the weighted states
    // below are axpys and copies over contiguous prefixes (Sₖ itself, 6 × nz, would make every
    // one of them a stride-6 gather)
    let block = 6 * nz;
    let mut sens_t = vec![0.0; (hp + 1) * block];
    for k in 0..hp {
        let a = m.ad + m.gamma * m.model.jacobian_g(&traj[k]);
        let w = width[k];
        let (done, next) = sens_t.split_at_mut((k + 1) * block);
        let (src, dst) = (&done[k * block..], &mut next[..block]);
        // Sₖ₊₁ᵀ = Sₖᵀ Aₖᵀ + DₖᵀBdᵀ: column r of Sₖ₊₁ᵀ is Σ_c A[r, c]·(column c of Sₖᵀ)
        for r in 0..6 {
            let out = &mut dst[r * nz..r * nz + w];
            for c in 0..6 {
                let arc = a[(r, c)];
                if arc != 0.0 {
                    axpy(arc, &src[c * nz..c * nz + w], out);
                }
            }
        }
        for (j, &c) in counts[k].iter().enumerate() {
            if c != 0.0 {
                for i in 0..3 {
                    for r in 0..6 {
                        dst[r * nz + V + 3 * j + i] += m.bd[(r, i)] * c;
                    }
                }
            }
        }
    }
    let sens = |k: usize, r: usize| &sens_t[k * block + r * nz..k * block + (r + 1) * nz];
    let affine: Vec<[f64; 6]> = (0..=hp)
        .map(|k| {
            let w = width[k];
            std::array::from_fn(|r| traj[k][r] - dot(&sens(k, r)[..w], &y_hat.as_slice()[..w]))
        })
        .collect();
    // cost
    let mut h = DMatrix::zeros(nz, nz);
    let mut g = DVector::zeros(nz);
    // Σₖ Sₖᵀ 2Q Sₖ as one product MᵀM, M stacking the rows √(2qᵣ)·Sₖ[r, :] of the weighted
    // states (q ≥ 0 is validated; zero weights drop out): one large product instead of hp
    // small ones, which dominated the condensing time
    let weighted: Vec<(usize, f64)> = (0..6)
        .filter(|&r| st.q[r] > 0.0)
        .map(|r| (r, (2.0 * st.q[r]).sqrt()))
        .collect();
    // Mᵀ is built (its columns, the rows of M, are contiguous), then M as its transpose: gemm
    // on the explicit transpose, since nalgebra's gemm_tr forms one dot product per entry
    // while gemm goes through the blocked kernel
    let stacked_rows = weighted.len() * hp.saturating_sub(1);
    let mut stacked_t = DMatrix::zeros(nz, stacked_rows);
    let mut rho = DVector::zeros(stacked_rows);
    for k in 1..hp {
        let w = width[k];
        for (c, &(r, sq)) in weighted.iter().enumerate() {
            let row = (k - 1) * weighted.len() + c;
            let col = &mut stacked_t.as_mut_slice()[row * nz..row * nz + w];
            for (out, s) in col.iter_mut().zip(&sens(k, r)[..w]) {
                *out = sq * s;
            }
            rho[row] = sq * (affine[k][r] - reference[r]);
        }
    }
    let stacked = stacked_t.transpose();
    // the rows of step k are zero beyond width[k], which grows with k: groups of
    // STAIRCASE_STEPS steps take the product on their widest prefix only (a quarter fewer
    // flops at Hp = 32), the steps at full width in one product
    let per_step = weighted.len();
    let mut k = 1;
    while k < hp {
        let full = width[k] == nz;
        let end = if full {
            hp
        } else {
            (k + STAIRCASE_STEPS).min(hp)
        };
        let w = width[end - 1];
        let (r0, len) = ((k - 1) * per_step, (end - k) * per_step);
        h.view_mut((0, 0), (w, w)).gemm(
            1.0,
            &stacked_t.view((0, r0), (w, len)),
            &stacked.view((r0, 0), (len, w)),
            1.0,
        );
        k = end;
    }
    g.gemv_tr(1.0, &stacked, &rho, 1.0);
    // Σₖ DₖᵀRDₖ: every input component has the same counts, so their Gram matrix Σₖ cₖcₖᵀ
    // (and Σₖ cₖ for the gradient) is formed once and scaled by each 2rᵢ
    let mut gram = DMatrix::<f64>::zeros(nb, nb);
    let mut column_sums = vec![0.0; nb];
    for ck in &counts {
        for (j1, &c1) in ck.iter().enumerate() {
            if c1 == 0.0 {
                continue;
            }
            column_sums[j1] += c1;
            for (j2, &c2) in ck.iter().enumerate() {
                gram[(j1, j2)] += c1 * c2;
            }
        }
    }
    for i in 0..3 {
        let two_r = 2.0 * st.r[i];
        for j1 in 0..nb {
            g[V + 3 * j1 + i] += two_r * column_sums[j1] * u_prev[i];
            for j2 in 0..nb {
                h[(V + 3 * j1 + i, V + 3 * j2 + i)] += two_r * gram[(j1, j2)];
            }
        }
    }
    for j in 0..nb {
        let steps = (((j + 1) * st.hi).min(st.hc) - j * st.hi) as f64;
        for i in 0..3 {
            h[(V + 3 * j + i, V + 3 * j + i)] += 2.0 * st.s[i] * steps;
        }
    }
    h[(E, E)] += EPS_CURVATURE;
    g[E] += st.lambda;
    // rows, written in place: soft state and obstacle rows per step, inputs, rates, ε ≥ 0
    let n_obs = obstacles.len().min(lay.no);
    let rows = hp * (lay.ns + n_obs) + 6 * hp + 6 * nb + 1;
    let mut ct = DMatrix::zeros(nz, rows);
    let mut d = DVector::zeros(rows);
    let mut support = vec![0; rows];
    let mut row = 0;
    let state_rows: Vec<Vec<(usize, f64)>> = (0..lay.ns)
        .map(|i| {
            (0..6)
                .filter(|&c| set.state_a[(i, c)] != 0.0)
                .map(|c| (c, set.state_a[(i, c)]))
                .collect()
        })
        .collect();
    for k in 1..=hp {
        let (w, xk) = (width[k], &traj[k]);
        for (i, entries) in state_rows.iter().enumerate() {
            let col = &mut ct.as_mut_slice()[row * nz..row * nz + nz];
            let mut off = set.state_b[i];
            for &(c, v) in entries {
                axpy(v, &sens(k, c)[..w], &mut col[..w]);
                off -= v * affine[k][c];
            }
            col[E] = -scales[i];
            d[row] = off;
            support[row] = w.max(V);
            row += 1;
        }
        for ob in obstacles.iter().take(lay.no) {
            let (phi, gr) = ob.phi(xk[5], xk[4], set.s_z, set.y_z);
            let col = &mut ct.as_mut_slice()[row * nz..row * nz + w];
            for (q, cq) in col.iter_mut().enumerate() {
                *cq = -(gr[0] * sens(k, 5)[q] + gr[1] * sens(k, 4)[q]);
            }
            col[E] = -1.0;
            d[row] = phi - 1.0 - gr[0] * xk[5] - gr[1] * xk[4]
                + gr[0] * affine[k][5]
                + gr[1] * affine[k][4];
            support[row] = w.max(V);
            row += 1;
        }
    }
    // every u_k moves with Δv_0 at least (count(k, 0) ≥ 1), so no input row is constant
    for (k, ck) in counts.iter().enumerate() {
        for i in 0..3 {
            for (j, &cj) in ck.iter().enumerate() {
                ct[(V + 3 * j + i, row)] = cj;
                ct[(V + 3 * j + i, row + 1)] = -cj;
            }
            d[row] = set.input_hi[i] - u_prev[i];
            d[row + 1] = u_prev[i] - set.input_lo[i];
            support[row] = input_width(k);
            support[row + 1] = input_width(k);
            row += 2;
        }
    }
    for j in 0..nb {
        for i in 0..3 {
            ct[(V + 3 * j + i, row)] = 1.0;
            ct[(V + 3 * j + i, row + 1)] = -1.0;
            d[row] = set.rate[i];
            d[row + 1] = set.rate[i];
            support[row] = V + 3 * j + i + 1;
            support[row + 1] = V + 3 * j + i + 1;
            row += 2;
        }
    }
    ct[(E, row)] = -1.0;
    support[row] = V;
    debug_assert_eq!(row + 1, rows);
    CondensedQp {
        h,
        g,
        ct,
        d,
        support,
    }
}
