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
//! The set file is also loaded R times (`load_median_s`: read, parse and the whole check).
//! Prints one JSON line per case:
//! `{"name", "median_s", "max_s", "built_median_s", "warm_median_s", "load_median_s", "cost", "slack", "status",
//!   "qp_iterations", "sqp_iterations", "inputs": [[3] × Hp], "states": [[6] × (Hp+1)]}`.
//!
//! `mpc_timing --closed-loop SET [--steps N] [--seed S] [--print-first-plan] [--print-final-state]`
//! runs instead the
//! closed loop of `examples/c/controller.c` through the Rust API: the same settings, obstacles,
//! disturbance sequence and arithmetic, and the same output lines, so that the C ABI's
//! per-step time can be compared with the Rust API's (docs/export.md) and the final states
//! compared digit for digit.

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
    if args.get(1).is_some_and(|a| a == "--closed-loop") {
        return closed_loop(&args[2..]);
    }
    let path = args
        .get(1)
        .ok_or("usage: mpc_timing INPUT.json [--reps R]")?;
    let reps: usize = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1))
        .map_or(Ok(21), |r| r.parse())?;
    let input: Input = serde_json::from_str(&std::fs::read_to_string(path)?)?;
    let mut loads = Vec::new();
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        TubeSet::load(std::path::Path::new(&input.set))?;
        loads.push(t.elapsed().as_secs_f64());
    }
    loads.sort_by(f64::total_cmp);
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
            "load_median_s": loads[loads.len() / 2],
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

/// splitmix64, as in `examples/c/controller.c`.
fn next_u64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Uniform in [−1, 1).
fn next_unit(state: &mut u64) -> f64 {
    (next_u64(state) >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0) * 2.0 - 1.0
}

/// The loop of `examples/c/controller.c`, operation for operation.
fn closed_loop(args: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    let usage = "usage: mpc_timing --closed-loop SET [--steps N] [--seed S] [--print-first-plan] \
                 [--print-final-state]";
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
    };
    let path = args.first().filter(|a| !a.starts_with("--")).ok_or(usage)?;
    let steps: usize = value("--steps").map_or(Ok(100), |s| s.parse())?;
    let mut rng: u64 = value("--seed").map_or(Ok(2014), |s| s.parse())?;
    let print_first_plan = args.iter().any(|a| a == "--print-first-plan");
    let print_final_state = args.iter().any(|a| a == "--print-final-state");
    if steps == 0 {
        return Err(usage.into());
    }
    let set = TubeSet::load(std::path::Path::new(path))?;
    let g = &set.file().disturbance.generators;
    let m = g.first().map_or(0, Vec::len);
    let h = set.file().tube.h.clone();
    let settings = MpcSettings {
        hp: 32,
        hc: 32,
        ..MpcSettings::default()
    };
    let hp = settings.hp;
    let mut mpc = Mpc::new(set.clone(), settings)?;
    let obstacles = [
        Obstacle {
            s_o: 25.0,
            y_o: 0.5,
            a_o: 4.0,
            b_o: 1.5,
        },
        Obstacle {
            s_o: 70.0,
            y_o: -0.5,
            a_o: 4.0,
            b_o: 1.5,
        },
    ];
    let mut xi = [0.0, set.v_nominal(), 0.0, 0.0, 0.2, 0.0];
    let mut xi_bar = xi;
    let mut u_prev = [0.0; 3];
    let (mut fallbacks, mut slack_steps, mut clipped_steps, mut in_outer) = (0, 0, 0, 0);
    let mut max_abs_ey = 0.0f64;
    let mut times = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = Instant::now();
        let plan = mpc.step(&xi_bar, &u_prev, &obstacles, &[])?;
        times.push(t.elapsed().as_secs_f64());
        if k == 0 && print_first_plan {
            let line: Vec<String> = plan
                .inputs
                .concat()
                .iter()
                .map(|x| format!("{x:e}"))
                .collect();
            println!("first_plan {}", line.join(" "));
        }
        fallbacks += usize::from(matches!(
            plan.status,
            tubesynth_runtime::PlanStatus::Fallback(_)
        ));
        slack_steps += usize::from(plan.slack > 0.0);
        let a = set.ancillary(&plan.inputs[0], &xi, &xi_bar);
        clipped_steps += usize::from(a.clipped.iter().any(|&c| c));
        let next = set.model().step(&xi.into(), &a.u.into(), 0.0);
        let c: Vec<f64> = (0..m).map(|_| next_unit(&mut rng)).collect();
        for r in 0..6 {
            let mut w = 0.0;
            for q in 0..m {
                w += g[r][q] * c[q];
            }
            xi[r] = next[r] + w;
            xi_bar[r] = plan.states[1][r];
        }
        u_prev = plan.inputs[0];
        let inside = h.a.iter().zip(&h.b).all(|(row, b)| {
            let mut s = 0.0;
            for q in 0..6 {
                s += row[q] * (xi[q] - xi_bar[q]);
            }
            s <= b + 1e-9
        });
        in_outer += usize::from(inside);
        max_abs_ey = max_abs_ey.max(xi[4].abs());
    }
    times.sort_by(f64::total_cmp);
    println!(
        "mpc_timing: {steps} steps (Hp {hp}), {fallbacks} fallbacks, {slack_steps} with slack, \
         {clipped_steps} clipped, e in Z's outer bound {in_outer}/{steps}, max |e_y| {max_abs_ey:.3} m, \
         s {:.2} m; step median {:.4} ms, max {:.4} ms",
        xi[5],
        1e3 * times[steps / 2],
        1e3 * times[steps - 1]
    );
    if print_final_state {
        let fin: Vec<String> = xi.iter().map(|x| format!("{x:e}")).collect();
        println!("final_xi {}", fin.join(" "));
    }
    Ok(())
}
