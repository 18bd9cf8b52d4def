//! Reading and writing polytope files (schema in `tubesynth_runtime::schema`).

mod atomic;
mod polytope_io;

pub use atomic::write_atomic;
pub use polytope_io::{read_set, set_to_file, write_set, SetFile};

/// Error types of set-file reading and writing.
pub mod polytope_io_errors {
    pub use super::polytope_io::{SetReadError, SetWriteError};
}
