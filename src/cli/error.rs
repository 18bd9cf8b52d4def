use crate::io::polytope_io_errors::{SetReadError, SetWriteError};
use crate::polytope::PolytopeError;
use thiserror::Error;

/// A failed command: printed as one line.
#[derive(Debug, Error)]
pub enum CliError {
    /// An input file could not be read or is not a valid set.
    #[error("{path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        source: SetReadError,
    },
    /// An input file holds a set that is not admissible for the operation.
    #[error("{path}: {source}")]
    Input {
        /// The file.
        path: String,
        /// Why.
        source: PolytopeError,
    },
    /// The operation itself failed.
    #[error("{op}: {source}")]
    Op {
        /// The operation.
        op: String,
        /// Why.
        source: PolytopeError,
    },
    /// The output could not be written.
    #[error("{path}: {source}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        source: SetWriteError,
    },
    /// Inconsistent arguments.
    #[error("{0}")]
    Usage(String),
    /// Writing to stdout failed.
    #[error("output: {0}")]
    Stdout(#[from] std::io::Error),
}
