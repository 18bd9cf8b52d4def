//! The monitor's C structs and constants, and their conversions from and to the runtime's
//! types: settings and observations checked field by field (the field named in the message),
//! statuses and verdicts with the fields that do not apply to a reason at −1 or 0.

use crate::args::{finite, scalar};
use crate::error::{
    write_c_string, Failure, TSR_ERR_INPUT, TSR_ERR_NOT_FINITE, TSR_ERR_SET, TSR_ERR_SETTINGS,
};
use crate::mpc::TSR_REASON_LEN;
use std::ffi::c_char;
use tubesynth_runtime::monitor::{
    Failed, MonitorError, MonitorSettings, MonitorStats, MonitorStatus, StepObservation,
    VoidReason, REASONS,
};

/// `tsr_monitor_status::reason` when the guarantee holds.
pub const TSR_VOID_NONE: i32 = -1;
/// No re-anchoring yet.
pub const TSR_VOID_NOT_ANCHORED: i32 = 0;
/// The plan used its slack.
pub const TSR_VOID_SLACK: i32 = 1;
/// ξ̄ ∉ Ξ̄ or ū ∉ Ū (`row`).
pub const TSR_VOID_NOMINAL_OUTSIDE_TIGHTENED: i32 = 2;
/// ξ ∉ Ξ (`row`).
pub const TSR_VOID_OUTSIDE_ENVELOPE: i32 = 3;
/// u ≠ ū + K e (`input`).
pub const TSR_VOID_INPUT_CLIPPED: i32 = 4;
/// w ∉ W_d (`state`, `gauge`).
pub const TSR_VOID_DISTURBANCE_OUTSIDE: i32 = 5;
/// ξ̄ did not move by f_d.
pub const TSR_VOID_NOMINAL_OFF_MODEL: i32 = 6;
/// No family member applies.
pub const TSR_VOID_NO_MEMBER: i32 = 7;
/// e ∉ Z while every condition held: a soundness failure of the tool.
pub const TSR_VOID_ERROR_OUTSIDE_Z: i32 = 8;
/// The number of reasons (`tsr_monitor_stats::reason_counts`).
pub const TSR_N_VOID_REASONS: usize = 9;

/// `tsr_verdict::failed`: the plan used slack.
pub const TSR_FAILED_SLACK: u32 = 1 << 0;
/// ξ̄_k ∉ Ξ̄ or ū_k ∉ Ū.
pub const TSR_FAILED_NOMINAL_OUTSIDE: u32 = 1 << 1;
/// ξ_k ∉ Ξ.
pub const TSR_FAILED_OUTSIDE_ENVELOPE: u32 = 1 << 2;
/// u_k ≠ ū_k + K e_k.
pub const TSR_FAILED_CLIPPED: u32 = 1 << 3;
/// w_k ∉ W_d.
pub const TSR_FAILED_DISTURBANCE: u32 = 1 << 4;
/// ξ̄_k ≠ f_d(ξ̄_{k−1}, ū_{k−1}) without a re-anchoring.
pub const TSR_FAILED_OFF_MODEL: u32 = 1 << 5;

/// The largest window a caller may ask for (48 bytes a step are kept).
pub const MAX_WINDOW: usize = 1_000_000;

// the constants follow the runtime's list of reasons, in its order
const _: () = assert!(REASONS.len() == TSR_N_VOID_REASONS);
const _: () = assert!(TSR_VOID_ERROR_OUTSIDE_Z as usize == TSR_N_VOID_REASONS - 1);

/// Monitor settings (C: `tsr_monitor_settings`); the fields of [`MonitorSettings`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TsrMonitorSettings {
    /// Steps of the windowed largest gauge, 1 ..= [`MAX_WINDOW`].
    pub window: usize,
    /// Slack at or below this is none.
    pub slack_tol: f64,
    /// Relative tolerance of ξ̄ ∈ Ξ̄, ū ∈ Ū.
    pub nominal_tol: f64,
    /// Relative tolerance of ξ̄_{k+1} = f_d(ξ̄_k, ū_k).
    pub model_tol: f64,
    /// Absolute tolerance of u = ū + K e.
    pub input_tol: f64,
    /// 1: restart the guarantee at any step whose e ∈ Z is confirmed; 0: only at a
    /// re-anchoring.
    pub restart_on_containment: i32,
}

/// One step (C: `tsr_observation`); the fields of [`StepObservation`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TsrObservation {
    /// The measured ξ_k.
    pub xi: [f64; 6],
    /// The input applied over the step.
    pub u: [f64; 3],
    /// The measured ξ_{k+1}.
    pub xi_next: [f64; 6],
    /// The plan's ξ̄_k.
    pub xi_bar: [f64; 6],
    /// The plan's ū_k.
    pub u_bar: [f64; 3],
    /// The plan's slack ε.
    pub slack: f64,
    /// The road heading rate of the nominal's f_d.
    pub psi_dot_d: f64,
    /// 1: ξ̄_k was set to ξ_k at this step; 0: not.
    pub reanchored: i32,
}

/// The status for the coming steps (C: `tsr_monitor_status`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TsrMonitorStatus {
    /// 1: guaranteed; 0: void.
    pub guaranteed: i32,
    /// The step whose condition failed; 0 when guaranteed.
    pub since: u64,
    /// `TSR_VOID_*` ([`TSR_VOID_NONE`] when guaranteed).
    pub reason: i32,
    /// The state driving the gauge (disturbance_outside), else −1.
    pub state: i32,
    /// The violated row (nominal_outside_tightened: Ξ̄'s rows then Ū's; outside_envelope:
    /// Ξ's rows), else −1.
    pub row: i32,
    /// The input (input_clipped), else −1.
    pub input: i32,
    /// The gauge (disturbance_outside), else 0.
    pub gauge: f64,
    /// One line, NUL-terminated UTF-8; "" when guaranteed.
    pub reason_text: [c_char; TSR_REASON_LEN],
}

/// One step's finding (C: `tsr_verdict`); the fields of
/// [`StepVerdict`](tubesynth_runtime::monitor::StepVerdict).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TsrVerdict {
    /// The step k.
    pub step: u64,
    /// e_k was covered by the guarantee.
    pub guaranteed: i32,
    /// e_k ∈ Z.
    pub in_z: i32,
    /// Covered and outside Z.
    pub soundness_failure: i32,
    /// w_k = ξ_{k+1} − f_d(ξ_k, u_k).
    pub w: [f64; 6],
    /// Its gauge in W_d.
    pub gauge: f64,
    /// The state driving it.
    pub gauge_state: i32,
    /// The gauge per state.
    pub gauge_by_state: [f64; 6],
    /// `TSR_FAILED_*` bits: the conditions of step k that failed.
    pub failed: u32,
    /// The status for the coming steps.
    pub status: TsrMonitorStatus,
}

/// Counts (C: `tsr_monitor_stats`); the fields of [`MonitorStats`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TsrMonitorStats {
    /// Steps observed.
    pub steps: u64,
    /// Steps covered by the guarantee.
    pub guaranteed_steps: u64,
    /// Of them, with e ∈ Z.
    pub guaranteed_in_z: u64,
    /// Covered steps with e ∉ Z.
    pub soundness_failures: u64,
    /// Steps with e ∈ Z.
    pub in_z: u64,
    /// Re-anchorings.
    pub reanchors: u64,
    /// Steps at which each condition failed, indexed by `TSR_VOID_*`.
    pub reason_counts: [u64; TSR_N_VOID_REASONS],
    /// Steps with w ∉ W_d, by the state driving the gauge.
    pub w_outside_by_state: [u64; 6],
    /// The largest gauge per state.
    pub max_gauge: [f64; 6],
    /// The largest gauge per state over the last `window` steps.
    pub window_max_gauge: [f64; 6],
}

impl From<&MonitorSettings> for TsrMonitorSettings {
    fn from(s: &MonitorSettings) -> Self {
        Self {
            window: s.window,
            slack_tol: s.slack_tol,
            nominal_tol: s.nominal_tol,
            model_tol: s.model_tol,
            input_tol: s.input_tol,
            restart_on_containment: i32::from(s.restart_on_containment),
        }
    }
}

impl TryFrom<&TsrMonitorSettings> for MonitorSettings {
    type Error = Failure;

    /// The settings, refused with the field when a flag is not 0 or 1, a tolerance is not a
    /// finite number ≥ 0, or the window is 0 or beyond [`MAX_WINDOW`].
    fn try_from(c: &TsrMonitorSettings) -> Result<Self, Failure> {
        let bad = |message: String| Failure::new(TSR_ERR_SETTINGS, message);
        let restart_on_containment = match c.restart_on_containment {
            0 => false,
            1 => true,
            v => {
                return Err(bad(format!(
                    "settings.restart_on_containment = {v} is not 0 or 1"
                )))
            }
        };
        if c.window == 0 || c.window > MAX_WINDOW {
            return Err(bad(format!(
                "settings.window = {} must be in 1..={MAX_WINDOW}",
                c.window
            )));
        }
        for (x, name) in [
            (c.slack_tol, "slack_tol"),
            (c.nominal_tol, "nominal_tol"),
            (c.model_tol, "model_tol"),
            (c.input_tol, "input_tol"),
        ] {
            scalar(x, &format!("settings.{name}"))?;
            if x < 0.0 {
                return Err(bad(format!("settings.{name} = {x} must be ≥ 0")));
            }
        }
        let s = MonitorSettings {
            window: c.window,
            slack_tol: c.slack_tol,
            nominal_tol: c.nominal_tol,
            model_tol: c.model_tol,
            input_tol: c.input_tol,
            restart_on_containment,
        };
        s.validate().map_err(|e| monitor_failure(e, TSR_ERR_SET))?;
        Ok(s)
    }
}

impl TryFrom<&TsrObservation> for StepObservation {
    type Error = Failure;

    /// The observation, refused naming the element when a number is not finite, or when
    /// `reanchored` is not 0 or 1.
    fn try_from(c: &TsrObservation) -> Result<Self, Failure> {
        for (xs, what) in [
            (&c.xi[..], "observation->xi"),
            (&c.u[..], "observation->u"),
            (&c.xi_next[..], "observation->xi_next"),
            (&c.xi_bar[..], "observation->xi_bar"),
            (&c.u_bar[..], "observation->u_bar"),
        ] {
            finite(xs, what)?;
        }
        scalar(c.slack, "observation->slack")?;
        scalar(c.psi_dot_d, "observation->psi_dot_d")?;
        let reanchored = match c.reanchored {
            0 => false,
            1 => true,
            v => {
                return Err(Failure::new(
                    TSR_ERR_INPUT,
                    format!("observation->reanchored = {v} is not 0 or 1"),
                ))
            }
        };
        Ok(Self {
            xi: c.xi,
            u: c.u,
            xi_next: c.xi_next,
            xi_bar: c.xi_bar,
            u_bar: c.u_bar,
            slack: c.slack,
            psi_dot_d: c.psi_dot_d,
            reanchored,
        })
    }
}

impl From<&MonitorStats> for TsrMonitorStats {
    fn from(s: &MonitorStats) -> Self {
        Self {
            steps: s.steps,
            guaranteed_steps: s.guaranteed_steps,
            guaranteed_in_z: s.guaranteed_in_z,
            soundness_failures: s.soundness_failures,
            in_z: s.in_z,
            reanchors: s.reanchors,
            reason_counts: s.reason_counts,
            w_outside_by_state: s.w_outside_by_state,
            max_gauge: s.max_gauge,
            window_max_gauge: s.window_max_gauge,
        }
    }
}

/// A [`MonitorError`] as a failure; `set_code` is the code of a [`MonitorError::Set`] (the set
/// cannot be monitored at construction; an LP failed during a step).
pub(super) fn monitor_failure(e: MonitorError, set_code: i32) -> Failure {
    let code = match e {
        MonitorError::Set(_) => set_code,
        MonitorError::Settings(_) => TSR_ERR_SETTINGS,
        MonitorError::Input(_) => TSR_ERR_NOT_FINITE,
    };
    Failure::new(code, e.to_string())
}

pub(super) fn index(i: usize) -> i32 {
    i32::try_from(i).unwrap_or(i32::MAX)
}

/// `s` as its C struct, with `text` its line (ignored when guaranteed).
pub(super) fn c_status(s: &MonitorStatus, text: &str) -> TsrMonitorStatus {
    let mut c = TsrMonitorStatus {
        guaranteed: 1,
        since: 0,
        reason: TSR_VOID_NONE,
        state: -1,
        row: -1,
        input: -1,
        gauge: 0.0,
        reason_text: [0; TSR_REASON_LEN],
    };
    if let MonitorStatus::Void { since, reason } = *s {
        c.guaranteed = 0;
        c.since = since;
        c.reason = index(reason.index());
        match reason {
            VoidReason::NominalOutsideTightened { row } | VoidReason::OutsideEnvelope { row } => {
                c.row = index(row)
            }
            VoidReason::InputClipped { input } => c.input = index(input),
            VoidReason::DisturbanceOutside { state, gauge } => {
                c.state = index(state);
                c.gauge = gauge;
            }
            _ => {}
        }
        write_c_string(text, &mut c.reason_text);
    }
    c
}

pub(super) fn failed_mask(f: &Failed) -> u32 {
    [
        (f.slack, TSR_FAILED_SLACK),
        (f.nominal_outside, TSR_FAILED_NOMINAL_OUTSIDE),
        (f.outside_envelope, TSR_FAILED_OUTSIDE_ENVELOPE),
        (f.clipped, TSR_FAILED_CLIPPED),
        (f.disturbance, TSR_FAILED_DISTURBANCE),
        (f.off_model, TSR_FAILED_OFF_MODEL),
    ]
    .iter()
    .filter(|(hit, _)| *hit)
    .map(|(_, bit)| bit)
    .sum()
}

/// The name of a `TSR_VOID_*` reason, e.g. "disturbance_outside" ("guaranteed" for
/// [`TSR_VOID_NONE`], "unknown reason" otherwise), with its terminating NUL.
pub fn void_reason_name_c(reason: i32) -> &'static str {
    const NAMES: [&str; TSR_N_VOID_REASONS] = [
        "not_anchored\0",
        "slack\0",
        "nominal_outside_tightened\0",
        "outside_envelope\0",
        "input_clipped\0",
        "disturbance_outside\0",
        "nominal_off_model\0",
        "no_member\0",
        "error_outside_z\0",
    ];
    if reason == TSR_VOID_NONE {
        return "guaranteed\0";
    }
    usize::try_from(reason)
        .ok()
        .and_then(|i| NAMES.get(i))
        .map_or("unknown reason\0", |n| n)
}

/// The name of a `TSR_VOID_*` reason (static storage).
#[no_mangle]
pub extern "C" fn tsr_void_reason_name(reason: i32) -> *const c_char {
    void_reason_name_c(reason).as_ptr().cast()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reason_names_are_the_runtimes() {
        for (i, name) in REASONS.iter().enumerate() {
            let c = void_reason_name_c(i as i32);
            assert_eq!(c.trim_end_matches('\0'), *name);
        }
        assert_eq!(void_reason_name_c(TSR_VOID_NONE), "guaranteed\0");
        assert_eq!(void_reason_name_c(9), "unknown reason\0");
        assert_eq!(void_reason_name_c(-2), "unknown reason\0");
    }

    #[test]
    fn a_void_status_fills_only_the_fields_of_its_reason() {
        let s = MonitorStatus::Void {
            since: 4,
            reason: VoidReason::DisturbanceOutside {
                state: 2,
                gauge: 1.3,
            },
        };
        let c = c_status(&s, "w left W");
        assert_eq!(
            (c.guaranteed, c.since, c.reason, c.state, c.row, c.input),
            (0, 4, TSR_VOID_DISTURBANCE_OUTSIDE, 2, -1, -1)
        );
        assert_eq!(c.gauge, 1.3);
        assert_eq!(c.reason_text[0] as u8, b'w');
        let c = c_status(&MonitorStatus::Guaranteed, "ignored");
        assert_eq!(
            (c.guaranteed, c.reason, c.reason_text[0]),
            (1, TSR_VOID_NONE, 0)
        );
        let mask = failed_mask(&Failed {
            slack: true,
            off_model: true,
            ..Failed::default()
        });
        assert_eq!(mask, TSR_FAILED_SLACK | TSR_FAILED_OFF_MODEL);
    }

    #[test]
    fn each_reason_has_the_constant_of_its_index() {
        let pairs = [
            (VoidReason::NotAnchored, TSR_VOID_NOT_ANCHORED),
            (VoidReason::Slack, TSR_VOID_SLACK),
            (
                VoidReason::NominalOutsideTightened { row: 0 },
                TSR_VOID_NOMINAL_OUTSIDE_TIGHTENED,
            ),
            (
                VoidReason::OutsideEnvelope { row: 0 },
                TSR_VOID_OUTSIDE_ENVELOPE,
            ),
            (
                VoidReason::InputClipped { input: 0 },
                TSR_VOID_INPUT_CLIPPED,
            ),
            (
                VoidReason::DisturbanceOutside {
                    state: 0,
                    gauge: 2.0,
                },
                TSR_VOID_DISTURBANCE_OUTSIDE,
            ),
            (VoidReason::NominalOffModel, TSR_VOID_NOMINAL_OFF_MODEL),
            (VoidReason::NoMember, TSR_VOID_NO_MEMBER),
            (VoidReason::ErrorOutsideZ, TSR_VOID_ERROR_OUTSIDE_Z),
        ];
        for (reason, constant) in pairs {
            assert_eq!(reason.index() as i32, constant, "{}", reason.name());
        }
    }
}
