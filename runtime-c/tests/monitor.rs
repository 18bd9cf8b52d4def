//! The monitor through the C ABI against the Rust `Monitor` on the same observations: every
//! field of every verdict, the status and the counts must be equal — w inside W, w just
//! outside W in one state (its gauge and the state named), the next step uncovered, a
//! re-anchoring restoring the guarantee, the plan's slack, an input that is not ū + K e.

mod common;

use common::repo;
use std::ffi::{CStr, CString};
use std::ptr::null;
use tubesynth_runtime::model::{Input, State};
use tubesynth_runtime::monitor::{
    Monitor, MonitorSettings, MonitorStatus, StepObservation, StepVerdict, VoidReason,
};
use tubesynth_runtime::TubeSet;
use tubesynth_runtime_c::error::{TSR_ERROR_MESSAGE_LEN, TSR_OK};
use tubesynth_runtime_c::monitor::*;
use tubesynth_runtime_c::set::{tsr_set_free, tsr_set_load};
use tubesynth_runtime_c::TsrError;

fn new_error() -> TsrError {
    TsrError {
        code: -1,
        message: [0; TSR_ERROR_MESSAGE_LEN],
    }
}

fn text(buf: &[std::ffi::c_char]) -> String {
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_str()
        .unwrap()
        .to_string()
}

/// A closed loop on f_d with w = G c: ū = 0, u = K e (or off by `u_off` in input 1), ξ̄ on
/// f_d, re-anchored where `reanchor` says.
struct Loop<'a> {
    set: &'a TubeSet,
    xi: [f64; 6],
    xi_bar: [f64; 6],
}

impl Loop<'_> {
    fn step(&mut self, c: [f64; 6], reanchor: bool, slack: f64, u_off: f64) -> StepObservation {
        if reanchor {
            self.xi_bar = self.xi;
        }
        let g = &self.set.file().disturbance.generators;
        let mut u = self.set.ancillary(&[0.0; 3], &self.xi, &self.xi_bar).u;
        u[1] += u_off;
        let next = self
            .set
            .model()
            .step(&State::from(self.xi), &Input::from(u), 0.0);
        let w: [f64; 6] = std::array::from_fn(|i| (0..6).map(|j| g[i][j] * c[j]).sum());
        let o = StepObservation {
            xi: self.xi,
            u,
            xi_next: std::array::from_fn(|i| next[i] + w[i]),
            xi_bar: self.xi_bar,
            u_bar: [0.0; 3],
            slack,
            psi_dot_d: 0.0,
            reanchored: reanchor,
        };
        let nominal = self
            .set
            .model()
            .step(&State::from(self.xi_bar), &Input::zeros(), 0.0);
        self.xi = o.xi_next;
        self.xi_bar = nominal.into();
        o
    }
}

fn c_observation(o: &StepObservation) -> TsrObservation {
    TsrObservation {
        xi: o.xi,
        u: o.u,
        xi_next: o.xi_next,
        xi_bar: o.xi_bar,
        u_bar: o.u_bar,
        slack: o.slack,
        psi_dot_d: o.psi_dot_d,
        reanchored: i32::from(o.reanchored),
    }
}

/// The C status must say what the Rust status says.
fn same_status(c: &TsrMonitorStatus, r: &MonitorStatus, set: &TubeSet, at: &str) {
    let envelope = &set.file().constraints.state.names;
    let tightened: Vec<String> = set
        .state_names()
        .iter()
        .chain(&set.file().tightened.input.names)
        .cloned()
        .collect();
    match *r {
        MonitorStatus::Guaranteed => {
            assert_eq!(
                (c.guaranteed, c.since, c.reason),
                (1, 0, TSR_VOID_NONE),
                "{at}"
            );
            assert_eq!(
                (c.state, c.row, c.input, c.gauge),
                (-1, -1, -1, 0.0),
                "{at}"
            );
            assert_eq!(text(&c.reason_text), "", "{at}");
        }
        MonitorStatus::Void { since, reason } => {
            assert_eq!(c.guaranteed, 0, "{at}");
            assert_eq!(c.since, since, "{at}");
            assert_eq!(c.reason, reason.index() as i32, "{at}");
            let (state, row, input, gauge) = match reason {
                VoidReason::DisturbanceOutside { state, gauge } => (state as i32, -1, -1, gauge),
                VoidReason::NominalOutsideTightened { row }
                | VoidReason::OutsideEnvelope { row } => (-1, row as i32, -1, 0.0),
                VoidReason::InputClipped { input } => (-1, -1, input as i32, 0.0),
                _ => (-1, -1, -1, 0.0),
            };
            assert_eq!((c.state, c.row, c.input), (state, row, input), "{at}");
            assert_eq!(c.gauge.to_bits(), gauge.to_bits(), "{at}");
            assert_eq!(
                text(&c.reason_text),
                reason.describe(envelope, &tightened),
                "{at}"
            );
        }
    }
}

fn same_verdict(c: &TsrVerdict, r: &StepVerdict, set: &TubeSet) {
    let at = format!("step {}", r.step);
    assert_eq!(c.step, r.step, "{at}");
    assert_eq!(
        (c.guaranteed, c.in_z, c.soundness_failure),
        (
            i32::from(r.guaranteed),
            i32::from(r.in_z),
            i32::from(r.soundness_failure)
        ),
        "{at}"
    );
    assert_eq!(c.w.map(f64::to_bits), r.w.map(f64::to_bits), "{at}");
    assert_eq!(c.gauge.to_bits(), r.gauge.value.to_bits(), "{at}");
    assert_eq!(c.gauge_state, r.gauge.state as i32, "{at}");
    assert_eq!(c.gauge_by_state, r.gauge.by_state, "{at}");
    let f = &r.failed;
    let mask = [
        (f.slack, TSR_FAILED_SLACK),
        (f.nominal_outside, TSR_FAILED_NOMINAL_OUTSIDE),
        (f.outside_envelope, TSR_FAILED_OUTSIDE_ENVELOPE),
        (f.clipped, TSR_FAILED_CLIPPED),
        (f.disturbance, TSR_FAILED_DISTURBANCE),
        (f.off_model, TSR_FAILED_OFF_MODEL),
    ]
    .iter()
    .filter(|(hit, _)| *hit)
    .fold(0, |m, (_, bit)| m | bit);
    assert_eq!(c.failed, mask, "{at}");
    same_status(&c.status, &r.status, set, &at);
}

#[test]
fn the_c_monitor_gives_the_rust_monitors_verdicts() {
    let path = repo("sets/gao2014.tube.ron");
    let set = TubeSet::load(&path).unwrap();
    let mut rust = Monitor::new(&set, MonitorSettings::default()).unwrap();
    let mut e = new_error();
    let c_path = CString::new(path.to_str().unwrap()).unwrap();
    let c_set = unsafe { tsr_set_load(c_path.as_ptr(), &mut e) };
    assert!(!c_set.is_null());
    let c_mon = unsafe { tsr_monitor_new(c_set, null(), &mut e) };
    assert!(!c_mon.is_null(), "{}", text(&e.message));
    unsafe { tsr_set_free(c_set) };

    let mut lp = Loop {
        set: &set,
        xi: [0.0, set.v_nominal(), 0.0, 0.0, 0.0, 0.0],
        xi_bar: [0.0; 6],
    };
    let inside = [0.5, -0.3, 0.2, 0.9, -0.7, 0.1];
    let mut gust = inside;
    gust[2] = 1.2; // yaw_rate just outside W
                   // (c, re-anchored, slack, input offset)
    let steps = [
        (inside, true, 0.0, 0.0),
        (inside, false, 0.0, 0.0),
        (gust, false, 0.0, 0.0),
        (inside, false, 0.0, 0.0),
        (inside, true, 0.0, 0.0),
        (inside, false, 0.01, 0.0),
        (inside, true, 0.0, 0.0),
        (inside, false, 0.0, 0.01),
        (inside, true, 0.0, 0.0),
    ];
    let mut verdicts = Vec::new();
    for (k, &(c, reanchor, slack, u_off)) in steps.iter().enumerate() {
        let o = lp.step(c, reanchor, slack, u_off);
        let r = rust.observe(&o).unwrap();
        let mut v: TsrVerdict = unsafe { std::mem::zeroed() };
        let code = unsafe { tsr_monitor_observe(c_mon, &c_observation(&o), &mut v, &mut e) };
        assert_eq!(code, TSR_OK, "step {k}: {}", text(&e.message));
        same_verdict(&v, &r, &set);
        let mut s: TsrMonitorStatus = unsafe { std::mem::zeroed() };
        assert_eq!(
            unsafe { tsr_monitor_status_get(c_mon, &mut s, &mut e) },
            TSR_OK
        );
        assert_eq!(s, v.status, "step {k}: the status is the verdict's");
        verdicts.push((v, r));
    }
    // what the loop was built to show
    let status = |k: usize| verdicts[k].1.status;
    assert!(verdicts[1].1.guaranteed && status(1).is_guaranteed());
    let MonitorStatus::Void { since: 2, reason } = status(2) else {
        panic!("{:?}", status(2))
    };
    let VoidReason::DisturbanceOutside { state: 2, gauge } = reason else {
        panic!("{reason:?}")
    };
    assert!((gauge - 1.2).abs() < 1e-9, "{gauge}");
    let line = text(&verdicts[2].0.status.reason_text);
    assert!(line.contains("yaw_rate") && line.contains("20 %"), "{line}");
    assert_eq!(verdicts[2].0.gauge_state, 2);
    assert!(!verdicts[3].1.guaranteed, "not covered after the gust");
    assert!(verdicts[4].1.guaranteed && status(4).is_guaranteed());
    assert_eq!(verdicts[5].0.status.reason, TSR_VOID_SLACK);
    assert_eq!(
        (verdicts[7].0.status.reason, verdicts[7].0.status.input),
        (TSR_VOID_INPUT_CLIPPED, 1)
    );
    assert!(status(8).is_guaranteed());

    // the counts
    let mut c: TsrMonitorStats = Default::default();
    assert_eq!(
        unsafe { tsr_monitor_stats_get(c_mon, &mut c, &mut e) },
        TSR_OK
    );
    let r = rust.stats();
    assert_eq!(
        (
            c.steps,
            c.guaranteed_steps,
            c.guaranteed_in_z,
            c.soundness_failures,
            c.in_z,
            c.reanchors
        ),
        (
            r.steps,
            r.guaranteed_steps,
            r.guaranteed_in_z,
            r.soundness_failures,
            r.in_z,
            r.reanchors
        )
    );
    assert_eq!(c.reason_counts, r.reason_counts);
    assert_eq!(c.w_outside_by_state, r.w_outside_by_state);
    assert_eq!(c.max_gauge, r.max_gauge);
    assert_eq!(c.window_max_gauge, r.window_max_gauge);
    assert_eq!((c.steps, c.reanchors), (9, 4));
    assert_eq!(c.reason_counts[TSR_VOID_DISTURBANCE_OUTSIDE as usize], 1);
    assert_eq!(c.w_outside_by_state[2], 1);

    // a reset forgets, on both sides
    rust.reset();
    assert_eq!(unsafe { tsr_monitor_reset(c_mon, &mut e) }, TSR_OK);
    let mut s: TsrMonitorStatus = unsafe { std::mem::zeroed() };
    unsafe { tsr_monitor_status_get(c_mon, &mut s, &mut e) };
    same_status(&s, &rust.status(), &set, "after reset");
    assert_eq!(s.reason, TSR_VOID_NOT_ANCHORED);
    unsafe { tsr_monitor_free(c_mon) };
}
