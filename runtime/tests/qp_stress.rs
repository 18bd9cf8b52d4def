//! The stress suite of the dual active-set QP solver ([MPC-DEFAULT]): condensed MPC QPs drawn
//! from the real problem (states across the envelope, u(t−1) across Ū, 0–3 obstacles, road
//! preview, cold and warm controllers), and degenerate QPs made from them: duplicate and nearly
//! duplicate rows, rows active at the optimum with zero multipliers (LICQ fails), a Hessian
//! nearly singular in the ε direction, bounds pinched to a point, and infeasible problems.
//!
//! Every solution must meet its KKT conditions to `das::KKT_TOL`, and agree with Clarabel,
//! solving the same dense QP, on the cost to 1e-6 relative. An infeasible problem must be
//! reported as such. The default run draws 600 QPs, with the degenerate variants of every tenth;
//! the long one draws 10 000: `cargo test --release -p tubesynth-runtime --test qp_stress --
//! --ignored`.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};
use std::path::PathBuf;
use tubesynth_runtime::mpc::das::{self, DasStatus};
use tubesynth_runtime::mpc::CondensedQp;
use tubesynth_runtime::{Mpc, MpcSettings, Obstacle, TubeSet};

/// Costs of the two solvers agree to this, relative to 1 + |cost|.
const COST_TOL: f64 = 1e-6;

/// SplitMix64: a fixed, seeded stream.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

fn set() -> TubeSet {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.ron");
    TubeSet::load(&p).unwrap()
}

/// A QP in the solver's form: min ½xᵀHx + gᵀx s.t. ctᵀx ≤ d.
#[derive(Clone)]
struct Qp {
    h: DMatrix<f64>,
    g: DVector<f64>,
    ct: DMatrix<f64>,
    d: DVector<f64>,
}

impl From<CondensedQp> for Qp {
    fn from(c: CondensedQp) -> Self {
        Self {
            h: c.h,
            g: c.g,
            ct: c.ct,
            d: c.d,
        }
    }
}

impl Qp {
    fn cost(&self, x: &DVector<f64>) -> f64 {
        0.5 * x.dot(&(&self.h * x)) + self.g.dot(x)
    }

    /// Append rows (normal, rhs).
    fn with_rows(&self, rows: &[(DVector<f64>, f64)]) -> Self {
        let (n, m) = self.ct.shape();
        let mut ct = self.ct.clone().resize_horizontally(m + rows.len(), 0.0);
        let mut d = self.d.clone().resize_vertically(m + rows.len(), 0.0);
        for (k, (c, b)) in rows.iter().enumerate() {
            ct.set_column(m + k, c);
            d[m + k] = *b;
        }
        assert_eq!(ct.nrows(), n);
        Self {
            h: self.h.clone(),
            g: self.g.clone(),
            ct,
            d,
        }
    }
}

/// Clarabel on the same dense QP: its status and cost.
fn clarabel(qp: &Qp) -> (SolverStatus, f64) {
    let (n, m) = qp.ct.shape();
    let csc = |rows: usize, cols: usize, at: &dyn Fn(usize, usize) -> f64, upper: bool| {
        let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
        for j in 0..cols {
            for i in 0..rows {
                let v = at(i, j);
                if v != 0.0 && (!upper || i <= j) {
                    rowval.push(i);
                    nzval.push(v);
                }
            }
            colptr.push(rowval.len());
        }
        CscMatrix::new(rows, cols, colptr, rowval, nzval)
    };
    let p = csc(n, n, &|i, j| qp.h[(i, j)], true);
    let a = csc(m, n, &|i, j| qp.ct[(j, i)], false);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .max_iter(200)
        .build()
        .unwrap();
    let cones = [SupportedConeT::NonnegativeConeT(m)];
    let q: Vec<f64> = qp.g.iter().copied().collect();
    let b: Vec<f64> = qp.d.iter().copied().collect();
    let mut s = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
    s.solve();
    let x = DVector::from_column_slice(&s.solution.x);
    (s.solution.status, qp.cost(&x))
}

/// Solve with the active-set method, cold and from `guess`, check both and compare with
/// Clarabel; returns the cold solution.
fn check_solved(qp: &Qp, guess: &[usize], what: &str) -> das::DasSolution {
    let limit = 4 * (qp.d.len() + qp.g.len()) as u32;
    let cold = das::solve_from(&qp.h, &qp.g, &qp.ct, &qp.d, None, &[], limit);
    let warm = das::solve_from(&qp.h, &qp.g, &qp.ct, &qp.d, None, guess, limit);
    let (status, reference) = clarabel(qp);
    assert!(
        matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved),
        "{what}: Clarabel {status:?}"
    );
    for (s, start) in [(&cold, "cold"), (&warm, "warm")] {
        assert_eq!(s.status, DasStatus::Solved, "{what} ({start})");
        let kkt = das::kkt_residuals(&qp.h, &qp.g, &qp.ct, &qp.d, s);
        assert!(kkt.worst() <= das::KKT_TOL, "{what} ({start}): {kkt:?}");
        let cost = qp.cost(&s.x);
        assert!(
            (cost - reference).abs() <= COST_TOL * (1.0 + reference.abs()),
            "{what} ({start}): cost {cost} against Clarabel's {reference}"
        );
    }
    cold
}

/// A condensed QP of the real controller at a random situation.
fn random_qp(set: &TubeSet, rng: &mut Rng) -> Qp {
    let env = &set.file().vehicle.envelope;
    let hp = [16, 16, 32, 48][rng.below(4)];
    let settings = MpcSettings {
        hp,
        hc: hp,
        hi: if hp == 48 { 4 } else { 2 },
        max_obstacles: 3,
        ..MpcSettings::default()
    };
    let mut mpc = Mpc::new(set.clone(), settings).unwrap();
    let mut state = || {
        [
            rng.uniform(env.vy_p.0, env.vy_p.1),
            rng.uniform(env.vx_p.0, env.vx_p.1),
            rng.uniform(env.yaw_rate.0, env.yaw_rate.1),
            rng.uniform(env.e_psi.0, env.e_psi.1),
            rng.uniform(env.e_y.0, env.e_y.1),
            0.0,
        ]
    };
    let xi = state();
    let xi_warm = state();
    let u_prev: [f64; 3] =
        std::array::from_fn(|j| rng.uniform(set.input_lo()[j], set.input_hi()[j]));
    let obstacles: Vec<Obstacle> = (0..rng.below(4))
        .map(|_| Obstacle {
            s_o: rng.uniform(5.0, 40.0),
            y_o: rng.uniform(-2.5, 2.5),
            a_o: rng.uniform(2.0, 5.0),
            b_o: rng.uniform(1.0, 2.0),
        })
        .collect();
    let kappa = rng.uniform(-0.02, 0.02);
    let preview = vec![kappa * xi[1]; hp];
    if rng.next() < 0.5 {
        // a warm controller: its previous plan seeds the linearisation
        mpc.step(&xi_warm, &u_prev, &obstacles, &preview).unwrap();
    }
    mpc.condensed_qp(&xi, &u_prev, &obstacles, &preview)
        .unwrap()
        .into()
}

/// The degenerate variants of a solved QP.
fn degenerate(qp: &Qp, sol: &das::DasSolution, rng: &mut Rng, what: &str) {
    let n = qp.g.len();
    let active: Vec<usize> = sol.active.iter().map(|a| a.0).collect();
    let row = |i: usize| (qp.ct.column(i).into_owned(), qp.d[i]);
    if !active.is_empty() {
        // duplicates and near duplicates of active rows
        let mut rows = Vec::new();
        for &i in active.iter().take(4) {
            let (c, b) = row(i);
            rows.push((c.clone(), b));
            let wiggle = DVector::from_fn(n, |_, _| rng.uniform(-1e-11, 1e-11));
            rows.push((&c + wiggle.component_mul(&c), b));
        }
        check_solved(
            &qp.with_rows(&rows),
            &active,
            &format!("{what}, duplicates"),
        );
        // implied rows through the optimum: c = c_i + c_j, d = d_i + d_j is active with a zero
        // multiplier possible and LICQ fails
        let rows: Vec<_> = active
            .windows(2)
            .take(4)
            .map(|w| {
                let ((a, da), (b, db)) = (row(w[0]), row(w[1]));
                (a + b, da + db)
            })
            .collect();
        if !rows.is_empty() {
            check_solved(&qp.with_rows(&rows), &active, &format!("{what}, implied"));
        }
    }
    // ε (variable 0) nearly without curvature
    let mut flat = qp.clone();
    flat.h[(0, 0)] = 1e-12 * qp.h[(0, 0)].max(1.0);
    check_solved(&flat, &active, &format!("{what}, flat ε"));
    // a block increment pinched to a point: x_j ≤ a and −x_j ≤ −a, at the optimum's value
    let j = 1 + rng.below(n - 1);
    let a = sol.x[j];
    let e = DVector::from_fn(n, |i, _| if i == j { 1.0 } else { 0.0 });
    let pinched = qp.with_rows(&[(e.clone(), a), (-e.clone(), -a)]);
    check_solved(&pinched, &active, &format!("{what}, pinched x_{j}"));
    // infeasible: x_j ≤ a − 1 and x_j ≥ a
    let infeasible = qp.with_rows(&[(e.clone(), a - 1.0), (-e, -a)]);
    let limit = 4 * (infeasible.d.len() + n) as u32;
    for guess in [&[][..], &active[..]] {
        let s = das::solve_from(
            &infeasible.h,
            &infeasible.g,
            &infeasible.ct,
            &infeasible.d,
            None,
            guess,
            limit,
        );
        assert_eq!(s.status, DasStatus::Infeasible, "{what}, infeasible");
    }
    let (status, _) = clarabel(&infeasible);
    assert!(
        matches!(
            status,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible
        ),
        "{what}, infeasible: Clarabel {status:?}"
    );
}

fn stress(cases: usize, seed: u64) {
    let set = set();
    let mut rng = Rng(seed);
    let mut previous: Vec<usize> = Vec::new();
    let (mut rows, mut active) = (0usize, 0usize);
    for case in 0..cases {
        let qp = random_qp(&set, &mut rng);
        let what = format!("case {case}");
        // warm-started from the previous case's active set: a wrong guess, as after a jump
        let sol = check_solved(&qp, &previous, &what);
        rows += qp.d.len();
        active += sol.active.len();
        previous = sol.active.iter().map(|a| a.0).collect();
        if case % 10 == 0 {
            degenerate(&qp, &sol, &mut rng, &what);
        }
    }
    println!(
        "{cases} QPs: {:.0} rows and {:.1} active at the optimum on average",
        rows as f64 / cases as f64,
        active as f64 / cases as f64
    );
}

#[test]
fn random_mpc_qps_and_their_degenerate_variants() {
    stress(600, 1);
}

#[test]
#[ignore]
fn ten_thousand_mpc_qps() {
    stress(10_000, 2);
}
