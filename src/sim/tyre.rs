//! The tyre: Pacejka's magic formula with combined slip by the similarity method.
//!
//! Slips are the *theoretical* ones, σ_x = (ωR − v_x)/|ωR| and σ_y = −v_y/|ωR| (wheel frame;
//! the denominator is held above [`Tyre::min_speed`] so that a locked wheel saturates instead of
//! dividing by zero). The linear forces they would give are C_κσ_x and C_ασ_y with stiffnesses
//! proportional to the normal load, C = k·F_z. Combined slip is handled by one normalised slip
//!
//! ```text
//!     λ = ‖(k_κ σ_x, k_α σ_y)‖ / μ          (the linear force over the friction limit)
//!     |F| = μ F_z · sin(C · atan(λ / C))    (the magic formula with B·C·D = μF_z, E = 0)
//! ```
//!
//! and the force points along (k_κσ_x, k_ασ_y). So for small slip F → (C_κσ_x, C_ασ_y), the
//! friction circle |F| ≤ μF_z holds for every slip, the peak |F| = μF_z is reached at
//! λ = C·tan(π/2C), and a sliding tyre keeps sin(Cπ/2) of it. Because F·(slip velocity) ≤ 0
//! the tyre only ever dissipates energy. Pacejka, *Tyre and Vehicle Dynamics*, 3rd ed. (2012),
//! §4.3 (magic formula) and §3.2.3 (similarity method for combined slip).

/// Tyre parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tyre {
    /// Magic-formula shape factor C (> 1: the force falls past its peak).
    pub shape: f64,
    /// Cornering stiffness per unit normal load k_α = C_α/F_z (1/rad).
    pub cornering_per_load: f64,
    /// Longitudinal slip stiffness per unit normal load k_κ = C_κ/F_z.
    pub slip_per_load: f64,
    /// Floor of the slip denominator |ωR| (m/s).
    pub min_speed: f64,
}

/// The largest force ratio |F|/(μF_z) the force controller asks of a tyre: just below the
/// peak, where the curve is still rising, so that its inversion is unique.
pub const PEAK_RATIO_CAP: f64 = 0.98;

impl Tyre {
    /// |F|/(μF_z) for the normalised slip λ ≥ 0.
    pub fn ratio(&self, lambda: f64) -> f64 {
        (self.shape * (lambda / self.shape).atan()).sin()
    }

    /// The normalised slip of the peak force.
    pub fn peak_slip(&self) -> f64 {
        self.shape * (std::f64::consts::FRAC_PI_2 / self.shape).tan()
    }

    /// Wheel-frame forces (F_x, F_y) for theoretical slips σ_x, σ_y, load `fz` and friction `mu`.
    pub fn forces(&self, fz: f64, mu: f64, sigma_x: f64, sigma_y: f64) -> (f64, f64) {
        let (lx, ly) = (
            self.slip_per_load * sigma_x,
            self.cornering_per_load * sigma_y,
        );
        let lin = lx.hypot(ly);
        if fz <= 0.0 || lin == 0.0 {
            return (0.0, 0.0);
        }
        let lambda = lin / mu;
        // |F| / ‖linear force per load‖ — tends to F_z as λ → 0, so the small-slip limit is exact
        let scale = mu * fz * self.ratio(lambda) / lin;
        (scale * lx, scale * ly)
    }

    /// The slips (σ_x, σ_y) that give wheel-frame forces (f_x, f_y) at load `fz` and friction
    /// `mu` on the rising branch; a demand above [`PEAK_RATIO_CAP`]·μF_z is scaled down to it.
    pub fn slips_for(&self, fz: f64, mu: f64, fx: f64, fy: f64) -> (f64, f64) {
        let f = fx.hypot(fy);
        if f == 0.0 || fz <= 0.0 {
            return (0.0, 0.0);
        }
        let rho = (f / (mu * fz)).min(PEAK_RATIO_CAP);
        // invert sin(C atan(λ/C)) = ρ on the rising branch
        let lambda = self.shape * (rho.asin() / self.shape).tan();
        let lin = lambda * mu; // ‖(k_κσ_x, k_ασ_y)‖
        (
            lin * fx / f / self.slip_per_load,
            lin * fy / f / self.cornering_per_load,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tyre() -> Tyre {
        Tyre {
            shape: 1.4,
            cornering_per_load: 13.1,
            slip_per_load: 15.0,
            min_speed: 0.5,
        }
    }

    #[test]
    fn small_slip_is_linear_and_the_circle_holds() {
        let t = tyre();
        let (fx, fy) = t.forces(5000.0, 0.5, 1e-5, -2e-5);
        assert!((fx / (15.0 * 5000.0 * 1e-5) - 1.0).abs() < 1e-6);
        assert!((fy / (13.1 * 5000.0 * -2e-5) - 1.0).abs() < 1e-6);
        for i in 0..200 {
            let s = i as f64 * 0.01;
            let (fx, fy) = t.forces(5000.0, 0.5, s * 0.3, -s);
            assert!(fx.hypot(fy) <= 0.5 * 5000.0 * (1.0 + 1e-12));
        }
        let peak = t.ratio(t.peak_slip());
        assert!((peak - 1.0).abs() < 1e-12);
    }

    #[test]
    fn inversion_round_trips_below_the_peak() {
        let t = tyre();
        for &(fx, fy) in &[(300.0, 1200.0), (-1500.0, 200.0), (0.0, -2000.0)] {
            let (sx, sy) = t.slips_for(5000.0, 0.5, fx, fy);
            let (gx, gy) = t.forces(5000.0, 0.5, sx, sy);
            assert!(
                (gx - fx).abs() < 1e-6 && (gy - fy).abs() < 1e-6,
                "{fx} {fy}: {gx} {gy}"
            );
        }
        // above the peak: capped, in the demanded direction
        let (sx, sy) = t.slips_for(5000.0, 0.5, 0.0, 9000.0);
        let (gx, gy) = t.forces(5000.0, 0.5, sx, sy);
        assert!(gx.abs() < 1e-9 && (gy - PEAK_RATIO_CAP * 2500.0).abs() < 1e-6);
    }
}
