//! Settings of the nominal MPC, with the paper's two presets.

use super::error::MpcError;

/// How many QPs per step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SqpMode {
    /// Real-time iteration: one QP per step from the shifted previous solution.
    RealTime,
    /// Iterate until the step in the inputs falls below `sqp_tol` (or `max_sqp_iterations`).
    Converged,
}

/// Where the active-set solver starts at the first SQP iteration of a step (later iterations
/// of the same step always start from the one before).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WarmStart {
    /// From no active row.
    Cold,
    /// From the previous step's final active set, row for row.
    Previous,
    /// From the previous step's final active set shifted one block (Hi steps) earlier: a row
    /// of step k becomes the same row of step k − Hi, a rate row of block j that of block
    /// j − 1; rows that fall off the front are dropped.
    Shifted,
}

/// How each SQP subproblem is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpSolver {
    /// The sparse multiple-shooting QP by Clarabel's interior-point method, built once and
    /// updated in place.
    Clarabel,
    /// The QP condensed onto the blocked input increments and the slack, by a dense dual
    /// active-set method (Goldfarb–Idnani): exact, and about as many steps as active rows.
    /// A solve that hits its step limit or reports infeasibility, and the QP whose solution
    /// the step returns if it fails the KKT check, are re-solved by Clarabel in the same step
    /// (`Plan::qp_resolves`). The default.
    DualActiveSet,
}

/// Horizon, weights and solver settings of (37).
#[derive(Debug, Clone, PartialEq)]
pub struct MpcSettings {
    /// Prediction horizon Hp (steps of the set file's Ts).
    pub hp: usize,
    /// Control horizon Hc: Δu = 0 from step Hc on.
    pub hc: usize,
    /// Blocking: Δu is held constant over blocks of Hi steps.
    pub hi: usize,
    /// State weight diag(Q).
    pub q: [f64; 6],
    /// Input weight diag(R).
    pub r: [f64; 3],
    /// Rate weight diag(S).
    pub s: [f64; 3],
    /// Exact-penalty weight λ of the slack.
    pub lambda: f64,
    /// Reference state ξ_ref (`None`: (0, v̄, 0, 0, 0, 0)).
    pub reference: Option<[f64; 6]>,
    /// Obstacle slots in the QP (more obstacles than this: the nearest ahead are used).
    pub max_obstacles: usize,
    /// RTI or converged SQP.
    pub mode: SqpMode,
    /// Most SQP iterations in converged mode.
    pub max_sqp_iterations: usize,
    /// Convergence: max |Δv| of an SQP step (1e-4 of a normalised force changes the optimal
    /// cost by less than 1e-6 relative in `tools/compare_mpc.py`).
    pub sqp_tol: f64,
    /// Clarabel's iteration limit per QP.
    pub qp_max_iter: u32,
    /// The QP solver (default: the dual active-set method, with Clarabel as its safety net).
    pub qp_solver: QpSolver,
    /// The active-set solver's start across steps.
    pub warm_start: WarmStart,
}

impl Default for MpcSettings {
    /// The paper's simulation (Table 1): Hp = Hc = 16, Hi = 2, Q = diag(0, 0.1, 1, 1, 5, 0),
    /// R = S = I, λ = 10⁴; RTI, the dual active-set QP solver.
    fn default() -> Self {
        Self {
            hp: 16,
            hc: 16,
            hi: 2,
            q: [0.0, 0.1, 1.0, 1.0, 5.0, 0.0],
            r: [1.0; 3],
            s: [1.0; 3],
            lambda: 1e4,
            reference: None,
            max_obstacles: 2,
            mode: SqpMode::RealTime,
            max_sqp_iterations: 20,
            sqp_tol: 1e-4,
            qp_max_iter: 100,
            qp_solver: QpSolver::DualActiveSet,
            warm_start: WarmStart::Shifted,
        }
    }
}

impl MpcSettings {
    /// The experiment (Table 2): Hp = 12, Hc = 8, Hi = 2, R = S = I, and the printed
    /// Q = (1, 20, 5, 10) read as the weights of (vx_p, yaw_rate, e_psi, e_y).
    pub fn table2() -> Self {
        Self {
            hp: 12,
            hc: 8,
            q: [0.0, 1.0, 20.0, 5.0, 10.0, 0.0],
            ..Self::default()
        }
    }

    /// Horizons ≥ 1 with Hc ≤ Hp, weights ≥ 0 and finite, λ > 0.
    pub fn validate(&self) -> Result<(), MpcError> {
        let bad = |m: String| Err(MpcError::Settings(m));
        if self.hp == 0 || self.hc == 0 || self.hi == 0 || self.hc > self.hp {
            return bad(format!(
                "horizons must satisfy 1 ≤ Hc ≤ Hp and Hi ≥ 1 (Hp = {}, Hc = {}, Hi = {})",
                self.hp, self.hc, self.hi
            ));
        }
        let weights = self.q.iter().chain(&self.r).chain(&self.s);
        if weights.clone().any(|w| !w.is_finite() || *w < 0.0) {
            return bad("Q, R and S must be finite and ≥ 0".into());
        }
        if self.r.iter().chain(&self.s).any(|w| *w <= 0.0) {
            return bad("R and S must be positive (the QP must be strictly convex in u)".into());
        }
        if !(self.lambda.is_finite() && self.lambda > 0.0) {
            return bad(format!("λ must be positive, is {}", self.lambda));
        }
        if self
            .reference
            .is_some_and(|r| r.iter().any(|x| !x.is_finite()))
        {
            return bad("the reference must be finite".into());
        }
        if self.max_sqp_iterations == 0
            || self.sqp_tol.is_nan()
            || self.sqp_tol <= 0.0
            || self.qp_max_iter == 0
        {
            return bad("SQP limits must be positive".into());
        }
        Ok(())
    }

    /// Number of Δu blocks ⌈Hc/Hi⌉.
    pub fn blocks(&self) -> usize {
        self.hc.div_ceil(self.hi)
    }
}
