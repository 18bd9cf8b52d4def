//! Reading and writing polytope and tube set files (schemas in `tubesynth_runtime::schema`).

mod atomic;
mod certified_set;
mod invariant_io;
mod polytope_io;
mod tube_io;

pub use atomic::{write_atomic, write_atomic_with};
pub use certified_set::certified_set_file;
pub use polytope_io::{file_to_set as read_set_file, read_set, set_to_file, write_set, SetFile};
pub use tube_io::{
    constraint_rows, gain_weights, input_rows, to_tube_file, verify, Verification, MATRIX_AGREEMENT,
};

/// Error types of set-file reading and writing.
pub mod polytope_io_errors {
    pub use super::polytope_io::{SetReadError, SetWriteError};
}
pub use invariant_io::{
    problem_of, to_invariant_file, verify_invariant, CertificateRecord, InnerRecord, InvariantFile,
    InvariantVerification, SystemRecord, INVARIANT_FORMAT, INVARIANT_VERSION, SLACK_AGREEMENT,
};
