//! # tubesynth-runtime
//!
//! The runtime side of tubesynth: the on-disk schemas that other controllers read, loaded and
//! validated without the synthesis crate: polytope files ([`schema::PolytopeFile`]) and tube
//! set files ([`schema::TubeFile`]: the certified tube Z, the tightened sets, K and the model;
//! field reference in `docs/set-file.md`), the check of a set file's certificate
//! ([`certificate`]), and the tube MPC that acts on a checked set ([`TubeSet`], [`Mpc`]).
//!
//! A [`TubeSet`] exists only for a file that has passed the whole check: [`TubeSet::load`],
//! [`TubeSet::parse`] and [`TubeSet::from_file`] run it and refuse a file that fails, and
//! [`Mpc::new`] takes a [`TubeSet`]. There is no unchecked constructor.

#![warn(missing_docs)]

mod ancillary;
pub mod certificate;
pub mod family;
pub mod model;
pub mod monitor;
pub mod mpc;
pub mod schema;
mod tube_set;

pub use ancillary::{AncillaryInput, CLIP_TOLERANCE};
pub use family::{MemberId, Schedule, ScheduledPlan, Scheduler, TubeFamily};
pub use monitor::{
    Monitor, MonitorSettings, MonitorStatus, StepObservation, StepVerdict, VoidReason,
};
pub use mpc::{
    Mpc, MpcError, MpcSettings, Obstacle, Plan, PlanStatus, QpSolver, SqpMode, WarmStart,
};
pub use schema::{FileFormat, PolytopeFile, SchemaError, SchemaFile, TubeFile};
pub use tube_set::TubeSet;
