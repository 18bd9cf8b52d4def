//! The guarantee watched at run time (SPEC §9–11, §15).
//!
//! # What holds, and why
//!
//! The tube's promise is inductive. With e_k = ξ_k − ξ̄_k and the ancillary law u_k = ū_k + K e_k,
//!
//! ```text
//! e_{k+1} = ξ_{k+1} − ξ̄_{k+1}
//!         = [f_d(ξ_k, u_k) + w_k] − f_d(ξ̄_k, ū_k)
//!         = A_K e_k + Γ (g(ξ_k) − g(ξ̄_k)) + w_k,        w_k := ξ_{k+1} − f_d(ξ_k, u_k),
//! ```
//!
//! exactly, on any plant, as long as the nominal moves by the model (ξ̄_{k+1} = f_d(ξ̄_k, ū_k),
//! propagated with the same road term) and the applied input is the law's (unclipped). The
//! certificate says A_K Z ⊕ W_d ⊕ B(Z) ⊆ Z, where B bounds the nonlinear term for ξ, ξ̄ ∈ Ξ. So if
//! e_k ∈ Z, ξ_k ∈ Ξ, ξ̄_k ∈ Ξ̄ ⊆ Ξ, ū_k ∈ Ū, u_k = ū_k + K e_k and w_k ∈ W_d, then e_{k+1} ∈ Z. Every
//! one of these is measurable after the step, and a re-anchoring ξ̄ := ξ makes e = 0 ∈ Z.
//!
//! A [`Monitor`] checks each of them at every step ([`Monitor::observe`]): w_k and its exact
//! gauge in W_d ([`gauge`]); e_k ∈ Z exactly ([`membership`], the simulator's test); ξ_k ∈ Ξ;
//! ξ̄_k ∈ Ξ̄ and ū_k ∈ Ū; the plan's slack; u_k against ū_k + K e_k; the nominal's transition. Its
//! status is [`MonitorStatus::Guaranteed`] while all have held since the last re-anchoring, and
//! [`MonitorStatus::Void`] with the first failure otherwise ([`VoidReason`]). A covered step with
//! e ∉ Z is [`VoidReason::ErrorOutsideZ`]: a soundness failure of the tool — of the
//! certificate, the bounds or this monitor — never of the plant.
//!
//! # What it does not say
//!
//! The guarantee is about the model plus W_d and the measured state. A sensor that lies, a
//! state estimate with an error the log never saw, an actuator that does not deliver the
//! commanded force: none of them is visible in ξ_{k+1} − f_d(ξ_k, u_k) unless the measurement
//! shows it. "Guaranteed" means the premise held for the numbers the monitor was given.
//!
//! # Cost
//!
//! After construction nothing here allocates for a box or parallelotope W (the gauge is
//! ‖T⁻¹w‖∞ scaled) and for errors the cheap tests decide (the box hull, the H outer bound, the
//! inscribed box, the least-norm coefficients). The LPs of a general zonotope W and of errors
//! near Z's boundary run in Clarabel workspaces built at construction.

mod gauge;
mod linf;
mod membership;
mod polar;
mod status;
mod watch;

pub use gauge::{DisturbanceGauge, Gauge, BASIS_CONDITION};
pub use linf::{LinfLp, LP_TOL};
pub use membership::{MembershipWorkspace, TubeMembership, MEMBERSHIP_TOL};
pub use polar::{PolarGauge, PolarOutcome, MAX_PIVOTS, MAX_ROWS};
pub use status::{MonitorStatus, VoidReason, REASONS};
pub use watch::{
    Failed, Monitor, MonitorError, MonitorSettings, MonitorStats, StepObservation, StepVerdict,
    GAUGE_TOL,
};
