//! # tubesynth-runtime-c
//!
//! The C ABI of `tubesynth-runtime`, declared in `include/tubesynth_runtime.h` (the contract;
//! read it first). It builds as a static and a dynamic library, so a C or C++ controller can
//! load a tube set file through the runtime's whole check, run the tube MPC and watch its
//! guarantee step by step (the run-time monitor), without a Rust toolchain on the target side.
//!
//! What crosses the boundary is plain data: opaque handles (`tsr_set`, `tsr_mpc`,
//! `tsr_monitor`), `#[repr(C)]`
//! structs of numbers, caller-owned buffers with their lengths, and status codes with a
//! one-line message in the caller's `tsr_error`. Nothing else does:
//!
//! - every entry point runs under `catch_unwind` ([`error::guard`]): a defect inside the
//!   runtime is `TSR_ERR_INTERNAL`, never an unwind into C;
//! - every pointer, number and length is checked before anything is written ([`args`]): NULL
//!   is `TSR_ERR_NULL`, NaN or infinity `TSR_ERR_NOT_FINITE`, a short buffer `TSR_ERR_SIZE`;
//! - a set handle exists only for a file that passed the check, exactly as a `TubeSet` does.
//!
//! Ownership and threads: handles belong to the caller and are freed with `tsr_set_free`,
//! `tsr_mpc_free` and `tsr_monitor_free` (NULL is a no-op); a `tsr_mpc` and a `tsr_monitor`
//! hold what they need of the set. A `tsr_set` is immutable (`TubeSet: Sync`) and may be
//! shared between threads; a `tsr_mpc` and a `tsr_monitor` are `Send` but not `Sync`: one
//! thread at a time.

#![warn(missing_docs)]

pub mod args;
pub mod error;
pub mod monitor;
pub mod mpc;
pub mod set;

pub use error::{status_name, Failure, TsrError};
pub use monitor::{
    TsrMonitor, TsrMonitorSettings, TsrMonitorStats, TsrMonitorStatus, TsrObservation, TsrVerdict,
};
pub use mpc::{TsrMpc, TsrMpcSettings, TsrObstacle, TsrPlan};
pub use set::{TsrSet, TsrSetInfo};

use std::ffi::c_char;

/// The runtime's version (static storage).
#[no_mangle]
pub extern "C" fn tsr_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The name of a status code (static storage).
#[no_mangle]
pub extern "C" fn tsr_status_name(code: i32) -> *const c_char {
    error::status_name_c(code).as_ptr().cast()
}

// the handles' thread rules, checked by the compiler
const _: () = {
    const fn send_sync<T: Send + Sync>() {}
    const fn send<T: Send>() {}
    send_sync::<TsrSet>();
    send::<TsrMpc>();
    send::<TsrMonitor>();
};
