//! One MPC step on the shipped set (Hp = 16 and 32, two obstacles in view), in real-time-
//! iteration mode and converged, warm (the controller persists between steps, as in a loop),
//! with each QP solver: Clarabel (sparse interior point) and the dual active-set method on the
//! condensed QP (the default). Also the max over 200 consecutive RTI steps of each, printed,
//! since criterion reports medians, and what the active-set solver's warm start across steps
//! saves (printed).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;
use tubesynth_runtime::{Mpc, MpcSettings, Obstacle, QpSolver, SqpMode, TubeSet, WarmStart};

fn bench(c: &mut Criterion) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.ron");
    let set = TubeSet::load(&p).expect("the shipped set loads");
    let xi = [0.0, set.v_nominal(), 0.0, 0.0, 0.0, 0.0];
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
    let solvers = [
        (QpSolver::Clarabel, "clarabel"),
        (QpSolver::DualActiveSet, "das"),
    ];
    for (solver, tag) in solvers {
        for (hp, mode, what) in [
            (16, SqpMode::RealTime, "rti_hp16"),
            (16, SqpMode::Converged, "converged_hp16"),
            (32, SqpMode::RealTime, "rti_hp32"),
            (32, SqpMode::Converged, "converged_hp32"),
        ] {
            let name = format!("mpc_step_{what}_two_obstacles_{tag}");
            bench_step(c, &set, &xi, &obstacles, hp, mode, solver, &name);
        }
    }
    for (solver, tag) in solvers {
        closed_loop(&set, &xi, &obstacles, solver, tag);
    }
    warm_starts(&set, &xi, &obstacles);
}

/// What the active-set solver's start across steps saves: 200-step closed loops on f_d past
/// the two obstacles at Hp = 16, 32 and 48, RTI and converged, cold, from the previous step's
/// active set, and from it shifted one block. Prints the median and max step time and the mean
/// active-set changes per step.
fn warm_starts(set: &TubeSet, xi: &[f64; 6], obstacles: &[Obstacle]) {
    for hp in [16, 32, 48] {
        for mode in [SqpMode::RealTime, SqpMode::Converged] {
            for warm in [WarmStart::Cold, WarmStart::Previous, WarmStart::Shifted] {
                let settings = MpcSettings {
                    hp,
                    hc: hp,
                    hi: if hp == 48 { 4 } else { 2 },
                    mode,
                    warm_start: warm,
                    ..MpcSettings::default()
                };
                let mut mpc = Mpc::new(set.clone(), settings).expect("valid settings");
                let (mut x, mut u) = (*xi, [0.0; 3]);
                let (mut times, mut changes) = (Vec::new(), 0u64);
                for _ in 0..200 {
                    let t = Instant::now();
                    let plan = mpc.step(&x, &u, obstacles, &[]).expect("a plan");
                    times.push(t.elapsed().as_secs_f64() * 1e3);
                    changes += u64::from(plan.qp_iterations);
                    x = plan.states[1];
                    u = plan.inputs[0];
                }
                times.sort_by(f64::total_cmp);
                println!(
                    "warm start {warm:?}, Hp = {hp}, {mode:?}: median {:.3} ms, max {:.3} ms, {:.1} active-set changes per step",
                    times[100],
                    times[199],
                    changes as f64 / 200.0
                );
            }
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn bench_step(
    c: &mut Criterion,
    set: &TubeSet,
    xi: &[f64; 6],
    obstacles: &[Obstacle],
    hp: usize,
    mode: SqpMode,
    qp_solver: QpSolver,
    name: &str,
) {
    {
        let settings = MpcSettings {
            hp,
            hc: hp,
            mode,
            qp_solver,
            ..MpcSettings::default()
        };
        let mut mpc = Mpc::new(set.clone(), settings).expect("valid settings");
        mpc.step(xi, &[0.0; 3], obstacles, &[]).expect("a plan");
        c.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    mpc.step(xi, &[0.0; 3], obstacles, &[])
                        .expect("a plan")
                        .slack,
                )
            })
        });
    }
}

/// A closed loop on f_d: the worst step of 200 RTI steps passing the two obstacles.
fn closed_loop(
    set: &TubeSet,
    xi: &[f64; 6],
    obstacles: &[Obstacle],
    qp_solver: QpSolver,
    tag: &str,
) {
    let settings = MpcSettings {
        qp_solver,
        ..MpcSettings::default()
    };
    let mut mpc = Mpc::new(set.clone(), settings).expect("valid settings");
    let (mut x, mut u) = (*xi, [0.0; 3]);
    let mut times = Vec::new();
    for _ in 0..200 {
        let t = Instant::now();
        let plan = mpc.step(&x, &u, obstacles, &[]).expect("a plan");
        times.push(t.elapsed().as_secs_f64() * 1e3);
        x = plan.states[1];
        u = plan.inputs[0];
    }
    times.sort_by(f64::total_cmp);
    println!(
        "closed loop, 200 RTI steps (Hp = 16, two obstacles, {tag}): median {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        times[100], times[197], times[199]
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
