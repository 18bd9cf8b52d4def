//! Load `sets/gao2014.tube.ron` with the runtime crate — which re-checks its certificate and
//! tightened sets and refuses a file that fails — and run one MPC step with an obstacle ahead,
//! then apply the ancillary law: what a controller does every sampling period.
//!
//! `cargo run --release --example load_set`

use tubesynth_runtime::{Mpc, MpcSettings, Obstacle, TubeSet};

fn main() {
    // errors as one line (a refused set file names the field and the inequality)
    if let Err(e) = run() {
        eprintln!("load_set: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let started = std::time::Instant::now();
    let set = TubeSet::load(std::path::Path::new("sets/gao2014.tube.ron"))?;
    let c = &set.certificate().certificate;
    println!(
        "checked in {:.1} ms: A_K Z ⊕ W_d ⊕ B(Z) ⊆ Z (radius slack {:.2e}), Ξ̄ ⊆ Ξ ⊖ Z, Ū ⊆ U ⊖ KZ",
        started.elapsed().as_secs_f64() * 1e3,
        c.radius_slack
    );
    println!(
        "loaded: Ts = {} s, v̄ = {:.2} m/s, s_Z = {:.3} m, y_Z = {:.3} m, Ū(β_yf) = [{:.3}, {:.3}]",
        set.ts(),
        set.v_nominal(),
        set.s_z(),
        set.y_z(),
        set.input_lo()[1],
        set.input_hi()[1]
    );
    let mut mpc = Mpc::new(set.clone(), MpcSettings::default())?;
    // on the centre line at v̄, an obstacle 12 m ahead slightly left of the centre
    let xi = [0.0, set.v_nominal(), 0.0, 0.0, 0.0, 0.0];
    let obstacle = Obstacle {
        s_o: 12.0,
        y_o: 0.5,
        a_o: 4.0,
        b_o: 1.5,
    };
    let plan = mpc.step(&xi, &[0.0; 3], &[obstacle], &[])?;
    println!(
        "plan: {:?}, slack {:.2e}, {} QP iterations, {:.2} ms",
        plan.status,
        plan.slack,
        plan.qp_iterations,
        plan.solve_time.as_secs_f64() * 1e3
    );
    for (k, (x, u)) in plan.states.iter().zip(&plan.inputs).enumerate() {
        println!(
            "  k = {k:2}: s = {:6.2} m, e_y = {:+.3} m, e_psi = {:+.4} rad, β_yf = {:+.3}",
            x[5], x[4], x[3], u[1]
        );
    }
    // the ancillary law with a measured state slightly off the plan
    let mut measured = plan.states[0];
    measured[4] += 0.05;
    let u = set.ancillary(&plan.inputs[0], &measured, &plan.states[0]);
    println!("applied u = {:?} (clipped: {:?})", u.u, u.clipped);
    Ok(())
}
