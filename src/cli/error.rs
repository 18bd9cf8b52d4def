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
        source: Box<SetReadError>,
    },
    /// An input file holds a set that is not admissible for the operation.
    #[error("{path}: {source}")]
    Input {
        /// The file.
        path: String,
        /// Why.
        source: Box<PolytopeError>,
    },
    /// The operation itself failed.
    #[error("{op}: {source}")]
    Op {
        /// The operation.
        op: String,
        /// Why.
        source: Box<PolytopeError>,
    },
    /// The output could not be written.
    #[error("{path}: {source}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        source: Box<SetWriteError>,
    },
    /// A vehicle file that cannot be used.
    #[error("{path}: {message}")]
    Vehicle {
        /// The file.
        path: String,
        /// Why (with line and column where known).
        message: String,
    },
    /// Inconsistent arguments.
    #[error("{0}")]
    Usage(String),
    /// A campaign's shard or merge failed.
    #[error("{0}")]
    Campaign(#[from] crate::campaign::CampaignError),
    /// Writing to stdout failed.
    #[error("output: {0}")]
    Stdout(#[from] std::io::Error),
}

impl CliError {
    /// An unreadable or invalid input file.
    pub fn read(path: String, e: SetReadError) -> Self {
        Self::Read {
            path,
            source: Box::new(e),
        }
    }
    /// An input whose set is not admissible.
    pub fn input(path: String, e: PolytopeError) -> Self {
        Self::Input {
            path,
            source: Box::new(e),
        }
    }
    /// A failed operation.
    pub fn op(op: &str, e: PolytopeError) -> Self {
        Self::Op {
            op: op.into(),
            source: Box::new(e),
        }
    }
    /// An output that could not be written.
    pub fn write(path: String, e: SetWriteError) -> Self {
        Self::Write {
            path,
            source: Box::new(e),
        }
    }
}
