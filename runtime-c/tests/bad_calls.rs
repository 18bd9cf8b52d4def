//! The error paths of the C ABI, called as C would call them: a missing file, a tampered set,
//! NaN, NULL handles and buffers, short buffers, bad settings and obstacles, bad monitor
//! observations and settings. Each must return its code with a message naming the cause,
//! and write nothing.

mod common;

use common::repo;
use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};
use tubesynth_runtime_c::error::*;
use tubesynth_runtime_c::monitor::*;
use tubesynth_runtime_c::mpc::*;
use tubesynth_runtime_c::set::*;
use tubesynth_runtime_c::{TsrError, TsrMpcSettings, TsrObstacle, TsrPlan, TsrSetInfo};

fn new_error() -> TsrError {
    TsrError {
        code: -1,
        message: [0; TSR_ERROR_MESSAGE_LEN],
    }
}

fn message(e: &TsrError) -> String {
    unsafe { CStr::from_ptr(e.message.as_ptr()) }
        .to_str()
        .unwrap()
        .to_string()
}

fn load(path: &std::path::Path) -> (*mut TsrSet, TsrError) {
    let c = CString::new(path.to_str().unwrap()).unwrap();
    let mut e = new_error();
    let set = unsafe { tsr_set_load(c.as_ptr(), &mut e) };
    (set, e)
}

fn good_set() -> *mut TsrSet {
    let (set, e) = load(&repo("sets/gao2014.tube.ron"));
    assert!(!set.is_null(), "{}", message(&e));
    assert_eq!(e.code, TSR_OK);
    assert_eq!(message(&e), "");
    set
}

/// `tsr_mpc_step` from `xi` with u_prev = 0, the obstacles and the preview as (pointer, count).
unsafe fn step(
    mpc: *mut TsrMpc,
    xi: &[f64; 6],
    (obs, n_obs): (*const TsrObstacle, usize),
    (preview, n_preview): (*const f64, usize),
    plan: *mut TsrPlan,
    err: *mut TsrError,
) -> i32 {
    tsr_mpc_step(
        mpc,
        xi.as_ptr(),
        [0.0; 3].as_ptr(),
        obs,
        n_obs,
        preview,
        n_preview,
        plan,
        err,
    )
}

fn empty_plan(inputs: &mut [f64], states: &mut [f64]) -> TsrPlan {
    TsrPlan {
        inputs: inputs.as_mut_ptr(),
        inputs_len: inputs.len(),
        states: states.as_mut_ptr(),
        states_len: states.len(),
        hp: 0,
        slack: -1.0,
        cost: 0.0,
        solve_time_s: 0.0,
        status: -1,
        qp_iterations: 0,
        sqp_iterations: 0,
        qp_resolves: 0,
        reason: [0; TSR_REASON_LEN],
    }
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let (set, e) = load(&repo("sets/no-such.tube.ron"));
    assert!(set.is_null());
    assert_eq!(e.code, TSR_ERR_IO);
    assert!(message(&e).contains("no-such.tube.ron"), "{}", message(&e));
    // err may be NULL
    let c = CString::new("nowhere.tube.ron").unwrap();
    assert!(unsafe { tsr_set_load(c.as_ptr(), null_mut()) }.is_null());
    let mut e = new_error();
    assert!(unsafe { tsr_set_load(null(), &mut e) }.is_null());
    assert_eq!(e.code, TSR_ERR_NULL);
}

#[test]
fn a_tampered_set_is_refused_with_the_check_that_failed() {
    let text = std::fs::read_to_string(repo("sets/gao2014.tube.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let y = v["tube"]["y_z"].as_f64().unwrap();
    v["tube"]["y_z"] = serde_json::json!(y * 0.5);
    let dir = common::temp_dir("tampered");
    let path = dir.join("bad.tube.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let (set, e) = load(&path);
    assert!(set.is_null());
    assert_eq!(e.code, TSR_ERR_SET);
    let m = message(&e);
    assert!(m.contains("y_z"), "{m}");
    assert!(!m.contains('\n'), "one line: {m}");
    // and a file that is not a set at all
    std::fs::write(dir.join("junk.tube.json"), "{ not json").unwrap();
    let (set, e) = load(&dir.join("junk.tube.json"));
    assert!(set.is_null());
    assert_eq!(e.code, TSR_ERR_SET);
}

#[test]
fn null_handles_and_buffers_are_refused_and_free_of_null_is_a_no_op() {
    unsafe {
        tsr_set_free(null_mut());
        tsr_mpc_free(null_mut());
        let mut e = new_error();
        let mut info = TsrSetInfo::default();
        assert_eq!(tsr_set_info_get(null(), &mut info, &mut e), TSR_ERR_NULL);
        assert!(message(&e).contains("set"), "{}", message(&e));
        assert!(tsr_mpc_new(null(), null(), &mut e).is_null());
        assert_eq!(e.code, TSR_ERR_NULL);
        let set = good_set();
        assert_eq!(tsr_set_info_get(set, null_mut(), &mut e), TSR_ERR_NULL);
        let mut u = [7.0; 3];
        let xi = [0.0, 13.9, 0.0, 0.0, 0.0, 0.0];
        let code = tsr_ancillary(
            set,
            null(),
            xi.as_ptr(),
            xi.as_ptr(),
            u.as_mut_ptr(),
            null_mut(),
            &mut e,
        );
        assert_eq!(code, TSR_ERR_NULL);
        assert!(message(&e).contains("u_bar"), "{}", message(&e));
        assert_eq!(u, [7.0; 3], "nothing written");
        let mut hp = 0usize;
        assert_eq!(tsr_mpc_horizon(null(), &mut hp, &mut e), TSR_ERR_NULL);
        let mut plan = empty_plan(&mut [0.0; 48], &mut [0.0; 102]);
        let code = step(null_mut(), &xi, (null(), 0), (null(), 0), &mut plan, &mut e);
        assert_eq!(code, TSR_ERR_NULL);
        assert_eq!(tsr_mpc_reset(null_mut(), &mut e), TSR_ERR_NULL);
        let mpc = tsr_mpc_new(set, null(), &mut e);
        assert!(!mpc.is_null(), "{}", message(&e));
        // the controller keeps its own copy of the set
        tsr_set_free(set);
        // obstacles announced but not passed
        let code = step(mpc, &xi, (null(), 2), (null(), 0), &mut plan, &mut e);
        assert_eq!(code, TSR_ERR_NULL);
        assert!(message(&e).contains("obs"), "{}", message(&e));
        let code = step(mpc, &xi, (null(), 0), (null(), 0), null_mut(), &mut e);
        assert_eq!(code, TSR_ERR_NULL);
        // with everything in place the step runs, even with err NULL
        let code = step(mpc, &xi, (null(), 0), (null(), 0), &mut plan, null_mut());
        assert_eq!(code, TSR_OK);
        assert_eq!((plan.hp, plan.status), (16, TSR_PLAN_RTI));
        tsr_mpc_free(mpc);
    }
}

#[test]
fn nan_and_infinity_are_refused_naming_the_element() {
    unsafe {
        let set = good_set();
        let mut e = new_error();
        let mpc = tsr_mpc_new(set, null(), &mut e);
        let mut inputs = [5.0; 48];
        let mut states = [5.0; 102];
        let mut plan = empty_plan(&mut inputs, &mut states);
        let mut xi = [0.0, 13.9, 0.0, 0.0, 0.0, 0.0];
        xi[3] = f64::NAN;
        let code = step(mpc, &xi, (null(), 0), (null(), 0), &mut plan, &mut e);
        assert_eq!(code, TSR_ERR_NOT_FINITE);
        assert!(message(&e).contains("xi0[3]"), "{}", message(&e));
        xi[3] = 0.0;
        let obs = [TsrObstacle {
            s_o: 30.0,
            y_o: f64::INFINITY,
            a_o: 4.0,
            b_o: 1.5,
        }];
        let code = step(mpc, &xi, (obs.as_ptr(), 1), (null(), 0), &mut plan, &mut e);
        assert_eq!(code, TSR_ERR_NOT_FINITE);
        assert!(message(&e).contains("obs[0]"), "{}", message(&e));
        let preview = [0.0, f64::NAN];
        let code = step(
            mpc,
            &xi,
            (null(), 0),
            (preview.as_ptr(), 2),
            &mut plan,
            &mut e,
        );
        assert_eq!(code, TSR_ERR_NOT_FINITE);
        assert!(message(&e).contains("preview[1]"), "{}", message(&e));
        let mut next = [9.0; 6];
        let code = tsr_set_step_model(
            set,
            xi.as_ptr(),
            [0.0; 3].as_ptr(),
            f64::NAN,
            next.as_mut_ptr(),
            &mut e,
        );
        assert_eq!(code, TSR_ERR_NOT_FINITE);
        assert_eq!(next, [9.0; 6]);
        let mut inside = -1;
        let code = tsr_set_in_tightened_state(set, xi.as_ptr(), -1.0, &mut inside, &mut e);
        assert_eq!((code, inside), (TSR_ERR_INPUT, -1));
        assert_eq!((inputs[0], states[0]), (5.0, 5.0), "nothing written");
        // a bad obstacle is the runtime's own input error
        let obs = [TsrObstacle {
            s_o: 30.0,
            y_o: 0.0,
            a_o: 0.0,
            b_o: 1.5,
        }];
        let code = step(mpc, &xi, (obs.as_ptr(), 1), (null(), 0), &mut plan, &mut e);
        assert_eq!(code, TSR_ERR_INPUT, "{}", message(&e));
        tsr_mpc_free(mpc);
        tsr_set_free(set);
    }
}

#[test]
fn short_buffers_are_refused_before_anything_is_written() {
    unsafe {
        let set = good_set();
        let mut e = new_error();
        let mut k = [3.0; 17];
        assert_eq!(
            tsr_set_k(set, k.as_mut_ptr(), k.len(), &mut e),
            TSR_ERR_SIZE
        );
        assert!(message(&e).contains("18"), "{}", message(&e));
        assert_eq!(k, [3.0; 17]);
        let mut info = TsrSetInfo::default();
        assert_eq!(tsr_set_info_get(set, &mut info, &mut e), TSR_OK);
        let n = info.n_state_rows;
        let (mut a, mut b) = (vec![1.0; 6 * n], vec![1.0; n - 1]);
        let code = tsr_set_state_rows(
            set,
            a.as_mut_ptr(),
            a.len(),
            b.as_mut_ptr(),
            b.len(),
            &mut e,
        );
        assert_eq!(code, TSR_ERR_SIZE);
        assert!(a.iter().all(|&x| x == 1.0), "a untouched when b is short");
        let mut name = [0 as c_char; 4];
        let code = tsr_set_vehicle_name(set, name.as_mut_ptr(), name.len(), &mut e);
        assert_eq!(code, TSR_ERR_SIZE, "gao2014 needs 8 bytes");
        let mpc = tsr_mpc_new(set, null(), &mut e);
        let mut inputs = [5.0; 47];
        let mut states = [5.0; 102];
        let mut plan = empty_plan(&mut inputs, &mut states);
        let xi = [0.0, 13.9, 0.0, 0.0, 0.0, 0.0];
        let code = step(mpc, &xi, (null(), 0), (null(), 0), &mut plan, &mut e);
        assert_eq!(code, TSR_ERR_SIZE);
        assert!(message(&e).contains("out->inputs"), "{}", message(&e));
        assert!(inputs.iter().chain(&states).all(|&x| x == 5.0));
        // states may be left out, but not given short
        let mut inputs = [0.0; 48];
        let mut plan = empty_plan(&mut inputs, &mut states[..101]);
        let code = step(mpc, &xi, (null(), 0), (null(), 0), &mut plan, &mut e);
        assert_eq!(code, TSR_ERR_SIZE);
        plan.states = null_mut();
        plan.states_len = 0;
        let code = step(mpc, &xi, (null(), 0), (null(), 0), &mut plan, &mut e);
        assert_eq!(code, TSR_OK, "{}", message(&e));
        let code = step(mpc, &xi, (null(), 1 << 40), (null(), 0), &mut plan, &mut e);
        assert_eq!(code, TSR_ERR_SIZE);
        tsr_mpc_free(mpc);
        tsr_set_free(set);
    }
}

#[test]
fn bad_settings_are_refused_with_the_field() {
    unsafe {
        let set = good_set();
        let mut e = new_error();
        let mut s: TsrMpcSettings = std::mem::zeroed();
        assert_eq!(tsr_mpc_settings_preset(7, &mut s, &mut e), TSR_ERR_SETTINGS);
        assert_eq!(
            tsr_mpc_settings_preset(TSR_PRESET_TABLE2, &mut s, &mut e),
            TSR_OK
        );
        assert_eq!((s.hp, s.hc, s.hi), (12, 8, 2));
        let base = s;
        s.mode = 5;
        assert!(tsr_mpc_new(set, &s, &mut e).is_null());
        assert_eq!(e.code, TSR_ERR_SETTINGS);
        assert!(message(&e).contains("settings.mode"), "{}", message(&e));
        s = base;
        s.hc = s.hp + 1;
        assert!(tsr_mpc_new(set, &s, &mut e).is_null());
        assert!(message(&e).contains("Hc"), "{}", message(&e));
        s = base;
        s.lambda = f64::NAN;
        assert!(tsr_mpc_new(set, &s, &mut e).is_null());
        assert_eq!(e.code, TSR_ERR_NOT_FINITE);
        s = base;
        s.hp = usize::MAX;
        s.hc = 1;
        assert!(tsr_mpc_new(set, &s, &mut e).is_null());
        assert_eq!(e.code, TSR_ERR_SETTINGS);
        let mpc = tsr_mpc_new(set, &base, &mut e);
        assert!(!mpc.is_null());
        let r = [0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(
            tsr_mpc_set_reference(mpc, r.as_ptr(), &mut e),
            TSR_ERR_NOT_FINITE
        );
        assert_eq!(tsr_mpc_set_reference(mpc, null(), &mut e), TSR_OK);
        tsr_mpc_free(mpc);
        tsr_set_free(set);
        assert_eq!(
            CStr::from_ptr(tubesynth_runtime_c::tsr_status_name(TSR_ERR_SET)).to_str(),
            Ok("TSR_ERR_SET")
        );
    }
}

/// An observation at v̄ on f_d with w = 0, re-anchored (every condition holds).
fn calm_observation(set: *const TsrSet) -> TsrObservation {
    let xi = [0.0, 13.9, 0.0, 0.0, 0.0, 0.0];
    let mut next = [0.0; 6];
    let mut e = new_error();
    let code = unsafe {
        tsr_set_step_model(
            set,
            xi.as_ptr(),
            [0.0; 3].as_ptr(),
            0.0,
            next.as_mut_ptr(),
            &mut e,
        )
    };
    assert_eq!(code, TSR_OK, "{}", message(&e));
    TsrObservation {
        xi,
        u: [0.0; 3],
        xi_next: next,
        xi_bar: xi,
        u_bar: [0.0; 3],
        slack: 0.0,
        psi_dot_d: 0.0,
        reanchored: 1,
    }
}

fn blank_verdict() -> TsrVerdict {
    // every field set to something the monitor never writes
    let mut v: TsrVerdict = unsafe { std::mem::zeroed() };
    v.step = 77;
    v.gauge = -5.0;
    v
}

#[test]
fn the_monitor_refuses_null_handles_observations_and_outputs() {
    unsafe {
        tsr_monitor_free(null_mut());
        let mut e = new_error();
        assert!(tsr_monitor_new(null(), null(), &mut e).is_null());
        assert_eq!(e.code, TSR_ERR_NULL);
        assert!(message(&e).contains("set"), "{}", message(&e));
        assert_eq!(
            tsr_monitor_settings_default(null_mut(), &mut e),
            TSR_ERR_NULL
        );
        let set = good_set();
        let obs = calm_observation(set);
        let mut v = blank_verdict();
        let code = tsr_monitor_observe(null_mut(), &obs, &mut v, &mut e);
        assert_eq!(code, TSR_ERR_NULL);
        assert!(message(&e).contains("monitor"), "{}", message(&e));
        let monitor = tsr_monitor_new(set, null(), &mut e);
        assert!(!monitor.is_null(), "{}", message(&e));
        // the monitor keeps what it needs of the set
        tsr_set_free(set);
        let code = tsr_monitor_observe(monitor, null(), &mut v, &mut e);
        assert_eq!(code, TSR_ERR_NULL);
        assert!(message(&e).contains("observation"), "{}", message(&e));
        assert_eq!((v.step, v.gauge), (77, -5.0), "nothing written");
        let mut status: TsrMonitorStatus = std::mem::zeroed();
        let mut stats = TsrMonitorStats::default();
        assert_eq!(
            tsr_monitor_status_get(null(), &mut status, &mut e),
            TSR_ERR_NULL
        );
        assert_eq!(
            tsr_monitor_status_get(monitor, null_mut(), &mut e),
            TSR_ERR_NULL
        );
        assert_eq!(
            tsr_monitor_stats_get(null(), &mut stats, &mut e),
            TSR_ERR_NULL
        );
        assert_eq!(
            tsr_monitor_stats_get(monitor, null_mut(), &mut e),
            TSR_ERR_NULL
        );
        assert_eq!(tsr_monitor_reset(null_mut(), &mut e), TSR_ERR_NULL);
        // a refused observation was not counted
        assert_eq!(tsr_monitor_stats_get(monitor, &mut stats, &mut e), TSR_OK);
        assert_eq!(stats.steps, 0);
        // before any re-anchoring nothing is claimed
        assert_eq!(tsr_monitor_status_get(monitor, &mut status, &mut e), TSR_OK);
        assert_eq!(
            (status.guaranteed, status.reason, status.since),
            (0, TSR_VOID_NOT_ANCHORED, 0)
        );
        assert_eq!(
            CStr::from_ptr(status.reason_text.as_ptr()).to_str(),
            Ok("no re-anchoring yet")
        );
        // the verdict may be left out, and err too
        assert_eq!(
            tsr_monitor_observe(monitor, &obs, null_mut(), null_mut()),
            TSR_OK
        );
        assert_eq!(tsr_monitor_status_get(monitor, &mut status, &mut e), TSR_OK);
        assert_eq!((status.guaranteed, status.reason), (1, TSR_VOID_NONE));
        assert_eq!(status.reason_text[0], 0);
        assert_eq!(tsr_monitor_observe(monitor, &obs, &mut v, &mut e), TSR_OK);
        assert_eq!((v.step, v.guaranteed, v.in_z, v.failed), (1, 1, 1, 0));
        assert_eq!(tsr_monitor_reset(monitor, &mut e), TSR_OK);
        assert_eq!(tsr_monitor_stats_get(monitor, &mut stats, &mut e), TSR_OK);
        assert_eq!(stats, TsrMonitorStats::default());
        tsr_monitor_free(monitor);
    }
}

#[test]
fn the_monitor_refuses_nan_in_every_array_naming_the_field() {
    unsafe {
        let set = good_set();
        let mut e = new_error();
        let monitor = tsr_monitor_new(set, null(), &mut e);
        let good = calm_observation(set);
        let mut v = blank_verdict();
        type Poke = fn(&mut TsrObservation, f64);
        let fields: [(&str, Poke); 7] = [
            ("observation->xi[3]", |o, x| o.xi[3] = x),
            ("observation->u[2]", |o, x| o.u[2] = x),
            ("observation->xi_next[5]", |o, x| o.xi_next[5] = x),
            ("observation->xi_bar[0]", |o, x| o.xi_bar[0] = x),
            ("observation->u_bar[1]", |o, x| o.u_bar[1] = x),
            ("observation->slack", |o, x| o.slack = x),
            ("observation->psi_dot_d", |o, x| o.psi_dot_d = x),
        ];
        for (name, poke) in fields {
            for bad in [f64::NAN, f64::NEG_INFINITY] {
                let mut o = good;
                poke(&mut o, bad);
                let code = tsr_monitor_observe(monitor, &o, &mut v, &mut e);
                assert_eq!(code, TSR_ERR_NOT_FINITE, "{name}");
                assert!(message(&e).contains(name), "{name}: {}", message(&e));
            }
        }
        let mut o = good;
        o.reanchored = 2;
        let code = tsr_monitor_observe(monitor, &o, &mut v, &mut e);
        assert_eq!(code, TSR_ERR_INPUT);
        assert!(message(&e).contains("reanchored = 2"), "{}", message(&e));
        assert_eq!((v.step, v.gauge), (77, -5.0), "nothing written");
        let mut stats = TsrMonitorStats::default();
        tsr_monitor_stats_get(monitor, &mut stats, &mut e);
        assert_eq!(stats.steps, 0, "no refused observation was counted");
        tsr_monitor_free(monitor);
        tsr_set_free(set);
    }
}

#[test]
fn invalid_monitor_settings_are_refused_with_the_field() {
    unsafe {
        let set = good_set();
        let mut e = new_error();
        let mut base: TsrMonitorSettings = std::mem::zeroed();
        assert_eq!(tsr_monitor_settings_default(&mut base, &mut e), TSR_OK);
        assert_eq!((base.window, base.restart_on_containment), (200, 0));
        type Poke = fn(&mut TsrMonitorSettings);
        let cases: [(Poke, i32, &str); 7] = [
            (|s| s.window = 0, TSR_ERR_SETTINGS, "settings.window"),
            (
                |s| s.window = usize::MAX,
                TSR_ERR_SETTINGS,
                "settings.window",
            ),
            (
                |s| s.slack_tol = -1e-6,
                TSR_ERR_SETTINGS,
                "settings.slack_tol",
            ),
            (
                |s| s.input_tol = -0.5,
                TSR_ERR_SETTINGS,
                "settings.input_tol",
            ),
            (
                |s| s.nominal_tol = f64::NAN,
                TSR_ERR_NOT_FINITE,
                "settings.nominal_tol",
            ),
            (
                |s| s.model_tol = f64::INFINITY,
                TSR_ERR_NOT_FINITE,
                "settings.model_tol",
            ),
            (
                |s| s.restart_on_containment = -1,
                TSR_ERR_SETTINGS,
                "settings.restart_on_containment",
            ),
        ];
        for (poke, code, name) in cases {
            let mut s = base;
            poke(&mut s);
            assert!(tsr_monitor_new(set, &s, &mut e).is_null(), "{name}");
            assert_eq!(e.code, code, "{name}: {}", message(&e));
            assert!(message(&e).contains(name), "{name}: {}", message(&e));
        }
        let monitor = tsr_monitor_new(set, &base, &mut e);
        assert!(!monitor.is_null(), "{}", message(&e));
        tsr_monitor_free(monitor);
        tsr_set_free(set);
        assert_eq!(
            CStr::from_ptr(tubesynth_runtime_c::monitor::tsr_void_reason_name(
                TSR_VOID_DISTURBANCE_OUTSIDE
            ))
            .to_str(),
            Ok("disturbance_outside")
        );
    }
}
