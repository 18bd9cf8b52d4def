//! Vehicle parameters (SPEC §2) and the quantities derived from them.

use super::VehicleError;
use serde::{Deserialize, Serialize};

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.81;

/// Physical parameters of the car (field names as in the set file's `model` record).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// Mass m, kg.
    pub mass: f64,
    /// Yaw inertia I_z, kg·m².
    pub yaw_inertia: f64,
    /// Distance from the centre of gravity to the front axle, m.
    pub a: f64,
    /// Distance from the centre of gravity to the rear axle, m.
    pub b: f64,
    /// Rear cornering stiffness per tyre C_α, N/rad (positive).
    pub cornering_stiffness: f64,
    /// Nominal tyre–road friction coefficient μ.
    pub mu: f64,
}

impl VehicleParams {
    /// The paper's test car (m = 2050 kg, I_z = 3344 kg·m², C_α = 65 000 N/rad) with
    /// a = 1.43 m, b = 1.47 m and the given μ.
    pub fn gao2014(mu: f64) -> Self {
        Self {
            mass: 2050.0,
            yaw_inertia: 3344.0,
            a: 1.43,
            b: 1.47,
            cornering_stiffness: 65_000.0,
            mu,
        }
    }

    /// Every field finite and positive.
    pub fn validate(&self) -> Result<(), VehicleError> {
        for (field, v) in [
            ("mass", self.mass),
            ("yaw_inertia", self.yaw_inertia),
            ("a", self.a),
            ("b", self.b),
            ("cornering_stiffness", self.cornering_stiffness),
            ("mu", self.mu),
        ] {
            if !v.is_finite() || v <= 0.0 {
                return Err(VehicleError::Parameter {
                    field,
                    problem: format!("must be finite and positive, is {v}"),
                });
            }
        }
        Ok(())
    }

    /// Distance from the centre of gravity to the centre of percussion, p = I_z / (m b).
    pub fn p(&self) -> f64 {
        self.yaw_inertia / (self.mass * self.b)
    }

    /// Static normal load per front tyre, F_zf = m g b / (2(a + b)), N.
    pub fn fzf(&self) -> f64 {
        self.mass * GRAVITY * self.b / (2.0 * (self.a + self.b))
    }

    /// Static normal load per rear tyre, F_zr = m g a / (2(a + b)), N.
    pub fn fzr(&self) -> f64 {
        self.mass * GRAVITY * self.a / (2.0 * (self.a + self.b))
    }
}
