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
        const NAMES: [&str; 6] = super::STATE_NAMES;
        for i in 0..6 {
            let (lo, hi) = (self.lo[i], self.hi[i]);
            let infinite_ok = i == 5;
            if lo.is_nan() || hi.is_nan() || (!infinite_ok && (!lo.is_finite() || !hi.is_finite()))
            {
                return Err(VehicleError::Parameter {
                    field: NAMES[i],
                    problem: format!("bounds must be finite numbers, are [{lo}, {hi}]"),
                });
            }
            if lo > hi {
                return Err(VehicleError::Parameter {
                    field: NAMES[i],
                    problem: format!("lower bound {lo} is above upper bound {hi}"),
                });
            }
        }
        if self.lo[1] <= 0.0 {
            return Err(VehicleError::Parameter {
                field: "vx_p",
                problem: format!("the lowest speed must be positive, is {}", self.lo[1]),
            });
        }
        if !(self.alpha_max > 0.0 && self.alpha_max < std::f64::consts::FRAC_PI_2) {
            return Err(VehicleError::Parameter {
                field: "alpha_max",
                problem: format!("must lie in (0, π/2) rad, is {}", self.alpha_max),
            });
        }
        Ok(())
    }

    /// The slip bound tan(α_max) · v_min on |vy_p − (p+b)ψ̇|.
    pub fn slip_bound(&self) -> f64 {
        self.alpha_max.tan() * self.lo[1]
    }
}
