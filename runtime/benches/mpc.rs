//! One MPC step on the shipped set (Hp = 16 and 32, two obstacles in view), in real-time-
//! iteration mode and converged, warm (the controller persists between steps, as in a loop).
//! Also the max over 200 consecutive RTI steps, printed, since criterion reports medians.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;
use tubesynth_runtime::{Mpc, MpcSettings, Obstacle, SqpMode, TubeSet};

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
    for (hp, mode, name) in [
        (16, SqpMode::RealTime, "mpc_step_rti_hp16_two_obstacles"),
        (
            16,
            SqpMode::Converged,
            "mpc_step_converged_hp16_two_obstacles",
        ),
        (32, SqpMode::RealTime, "mpc_step_rti_hp32_two_obstacles"),
    ] {
        let settings = MpcSettings {
            hp,
            hc: hp,
            mode,
            ..MpcSettings::default()
        };
        let mut mpc = Mpc::new(set.clone(), settings).expect("valid settings");
        mpc.step(&xi, &[0.0; 3], &obstacles, &[]).expect("a plan");
        c.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    mpc.step(&xi, &[0.0; 3], &obstacles, &[])
                        .expect("a plan")
                        .slack,
                )
            })
        });
    }
    // a closed loop on f_d: the worst step of 200 RTI steps passing the two obstacles
    let mut mpc = Mpc::new(set.clone(), MpcSettings::default()).expect("valid settings");
    let (mut x, mut u) = (xi, [0.0; 3]);
    let mut times = Vec::new();
    for _ in 0..200 {
        let t = Instant::now();
        let plan = mpc.step(&x, &u, &obstacles, &[]).expect("a plan");
        times.push(t.elapsed().as_secs_f64() * 1e3);
        x = plan.states[1];
        u = plan.inputs[0];
    }
    times.sort_by(f64::total_cmp);
    println!(
        "closed loop, 200 RTI steps (Hp = 16, two obstacles): median {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        times[100], times[197], times[199]
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
