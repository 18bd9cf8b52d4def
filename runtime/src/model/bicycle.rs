//! The continuous model (27) and its exact split (28)–(29) about the nominal speed v̄.
//!
//! ```text
//! d(vy_p)/dt  = 2(a+b)μF_zf/(m b) · β_yf − ψ̇ · vx_p
//! d(vx_p)/dt  = 2μF_zf/m · β_xf + 2μF_zr/m · β_r + ψ̇ · vy_p − p ψ̇²
//! d(ψ̇)/dt     = 2aμF_zf/I_z · β_yf + (2bC_α/I_z) · (vy_p − (p+b)ψ̇)/vx_p
//! d(e_psi)/dt = ψ̇ − ψ̇_d
//! d(e_y)/dt   = vy_p + vx_p · e_psi
//! d(s)/dt     = vx_p
//! ```
//!
//! With Δv = vx_p − v̄ this is exactly ξ̇ = Aξ + Bu + g(ξ) + G(ψ̇_d): the rear-tyre term splits
//! as c·α/vx = c·α/v̄ − c·α·Δv/(v̄ vx) with c = 2bC_α/I_z and α = vy_p − (p+b)ψ̇, so
//! g = (−ψ̇Δv, ψ̇ vy_p − pψ̇², −c α Δv/(v̄ vx_p), 0, Δv e_psi, 0) and G = (0, 0, 0, −ψ̇_d, 0, 0).
//! The rear slip angle is α_r = α / vx_p (sign convention of SPEC §3: F_yr = −C_α α_r).

use super::{VehicleError, VehicleParams};
use nalgebra::{SMatrix, SVector};

/// State ξ ∈ R⁶.
pub type State = SVector<f64, 6>;
/// Input u ∈ R³.
pub type Input = SVector<f64, 3>;

/// State names, in order (as used in files).
pub const STATE_NAMES: [&str; 6] = ["vy_p", "vx_p", "yaw_rate", "e_psi", "e_y", "s"];
/// SI units of the states, in order.
pub const STATE_UNITS: [&str; 6] = ["m/s", "m/s", "rad/s", "rad", "m", "m"];
/// Input names, in order.
pub const INPUT_NAMES: [&str; 3] = ["beta_xf", "beta_yf", "beta_r"];
/// States of the lateral block.
pub const LAT: [usize; 4] = [0, 2, 3, 4];
/// Input of the lateral block.
pub const LAT_INPUT: [usize; 1] = [1];
/// States of the longitudinal block.
pub const LON: [usize; 2] = [1, 5];
/// Inputs of the longitudinal block.
pub const LON_INPUTS: [usize; 2] = [0, 2];

/// The bicycle model of a car at a nominal speed.
#[derive(Debug, Clone, PartialEq)]
pub struct BicycleModel {
    /// Vehicle parameters.
    pub params: VehicleParams,
    /// Nominal speed v̄, m/s.
    pub v_nominal: f64,
    /// Linear part A.
    pub a: SMatrix<f64, 6, 6>,
    /// Input matrix B.
    pub b: SMatrix<f64, 6, 3>,
}

impl BicycleModel {
    /// The split about `v_nominal` (> 0).
    pub fn new(params: VehicleParams, v_nominal: f64) -> Result<Self, VehicleError> {
        params.validate()?;
        if !v_nominal.is_finite() || v_nominal <= 0.0 {
            return Err(VehicleError::Parameter {
                field: "v_nominal",
                problem: format!("must be finite and positive, is {v_nominal}"),
            });
        }
        let VehicleParams {
            mass: m,
            yaw_inertia: iz,
            a,
            b,
            cornering_stiffness: ca,
            mu,
        } = params;
        let (p, fzf, fzr, v) = (params.p(), params.fzf(), params.fzr(), v_nominal);
        let mut am = SMatrix::<f64, 6, 6>::zeros();
        am[(0, 2)] = -v;
        am[(2, 0)] = 2.0 * b * ca / (iz * v);
        am[(2, 2)] = -2.0 * b * ca * (p + b) / (iz * v);
        am[(3, 2)] = 1.0;
        am[(4, 0)] = 1.0;
        am[(4, 3)] = v;
        am[(5, 1)] = 1.0;
        let mut bm = SMatrix::<f64, 6, 3>::zeros();
        bm[(0, 1)] = 2.0 * (a + b) * mu * fzf / (m * b);
        bm[(1, 0)] = 2.0 * mu * fzf / m;
        bm[(1, 2)] = 2.0 * mu * fzr / m;
        bm[(2, 1)] = 2.0 * a * mu * fzf / iz;
        Ok(Self {
            params,
            v_nominal,
            a: am,
            b: bm,
        })
    }

    fn c_rear(&self) -> f64 {
        2.0 * self.params.b * self.params.cornering_stiffness / self.params.yaw_inertia
    }

    /// The full nonlinear right-hand side (27) with road heading rate `psi_dot_d`.
    /// Requires vx_p > 0.
    pub fn rhs(&self, xi: &State, u: &Input, psi_dot_d: f64) -> State {
        let VehicleParams {
            mass: m,
            yaw_inertia: iz,
            a,
            b,
            mu,
            ..
        } = self.params;
        let (p, fzf, fzr) = (self.params.p(), self.params.fzf(), self.params.fzr());
        let (vy, vx, r, epsi) = (xi[0], xi[1], xi[2], xi[3]);
        State::from([
            2.0 * (a + b) * mu * fzf / (m * b) * u[1] - r * vx,
            2.0 * mu * fzf / m * u[0] + 2.0 * mu * fzr / m * u[2] + r * vy - p * r * r,
            2.0 * a * mu * fzf / iz * u[1] + self.c_rear() * (vy - (p + b) * r) / vx,
            r - psi_dot_d,
            vy + vx * epsi,
            vx,
        ])
    }

    /// The nonlinear remainder g(ξ) of the split.
    pub fn g(&self, xi: &State) -> State {
        let (p, b, v) = (self.params.p(), self.params.b, self.v_nominal);
        let (vy, vx, r, epsi) = (xi[0], xi[1], xi[2], xi[3]);
        let dv = vx - v;
        State::from([
            -r * dv,
            r * vy - p * r * r,
            -self.c_rear() * (vy - (p + b) * r) * dv / (v * vx),
            0.0,
            dv * epsi,
            0.0,
        ])
    }

    /// G(ψ̇_d) = (0, 0, 0, −ψ̇_d, 0, 0).
    pub fn g_road(psi_dot_d: f64) -> State {
        State::from([0.0, 0.0, 0.0, -psi_dot_d, 0.0, 0.0])
    }

    /// The analytic Jacobian ∂g/∂ξ.
    pub fn jacobian_g(&self, xi: &State) -> SMatrix<f64, 6, 6> {
        let (p, b, v, c) = (
            self.params.p(),
            self.params.b,
            self.v_nominal,
            self.c_rear(),
        );
        let (vy, vx, r, epsi) = (xi[0], xi[1], xi[2], xi[3]);
        let dv = vx - v;
        let alpha = vy - (p + b) * r;
        let mut j = SMatrix::<f64, 6, 6>::zeros();
        j[(0, 1)] = -r;
        j[(0, 2)] = -dv;
        j[(1, 0)] = r;
        j[(1, 2)] = vy - 2.0 * p * r;
        // g₂ = −(c/v̄)·α + c·α/vx
        j[(2, 0)] = -c * dv / (v * vx);
        j[(2, 1)] = -c * alpha / (vx * vx);
        j[(2, 2)] = c * (p + b) * dv / (v * vx);
        j[(4, 1)] = epsi;
        j[(4, 3)] = dv;
        j
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_state(seed: &mut u64) -> (State, Input) {
        let mut next = || {
            *seed ^= *seed << 13;
            *seed ^= *seed >> 7;
            *seed ^= *seed << 17;
            (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let xi = State::from([
            2.0 * next(),
            14.0 + 5.0 * next(),
            0.5 * next(),
            0.2 * next(),
            3.0 * next(),
            100.0 * next(),
        ]);
        let u = Input::from([next(), next(), next()]);
        (xi, u)
    }

    #[test]
    fn the_split_is_exact() {
        let m = BicycleModel::new(VehicleParams::gao2014(0.5), 13.89).unwrap();
        let mut seed = 0x1234_5678_u64;
        for _ in 0..1000 {
            let (xi, u) = random_state(&mut seed);
            let psi_d = 0.1 * xi[3];
            let split = m.a * xi + m.b * u + m.g(&xi) + BicycleModel::g_road(psi_d);
            let full = m.rhs(&xi, &u, psi_d);
            assert!(
                (split - full).amax() <= 1e-12 * (1.0 + full.amax()),
                "{split} vs {full}"
            );
        }
    }

    #[test]
    fn the_jacobian_matches_central_differences() {
        let m = BicycleModel::new(VehicleParams::gao2014(0.3), 9.72).unwrap();
        let mut seed = 0xfeed_u64;
        for _ in 0..200 {
            let (xi, _) = random_state(&mut seed);
            let j = m.jacobian_g(&xi);
            for k in 0..6 {
                let h = 1e-6 * (1.0 + xi[k].abs());
                let mut up = xi;
                let mut dn = xi;
                up[k] += h;
                dn[k] -= h;
                let fd = (m.g(&up) - m.g(&dn)) / (2.0 * h);
                for i in 0..6 {
                    assert!(
                        (fd[i] - j[(i, k)]).abs() <= 1e-6 * (1.0 + j[(i, k)].abs()),
                        "∂g{i}/∂ξ{k}: {} vs {}",
                        fd[i],
                        j[(i, k)]
                    );
                }
            }
        }
    }

    #[test]
    fn linear_part_is_block_diagonal_and_parameters_are_checked() {
        let m = BicycleModel::new(VehicleParams::gao2014(0.5), 13.89).unwrap();
        for &i in &LAT {
            for &j in &LON {
                assert_eq!(m.a[(i, j)], 0.0);
                assert_eq!(m.a[(j, i)], 0.0);
            }
        }
        assert_eq!(m.b[(0, 0)], 0.0);
        assert_eq!(m.b[(1, 1)], 0.0);
        let mut bad = VehicleParams::gao2014(0.5);
        bad.mass = -1.0;
        assert!(BicycleModel::new(bad, 13.89)
            .unwrap_err()
            .to_string()
            .starts_with("mass:"));
        assert!(BicycleModel::new(VehicleParams::gao2014(0.5), 0.0).is_err());
        // derived quantities of the paper's car
        let p = VehicleParams::gao2014(0.5);
        assert!((p.p() - 3344.0 / (2050.0 * 1.47)).abs() < 1e-12);
        assert!((p.fzf() + p.fzr() - 2050.0 * crate::model::GRAVITY / 2.0).abs() < 1e-9);
    }
}
