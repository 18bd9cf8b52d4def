//! A Clarabel QP with a fixed dense pattern, built once and updated in place.

use super::problem::QpData;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// The outcome of one QP.
#[derive(Debug, Clone, PartialEq)]
pub struct QpResult {
    /// The solution (when solved).
    pub z: Option<Vec<f64>>,
    /// The solver's status, for messages.
    pub status: String,
    /// Iterations (interior-point iterations, or active-set changes).
    pub iterations: u32,
}

/// The persistent solver.
pub struct Qp {
    solver: DefaultSolver<f64>,
}

fn settings(max_iter: u32) -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        // measured: iterative refinement of the KKT solves took 60 % of the time of a step
        // (1.4 of 2.3 ms at Hp = 16) and changed neither the iteration count nor the optimum
        // (costs against IPOPT agree to the same 5e-7 either way; `tools/compare_mpc.py`)
        .iterative_refinement_enable(false)
        .max_iter(max_iter)
        .build()
        .expect("valid Clarabel settings")
}

impl Qp {
    /// Build the solver for the first data.
    pub fn new(d: &QpData, max_iter: u32) -> Result<Self, String> {
        let cones = [
            SupportedConeT::ZeroConeT(d.eq),
            SupportedConeT::NonnegativeConeT(d.b.len() - d.eq),
        ];
        let solver = DefaultSolver::new(&d.p, &d.q, &d.a, &d.b, &cones, settings(max_iter))
            .map_err(|e| format!("QP setup: {e}"))?;
        Ok(Self { solver })
    }

    /// Replace the data (same shapes) and solve.
    pub fn update_and_solve(&mut self, d: &QpData) -> Result<QpResult, String> {
        let up = |e: &dyn std::fmt::Display| format!("QP update: {e}");
        self.solver.update_P(&d.p).map_err(|e| up(&e))?;
        self.solver.update_q(&d.q).map_err(|e| up(&e))?;
        self.solver.update_A(&d.a).map_err(|e| up(&e))?;
        self.solver.update_b(&d.b).map_err(|e| up(&e))?;
        Ok(self.solve())
    }

    /// Solve the current data.
    pub fn solve(&mut self) -> QpResult {
        self.solver.solve();
        let s = &self.solver.solution;
        let ok = matches!(s.status, SolverStatus::Solved | SolverStatus::AlmostSolved);
        QpResult {
            z: ok.then(|| s.x.clone()),
            status: format!("{:?}", s.status),
            iterations: s.iterations,
        }
    }
}
