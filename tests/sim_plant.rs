//! The Pacejka plant against the model it must agree with at small slip, and its physics.

use tubesynth::sim::force_control::Actuation;
use tubesynth::sim::plant::{PacejkaPlant, PlantParams};
use tubesynth::sim::road::Road;
use tubesynth_runtime::model::{discretise, BicycleModel, Input, State, VehicleParams};

const V: f64 = 13.8889;

fn plant(xi: &[f64; 6]) -> PacejkaPlant {
    PacejkaPlant::new(PlantParams::sedan(VehicleParams::gao2014(0.5)), xi)
}

/// β_xf that cancels the aerodynamic drag at speed v (the force controller already
/// compensates rolling resistance).
fn drag_trim(p: &PlantParams, v: f64) -> f64 {
    p.drag * v * v / (2.0 * p.vehicle.mu * p.vehicle.fzf())
}

#[test]
fn steady_cornering_matches_the_linear_model_at_small_slip() {
    let mut pl = plant(&[0.0, V, 0.0, 0.0, 0.0, 0.0]);
    let beta = 0.02;
    let trim = drag_trim(&pl.params, V);
    let road = Road::straight();
    for _ in 0..80 {
        pl.advance(&[trim, beta, 0.0], 0.5, &road, 0.05);
    }
    let xi = pl.model_state();
    // linear model (27) at the plant's speed: 0 = B₀β − r v and 0 = B₂β + c (vy_p − (p+b) r)/v
    let v = xi[1];
    let m = BicycleModel::new(VehicleParams::gao2014(0.5), v).unwrap();
    let prm = m.params;
    let r_lin = m.b[(0, 1)] * beta / v;
    let c = 2.0 * prm.b * prm.cornering_stiffness / prm.yaw_inertia;
    let vy_lin = (prm.p() + prm.b) * r_lin - m.b[(2, 1)] * beta * v / c;
    assert!((v - V).abs() < 0.05, "speed drifted to {v}");
    assert!(
        (xi[2] / r_lin - 1.0).abs() < 0.01,
        "yaw rate {} against the linear {r_lin}",
        xi[2]
    );
    assert!(
        (xi[0] - vy_lin).abs() < 0.03 * vy_lin.abs().max(0.02),
        "vy_p {} against the linear {vy_lin}",
        xi[0]
    );
}

#[test]
fn a_lateral_force_step_turns_the_car_left_as_fast_as_the_model_says() {
    let xi0 = [0.0, V, 0.0, 0.0, 0.0, 0.0];
    let mut pl = plant(&xi0);
    let model = discretise(
        &BicycleModel::new(VehicleParams::gao2014(0.5), V).unwrap(),
        0.05,
    )
    .unwrap();
    let mut xm = State::from(xi0);
    let u = [0.0, 0.1, 0.0];
    let road = Road::straight();
    for _ in 0..10 {
        pl.advance(&u, 0.5, &road, 0.05);
        xm = model.step(&xm, &Input::from(u), 0.0);
    }
    let xi = pl.model_state();
    assert!(
        xi[2] > 0.0 && xi[4] > 0.0,
        "a positive β_yf turns left: {xi:?}"
    );
    let ratio = xi[2] / xm[2];
    assert!(
        (0.95..1.05).contains(&ratio),
        "yaw rate after 0.5 s: plant {} vs model {} (ratio {ratio})",
        xi[2],
        xm[2]
    );
}

#[test]
fn without_torque_the_plant_never_gains_energy() {
    let mut pl = plant(&[0.4, V, 0.2, 0.05, 0.0, 0.0]);
    let road = Road {
        curvature: vec![(5.0, 0.01)],
    };
    let act = Actuation {
        steer: 0.08,
        torque: [0.0; 4],
    };
    let mut e = pl.energy();
    let e0 = e;
    for _ in 0..300 {
        pl.advance_open(&act, 0.5, &road, 0.01);
        let next = pl.energy();
        assert!(next <= e * (1.0 + 1e-12), "energy rose from {e} to {next}");
        e = next;
    }
    assert!(e < 0.99 * e0, "tyres and drag must dissipate: {e0} → {e}");
}

#[test]
fn demands_beyond_the_friction_limit_saturate_without_blowing_up() {
    let mut pl = plant(&[0.0, V, 0.0, 0.0, 0.0, 0.0]);
    let road = Road::straight();
    for _ in 0..40 {
        pl.advance(&[-0.5, 0.5, 0.0], 0.1, &road, 0.05);
    }
    let x = pl.state();
    assert!(x.iter().all(|v| v.is_finite()), "{x:?}");
    // at μ = 0.1 the car cannot decelerate faster than μg
    assert!(pl.model_state()[1] > V - 0.1 * 9.81 * 2.0 - 0.5, "{x:?}");
}
