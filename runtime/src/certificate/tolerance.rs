//! The check's tolerances, in one place. Each one is relative to the data it compares, and
//! each one is far above the floating-point rounding of the computation it covers and far
//! below anything physical (10⁻⁹ of a metre is a nanometre).

use crate::model::ROUNDING_MARGIN;

/// Relative safety margin of every certified inequality: radii ≤ r̄, W_d ⊕ B(r̄) ⊆ W̃,
/// α_s ≤ α, and the tightened bounds. The synthesis builds every set with this margin to
/// spare; the check accepts a stored number that is looser than the recomputed one by at most
/// this much (see [`slack_tolerance`]). It lies far above the rounding of sums of ≤ 10⁶
/// terms (≈ 10⁻¹⁰ relative).
pub const CERT_MARGIN: f64 = 1e-9;

/// Relative agreement required between the stored generators of Z and the ones recomputed
/// from (s, α, W̃), relative to the largest recomputed entry.
pub const GENERATOR_AGREEMENT: f64 = 1e-9;

/// Relative agreement required between a stored matrix (Ad, Bd, Γ, A, B, W_d, the LQR
/// weights) and the one recomputed from the vehicle record, relative to the larger of their
/// largest entries.
pub const MATRIX_AGREEMENT: f64 = 1e-9;

/// How far below the recomputed bound a stored J̄, |Γ|J̄ or L_d entry may lie, relative: half
/// the rounding margin the bound itself carries ([`ROUNDING_MARGIN`]). The recomputed bound
/// is the analytic supremum enlarged by 10⁻¹², so a stored value within 5·10⁻¹³ below it is
/// still above the supremum — while a file written on another platform, whose `tan`, `exp` or
/// SVD differ in the last bit, still loads.
pub const BOUND_AGREEMENT: f64 = ROUNDING_MARGIN / 2.0;

/// A W̃ whose smallest singular value is below this fraction of its largest is flat: it has
/// no interior, and the Raković closing needs 0 in the interior. (The synthesis fattens a flat
/// W̃ to 10⁻⁹ of its size, far above this.)
pub const FLAT_REL: f64 = 1e-12;

/// Most candidate facet normals, C(m, n − 1), that the check enumerates for one W̃ (m
/// generators in n dimensions); a larger W̃ is refused rather than checked for minutes.
pub const MAX_FACET_SUBSETS: usize = 200_000;

/// How much looser than the recomputed value `x` a stored number may be: the semantics of
/// `tubesynth verify` since the first set files, [`CERT_MARGIN`] · max(|x|, 1).
pub fn slack_tolerance(x: f64) -> f64 {
    CERT_MARGIN * x.abs().max(1.0)
}
