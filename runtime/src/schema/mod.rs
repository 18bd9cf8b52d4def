//! File schemas and their validation.

mod error;
mod format;
mod polytope_file;

pub use error::SchemaError;
pub use format::FileFormat;
pub use polytope_file::{HFile, PolytopeFile, ZFile, POLYTOPE_FORMAT, POLYTOPE_VERSION};
