use crate::polytope::PolytopeError;
use crate::vehicle::VehicleError;
use thiserror::Error;

/// Errors of the tube engine: bad input, or a design that admits no tube. Limits that stop a
/// computation which could otherwise go on are reported as statuses, not errors.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TubeError {
    /// Inconsistent or non-finite input.
    #[error("{0}")]
    Input(String),
    /// The closed loop A_K is not Schur stable, so no bounded invariant set exists.
    #[error("the closed loop A_K is not stable (spectral radius {0:.6} ≥ 1)")]
    Unstable(f64),
    /// The small-gain test fails: the radius recursion of Algorithm 1 diverges.
    #[error("{0}")]
    SmallGain(String),
    /// A computation bound (iterations, generators, time) was hit.
    #[error("{0}")]
    Limit(String),
    /// A tightened set is empty.
    #[error("{0}")]
    Empty(String),
    /// The certificate check failed.
    #[error("certificate check failed: {0}")]
    Certificate(String),
    /// From the polytope algebra.
    #[error(transparent)]
    Polytope(#[from] PolytopeError),
    /// From the vehicle model.
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
}
