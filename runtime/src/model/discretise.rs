//! Zero-order-hold discretisation (SPEC §4) from one augmented matrix exponential:
//! exp([[A, I], [0, 0]] Ts) = [[Ad, Γ], [0, I]] with Ad = e^{A Ts}, Γ = ∫₀^{Ts} e^{Aτ} dτ, and
//! Bd = Γ B. The exponential is nalgebra's scaling-and-squaring Padé approximant, checked
//! against SciPy's `expm` to 1e-12 relative (`tests/vehicle_discretise.rs`).

use super::bicycle::{BicycleModel, Input, State};
use super::VehicleError;
use nalgebra::{DMatrix, SMatrix};

/// e^M for a square matrix.
pub fn expm(m: &DMatrix<f64>) -> DMatrix<f64> {
    m.clone().exp()
}

/// The discretised model ξ⁺ = Ad ξ + Bd u + Γ (g(ξ) + G).
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    /// The continuous model it came from.
    pub model: BicycleModel,
    /// Sampling time Ts, s.
    pub ts: f64,
    /// e^{A Ts}.
    pub ad: SMatrix<f64, 6, 6>,
    /// Γ = ∫₀^{Ts} e^{Aτ} dτ.
    pub gamma: SMatrix<f64, 6, 6>,
    /// Γ B.
    pub bd: SMatrix<f64, 6, 3>,
}

/// Discretise `model` with sampling time `ts` (> 0).
pub fn discretise(model: &BicycleModel, ts: f64) -> Result<Discrete, VehicleError> {
    if !ts.is_finite() || ts <= 0.0 {
        return Err(VehicleError::Parameter {
            field: "ts",
            problem: format!("must be finite and positive, is {ts}"),
        });
    }
    let mut aug = DMatrix::zeros(12, 12);
    for i in 0..6 {
        for j in 0..6 {
            aug[(i, j)] = model.a[(i, j)] * ts;
        }
        aug[(i, 6 + i)] = ts;
    }
    let e = expm(&aug);
    let ad = SMatrix::<f64, 6, 6>::from_fn(|i, j| e[(i, j)]);
    let gamma = SMatrix::<f64, 6, 6>::from_fn(|i, j| e[(i, 6 + j)]);
    Ok(Discrete {
        model: model.clone(),
        ts,
        ad,
        gamma,
        bd: gamma * model.b,
    })
}

impl Discrete {
    /// f_d(ξ, u) with road heading rate `psi_dot_d`.
    pub fn step(&self, xi: &State, u: &Input, psi_dot_d: f64) -> State {
        self.ad * xi
            + self.bd * u
            + self.gamma * (self.model.g(xi) + BicycleModel::g_road(psi_dot_d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::VehicleParams;

    #[test]
    fn zoh_of_the_linear_part_matches_a_fine_integration() {
        let m = BicycleModel::new(VehicleParams::gao2014(0.5), 13.89).unwrap();
        let d = discretise(&m, 0.05).unwrap();
        // integrate ẋ = A x + B u (u constant) with RK4 at 1e-5 s and compare with Ad x + Bd u
        let x0 = State::from([0.3, 1.0, 0.1, 0.02, 0.5, 0.0]);
        let u = Input::from([0.1, -0.2, 0.05]);
        let f = |x: &State| m.a * x + m.b * u;
        let (mut x, h) = (x0, 1e-5);
        for _ in 0..5000 {
            let k1 = f(&x);
            let k2 = f(&(x + k1 * (h / 2.0)));
            let k3 = f(&(x + k2 * (h / 2.0)));
            let k4 = f(&(x + k3 * h));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        let zoh = d.ad * x0 + d.bd * u;
        assert!((zoh - x).amax() < 1e-10, "{}", (zoh - x).amax());
        assert!(discretise(&m, 0.0).is_err());
    }
}
