//! The ancillary law of the tube: u = ū + K (ξ − ξ̄), clipped to the actuator bounds U.
//! While ξ − ξ̄ ∈ Z and ū ∈ Ū, u ∈ U and no clipping happens; a clip means the error has left
//! the tube (or the nominal input left Ū) and is reported per input.

use crate::tube_set::TubeSet;

/// A cut smaller than this (in normalised force) is not reported as clipping: a QP solution
/// within its tolerance of a bound — ū_j = 1e-10 on a held input with U_j = [0, 0] — is on it.
pub const CLIP_TOLERANCE: f64 = 1e-8;

/// The applied input and which components were clipped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AncillaryInput {
    /// u, within U.
    pub u: [f64; 3],
    /// `clipped[j]`: u_j was cut back to U.
    pub clipped: [bool; 3],
}

impl TubeSet {
    /// u = ū + K (ξ − ξ̄), clipped to U.
    pub fn ancillary(&self, u_bar: &[f64; 3], xi: &[f64; 6], xi_bar: &[f64; 6]) -> AncillaryInput {
        let mut u = [0.0; 3];
        let mut clipped = [false; 3];
        for j in 0..3 {
            let fb: f64 = (0..6).map(|i| self.k[(j, i)] * (xi[i] - xi_bar[i])).sum();
            let raw = u_bar[j] + fb;
            u[j] = raw.clamp(self.actuator_lo[j], self.actuator_hi[j]);
            clipped[j] = (u[j] - raw).abs() > CLIP_TOLERANCE;
        }
        AncillaryInput { u, clipped }
    }
}
