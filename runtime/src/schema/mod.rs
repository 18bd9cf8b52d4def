//! File schemas and their validation.

mod error;
mod format;
mod polytope_file;
mod tube_file;

pub use error::SchemaError;
pub use format::FileFormat;
pub use polytope_file::{HFile, PolytopeFile, ZFile, POLYTOPE_FORMAT, POLYTOPE_VERSION};
pub use tube_file::{
    AnalysisRecord, DisturbanceRecord, EnvelopeRecord, InputsRecord, IterationEntry,
    MatricesRecord, ModelRecord, NonlinearityRecord, RowRecord, TightenedRecord, TubeBlockRecord,
    TubeFile, TubeRecord, N_INPUTS, N_STATES, TUBE_FORMAT, TUBE_VERSION,
};
