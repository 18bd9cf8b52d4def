//! Closed-loop simulation: the tube NMPC of the runtime crate against a plant richer than its
//! model, single runs and Monte-Carlo trials, and the paper's scenarios (SPEC §11–§13).
//!
//! - [`plant`], [`tyre`], [`force_control`]: the four-wheel Pacejka plant and its low-level
//!   force controller; [`road`]: the centre line.
//! - [`scenario`]: the scenario file; [`noise`]: the seeded draws; [`maneuver`]: randomised
//!   manoeuvres per trial; [`randomise`]: randomised scenarios for validation campaigns.
//! - [`closed_loop`]: one run (MPC every N steps, ancillary law every step) and its metrics;
//!   [`containment`]: exact e ∈ Z; [`clearance`]: distances to the obstacles.
//! - [`monte_carlo`]: trials in parallel and the summary, read off a [`tally`] (exactly
//!   mergeable, with [`histogram`]s) with the campaign [`rates`]; [`report`]: `summary.json`,
//!   `trials.csv` and the SVG figures.

pub mod clearance;
pub mod closed_loop;
pub mod containment;
pub mod figures;
pub mod force_control;
pub mod histogram;
pub mod log_writer;
pub mod maneuver;
pub mod monte_carlo;
pub mod noise;
pub mod planner;
pub mod plant;
pub mod plant_params;
pub mod randomise;
pub mod rates;
pub mod report;
pub mod road;
pub mod scenario;
pub mod scenario_parts;
pub mod tally;
pub mod tyre;

pub use closed_loop::{Context, Controller, RunResult};
pub use scenario::Scenario;

/// A simulation that cannot run (a failed MPC solve is a plan status, not an error).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The scenario is inconsistent with its set.
    #[error("scenario: {0}")]
    Scenario(String),
    /// The set file cannot be used.
    #[error("set: {0}")]
    Set(String),
    /// The MPC refused its settings or inputs.
    #[error("{0}")]
    Mpc(tubesynth_runtime::MpcError),
    /// A log could not be written.
    #[error("log: {0}")]
    Log(String),
}
