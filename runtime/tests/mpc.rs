//! The nominal MPC on the shipped set: centre line, obstacle avoidance with the tightened
//! clearance, constraint satisfaction, infeasible situations, refused inputs, the ancillary law.

use std::path::PathBuf;
use tubesynth_runtime::{
    Mpc, MpcError, MpcSettings, Obstacle, Plan, PlanStatus, QpSolver, SchemaFile, SqpMode,
    TubeFile, TubeSet,
};

fn set() -> TubeSet {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.ron");
    TubeSet::load(&p).unwrap()
}

fn centre(set: &TubeSet) -> [f64; 6] {
    [0.0, set.v_nominal(), 0.0, 0.0, 0.0, 0.0]
}

/// Every soft row holds up to σ ε (+ solver tolerance); inputs in Ū; rates in ΔU.
fn check_constraints(set: &TubeSet, plan: &Plan, u_prev: &[f64; 3]) {
    let tol = 1e-6;
    for (k, x) in plan.states.iter().enumerate().skip(1) {
        for i in 0..set.state_b().len() {
            let ax: f64 = (0..6).map(|c| set.state_a()[(i, c)] * x[c]).sum();
            let half = set.state_b()[i].abs().max(1.0);
            assert!(
                ax <= set.state_b()[i] + plan.slack * half + tol,
                "k = {k}, row {}: {ax} > {}",
                set.state_names()[i],
                set.state_b()[i]
            );
        }
    }
    let mut last = *u_prev;
    for u in &plan.inputs {
        for j in 0..3 {
            assert!(
                u[j] >= set.input_lo()[j] - tol && u[j] <= set.input_hi()[j] + tol,
                "{u:?}"
            );
            assert!((u[j] - last[j]).abs() <= set.rate()[j] + tol);
        }
        last = *u;
    }
}

#[test]
fn straight_road_plan_stays_on_the_centre_line() {
    let set = set();
    for mode in [SqpMode::RealTime, SqpMode::Converged] {
        let settings = MpcSettings {
            mode,
            ..MpcSettings::default()
        };
        let mut mpc = Mpc::new(set.clone(), settings).unwrap();
        let plan = mpc.step(&centre(&set), &[0.0; 3], &[], &[]).unwrap();
        assert!(plan.slack < 1e-9, "{}", plan.slack);
        assert!(
            !matches!(plan.status, PlanStatus::Fallback(_)),
            "{:?}",
            plan.status
        );
        for x in &plan.states {
            assert!(x[4].abs() < 1e-6 && x[3].abs() < 1e-6, "{x:?}");
        }
        assert_eq!(plan.states.len(), 17);
        assert_eq!(plan.inputs.len(), 16);
        check_constraints(&set, &plan, &[0.0; 3]);
    }
}

#[test]
fn an_obstacle_ahead_is_passed_with_the_tightened_clearance() {
    let set = set();
    // a 1.6 s preview sees the obstacle in time (SPEC §13: Hp = 16 at 50 ms only sees 11 m)
    let settings = MpcSettings {
        hp: 32,
        hc: 32,
        mode: SqpMode::Converged,
        ..MpcSettings::default()
    };
    let mut mpc = Mpc::new(set.clone(), settings).unwrap();
    let ob = Obstacle {
        s_o: 30.0,
        y_o: 0.5,
        a_o: 4.0,
        b_o: 1.5,
    };
    let (mut xi, mut u_prev) = (centre(&set), [0.0; 3]);
    let (mut min_phi, mut max_slack) = (f64::INFINITY, 0.0f64);
    for step in 0..70 {
        let plan = mpc.step(&xi, &u_prev, &[ob], &[]).unwrap();
        assert!(
            !matches!(plan.status, PlanStatus::Fallback(_)),
            "step {step}: {:?}",
            plan.status
        );
        // without a terminal set (37) is not recursively feasible: riding a bound, a re-plan
        // may need a small slack (SPEC §11); it must stay small
        assert!(plan.slack < 1e-2, "step {step}: slack {}", plan.slack);
        max_slack = max_slack.max(plan.slack);
        check_constraints(&set, &plan, &u_prev);
        // the plan keeps the grown obstacle box outside: φ ≥ 1 − ε on every planned state
        for x in &plan.states[1..] {
            let (phi, _) = ob.phi(x[5], x[4], set.s_z(), set.y_z());
            assert!(
                phi >= 1.0 - plan.slack - 1e-6,
                "step {step}: φ = {phi} at {x:?}"
            );
        }
        // nominal closed loop: apply ū_0 and move to the predicted state
        u_prev = plan.inputs[0];
        xi = plan.states[1];
        min_phi = min_phi.min(ob.phi(xi[5], xi[4], set.s_z(), set.y_z()).0);
    }
    assert!(
        xi[5] > ob.s_o + ob.a_o,
        "the car passed the obstacle (s = {})",
        xi[5]
    );
    assert!(
        min_phi >= 1.0 - max_slack - 1e-6 && min_phi < 1.5,
        "passed close, not far: {min_phi}"
    );
}

#[test]
fn an_obstacle_blocking_the_road_gives_a_plan_with_slack() {
    let set = set();
    let mut mpc = Mpc::new(set.clone(), MpcSettings::default()).unwrap();
    let wall = Obstacle {
        s_o: 8.0,
        y_o: 0.0,
        a_o: 3.0,
        b_o: 10.0,
    };
    let plan = mpc.step(&centre(&set), &[0.0; 3], &[wall], &[]).unwrap();
    assert!(plan.slack > 0.1, "slack {}", plan.slack);
    assert_eq!(plan.status, PlanStatus::RealTimeIteration);
    check_constraints(&set, &plan, &[0.0; 3]);
}

#[test]
fn bad_inputs_and_settings_are_refused() {
    let set = set();
    let mut mpc = Mpc::new(set.clone(), MpcSettings::default()).unwrap();
    let mut xi = centre(&set);
    xi[2] = f64::NAN;
    assert!(matches!(
        mpc.step(&xi, &[0.0; 3], &[], &[]),
        Err(MpcError::Input(_))
    ));
    let bad = Obstacle {
        s_o: 1.0,
        y_o: 0.0,
        a_o: -1.0,
        b_o: 1.0,
    };
    assert!(matches!(
        mpc.step(&centre(&set), &[0.0; 3], &[bad], &[]),
        Err(MpcError::Input(_))
    ));
    let s = MpcSettings {
        hc: 20,
        ..MpcSettings::default()
    };
    assert!(matches!(
        Mpc::new(set.clone(), s),
        Err(MpcError::Settings(_))
    ));
    assert!(MpcSettings::table2().validate().is_ok());
    assert_eq!(MpcSettings::table2().blocks(), 4);
}

#[test]
fn a_set_whose_matrices_do_not_match_its_model_is_refused() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.json");
    let mut f = TubeFile::load(&p).unwrap();
    f.model.ad[0][2] *= 1.01;
    let e = TubeSet::from_file(f).unwrap_err().to_string();
    assert!(e.contains("model.ad[0][2]"), "{e}");
}

#[test]
fn ancillary_law_adds_the_feedback_and_reports_clipping() {
    let set = set();
    let x_bar = centre(&set);
    let mut x = x_bar;
    x[4] = 0.1; // 10 cm off the plan to the left
    let a = set.ancillary(&[0.0, 0.1, 0.0], &x, &x_bar);
    let expected = 0.1 + set.k()[(1, 4)] * 0.1;
    assert!((a.u[1] - expected).abs() < 1e-12 && a.clipped == [false; 3]);
    x[4] = 5.0; // far outside the tube: clipped to U
    let a = set.ancillary(&[0.0, 0.1, 0.0], &x, &x_bar);
    assert!(a.clipped[1] && (a.u[1].abs() - 0.5).abs() < 1e-12, "{a:?}");
}

/// A situation to plan in: (name, ξ0, u(t−1), obstacles, ψ̇_d).
type Situation = (&'static str, [f64; 6], [f64; 3], Vec<Obstacle>, f64);

/// The situations the two QP solvers are compared on.
fn situations(set: &TubeSet) -> Vec<Situation> {
    let v = set.v_nominal();
    let ob = |s_o, y_o, b_o| Obstacle {
        s_o,
        y_o,
        a_o: 4.0,
        b_o,
    };
    vec![
        ("straight", centre(set), [0.0; 3], vec![], 0.0),
        (
            "offset",
            [0.1, v - 0.4, 0.05, 0.02, 1.0, 0.0],
            [0.0, 0.1, 0.0],
            vec![],
            0.0,
        ),
        ("curve", centre(set), [0.0; 3], vec![], 0.1),
        (
            "one obstacle",
            centre(set),
            [0.0; 3],
            vec![ob(10.0, 0.6, 1.5)],
            0.0,
        ),
        (
            "two obstacles",
            centre(set),
            [0.0; 3],
            vec![ob(10.0, 0.6, 1.5), ob(25.0, -0.6, 1.5)],
            0.0,
        ),
        (
            "blocked",
            centre(set),
            [0.0; 3],
            vec![ob(8.0, 0.0, 10.0)],
            0.0,
        ),
    ]
}

#[test]
fn the_dual_active_set_solver_finds_the_same_plans_as_clarabel() {
    let set = set();
    for mode in [SqpMode::RealTime, SqpMode::Converged] {
        for hp in [16, 32] {
            for (name, xi, u_prev, obstacles, r) in situations(&set) {
                let preview = vec![r; hp];
                let plan = |solver| {
                    let st = MpcSettings {
                        hp,
                        hc: hp,
                        mode,
                        qp_solver: solver,
                        ..MpcSettings::default()
                    };
                    let mut mpc = Mpc::new(set.clone(), st).unwrap();
                    mpc.step(&xi, &u_prev, &obstacles, &preview).unwrap()
                };
                let (a, b) = (plan(QpSolver::Clarabel), plan(QpSolver::DualActiveSet));
                assert_eq!(a.status, b.status, "{name}, Hp {hp}, {mode:?}");
                assert_eq!(
                    a.sqp_iterations, b.sqp_iterations,
                    "{name}, Hp {hp}, {mode:?}"
                );
                let rel = (a.cost - b.cost).abs() / a.cost.abs().max(1.0);
                assert!(
                    rel < 1e-6,
                    "{name}, Hp {hp}, {mode:?}: cost {} vs {}",
                    a.cost,
                    b.cost
                );
                assert!(
                    (a.slack - b.slack).abs() < 1e-6,
                    "{name}: slack {} vs {}",
                    a.slack,
                    b.slack
                );
                let du = a
                    .inputs
                    .iter()
                    .zip(&b.inputs)
                    .flat_map(|(p, q)| (0..3).map(move |j| (p[j] - q[j]).abs()))
                    .fold(0.0, f64::max);
                assert!(
                    du < 1e-4,
                    "{name}, Hp {hp}, {mode:?}: inputs differ by {du}"
                );
                check_constraints(&set, &b, &u_prev);
            }
        }
    }
}

#[test]
fn an_infeasible_qp_falls_back_with_a_status_on_either_solver() {
    // u(t−1) outside Ū by more than one step's rate can reach: no u_0 is admissible
    // a set file whose tightened rates are stricter than ΔU: tighter is allowed, and checked
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.ron");
    let mut f = TubeFile::load(&p).unwrap();
    f.tightened.input_rate_lo = vec![-0.01; 3];
    f.tightened.input_rate_hi = vec![0.01; 3];
    let set = TubeSet::from_file(f).unwrap();
    assert_eq!(set.rate(), [0.01; 3]);
    let u_prev = [0.0, set.input_hi()[1] + 0.1, 0.0];
    for solver in [QpSolver::Clarabel, QpSolver::DualActiveSet] {
        let st = MpcSettings {
            qp_solver: solver,
            ..MpcSettings::default()
        };
        let mut mpc = Mpc::new(set.clone(), st).unwrap();
        let plan = mpc.step(&centre(&set), &u_prev, &[], &[]).unwrap();
        assert!(
            matches!(plan.status, PlanStatus::Fallback(_)),
            "{solver:?}: {:?}",
            plan.status
        );
        assert_eq!(plan.inputs.len(), 16);
        assert!(
            plan.inputs.iter().all(|u| *u == u_prev),
            "{solver:?}: holds u(t−1)"
        );
        // the active-set solver reports the infeasibility, its Clarabel net confirms it
        if solver == QpSolver::DualActiveSet {
            assert_eq!(plan.qp_resolves, 1);
            let PlanStatus::Fallback(why) = &plan.status else {
                unreachable!()
            };
            assert!(
                why.contains("active set Infeasible, then Clarabel"),
                "{why}"
            );
        } else {
            assert_eq!(plan.qp_resolves, 0);
        }
    }
}

#[test]
fn the_two_solvers_agree_on_random_situations() {
    // states across the tightened envelope, previous inputs across Ū, 0–2 random obstacles
    let set = set();
    let mut seed = 2014u64;
    let mut uniform = |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let v = set.v_nominal();
    let mut compared = 0;
    for case in 0..40 {
        let xi = [
            uniform(-0.3, 0.3),
            v + uniform(-0.6, 0.6),
            uniform(-0.15, 0.15),
            uniform(-0.08, 0.08),
            uniform(-2.0, 2.0),
            0.0,
        ];
        let u_prev: [f64; 3] =
            std::array::from_fn(|j| uniform(0.8 * set.input_lo()[j], 0.8 * set.input_hi()[j]));
        let n_obs = case % 3;
        let obstacles: Vec<Obstacle> = (0..n_obs)
            .map(|_| Obstacle {
                s_o: uniform(8.0, 30.0),
                y_o: uniform(-1.2, 1.2),
                a_o: uniform(2.0, 5.0),
                b_o: uniform(0.8, 2.0),
            })
            .collect();
        let preview = vec![uniform(-0.05, 0.05); 16];
        let plan = |solver| {
            let st = MpcSettings {
                mode: SqpMode::Converged,
                qp_solver: solver,
                ..MpcSettings::default()
            };
            Mpc::new(set.clone(), st)
                .unwrap()
                .step(&xi, &u_prev, &obstacles, &preview)
                .unwrap()
        };
        let (a, b) = (plan(QpSolver::Clarabel), plan(QpSolver::DualActiveSet));
        assert!(
            !matches!(b.status, PlanStatus::Fallback(_)),
            "case {case}: {:?}",
            b.status
        );
        if a.status != PlanStatus::Converged || b.status != PlanStatus::Converged {
            continue; // a non-convex obstacle can send the two SQPs to different local optima
        }
        let rel = (a.cost - b.cost).abs() / a.cost.abs().max(1.0);
        assert!(rel < 1e-5, "case {case}: cost {} vs {}", a.cost, b.cost);
        check_constraints(&set, &b, &u_prev);
        compared += 1;
    }
    assert!(
        compared >= 30,
        "only {compared} of 40 cases converged on both"
    );
}

#[test]
fn every_warm_start_reaches_the_same_plans() {
    // a closed loop past two obstacles at Hp = 16 and 48: the start of the active-set solver
    // across steps (cold, previous rows, rows shifted one block) changes the work, not the optimum
    use tubesynth_runtime::WarmStart;
    let set = set();
    let obstacles = [
        Obstacle {
            s_o: 10.0,
            y_o: 0.6,
            a_o: 4.0,
            b_o: 1.5,
        },
        Obstacle {
            s_o: 25.0,
            y_o: -0.6,
            a_o: 4.0,
            b_o: 1.5,
        },
    ];
    for (hp, hi) in [(16, 2), (48, 4)] {
        let run = |warm: WarmStart| {
            let st = MpcSettings {
                hp,
                hc: hp,
                hi,
                warm_start: warm,
                ..MpcSettings::default()
            };
            let mut mpc = Mpc::new(set.clone(), st).unwrap();
            let (mut x, mut u) = (centre(&set), [0.0; 3]);
            let mut plans = Vec::new();
            for _ in 0..40 {
                let p = mpc.step(&x, &u, &obstacles, &[]).unwrap();
                assert_eq!(p.qp_resolves, 0, "{warm:?}: the safety net was needed");
                x = p.states[1];
                u = p.inputs[0];
                plans.push(p);
            }
            plans
        };
        let cold = run(WarmStart::Cold);
        for warm in [WarmStart::Previous, WarmStart::Shifted] {
            for (k, (a, b)) in cold.iter().zip(run(warm)).enumerate() {
                assert!(
                    (a.cost - b.cost).abs() <= 1e-7 * (1.0 + a.cost.abs()),
                    "Hp {hp}, {warm:?}, step {k}: {} against {}",
                    b.cost,
                    a.cost
                );
            }
        }
    }
}
