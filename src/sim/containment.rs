//! Exact membership e ∈ Z for the closed loop's tube-containment figures: the runtime's test
//! ([`tubesynth_runtime::monitor::TubeMembership`]), the same one the run-time monitor applies,
//! so that the simulator and a deployed controller can never disagree about e ∈ Z.

pub use tubesynth_runtime::monitor::{TubeMembership as Containment, MEMBERSHIP_TOL};
