//! Errors of the polytope algebra.
//!
//! Outcomes a user must act on but that are not bugs (an empty result, an unbounded
//! H-set where a bounded one is needed, a representation larger than the configured
//! limit) are distinct variants so that callers can match on them; the binary turns
//! each into one line.

use thiserror::Error;

/// Everything that can go wrong in `crate::polytope`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PolytopeError {
    /// Operands or rows of different dimension.
    #[error("dimension mismatch: {what} (expected {expected}, got {got})")]
    DimensionMismatch {
        /// Which object had the wrong dimension.
        what: String,
        /// The expected dimension.
        expected: usize,
        /// The dimension found.
        got: usize,
    },
    /// A NaN or infinite number in the input.
    #[error("non-finite number in {0}")]
    NonFinite(String),
    /// The H-set has a non-zero recession cone, so it is not a polytope.
    #[error(
        "the H-set is unbounded (a recession direction exists), a bounded polytope is required"
    )]
    Unbounded,
    /// The operation is undefined for the empty set (e.g. Chebyshev centre).
    #[error("the set is empty")]
    Empty,
    /// A conversion would exceed a configured size limit.
    #[error("{what} would need {needed} elements, above the limit of {limit}")]
    TooLarge {
        /// What was being built.
        what: String,
        /// The size needed (or a lower bound of it).
        needed: usize,
        /// The configured limit.
        limit: usize,
    },
    /// Bad arguments that are not a dimension problem (e.g. a projection index out of range).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// An LP/QP that must succeed did not (numerical trouble in Clarabel).
    #[error("linear program failed: {0}")]
    Solver(String),
    /// The hull's topology became inconsistent (numerical failure; please report the input).
    #[error("convex hull failed: {0}")]
    Numerical(String),
}

/// Shorthand result type.
pub type Result<T> = std::result::Result<T, PolytopeError>;
