//! The nominal MPC on the shipped set: centre line, obstacle avoidance with the tightened
//! clearance, constraint satisfaction, infeasible situations, refused inputs, the ancillary law.

use std::path::PathBuf;
use tubesynth_runtime::{
    Mpc, MpcError, MpcSettings, Obstacle, Plan, PlanStatus, SchemaFile, SqpMode, TubeFile, TubeSet,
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
        for i in 0..set.state_b.len() {
            let ax: f64 = (0..6).map(|c| set.state_a[(i, c)] * x[c]).sum();
            let half = set.state_b[i].abs().max(1.0);
            assert!(
                ax <= set.state_b[i] + plan.slack * half + tol,
                "k = {k}, row {}: {ax} > {}",
                set.state_names[i],
                set.state_b[i]
            );
        }
    }
    let mut last = *u_prev;
    for u in &plan.inputs {
        for j in 0..3 {
            assert!(
                u[j] >= set.input_lo[j] - tol && u[j] <= set.input_hi[j] + tol,
                "{u:?}"
            );
            assert!((u[j] - last[j]).abs() <= set.rate[j] + tol);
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
            let (phi, _) = ob.phi(x[5], x[4], set.s_z, set.y_z);
            assert!(
                phi >= 1.0 - plan.slack - 1e-6,
                "step {step}: φ = {phi} at {x:?}"
            );
        }
        // nominal closed loop: apply ū_0 and move to the predicted state
        u_prev = plan.inputs[0];
        xi = plan.states[1];
        min_phi = min_phi.min(ob.phi(xi[5], xi[4], set.s_z, set.y_z).0);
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
    let expected = 0.1 + set.k[(1, 4)] * 0.1;
    assert!((a.u[1] - expected).abs() < 1e-12 && a.clipped == [false; 3]);
    x[4] = 5.0; // far outside the tube: clipped to U
    let a = set.ancillary(&[0.0, 0.1, 0.0], &x, &x_bar);
    assert!(a.clipped[1] && (a.u[1].abs() - 0.5).abs() < 1e-12, "{a:?}");
}
