//! Times MPC steps on given states, for `tools/compare_mpc.py`.
//!
//! Usage: `mpc_timing INPUT.json [--reps R]` with INPUT
//! `{"set": "sets/gao2014.tube.ron", "mode": "rti" | "converged", "hp", "hc", "hi",
//!   "solver": "clarabel" | "dual_active_set" (default),
//!   "cases": [{"name", "xi0": [6], "u_prev": [3], "obstacles": [[s_o, y_o, a_o, b_o], …],
//!              "preview": [ψ̇_d per step]}]}`.
//! Each case is solved R times from a fresh controller (cold: setup included, no previous
//! plan), R times on a built controller from zero increments (`built`: the QP structure
//! exists, the start is as cold), and R times warm (the previous plan seeds the guess).
//! Prints one JSON line per case:
//! `{"name", "median_s", "max_s", "built_median_s", "warm_median_s", "cost", "slack", "status", "qp_iterations",
//!   "sqp_iterations", "inputs": [[3] × Hp], "states": [[6] × (Hp+1)]}`.

use serde::Deserialize;
use std::time::Instant;
use tubesynth_runtime::{Mpc, MpcSettings, Obstacle, QpSolver, SqpMode, TubeSet};

#[derive(Deserialize)]
struct Case {
    name: String,
    xi0: [f64; 6],
    u_prev: [f64; 3],
    #[serde(default)]
    obstacles: Vec<[f64; 4]>,
    #[serde(default)]
    preview: Vec<f64>,
}

#[derive(Deserialize)]
struct Input {
    set: String,
    mode: String,
    hp: usize,
    hc: usize,
    hi: usize,
    /// `"clarabel"` or `"dual_active_set"` (default).
    #[serde(default)]
    solver: String,
    cases: Vec<Case>,
}

fn main() {
    // errors as one line (a refused set file names the field and the inequality)
    if let Err(e) = run() {
        eprintln!("mpc_timing: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .ok_or("usage: mpc_timing INPUT.json [--reps R]")?;
    let reps: usize = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1))
        .map_or(Ok(21), |r| r.parse())?;
    let input: Input = serde_json::from_str(&std::fs::read_to_string(path)?)?;
    let set = TubeSet::load(std::path::Path::new(&input.set))?;
    let settings = MpcSettings {
        hp: input.hp,
        hc: input.hc,
        hi: input.hi,
        mode: if input.mode == "converged" {
            SqpMode::Converged
        } else {
            SqpMode::RealTime
        },
        qp_solver: match input.solver.as_str() {
            "clarabel" => QpSolver::Clarabel,
            "" | "dual_active_set" => QpSolver::DualActiveSet,
            other => return Err(format!("unknown solver {other:?}").into()),
        },
        ..MpcSettings::default()
    };
    for case in &input.cases {
        let obstacles: Vec<Obstacle> = case
            .obstacles
            .iter()
            .map(|o| Obstacle {
                s_o: o[0],
                y_o: o[1],
                a_o: o[2],
                b_o: o[3],
            })
            .collect();
        let mut times = Vec::new();
        let mut plan = None;
        for _ in 0..reps.max(1) {
            let mut mpc = Mpc::new(set.clone(), settings.clone())?;
            let t = Instant::now();
            let p = mpc.step(&case.xi0, &case.u_prev, &obstacles, &case.preview)?;
            times.push(t.elapsed().as_secs_f64());
            plan = Some(p);
        }
        // built: the QP structure exists (as in a running controller), but every solve starts
        // from zero increments like a cold one — the same start IPOPT gets
        let mut mpc = Mpc::new(set.clone(), settings.clone())?;
        mpc.step(&case.xi0, &case.u_prev, &obstacles, &case.preview)?;
        let mut built = Vec::new();
        for _ in 0..reps.max(1) {
            mpc.reset();
            let t = Instant::now();
            mpc.step(&case.xi0, &case.u_prev, &obstacles, &case.preview)?;
            built.push(t.elapsed().as_secs_f64());
        }
        // warm: the solver exists and the previous plan seeds the guess
        let mut warm = Vec::new();
        for _ in 0..reps.max(1) {
            let t = Instant::now();
            mpc.step(&case.xi0, &case.u_prev, &obstacles, &case.preview)?;
            warm.push(t.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        warm.sort_by(f64::total_cmp);
        built.sort_by(f64::total_cmp);
        let p = plan.ok_or("no plan")?;
        let out = serde_json::json!({
            "name": case.name,
            "median_s": times[times.len() / 2],
            "max_s": times[times.len() - 1],
            "warm_median_s": warm[warm.len() / 2],
            "built_median_s": built[built.len() / 2],
            "cost": p.cost,
            "slack": p.slack,
            "status": format!("{:?}", p.status),
            "qp_iterations": p.qp_iterations,
            "sqp_iterations": p.sqp_iterations,
            "inputs": p.inputs,
            "states": p.states,
        });
        println!("{out}");
    }
    Ok(())
}
