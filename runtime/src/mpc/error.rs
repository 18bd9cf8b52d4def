//! The MPC's error: bad arguments only. A failed solve is a [`super::PlanStatus`], not an
//! error. Its own file, so that the settings (which validate into it) and the controller
//! (which returns it) both take it from here and neither imports the other for it.

/// Bad arguments (a failed solve is a [`super::PlanStatus`], not an error).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MpcError {
    /// Invalid settings.
    #[error("MPC settings: {0}")]
    Settings(String),
    /// Invalid step input (non-finite state, bad obstacle, …).
    #[error("MPC input: {0}")]
    Input(String),
}
