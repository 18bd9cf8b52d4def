//! File schemas and their validation.

mod disturbance;
mod error;
mod family_file;
mod format;
mod header;
mod polytope_file;
mod tube_file;
mod vehicle_file;

pub use disturbance::{
    split_by_blocks, DiscreteDisturbance, Disturbance, Reading, MAX_W_GENERATORS,
};
pub use error::SchemaError;
pub use family_file::{
    FamilyFile, FamilyGrid, FamilyMember, MemberStatus, FAMILY_FORMAT, FAMILY_VERSION,
};
pub use format::FileFormat;
pub use header::{check_header, SchemaFile};
pub use polytope_file::{HFile, PolytopeFile, ZFile, POLYTOPE_FORMAT, POLYTOPE_VERSION};
pub use tube_file::{
    BoundRecord, CertificateRecord, ConstraintsRecord, DisturbanceRecord, GainRecord, HRows,
    IterationEntry, ModelRecord, SynthesisRecord, TightenedRecord, TubeBlockRecord, TubeFile,
    TubeRecord, N_INPUTS, N_STATES, TUBE_FORMAT, TUBE_VERSION,
};
pub use vehicle_file::{
    Bounding, EnvelopeFile, InputsFile, Interval, SynthesisFile, TubeGain, VehicleFile,
    VehicleFileError, Weights,
};
