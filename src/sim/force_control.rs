//! The low-level force controller: commanded normalised forces β → road-wheel angle and wheel
//! torques.
//!
//! It knows what the MPC's model knows — the controller's μ̂ and the static axle loads — and
//! the measured velocities. The commanded body-frame axle forces are F_xf = 2μ̂F_zf β_xf,
//! F_yf = 2μ̂F_zf β_yf and F_xr = 2μ̂F_zr β_r (SPEC §3). At the front they are rotated into the
//! wheel frame for the current angle δ, the tyre model is inverted for the slips that give
//! them, and δ is set so that the wheel sees that slip angle; a few fixed-point passes settle
//! δ. Torques are the force times the wheel radius, plus the rolling-resistance torque. What
//! this cannot realise — the true μ and loads, saturation, the wheels' spin-up — is model
//! error that the tube's W has to cover.

use super::plant_params::PlantParams;

/// Fixed-point passes on δ (the rotation depends on δ itself; three passes change δ by less
/// than 1e-6 rad at the paper's force levels).
const STEER_PASSES: usize = 3;

/// What the actuators are told for one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuation {
    /// Road-wheel angle of the front wheels (rad).
    pub steer: f64,
    /// Drive (+) or brake (−) torque per wheel: front left, front right, rear left, rear right.
    pub torque: [f64; 4],
}

/// The actuation that realises `beta` from body velocities (vx, vy, r) at the CoG.
pub fn actuation(p: &PlantParams, beta: &[f64; 3], vx: f64, vy: f64, r: f64) -> Actuation {
    let v = &p.vehicle;
    let mu = v.mu; // the controller's μ̂
    let (fzf, fzr) = (v.fzf(), v.fzr());
    let (fx_f, fy_f, fx_r) = (
        2.0 * mu * fzf * beta[0],
        2.0 * mu * fzf * beta[1],
        2.0 * mu * fzr * beta[2],
    );
    let theta = (vy + v.a * r).atan2(vx);
    let mut steer = 0.0_f64;
    let mut fxw = fx_f;
    for _ in 0..STEER_PASSES {
        let (s, c) = steer.sin_cos();
        fxw = c * fx_f + s * fy_f;
        let fyw = -s * fx_f + c * fy_f;
        let (sx, sy) = p.tyre.slips_for(fzf, mu, 0.5 * fxw, 0.5 * fyw);
        // σ_y = −v_yw/|ωR| and |ωR|(1 − σ_x) = v_xw give tan α = −σ_y/(1 − σ_x), α = θ − δ
        steer = (theta + (sy / (1.0 - sx)).atan()).clamp(-p.max_steer, p.max_steer);
    }
    let rr_f = p.rolling_resistance * fzf * p.wheel_radius;
    let rr_r = p.rolling_resistance * fzr * p.wheel_radius;
    let tf = 0.5 * fxw * p.wheel_radius + rr_f;
    let tr = 0.5 * fx_r * p.wheel_radius + rr_r;
    Actuation {
        steer,
        torque: [tf, tf, tr, tr],
    }
}
