//! The state envelope Ξ (SPEC §5): a box on every state (the distance `s` may be unbounded),
//! intersected with the rear slip-angle bound |vy_p − (p+b)ψ̇| ≤ tan(α_max)·v_min, where
//! v_min is the envelope's lowest speed. The road bounds are the box's `e_y` limits.

use super::VehicleError;

/// Ξ = box ∩ {|vy_p − (p+b)ψ̇| ≤ tan(α_max) v_min}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// Lower corner of the box (state order of [`super::STATE_NAMES`]).
    pub lo: [f64; 6],
    /// Upper corner of the box.
    pub hi: [f64; 6],
    /// Largest rear slip angle α_max, rad.
    pub alpha_max: f64,
}

impl Envelope {
    /// Checks: finite bounds (±∞ allowed for `s` only), lo ≤ hi, a positive lowest speed
    /// (the model divides by vx_p) and 0 < α_max < π/2.
    pub fn validate(&self) -> Result<(), VehicleError> {
        for (i, (&lo, &hi)) in self.lo.iter().zip(&self.hi).enumerate() {
            let field = super::STATE_NAMES[i];
            let infinite_ok = i == 5; // s, the distance travelled, may be unbounded
            let finite = lo.is_finite() && hi.is_finite();
            if lo.is_nan() || hi.is_nan() || (!infinite_ok && !finite) {
                let problem = format!("bounds must be finite numbers, are [{lo}, {hi}]");
                return Err(VehicleError::Parameter { field, problem });
            }
            if lo > hi {
                let problem = format!("lower bound {lo} is above upper bound {hi}");
                return Err(VehicleError::Parameter { field, problem });
            }
        }
        if self.lo[1] <= 0.0 {
            let problem = format!("the lowest speed must be positive, is {}", self.lo[1]);
            return Err(VehicleError::Parameter {
                field: "vx_p",
                problem,
            });
        }
        if !(self.alpha_max > 0.0 && self.alpha_max < std::f64::consts::FRAC_PI_2) {
            let problem = format!("must lie in (0, π/2) rad, is {}", self.alpha_max);
            return Err(VehicleError::Parameter {
                field: "alpha_max",
                problem,
            });
        }
        Ok(())
    }

    /// The slip bound tan(α_max) · v_min on |vy_p − (p+b)ψ̇|.
    pub fn slip_bound(&self) -> f64 {
        self.alpha_max.tan() * self.lo[1]
    }
}
