//! The nominal NMPC (37) of the paper on the tightened sets of a tube set file, solved by
//! sequential quadratic programming (SPEC §11). Each QP is solved, by default, condensed onto
//! the input increments by a dual active-set method ([`QpSolver::DualActiveSet`]; the QP whose
//! solution a step returns is checked against its KKT conditions, with Clarabel on the sparse
//! form below as its safety net in the same step), or by Clarabel alone ([`QpSolver::Clarabel`]).
//!
//! The sparse form:
//! Decision variables are the blocked input increments Δv_j (Δu held constant over blocks of
//! Hi steps, zero from Hc on), one slack ε ≥ 0 and the predicted states x_1 … x_Hp (multiple
//! shooting: 25 + 96 variables for the paper's Hp = Hc = 16, Hi = 2). Each SQP iteration
//! linearises f_d and the obstacle constraints along the trajectory simulated from the current
//! iterate: x_{k+1} = ξ̂_{k+1} + (Ad + Γ ∂g/∂ξ(ξ̂_k))(x_k − ξ̂_k) + Bd (u_k − û_k). The QP is
//! built once with a fixed sparse pattern and updated in place (`update_P/q/A/b`; Clarabel
//! has no warm start, and refuses updates unless presolve is off).
//!
//! Precise reading of (37): the stage cost runs over k = 0..Hp−1; Δu_0 = u_0 − u(t−1); state
//! and obstacle constraints apply to the predicted states k = 1..Hp and are soft, each row
//! normalised by its own half-width so that one slack ε means the same fraction of every
//! bound; inputs and rates are hard; the rate box is imposed once per block.

mod condensed;
mod controller;
mod dual_active_set;
mod error;
mod kernels;
mod obstacle;
mod problem;
mod qp;
mod settings;
mod wide;

pub use condensed::CondensedQp;
pub use controller::{Mpc, Plan, PlanStatus};
pub use error::MpcError;
/// The dense QP solver of [`QpSolver::DualActiveSet`], for reuse and for testing.
pub mod das {
    pub use super::dual_active_set::{
        kkt_residuals, solve, solve_from, DasSolution, DasStatus, KktResiduals, FEAS_TOL, KKT_TOL,
    };
}
pub use obstacle::Obstacle;
pub use settings::{MpcSettings, QpSolver, SqpMode, WarmStart};
