//! The hand-written header against the Rust definitions: a C program prints every struct's
//! size and field offsets and every constant as the C compiler sees them, and each must equal
//! Rust's (the set, the MPC and the monitor's structs). A field added, moved or retyped on one side only fails here.

mod common;

use common::{compile, run, temp_dir, C99};
use std::mem::{offset_of, size_of};
use tubesynth_runtime_c::error as e;
use tubesynth_runtime_c::monitor as mon;
use tubesynth_runtime_c::mpc as m;
use tubesynth_runtime_c::{
    TsrError, TsrMonitorSettings, TsrMonitorStats, TsrMonitorStatus, TsrMpcSettings,
    TsrObservation, TsrObstacle, TsrPlan, TsrSetInfo, TsrVerdict,
};

#[test]
fn the_header_matches_the_rust_layout_and_constants() {
    let mut expected: Vec<(String, usize)> = Vec::new();
    let mut size = |c: &str, v: usize| expected.push((format!("sizeof({c})"), v));
    size("tsr_error", size_of::<TsrError>());
    size("tsr_set_info", size_of::<TsrSetInfo>());
    size("tsr_obstacle", size_of::<TsrObstacle>());
    size("tsr_mpc_settings", size_of::<TsrMpcSettings>());
    size("tsr_plan", size_of::<TsrPlan>());
    size("tsr_monitor_settings", size_of::<TsrMonitorSettings>());
    size("tsr_observation", size_of::<TsrObservation>());
    size("tsr_monitor_status", size_of::<TsrMonitorStatus>());
    size("tsr_verdict", size_of::<TsrVerdict>());
    size("tsr_monitor_stats", size_of::<TsrMonitorStats>());
    macro_rules! offsets {
        ($c:literal, $t:ty, $($f:ident),+) => {
            $(expected.push((format!("offsetof({}, {})", $c, stringify!($f)), offset_of!($t, $f)));)+
        };
    }
    offsets!("tsr_error", TsrError, code, message);
    offsets!(
        "tsr_set_info",
        TsrSetInfo,
        ts,
        v_nominal,
        mu,
        s_z,
        y_z,
        n_state_rows,
        n_z_rows,
        n_w_generators
    );
    offsets!("tsr_obstacle", TsrObstacle, s_o, y_o, a_o, b_o);
    offsets!(
        "tsr_mpc_settings",
        TsrMpcSettings,
        hp,
        hc,
        hi,
        q,
        r,
        s,
        lambda,
        has_reference,
        reference,
        max_obstacles,
        mode,
        max_sqp_iterations,
        sqp_tol,
        qp_max_iter,
        qp_solver,
        warm_start
    );
    offsets!(
        "tsr_plan",
        TsrPlan,
        inputs,
        inputs_len,
        states,
        states_len,
        hp,
        slack,
        cost,
        solve_time_s,
        status,
        qp_iterations,
        sqp_iterations,
        qp_resolves,
        reason
    );
    offsets!(
        "tsr_monitor_settings",
        TsrMonitorSettings,
        window,
        slack_tol,
        nominal_tol,
        model_tol,
        input_tol,
        restart_on_containment
    );
    offsets!(
        "tsr_observation",
        TsrObservation,
        xi,
        u,
        xi_next,
        xi_bar,
        u_bar,
        slack,
        psi_dot_d,
        reanchored
    );
    offsets!(
        "tsr_monitor_status",
        TsrMonitorStatus,
        guaranteed,
        since,
        reason,
        state,
        row,
        input,
        gauge,
        reason_text
    );
    offsets!(
        "tsr_verdict",
        TsrVerdict,
        step,
        guaranteed,
        in_z,
        soundness_failure,
        w,
        gauge,
        gauge_state,
        gauge_by_state,
        failed,
        status
    );
    offsets!(
        "tsr_monitor_stats",
        TsrMonitorStats,
        steps,
        guaranteed_steps,
        guaranteed_in_z,
        soundness_failures,
        in_z,
        reanchors,
        reason_counts,
        w_outside_by_state,
        max_gauge,
        window_max_gauge
    );
    let constants: &[(&str, i64)] = &[
        ("TSR_OK", e::TSR_OK.into()),
        ("TSR_ERR_NULL", e::TSR_ERR_NULL.into()),
        ("TSR_ERR_NOT_FINITE", e::TSR_ERR_NOT_FINITE.into()),
        ("TSR_ERR_SIZE", e::TSR_ERR_SIZE.into()),
        ("TSR_ERR_IO", e::TSR_ERR_IO.into()),
        ("TSR_ERR_SET", e::TSR_ERR_SET.into()),
        ("TSR_ERR_SETTINGS", e::TSR_ERR_SETTINGS.into()),
        ("TSR_ERR_INPUT", e::TSR_ERR_INPUT.into()),
        ("TSR_ERR_INTERNAL", e::TSR_ERR_INTERNAL.into()),
        ("TSR_ERROR_MESSAGE_LEN", e::TSR_ERROR_MESSAGE_LEN as i64),
        ("TSR_REASON_LEN", m::TSR_REASON_LEN as i64),
        ("TSR_PRESET_TABLE1", m::TSR_PRESET_TABLE1.into()),
        ("TSR_PRESET_TABLE2", m::TSR_PRESET_TABLE2.into()),
        ("TSR_MODE_RTI", m::TSR_MODE_RTI.into()),
        ("TSR_MODE_CONVERGED", m::TSR_MODE_CONVERGED.into()),
        ("TSR_QP_DUAL_ACTIVE_SET", m::TSR_QP_DUAL_ACTIVE_SET.into()),
        ("TSR_QP_CLARABEL", m::TSR_QP_CLARABEL.into()),
        ("TSR_WARM_SHIFTED", m::TSR_WARM_SHIFTED.into()),
        ("TSR_WARM_PREVIOUS", m::TSR_WARM_PREVIOUS.into()),
        ("TSR_WARM_COLD", m::TSR_WARM_COLD.into()),
        ("TSR_PLAN_RTI", m::TSR_PLAN_RTI.into()),
        ("TSR_PLAN_CONVERGED", m::TSR_PLAN_CONVERGED.into()),
        ("TSR_PLAN_NOT_CONVERGED", m::TSR_PLAN_NOT_CONVERGED.into()),
        ("TSR_PLAN_FALLBACK", m::TSR_PLAN_FALLBACK.into()),
        ("TSR_VOID_NONE", mon::TSR_VOID_NONE.into()),
        ("TSR_VOID_NOT_ANCHORED", mon::TSR_VOID_NOT_ANCHORED.into()),
        ("TSR_VOID_SLACK", mon::TSR_VOID_SLACK.into()),
        (
            "TSR_VOID_NOMINAL_OUTSIDE_TIGHTENED",
            mon::TSR_VOID_NOMINAL_OUTSIDE_TIGHTENED.into(),
        ),
        (
            "TSR_VOID_OUTSIDE_ENVELOPE",
            mon::TSR_VOID_OUTSIDE_ENVELOPE.into(),
        ),
        ("TSR_VOID_INPUT_CLIPPED", mon::TSR_VOID_INPUT_CLIPPED.into()),
        (
            "TSR_VOID_DISTURBANCE_OUTSIDE",
            mon::TSR_VOID_DISTURBANCE_OUTSIDE.into(),
        ),
        (
            "TSR_VOID_NOMINAL_OFF_MODEL",
            mon::TSR_VOID_NOMINAL_OFF_MODEL.into(),
        ),
        ("TSR_VOID_NO_MEMBER", mon::TSR_VOID_NO_MEMBER.into()),
        (
            "TSR_VOID_ERROR_OUTSIDE_Z",
            mon::TSR_VOID_ERROR_OUTSIDE_Z.into(),
        ),
        ("TSR_N_VOID_REASONS", mon::TSR_N_VOID_REASONS as i64),
        ("TSR_FAILED_SLACK", mon::TSR_FAILED_SLACK.into()),
        (
            "TSR_FAILED_NOMINAL_OUTSIDE",
            mon::TSR_FAILED_NOMINAL_OUTSIDE.into(),
        ),
        (
            "TSR_FAILED_OUTSIDE_ENVELOPE",
            mon::TSR_FAILED_OUTSIDE_ENVELOPE.into(),
        ),
        ("TSR_FAILED_CLIPPED", mon::TSR_FAILED_CLIPPED.into()),
        ("TSR_FAILED_DISTURBANCE", mon::TSR_FAILED_DISTURBANCE.into()),
        ("TSR_FAILED_OFF_MODEL", mon::TSR_FAILED_OFF_MODEL.into()),
        ("TSR_N_STATES", 6),
        ("TSR_N_INPUTS", 3),
    ];
    let mut src = String::from(
        "#include <stddef.h>\n#include <stdio.h>\n#include \"tubesynth_runtime.h\"\nint main(void) {\n",
    );
    for (expr, _) in &expected {
        src += &format!("    printf(\"%zu\\n\", (size_t){expr});\n");
    }
    for (name, _) in constants {
        src += &format!("    printf(\"%lld\\n\", (long long){name});\n");
    }
    src += "    return 0;\n}\n";
    let dir = temp_dir("layout");
    std::fs::write(dir.join("layout.c"), src).unwrap();
    let exe = dir.join("layout");
    compile("cc", C99, &[&dir.join("layout.c")], false, &exe);
    let (code, out, err) = run(&exe, &[]);
    assert_eq!(code, Some(0), "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), expected.len() + constants.len());
    for ((expr, v), line) in expected.iter().zip(&lines) {
        assert_eq!(
            line.parse::<usize>().unwrap(),
            *v,
            "{expr}: C {line}, Rust {v}"
        );
    }
    for ((name, v), line) in constants.iter().zip(&lines[expected.len()..]) {
        assert_eq!(
            line.parse::<i64>().unwrap(),
            *v,
            "{name}: C {line}, Rust {v}"
        );
    }
}
