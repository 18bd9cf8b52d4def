//! Small dense LPs and QPs through Clarabel.
//!
//! Every LP of the algebra (Chebyshev ball, support function of an H-set, implicit
//! equalities, zonotope membership) and the distance QP of the Hausdorff distance go
//! through [`solve`]. The outcome is a status value, not an error: infeasible and
//! unbounded problems are answers the caller interprets.

use super::error::{PolytopeError, Result};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DMatrix;

/// How a program ended.
#[derive(Debug, Clone, PartialEq)]
pub enum LpStatus {
    /// Solved (to full or reduced accuracy): the minimiser and the optimal value.
    Optimal {
        /// Minimiser.
        x: Vec<f64>,
        /// Optimal value of the objective.
        value: f64,
    },
    /// The constraints have no solution.
    Infeasible,
    /// The objective is unbounded below on the feasible set.
    Unbounded,
}

/// minimise ½ xᵀ P x + cᵀ x  s.t.  A x ≤ b,  E x = f.
///
/// `p` is `None` for an LP. Dense inputs; the sizes here are tens to a few thousand rows.
pub fn solve(
    p: Option<&DMatrix<f64>>,
    c: &[f64],
    a: &DMatrix<f64>,
    b: &[f64],
    e: &DMatrix<f64>,
    f: &[f64],
) -> Result<LpStatus> {
    run(p, c, a, b, e, f).map(|(status, _)| status)
}

/// minimise cᵀx s.t. A x ≤ b, with the solver's multipliers z ≥ 0 of the rows (empty unless
/// optimal). Aᵀz ≈ −c: a caller that needs a sound bound checks the certificate itself (weak
/// duality needs only z ≥ 0, not optimality).
pub fn solve_with_dual(c: &[f64], a: &DMatrix<f64>, b: &[f64]) -> Result<(LpStatus, Vec<f64>)> {
    run(None, c, a, b, &DMatrix::zeros(0, c.len()), &[])
}

fn run(
    p: Option<&DMatrix<f64>>,
    c: &[f64],
    a: &DMatrix<f64>,
    b: &[f64],
    e: &DMatrix<f64>,
    f: &[f64],
) -> Result<(LpStatus, Vec<f64>)> {
    let n = c.len();
    debug_assert!(a.ncols() == n || a.nrows() == 0);
    debug_assert!(e.ncols() == n || e.nrows() == 0);
    let (me, mi) = (e.nrows(), a.nrows());
    // Clarabel's rows: equalities first (zero cone), then inequalities (nonnegative cone).
    let mut stacked = DMatrix::<f64>::zeros(me + mi, n);
    if me > 0 {
        stacked.rows_mut(0, me).copy_from(e);
    }
    if mi > 0 {
        stacked.rows_mut(me, mi).copy_from(a);
    }
    let rhs: Vec<f64> = f.iter().chain(b.iter()).copied().collect();
    let a_csc = dense_to_csc(&stacked);
    let p_csc = match p {
        Some(p) => dense_to_csc(&p.upper_triangle()),
        None => CscMatrix::zeros((n, n)),
    };
    let mut cones = Vec::new();
    if me > 0 {
        cones.push(SupportedConeT::ZeroConeT(me));
    }
    if mi > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(mi));
    }
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-11)
        .tol_gap_rel(1e-11)
        .tol_feas(1e-11)
        .max_iter(400)
        .build()
        .map_err(|e| PolytopeError::Solver(format!("settings: {e:?}")))?;
    let mut solver = DefaultSolver::new(&p_csc, c, &a_csc, &rhs, &cones, settings)
        .map_err(|e| PolytopeError::Solver(format!("setup: {e}")))?;
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok((
            LpStatus::Optimal {
                x: sol.x.clone(),
                value: sol.obj_val,
            },
            sol.z[me..].to_vec(),
        )),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Ok((LpStatus::Infeasible, Vec::new()))
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
            Ok((LpStatus::Unbounded, Vec::new()))
        }
        other => Err(PolytopeError::Solver(format!(
            "Clarabel ended with {other:?} on a problem with {n} variables and {} rows",
            me + mi
        ))),
    }
}

/// Dense → compressed sparse column, dropping exact zeros.
pub fn dense_to_csc(m: &DMatrix<f64>) -> CscMatrix<f64> {
    let (rows, cols) = m.shape();
    let mut colptr = Vec::with_capacity(cols + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..cols {
        for i in 0..rows {
            let v = m[(i, j)];
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_lp_and_statuses() {
        // min -x - y on the unit box → -2 at (1, 1)
        let a = DMatrix::from_row_slice(4, 2, &[1., 0., 0., 1., -1., 0., 0., -1.]);
        let b = [1., 1., 1., 1.];
        let none = DMatrix::zeros(0, 2);
        match solve(None, &[-1., -1.], &a, &b, &none, &[]).unwrap() {
            LpStatus::Optimal { x, value } => {
                assert!((value + 2.0).abs() < 1e-8);
                assert!((x[0] - 1.0).abs() < 1e-7 && (x[1] - 1.0).abs() < 1e-7);
            }
            s => panic!("{s:?}"),
        }
        // x ≥ 2 and x ≤ 1: infeasible
        let a = DMatrix::from_row_slice(2, 1, &[1., -1.]);
        let s = solve(None, &[1.], &a, &[1., -2.], &DMatrix::zeros(0, 1), &[]).unwrap();
        assert_eq!(s, LpStatus::Infeasible);
        // min -x s.t. -x ≤ 0: unbounded
        let a = DMatrix::from_row_slice(1, 1, &[-1.]);
        let s = solve(None, &[-1.], &a, &[0.], &DMatrix::zeros(0, 1), &[]).unwrap();
        assert_eq!(s, LpStatus::Unbounded);
    }

    #[test]
    fn distance_qp() {
        // distance² from (2, 0) to the unit box: min |x - v|² = xᵀx - 2vᵀx + vᵀv
        let a = DMatrix::from_row_slice(4, 2, &[1., 0., 0., 1., -1., 0., 0., -1.]);
        let p = DMatrix::identity(2, 2) * 2.0;
        let s = solve(
            Some(&p),
            &[-4., 0.],
            &a,
            &[1.; 4],
            &DMatrix::zeros(0, 2),
            &[],
        )
        .unwrap();
        let LpStatus::Optimal { x, value } = s else {
            panic!()
        };
        assert!((x[0] - 1.0).abs() < 1e-7 && x[1].abs() < 1e-7);
        assert!((value + 4.0 - 1.0).abs() < 1e-7); // value + vᵀv = 1
    }
}
