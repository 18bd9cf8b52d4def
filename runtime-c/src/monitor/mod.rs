//! `tsr_monitor`: the runtime's [`Monitor`] behind a handle. Each step the caller hands in
//! what the controller did and what was measured after it (`tsr_observation`); the monitor
//! checks every condition the tube's guarantee rests on and answers with a `tsr_verdict`: w_k
//! and its gauge in W_d, e_k ∈ Z, the conditions that failed, and whether the guarantee
//! covers the coming steps (`tsr_monitor_status`), with a one-line reason when it does not.
//!
//! The guarantee is about the model plus W_d and the measured state (the module doc of
//! `tubesynth_runtime::monitor`): "guaranteed" means the premise held for the numbers the
//! monitor was given, never that a sensor it was not given told the truth.

mod records;

pub use records::{
    tsr_void_reason_name, void_reason_name_c, TsrMonitorSettings, TsrMonitorStats,
    TsrMonitorStatus, TsrObservation, TsrVerdict, MAX_WINDOW, TSR_FAILED_CLIPPED,
    TSR_FAILED_DISTURBANCE, TSR_FAILED_NOMINAL_OUTSIDE, TSR_FAILED_OFF_MODEL,
    TSR_FAILED_OUTSIDE_ENVELOPE, TSR_FAILED_SLACK, TSR_N_VOID_REASONS,
    TSR_VOID_DISTURBANCE_OUTSIDE, TSR_VOID_ERROR_OUTSIDE_Z, TSR_VOID_INPUT_CLIPPED,
    TSR_VOID_NOMINAL_OFF_MODEL, TSR_VOID_NOMINAL_OUTSIDE_TIGHTENED, TSR_VOID_NONE,
    TSR_VOID_NOT_ANCHORED, TSR_VOID_NO_MEMBER, TSR_VOID_OUTSIDE_ENVELOPE, TSR_VOID_SLACK,
};

use crate::args::{handle, handle_mut};
use crate::error::{guard, guard_status, TsrError, TSR_ERR_INTERNAL, TSR_ERR_SET};
use crate::set::TsrSet;
use records::{c_status, failed_mask, index, monitor_failure};
use tubesynth_runtime::monitor::{
    Monitor, MonitorSettings, MonitorStatus, StepObservation, StepVerdict,
};

/// A monitor (C: opaque `tsr_monitor`), with the row names its reasons are described by.
pub struct TsrMonitor {
    pub(crate) monitor: Monitor,
    envelope_rows: Vec<String>,
    tightened_rows: Vec<String>,
    /// The last status described and its line, so that a step with an unchanged status does
    /// not format (and allocate) its line again.
    described: (MonitorStatus, String),
}

impl TsrMonitor {
    /// The line of `status` (empty when guaranteed).
    fn line(&self, status: &MonitorStatus) -> String {
        match status {
            MonitorStatus::Guaranteed => String::new(),
            MonitorStatus::Void { reason, .. } => {
                reason.describe(&self.envelope_rows, &self.tightened_rows)
            }
        }
    }

    /// The current status as its C struct, its line formatted only when the status changed.
    fn status_now(&mut self) -> TsrMonitorStatus {
        let status = self.monitor.status();
        if self.described.0 != status {
            self.described = (status, self.line(&status));
        }
        c_status(&status, &self.described.1)
    }

    /// `v` as its C struct.
    fn verdict(&mut self, v: &StepVerdict) -> TsrVerdict {
        TsrVerdict {
            step: v.step,
            guaranteed: i32::from(v.guaranteed),
            in_z: i32::from(v.in_z),
            soundness_failure: i32::from(v.soundness_failure),
            w: v.w,
            gauge: v.gauge.value,
            gauge_state: index(v.gauge.state),
            gauge_by_state: v.gauge.by_state,
            failed: failed_mask(&v.failed),
            status: self.status_now(),
        }
    }
}

/// Fill `out_settings` with the defaults.
///
/// # Safety
/// `out_settings` NULL or writable; `err` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tsr_monitor_settings_default(
    out_settings: *mut TsrMonitorSettings,
    err: *mut TsrError,
) -> i32 {
    guard_status(err, || {
        *handle_mut(out_settings, "out")? = TsrMonitorSettings::from(&MonitorSettings::default());
        Ok(())
    })
}

/// A monitor of `set`; `settings` NULL: the defaults. It keeps what it needs, so the set may
/// be freed afterwards.
///
/// # Safety
/// `set` NULL or from `tsr_set_load`; `settings` NULL or readable; `err` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tsr_monitor_new(
    set: *const TsrSet,
    settings: *const TsrMonitorSettings,
    err: *mut TsrError,
) -> *mut TsrMonitor {
    guard(err, std::ptr::null_mut(), || {
        let set = &handle(set, "set")?.set;
        let settings = match settings.as_ref() {
            None => MonitorSettings::default(),
            Some(c) => MonitorSettings::try_from(c)?,
        };
        let monitor = Monitor::new(set, settings).map_err(|e| monitor_failure(e, TSR_ERR_SET))?;
        let tightened_rows = set
            .state_names()
            .iter()
            .chain(&set.file().tightened.input.names)
            .cloned()
            .collect();
        let mut m = TsrMonitor {
            envelope_rows: set.file().constraints.state.names.clone(),
            tightened_rows,
            described: (MonitorStatus::Guaranteed, String::new()),
            monitor,
        };
        m.status_now();
        Ok(Box::into_raw(Box::new(m)))
    })
    .0
}

/// Free a monitor; NULL is a no-op.
///
/// # Safety
/// `monitor` NULL or from [`tsr_monitor_new`] and not freed before.
#[no_mangle]
pub unsafe extern "C" fn tsr_monitor_free(monitor: *mut TsrMonitor) {
    if !monitor.is_null() {
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            drop(Box::from_raw(monitor))
        }));
    }
}

/// Observe one step; its verdict into `out_verdict` when that is not NULL.
///
/// # Safety
/// `monitor` NULL or live; `observation` NULL or readable; `out_verdict` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tsr_monitor_observe(
    monitor: *mut TsrMonitor,
    observation: *const TsrObservation,
    out_verdict: *mut TsrVerdict,
    err: *mut TsrError,
) -> i32 {
    guard_status(err, || {
        let m = handle_mut(monitor, "monitor")?;
        let o = StepObservation::try_from(handle(observation, "observation")?)?;
        let v = m
            .monitor
            .observe(&o)
            .map_err(|e| monitor_failure(e, TSR_ERR_INTERNAL))?;
        let c = m.verdict(&v);
        if let Some(out) = out_verdict.as_mut() {
            *out = c;
        }
        Ok(())
    })
}

/// The status for the coming steps.
///
/// # Safety
/// Pointers NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn tsr_monitor_status_get(
    monitor: *const TsrMonitor,
    out_status: *mut TsrMonitorStatus,
    err: *mut TsrError,
) -> i32 {
    guard_status(err, || {
        let m = handle(monitor, "monitor")?;
        let out = handle_mut(out_status, "out")?;
        let status = m.monitor.status();
        // observe and reset keep the line current; a const handle cannot update it
        *out = if m.described.0 == status {
            c_status(&status, &m.described.1)
        } else {
            c_status(&status, &m.line(&status))
        };
        Ok(())
    })
}

/// The counts so far.
///
/// # Safety
/// Pointers NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn tsr_monitor_stats_get(
    monitor: *const TsrMonitor,
    out_stats: *mut TsrMonitorStats,
    err: *mut TsrError,
) -> i32 {
    guard_status(err, || {
        let m = handle(monitor, "monitor")?;
        *handle_mut(out_stats, "out")? = TsrMonitorStats::from(&m.monitor.stats());
        Ok(())
    })
}

/// Forget everything: the next observation must be a re-anchoring to be guaranteed.
///
/// # Safety
/// Pointers NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn tsr_monitor_reset(monitor: *mut TsrMonitor, err: *mut TsrError) -> i32 {
    guard_status(err, || {
        let m = handle_mut(monitor, "monitor")?;
        m.monitor.reset();
        m.status_now();
        Ok(())
    })
}
