//! The gauge of a point in a zonotope, min ‖c‖∞ s.t. G c = x, as a linear program whose
//! workspace is built once: only the right-hand side x changes between solves (Clarabel's
//! `update_b`, which needs presolve off).
//!
//! Variables (c, t) ∈ R^m × R, minimise t subject to G c = x (zero cone) and c_j − t ≤ 0,
//! −c_j − t ≤ 0 (non-negative cone). x ∈ G[−1, 1]^m exactly when the optimum is ≤ 1.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DMatrix;

/// Clarabel's gap and feasibility tolerances for these LPs: the optimum is a gauge compared
/// with 1 to 10⁻⁹ ([`super::MEMBERSHIP_TOL`]), so it is solved two orders tighter.
pub const LP_TOL: f64 = 1e-11;

/// The persistent LP of one generator matrix.
pub struct LinfLp {
    solver: DefaultSolver<f64>,
    n: usize,
    m: usize,
    b: Vec<f64>,
}

impl std::fmt::Debug for LinfLp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "LinfLp({} × {})", self.n, self.m)
    }
}

fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .tol_gap_abs(LP_TOL)
        .tol_gap_rel(LP_TOL)
        .tol_feas(LP_TOL)
        .max_iter(400)
        .build()
        .expect("valid Clarabel settings")
}

impl LinfLp {
    /// The LP of G (n × m, m ≥ 1).
    pub fn new(g: &DMatrix<f64>) -> Result<Self, String> {
        let (n, m) = g.shape();
        if m == 0 || n == 0 {
            return Err(format!(
                "a zonotope of {n} × {m} generators has no gauge LP"
            ));
        }
        // columns c_0 … c_{m−1}, then t; rows: G c = x (n), c − t ≤ 0 (m), −c − t ≤ 0 (m)
        let rows = n + 2 * m;
        let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
        for j in 0..m {
            for i in 0..n {
                if g[(i, j)] != 0.0 {
                    rowval.push(i);
                    nzval.push(g[(i, j)]);
                }
            }
            rowval.extend([n + j, n + m + j]);
            nzval.extend([1.0, -1.0]);
            colptr.push(rowval.len());
        }
        for j in 0..m {
            rowval.extend([n + j, n + m + j]);
            nzval.extend([-1.0, -1.0]);
        }
        colptr.push(rowval.len());
        let a = CscMatrix::new(rows, m + 1, colptr, rowval, nzval);
        let p = CscMatrix::zeros((m + 1, m + 1));
        let mut q = vec![0.0; m + 1];
        q[m] = 1.0;
        let b = vec![0.0; rows];
        let cones = [
            SupportedConeT::ZeroConeT(n),
            SupportedConeT::NonnegativeConeT(2 * m),
        ];
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings())
            .map_err(|e| format!("gauge LP setup: {e}"))?;
        Ok(Self { solver, n, m, b })
    }

    /// The gauge of x and the generator whose coefficient reaches it (`None`: x is not in the
    /// span of G, or the solver failed). `x` has G's row count.
    pub fn gauge(&mut self, x: &[f64]) -> Option<(f64, usize)> {
        self.b[..self.n].copy_from_slice(&x[..self.n]);
        self.solver.update_b(&self.b).ok()?;
        self.solver.solve();
        let s = &self.solver.solution;
        if !matches!(s.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            return None;
        }
        let arg = (0..self.m).fold(0, |a, j| if s.x[j].abs() > s.x[a].abs() { j } else { a });
        Some((s.x[self.m].max(0.0), arg))
    }

    /// The optimal coefficients c of the last solve.
    pub fn coefficients(&self) -> &[f64] {
        &self.solver.solution.x[..self.m]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gauge_of_a_square() {
        let g = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 1.0]);
        let mut lp = LinfLp::new(&g).unwrap();
        // (2, 2) = 1·(1,0) + 1·(0,1) + 1·(1,1): gauge 1
        let (t, _) = lp.gauge(&[2.0, 2.0]).unwrap();
        assert!((t - 1.0).abs() < 1e-9, "{t}");
        let (t, j) = lp.gauge(&[0.5, 0.0]).unwrap();
        assert!((t - 0.25).abs() < 1e-9, "{t}");
        assert!(j < 3);
        // the same workspace, again: the same answer
        assert!((lp.gauge(&[2.0, 2.0]).unwrap().0 - 1.0).abs() < 1e-9);
        // not in the span
        let mut flat = LinfLp::new(&DMatrix::from_row_slice(2, 1, &[1.0, 0.0])).unwrap();
        assert!(flat.gauge(&[0.0, 1.0]).is_none());
    }
}
