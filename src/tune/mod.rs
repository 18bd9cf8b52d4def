//! Tuning the tube gain (SPEC §14, `docs/tuning.md`): the LQR weights that give the largest
//! disturbance margin κ* the file's specification allows.
//!
//! **The problem.** The tube gain K = LQR(Ad, Bd, Q, R) of each block decides A_K, the small-gain
//! matrix M = Σ|A_K^k Γ| J̄, the fixed point r* = (I − M)⁻¹ a, the tube Z and so what the tube
//! takes from every constraint: h_Z(a) of each envelope row, h_{KZ}(±eⱼ) of each input. In
//! componentwise mode Z(κW) = κ Z(W), so all of that is summarised by one number,
//!
//!   κ*(Q, R) = min over constraints of (room in the constraint) / (what Z(1) needs of it),
//!
//! the largest factor W could grow by before a tightened set empties. The tuner maximises κ*
//! over the diagonal weights (log₁₀, within [`LOG10_LO`, `LOG10_HI`]). κ* is a minimum of
//! smooth ratios: continuous, non-smooth where the binding constraint changes, and defined
//! when it is below 1 — so a search started from an infeasible file climbs out. Designs with
//! ρ(M) ≥ 1 have no tube at any scale and rank below all others, by ρ(M).
//!
//! **Trade-off.** A stiffer gain shrinks Z in the states but spends more of the inputs on K·Z;
//! κ* balances both through the binding constraint. Among designs within [`TIE_REL`] of the best
//! κ*, the one with the smallest y_Z (the tube's lateral half-width, which the obstacle
//! constraint (33) pays) wins.
//!
//! **Soundness.** Every candidate goes through the certified path (closing and certificate
//! check, [`crate::tube::margin_analysis`]); the closed form only reads κ* off a certified
//! Z(1). The winner is synthesised again in full and its set file verified before anything is
//! written (the CLI, `tubesynth tune`).

mod nelder_mead;
mod objective;
mod report;
mod run;
mod search;
mod space;
mod swarm;
mod tuned_file;
mod tuner;

pub use objective::{evaluate, Evaluation, Figures, Outcome, KAPPA_CAP, LIMIT_COST, Y_CAP_BINDING};
pub use report::{design_report, tune_report, weights_map, DesignReport, TuneReport};
pub use run::{StopReason, Trial, BOUND_PENALTY, NM_SD_TOL, SIMPLEX_STEP};
pub use search::{search, Optimiser, SearchPlan};
pub use space::{SearchSpace, Slot, LOG10_HI, LOG10_LO};
pub use tuned_file::{tuned_name, tuned_vehicle, tuned_vehicle_text};
pub use tuner::{pareto_front, round_gain, select, tune, TuneResult, TuneSettings, TIE_REL};

use crate::tube::TubeError;

/// Errors of the tuner: bad settings, or an input no weights can repair.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// Invalid tuner settings.
    #[error("{0}")]
    Settings(String),
    /// The file cannot be tuned as it is.
    #[error("{0}")]
    Input(String),
    /// From the tube engine, for every design (the input's own fault).
    #[error(transparent)]
    Tube(#[from] TubeError),
}
