use thiserror::Error;

/// Errors of the vehicle model and its control design.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum VehicleError {
    /// A parameter is out of its physical range.
    #[error("{field}: {problem}")]
    Parameter {
        /// Field name.
        field: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// Matrices of inconsistent shape.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// The pair (A, B) has an unstable mode that B cannot reach: no stabilising gain exists.
    #[error("(A, B) is not stabilisable: {0}")]
    NotStabilisable(String),
    /// The Riccati iteration failed to converge or its solution fails the residual check.
    #[error("the Riccati equation was not solved: {0}")]
    Riccati(String),
}
