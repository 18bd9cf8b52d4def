//! Ellipsoidal obstacles with the tube-tightened constraint (33), negative parts clipped:
//! φ(s, e_y) = (max(|s − s_o| − s_Z, 0)/a_o)² + (max(|e_y − y_o| − y_Z, 0)/b_o)² ≥ 1,
//! which is exactly "outside the obstacle ellipse grown by Z's box" (SPEC §11). φ is convex
//! and C¹, so its linearisation at any point is a lower bound: the linearised constraint is
//! a sufficient (inner) approximation of the true one.

/// An obstacle ellipse ((s − s_o)/a_o)² + ((e_y − y_o)/b_o)² ≥ 1 (semi-axes already include
/// the car's half-length and half-width, as in the paper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre along the road, m.
    pub s_o: f64,
    /// Lateral centre, m.
    pub y_o: f64,
    /// Semi-axis along the road, m.
    pub a_o: f64,
    /// Lateral semi-axis, m.
    pub b_o: f64,
}

impl Obstacle {
    /// φ and its gradient (∂/∂s, ∂/∂e_y) with the tube half-widths s_Z, y_Z.
    pub fn phi(&self, s: f64, e_y: f64, s_z: f64, y_z: f64) -> (f64, [f64; 2]) {
        let ds = s - self.s_o;
        let dy = e_y - self.y_o;
        let ps = (ds.abs() - s_z).max(0.0) / self.a_o;
        let py = (dy.abs() - y_z).max(0.0) / self.b_o;
        let phi = ps * ps + py * py;
        let grad = [
            2.0 * ps / self.a_o * ds.signum(),
            2.0 * py / self.b_o * dy.signum(),
        ];
        (phi, grad)
    }

    /// Finite, positive semi-axes.
    pub fn is_valid(&self) -> bool {
        [self.s_o, self.y_o, self.a_o, self.b_o]
            .iter()
            .all(|x| x.is_finite())
            && self.a_o > 0.0
            && self.b_o > 0.0
    }
}
