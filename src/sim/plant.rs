//! The simulation plant (SPEC §12): a four-wheel model richer than f_d in every respect the
//! tube has to absorb.
//!
//! - **Body:** planar rigid body at the CoG, v̇_x = ΣF_x/m + r v_y, v̇_y = ΣF_y/m − r v_x,
//!   I_z ṙ = Σ(x_i F_y,i − y_i F_x,i), with aerodynamic drag.
//! - **Kinematics, exact:** the reference point is the centre of percussion (CoP), whose body
//!   velocity is (v_x, v_y + p r), the point the model's `vy_p`, `e_y` and `s` describe. On a
//!   centre line of curvature κ(s): ṡ = (v_x cos e_ψ − v_yp sin e_ψ)/(1 − κ e_y),
//!   ė_y = v_x sin e_ψ + v_yp cos e_ψ, ė_ψ = r − κ ṡ. No small-angle terms.
//! - **Tyres:** magic formula with combined slip on each wheel ([`super::tyre`]), the wheel
//!   speeds as states (I_w ω̇ = T − R F_x − T_rr), load-proportional stiffness.
//! - **Load transfer:** quasi-static longitudinal and lateral transfer from the body's
//!   accelerations, through a first-order lag that stands in for pitch and roll.
//! - **Actuators:** [`super::force_control`] turns the commanded β into δ and torques, once
//!   per integration step (1 kHz).
//! - **Integration:** RK4 at [`PlantParams::dt`] (1 ms); the friction μ is given per call.
//!
//! Parameters that the paper does not give are typical of a mid-size sedan on passenger-car
//! tyres (sources in [`PlantParams::sedan`]).

use super::force_control::{actuation, Actuation};
pub use super::plant_params::PlantParams;
use super::road::Road;
use tubesynth_runtime::model::GRAVITY;

/// Indices into the plant state.
mod ix {
    pub const VX: usize = 0;
    pub const VY: usize = 1;
    pub const R: usize = 2;
    pub const EPSI: usize = 3;
    pub const EY: usize = 4;
    pub const S: usize = 5;
    pub const OMEGA: usize = 6;
    pub const AX: usize = 10;
    pub const AY: usize = 11;
}

/// Plant state: v_x, v_y (CoG), r, e_ψ, e_y and s (CoP), four wheel speeds, lagged a_x, a_y.
pub type PlantState = [f64; 12];

/// The four-wheel plant.
#[derive(Debug, Clone, PartialEq)]
pub struct PacejkaPlant {
    /// Parameters.
    pub params: PlantParams,
    x: PlantState,
}

impl PacejkaPlant {
    /// At the model state ξ = (vy_p, vx_p, ψ̇, e_ψ, e_y, s), wheels rolling freely.
    pub fn new(params: PlantParams, xi: &[f64; 6]) -> Self {
        let mut x = [0.0; 12];
        let p = params.vehicle.p();
        x[ix::VX] = xi[1];
        x[ix::R] = xi[2];
        x[ix::VY] = xi[0] - p * xi[2];
        x[ix::EPSI] = xi[3];
        x[ix::EY] = xi[4];
        x[ix::S] = xi[5];
        for w in 0..4 {
            x[ix::OMEGA + w] = xi[1] / params.wheel_radius;
        }
        Self { params, x }
    }

    /// The full state.
    pub fn state(&self) -> &PlantState {
        &self.x
    }

    /// The model state ξ = (vy_p, vx_p, ψ̇, e_ψ, e_y, s).
    pub fn model_state(&self) -> [f64; 6] {
        let x = &self.x;
        let p = self.params.vehicle.p();
        [
            x[ix::VY] + p * x[ix::R],
            x[ix::VX],
            x[ix::R],
            x[ix::EPSI],
            x[ix::EY],
            x[ix::S],
        ]
    }

    /// Add a disturbance given in model coordinates (the CoP's vy_p moves; the wheels keep
    /// their speeds and slip until they catch up).
    pub fn disturb(&mut self, w: &[f64; 6]) {
        let mut xi = self.model_state();
        for (v, d) in xi.iter_mut().zip(w) {
            *v += d;
        }
        let p = self.params.vehicle.p();
        self.x[ix::VX] = xi[1];
        self.x[ix::R] = xi[2];
        self.x[ix::VY] = xi[0] - p * xi[2];
        self.x[ix::EPSI] = xi[3];
        self.x[ix::EY] = xi[4];
        self.x[ix::S] = xi[5];
    }

    /// Kinetic energy: body, yaw and wheel spin (J).
    pub fn energy(&self) -> f64 {
        let (x, p) = (&self.x, &self.params);
        let w: f64 = (0..4).map(|i| x[ix::OMEGA + i].powi(2)).sum();
        0.5 * p.vehicle.mass * (x[ix::VX].powi(2) + x[ix::VY].powi(2))
            + 0.5 * p.vehicle.yaw_inertia * x[ix::R].powi(2)
            + 0.5 * p.wheel_inertia * w
    }

    /// Advance by `duration` with the commanded normalised forces `beta` held, true friction
    /// `mu`, on `road`.
    pub fn advance(&mut self, beta: &[f64; 3], mu: f64, road: &Road, duration: f64) {
        let n = (duration / self.params.dt).round().max(1.0) as usize;
        let h = duration / n as f64;
        for _ in 0..n {
            let x = &self.x;
            let act = actuation(&self.params, beta, x[ix::VX], x[ix::VY], x[ix::R]);
            self.integrate(&act, mu, road, h);
        }
    }

    /// Advance by `duration` with the actuators held (for tests of the open plant).
    pub fn advance_open(&mut self, act: &Actuation, mu: f64, road: &Road, duration: f64) {
        let n = (duration / self.params.dt).round().max(1.0) as usize;
        let h = duration / n as f64;
        for _ in 0..n {
            self.integrate(act, mu, road, h);
        }
    }

    fn integrate(&mut self, act: &Actuation, mu: f64, road: &Road, h: f64) {
        let f = |x: &PlantState| derivative(&self.params, x, act, mu, road);
        let x0 = self.x;
        let k1 = f(&x0);
        let k2 = f(&axpy(&x0, 0.5 * h, &k1));
        let k3 = f(&axpy(&x0, 0.5 * h, &k2));
        let k4 = f(&axpy(&x0, h, &k3));
        for i in 0..12 {
            self.x[i] = x0[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

fn axpy(x: &PlantState, h: f64, d: &PlantState) -> PlantState {
    std::array::from_fn(|i| x[i] + h * d[i])
}

/// Normal loads fl, fr, rl, rr from the lagged accelerations (clipped at 0: a lifted wheel).
fn loads(p: &PlantParams, ax: f64, ay: f64) -> [f64; 4] {
    let v = &p.vehicle;
    let (m, l, h) = (v.mass, p.wheelbase(), p.cog_height);
    let front = m * GRAVITY * v.b / l - m * ax * h / l;
    let rear = m * GRAVITY * v.a / l + m * ax * h / l;
    let lat = m * ay * h / p.track;
    let (df, dr) = (lat * v.b / l, lat * v.a / l);
    [
        0.5 * front - df,
        0.5 * front + df,
        0.5 * rear - dr,
        0.5 * rear + dr,
    ]
    .map(|f| f.max(0.0))
}

/// The plant's right-hand side.
pub fn derivative(
    p: &PlantParams,
    x: &PlantState,
    act: &Actuation,
    mu: f64,
    road: &Road,
) -> PlantState {
    let v = &p.vehicle;
    let (vx, vy, r) = (x[ix::VX], x[ix::VY], x[ix::R]);
    let fz = loads(p, x[ix::AX], x[ix::AY]);
    let half = 0.5 * p.track;
    // wheel positions (x forward, y left): fl, fr, rl, rr
    let pos = [(v.a, half), (v.a, -half), (-v.b, half), (-v.b, -half)];
    let mut dx = [0.0; 12];
    let (mut fx_sum, mut fy_sum, mut mz) = (0.0, 0.0, 0.0);
    for (i, &(px, py)) in pos.iter().enumerate() {
        let steer = if i < 2 { act.steer } else { 0.0 };
        let (s, c) = steer.sin_cos();
        let (vcx, vcy) = (vx - r * py, vy + r * px);
        let (vxw, vyw) = (c * vcx + s * vcy, -s * vcx + c * vcy);
        let omega = x[ix::OMEGA + i];
        let wr = omega * p.wheel_radius;
        let den = wr.abs().max(p.tyre.min_speed);
        let (fxw, fyw) = p.tyre.forces(fz[i], mu, (wr - vxw) / den, -vyw / den);
        let (fxb, fyb) = (c * fxw - s * fyw, s * fxw + c * fyw);
        fx_sum += fxb;
        fy_sum += fyb;
        mz += px * fyb - py * fxb;
        // rolling resistance opposes the spin (smoothed through zero speed)
        let t_rr = p.rolling_resistance * fz[i] * p.wheel_radius * wr / (wr.abs() + 0.1);
        dx[ix::OMEGA + i] = (act.torque[i] - p.wheel_radius * fxw - t_rr) / p.wheel_inertia;
    }
    let drag = p.drag * vx * vx.abs();
    let (ax, ay) = ((fx_sum - drag) / v.mass, fy_sum / v.mass);
    dx[ix::VX] = ax + r * vy;
    dx[ix::VY] = ay - r * vx;
    dx[ix::R] = mz / v.yaw_inertia;
    let (epsi, ey) = (x[ix::EPSI], x[ix::EY]);
    let vyp = vy + v.p() * r;
    let kappa = road.curvature_at(x[ix::S]);
    let (se, ce) = epsi.sin_cos();
    let sdot = (vx * ce - vyp * se) / (1.0 - kappa * ey);
    dx[ix::S] = sdot;
    dx[ix::EY] = vx * se + vyp * ce;
    dx[ix::EPSI] = r - kappa * sdot;
    dx[ix::AX] = (ax - x[ix::AX]) / p.load_lag;
    dx[ix::AY] = (ay - x[ix::AY]) / p.load_lag;
    dx
}
