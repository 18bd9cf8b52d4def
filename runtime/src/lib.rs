//! # tubesynth-runtime
//!
//! The runtime side of tubesynth: the on-disk schemas that other controllers read, loaded and
//! validated without the synthesis crate: polytope files ([`schema::PolytopeFile`]) and tube
//! set files ([`schema::TubeFile`]: the certified tube Z, the tightened sets, K and the model;
//! field reference in `docs/set-file.md`).

#![warn(missing_docs)]

pub mod model;
pub mod schema;

pub use schema::{FileFormat, PolytopeFile, SchemaError, SchemaFile, TubeFile};
