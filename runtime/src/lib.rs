//! # tubesynth-runtime
//!
//! The runtime side of tubesynth: the on-disk schemas that other controllers read, loaded and
//! validated without the synthesis crate. This release holds the polytope file schema
//! ([`schema::PolytopeFile`]), which the tube set files of later releases embed for the tube Z
//! and the tightened sets.

#![warn(missing_docs)]

pub mod schema;

pub use schema::{FileFormat, PolytopeFile, SchemaError, TubeFile};
