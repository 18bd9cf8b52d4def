//! The plant's parameters: the controller's vehicle data plus what the four-wheel plant adds
//! (CoG height, track, wheels, resistances, load lag, steering limit, tyre, step). Both the
//! plant ([`super::plant`]) and its actuators ([`super::force_control`]) read them, so they
//! live apart from both.

use super::tyre::Tyre;
use tubesynth_runtime::model::VehicleParams;

/// Plant parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantParams {
    /// Mass, inertia, axle distances, rear cornering stiffness and the *controller's* μ̂.
    pub vehicle: VehicleParams,
    /// CoG height (m).
    pub cog_height: f64,
    /// Track width (m).
    pub track: f64,
    /// Wheel rolling radius (m).
    pub wheel_radius: f64,
    /// Spin inertia per wheel, drivetrain share included (kg m²).
    pub wheel_inertia: f64,
    /// Rolling-resistance coefficient (force per unit load).
    pub rolling_resistance: f64,
    /// ½ρ c_d A (N s²/m²).
    pub drag: f64,
    /// Time constant of the load-transfer lag (s).
    pub load_lag: f64,
    /// Road-wheel angle limit (rad).
    pub max_steer: f64,
    /// The tyre.
    pub tyre: Tyre,
    /// Integration step (s).
    pub dt: f64,
}

impl PlantParams {
    /// The paper's car (its m, I_z, a, b, C_α) with typical values for the rest:
    /// h = 0.55 m, track 1.6 m, R = 0.33 m, I_w = 1.2 kg m², f_r = 0.012, c_dA = 0.66 m²
    /// (½ρc_dA = 0.40), load lag 0.1 s (Rajamani, *Vehicle Dynamics and Control*, 2nd ed. 2012,
    /// ch. 4 and 13; Gillespie, *Fundamentals of Vehicle Dynamics*, 1992, ch. 2 and 4).
    /// Tyre: shape C = 1.4 (peak at λ = 2.9, sliding at 0.81 of the peak), k_α = C_α/F_zr
    /// (the paper's rear stiffness at the static rear load, 13.1 /rad, the same tyre at the
    /// front), k_κ = 15 (Pacejka 2012, ch. 4: slip stiffness 10–20 times the load).
    pub fn sedan(vehicle: VehicleParams) -> Self {
        Self {
            vehicle,
            cog_height: 0.55,
            track: 1.6,
            wheel_radius: 0.33,
            wheel_inertia: 1.2,
            rolling_resistance: 0.012,
            drag: 0.40,
            load_lag: 0.1,
            max_steer: 0.6,
            tyre: Tyre {
                shape: 1.4,
                cornering_per_load: vehicle.cornering_stiffness / vehicle.fzr(),
                slip_per_load: 15.0,
                min_speed: 0.5,
            },
            dt: 1e-3,
        }
    }

    pub(super) fn wheelbase(&self) -> f64 {
        self.vehicle.a + self.vehicle.b
    }
}
