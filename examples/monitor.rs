//! The run-time monitor beside a tube controller: load `sets/gao2014.tube.ron`, plan with the
//! tube MPC every two steps from the nominal state, apply u = ū + K(ξ − ξ̄), and let a
//! `Monitor` check after every step what the guarantee rests on. The plant is f_d itself with
//! w drawn inside W_d, until at t = 2 s a gust pushes w out of W in the yaw rate; at t = 3 s the
//! controller re-plans from the measured state (a re-anchoring) and the guarantee returns.
//!
//! `cargo run --release --example monitor`

use tubesynth_runtime::model::{Input, State, STATE_NAMES};
use tubesynth_runtime::monitor::{Monitor, MonitorSettings, StepObservation};
use tubesynth_runtime::{Mpc, MpcSettings, TubeSet};

fn main() {
    if let Err(e) = run() {
        eprintln!("monitor: {e}");
        std::process::exit(1);
    }
}

/// SplitMix64 in [−1, 1]: the example's only randomness, fixed by its seed.
struct Draw(u64);

impl Draw {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let set = TubeSet::load(std::path::Path::new("sets/gao2014.tube.ron"))?;
    let mut mpc = Mpc::new(set.clone(), MpcSettings::default())?;
    let mut monitor = Monitor::new(&set, MonitorSettings::default())?;
    let g = set.file().disturbance.generators.clone();
    let (mut draw, steps) = (Draw(2014), 100);
    let mut xi = [0.0, set.v_nominal(), 0.0, 0.0, 0.2, 0.0];
    let (mut plan, mut age, mut u_prev) = (None, 0usize, [0.0; 3]);
    let mut last = String::new();
    for k in 0..steps {
        // re-plan every two steps from ξ̄, from the measured ξ at the start and at t = 3 s
        let anchor = k == 0 || k == 60;
        if k % 2 == 0 {
            let start = match (&plan, anchor) {
                (Some(p), false) => {
                    let p: &tubesynth_runtime::Plan = p;
                    p.states[age]
                }
                _ => xi,
            };
            plan = Some(mpc.step(&start, &u_prev, &[], &[])?);
            age = 0;
        }
        let p = plan.as_ref().expect("planned at k = 0");
        let (xi_bar, u_bar) = (p.states[age], p.inputs[age]);
        let u = set.ancillary(&u_bar, &xi, &xi_bar).u;
        // w = G c with c in [−1, 1]^6; from t = 2 s to 2.5 s the yaw-rate coefficient is 1.35
        let mut c: Vec<f64> = (0..g[0].len()).map(|_| 0.8 * draw.next()).collect();
        if (40..50).contains(&k) {
            c[2] = 1.35;
        }
        let next = set.model().step(&State::from(xi), &Input::from(u), 0.0);
        let xi_next: [f64; 6] =
            std::array::from_fn(|i| next[i] + (0..c.len()).map(|j| g[i][j] * c[j]).sum::<f64>());
        let v = monitor.observe(&StepObservation {
            xi,
            u,
            xi_next,
            xi_bar,
            u_bar,
            slack: p.slack,
            psi_dot_d: 0.0,
            reanchored: age == 0 && xi_bar == xi,
        })?;
        let now = match v.status {
            tubesynth_runtime::MonitorStatus::Guaranteed => "guaranteed".to_string(),
            tubesynth_runtime::MonitorStatus::Void { since, reason } => format!(
                "void since step {since}: {}",
                reason.describe(&set.file().constraints.state.names, set.state_names())
            ),
        };
        if now != last {
            println!(
                "t = {:.2} s: {now} (e in Z: {}, gauge of w {:.3} in {})",
                k as f64 * set.ts(),
                v.in_z,
                v.gauge.value,
                STATE_NAMES[v.gauge.state]
            );
            last = now;
        }
        xi = xi_next;
        u_prev = u_bar;
        age += 1;
    }
    let s = monitor.stats();
    println!(
        "{} steps: {} guaranteed, all in Z: {}; soundness failures {}; w outside W on {} steps; \
         largest gauge per state [{}]",
        s.steps,
        s.guaranteed_steps,
        s.guaranteed_in_z == s.guaranteed_steps,
        s.soundness_failures,
        s.w_outside_by_state.iter().sum::<u64>(),
        s.max_gauge
            .iter()
            .map(|g| format!("{g:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}
