//! What can go wrong reading logs and identifying W: each error is one line naming the file,
//! and the line and column where there is one.

use thiserror::Error;

/// A log or an identification that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IdentifyError {
    /// The file cannot be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// The log.
        file: String,
        /// Why.
        message: String,
    },
    /// A bad value at a line (1-based, the header is line 1) and column.
    #[error("{file}: line {line}, column {column}: {problem}")]
    Data {
        /// The log.
        file: String,
        /// Its line.
        line: u64,
        /// The column's name.
        column: String,
        /// What is wrong.
        problem: String,
    },
    /// A bad line that no single column explains (sampling, held inputs, field count).
    #[error("{file}: line {line}: {problem}")]
    Row {
        /// The log.
        file: String,
        /// Its line.
        line: u64,
        /// What is wrong.
        problem: String,
    },
    /// A problem of the whole file (a missing column, no rows, nothing in the envelope).
    #[error("{file}: {problem}")]
    File {
        /// The log.
        file: String,
        /// What is wrong.
        problem: String,
    },
    /// Settings or data that give nothing to fit.
    #[error("{0}")]
    Input(String),
}
