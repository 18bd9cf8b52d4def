//! `tsr_mpc`: the runtime's tube MPC behind a handle, its settings as a C struct with the
//! paper's two presets, and a step that writes the plan into the caller's buffers.

use crate::args::{array, finite, handle, handle_mut, out, slice};
use crate::error::{
    guard, guard_status, write_c_string, Failure, TsrError, TSR_ERR_INPUT, TSR_ERR_SETTINGS,
    TSR_ERR_SIZE,
};
use crate::set::TsrSet;
use std::ffi::c_char;
use tubesynth_runtime::{
    Mpc, MpcError, MpcSettings, Obstacle, PlanStatus, QpSolver, SqpMode, WarmStart,
};

/// Preset: the paper's simulation (Table 1).
pub const TSR_PRESET_TABLE1: i32 = 0;
/// Preset: the paper's experiment (Table 2).
pub const TSR_PRESET_TABLE2: i32 = 1;
/// One QP per step.
pub const TSR_MODE_RTI: i32 = 0;
/// SQP to convergence.
pub const TSR_MODE_CONVERGED: i32 = 1;
/// The dual active-set QP solver (the default).
pub const TSR_QP_DUAL_ACTIVE_SET: i32 = 0;
/// Clarabel.
pub const TSR_QP_CLARABEL: i32 = 1;
/// Warm start from the shifted previous active set (the default).
pub const TSR_WARM_SHIFTED: i32 = 0;
/// Warm start from the previous active set, row for row.
pub const TSR_WARM_PREVIOUS: i32 = 1;
/// No warm start.
pub const TSR_WARM_COLD: i32 = 2;
/// Plan status: one real-time iteration.
pub const TSR_PLAN_RTI: i32 = 0;
/// Plan status: SQP converged.
pub const TSR_PLAN_CONVERGED: i32 = 1;
/// Plan status: SQP hit its limit.
pub const TSR_PLAN_NOT_CONVERGED: i32 = 2;
/// Plan status: the QP failed and the shifted previous plan is returned.
pub const TSR_PLAN_FALLBACK: i32 = 3;
/// Bytes of `tsr_plan::reason`.
pub const TSR_REASON_LEN: usize = 160;

/// A tube MPC (C: opaque `tsr_mpc`).
pub struct TsrMpc {
    pub(crate) mpc: Mpc,
}

/// MPC settings (C: `tsr_mpc_settings`); the fields of [`MpcSettings`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TsrMpcSettings {
    /// Hp.
    pub hp: usize,
    /// Hc.
    pub hc: usize,
    /// Hi.
    pub hi: usize,
    /// diag(Q).
    pub q: [f64; 6],
    /// diag(R).
    pub r: [f64; 3],
    /// diag(S).
    pub s: [f64; 3],
    /// λ.
    pub lambda: f64,
    /// 1: track `reference`; 0: (0, v̄, 0, 0, 0, 0).
    pub has_reference: i32,
    /// ξ_ref.
    pub reference: [f64; 6],
    /// Obstacle slots.
    pub max_obstacles: usize,
    /// `TSR_MODE_*`.
    pub mode: i32,
    /// Converged mode's limit.
    pub max_sqp_iterations: usize,
    /// Converged mode's tolerance.
    pub sqp_tol: f64,
    /// Clarabel's limit per QP.
    pub qp_max_iter: u32,
    /// `TSR_QP_*`.
    pub qp_solver: i32,
    /// `TSR_WARM_*`.
    pub warm_start: i32,
}

/// A plan in the caller's buffers (C: `tsr_plan`).
#[repr(C)]
pub struct TsrPlan {
    /// ū_0 … ū_{Hp−1}, 3 × Hp.
    pub inputs: *mut f64,
    /// Its length.
    pub inputs_len: usize,
    /// ξ̄_0 … ξ̄_Hp, 6 × (Hp + 1), or NULL.
    pub states: *mut f64,
    /// Its length.
    pub states_len: usize,
    /// Hp.
    pub hp: usize,
    /// ε.
    pub slack: f64,
    /// Cost of (37).
    pub cost: f64,
    /// Wall-clock time of the step, s.
    pub solve_time_s: f64,
    /// `TSR_PLAN_*`.
    pub status: i32,
    /// Interior-point iterations.
    pub qp_iterations: u32,
    /// QPs solved.
    pub sqp_iterations: u32,
    /// QPs re-solved by Clarabel.
    pub qp_resolves: u32,
    /// Why, for a fallback.
    pub reason: [c_char; TSR_REASON_LEN],
}

impl From<&MpcSettings> for TsrMpcSettings {
    fn from(s: &MpcSettings) -> Self {
        Self {
            hp: s.hp,
            hc: s.hc,
            hi: s.hi,
            q: s.q,
            r: s.r,
            s: s.s,
            lambda: s.lambda,
            has_reference: i32::from(s.reference.is_some()),
            reference: s.reference.unwrap_or([0.0; 6]),
            max_obstacles: s.max_obstacles,
            mode: match s.mode {
                SqpMode::RealTime => TSR_MODE_RTI,
                SqpMode::Converged => TSR_MODE_CONVERGED,
            },
            max_sqp_iterations: s.max_sqp_iterations,
            sqp_tol: s.sqp_tol,
            qp_max_iter: s.qp_max_iter,
            qp_solver: match s.qp_solver {
                QpSolver::DualActiveSet => TSR_QP_DUAL_ACTIVE_SET,
                QpSolver::Clarabel => TSR_QP_CLARABEL,
            },
            warm_start: match s.warm_start {
                WarmStart::Shifted => TSR_WARM_SHIFTED,
                WarmStart::Previous => TSR_WARM_PREVIOUS,
                WarmStart::Cold => TSR_WARM_COLD,
            },
        }
    }
}

impl TryFrom<&TsrMpcSettings> for MpcSettings {
    type Error = Failure;

    /// The settings, refused when an enum value is unknown, a number is not finite, or
    /// [`MpcSettings::validate`] fails.
    fn try_from(c: &TsrMpcSettings) -> Result<Self, Failure> {
        let bad = |field: &str, v: i32| {
            Failure::new(
                TSR_ERR_SETTINGS,
                format!("settings.{field} = {v} is not a known value"),
            )
        };
        let reference = match c.has_reference {
            0 => None,
            1 => Some(c.reference),
            v => return Err(bad("has_reference", v)),
        };
        let numbers = [&c.q[..], &c.r, &c.s, &[c.lambda, c.sqp_tol]].concat();
        finite(&numbers, "settings (q, r, s, lambda, sqp_tol)")?;
        let s = MpcSettings {
            hp: c.hp,
            hc: c.hc,
            hi: c.hi,
            q: c.q,
            r: c.r,
            s: c.s,
            lambda: c.lambda,
            reference,
            max_obstacles: c.max_obstacles,
            mode: match c.mode {
                TSR_MODE_RTI => SqpMode::RealTime,
                TSR_MODE_CONVERGED => SqpMode::Converged,
                v => return Err(bad("mode", v)),
            },
            max_sqp_iterations: c.max_sqp_iterations,
            sqp_tol: c.sqp_tol,
            qp_max_iter: c.qp_max_iter,
            qp_solver: match c.qp_solver {
                TSR_QP_DUAL_ACTIVE_SET => QpSolver::DualActiveSet,
                TSR_QP_CLARABEL => QpSolver::Clarabel,
                v => return Err(bad("qp_solver", v)),
            },
            warm_start: match c.warm_start {
                TSR_WARM_SHIFTED => WarmStart::Shifted,
                TSR_WARM_PREVIOUS => WarmStart::Previous,
                TSR_WARM_COLD => WarmStart::Cold,
                v => return Err(bad("warm_start", v)),
            },
        };
        // horizons so large that the QP could not be allocated are a caller's mistake
        if s.hp > 10_000 || s.max_obstacles > 1_000 {
            return Err(Failure::new(
                TSR_ERR_SETTINGS,
                format!(
                    "settings: Hp = {} and max_obstacles = {} exceed 10000 and 1000",
                    s.hp, s.max_obstacles
                ),
            ));
        }
        s.validate().map_err(mpc_failure)?;
        Ok(s)
    }
}

fn mpc_failure(e: MpcError) -> Failure {
    let code = match e {
        MpcError::Settings(_) => TSR_ERR_SETTINGS,
        MpcError::Input(_) => TSR_ERR_INPUT,
    };
    Failure::new(code, e.to_string())
}

/// Fill `out` with a preset.
///
/// # Safety
/// `out` NULL or writable; `err` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tsr_mpc_settings_preset(
    preset: i32,
    out_settings: *mut TsrMpcSettings,
    err: *mut TsrError,
) -> i32 {
    guard_status(err, || {
        let s = match preset {
            TSR_PRESET_TABLE1 => MpcSettings::default(),
            TSR_PRESET_TABLE2 => MpcSettings::table2(),
            v => {
                return Err(Failure::new(
                    TSR_ERR_SETTINGS,
                    format!("preset {v} is not TSR_PRESET_TABLE1 or TSR_PRESET_TABLE2"),
                ))
            }
        };
        *handle_mut(out_settings, "out")? = TsrMpcSettings::from(&s);
        Ok(())
    })
}

/// A controller on a copy of `set`; `settings` NULL: Table 1.
///
/// # Safety
/// `set` NULL or from `tsr_set_load`; `settings` NULL or readable; `err` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tsr_mpc_new(
    set: *const TsrSet,
    settings: *const TsrMpcSettings,
    err: *mut TsrError,
) -> *mut TsrMpc {
    guard(err, std::ptr::null_mut(), || {
        let set = handle(set, "set")?;
        let settings = match settings.as_ref() {
            None => MpcSettings::default(),
            Some(c) => MpcSettings::try_from(c)?,
        };
        let mpc = Mpc::new(set.set.clone(), settings).map_err(mpc_failure)?;
        Ok(Box::into_raw(Box::new(TsrMpc { mpc })))
    })
    .0
}

/// Free a controller; NULL is a no-op.
///
/// # Safety
/// `mpc` NULL or from [`tsr_mpc_new`] and not freed before.
#[no_mangle]
pub unsafe extern "C" fn tsr_mpc_free(mpc: *mut TsrMpc) {
    if !mpc.is_null() {
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| drop(Box::from_raw(mpc))));
    }
}

/// Hp.
///
/// # Safety
/// Pointers NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn tsr_mpc_horizon(
    mpc: *const TsrMpc,
    hp: *mut usize,
    err: *mut TsrError,
) -> i32 {
    guard_status(err, || {
        let mpc = handle(mpc, "mpc")?;
        *handle_mut(hp, "hp")? = mpc.mpc.settings().hp;
        Ok(())
    })
}

unsafe fn step(
    mpc: *mut TsrMpc,
    (xi0, u_prev): (*const f64, *const f64),
    (obs, n_obs): (*const TsrObstacle, usize),
    (preview, n_preview): (*const f64, usize),
    plan: *mut TsrPlan,
) -> Result<(), Failure> {
    let mpc = &mut handle_mut(mpc, "mpc")?.mpc;
    let (xi0, u_prev) = (array::<6>(xi0, "xi0")?, array::<3>(u_prev, "u_prev")?);
    let obs = slice(obs, n_obs, "obs")?;
    let preview = slice(preview, n_preview, "preview")?;
    finite(preview, "preview")?;
    let obstacles: Vec<Obstacle> = obs
        .iter()
        .enumerate()
        .map(|(i, o)| {
            finite(
                &[o.s_o, o.y_o, o.a_o, o.b_o],
                &format!("obs[{i}] (s_o, y_o, a_o, b_o)"),
            )?;
            Ok(Obstacle {
                s_o: o.s_o,
                y_o: o.y_o,
                a_o: o.a_o,
                b_o: o.b_o,
            })
        })
        .collect::<Result<_, Failure>>()?;
    let plan = handle_mut(plan, "out")?;
    let hp = mpc.settings().hp;
    // both buffers are checked before the step, so a refused call changes nothing
    let inputs = out(plan.inputs, plan.inputs_len, 3 * hp, "out->inputs")?;
    let states = if plan.states.is_null() && plan.states_len == 0 {
        None
    } else {
        Some(out(
            plan.states,
            plan.states_len,
            6 * (hp + 1),
            "out->states",
        )?)
    };
    let p = mpc
        .step(&xi0, &u_prev, &obstacles, preview)
        .map_err(mpc_failure)?;
    if p.inputs.len() != hp || p.states.len() != hp + 1 {
        return Err(Failure::new(
            TSR_ERR_SIZE,
            "the plan's length differs from Hp (a defect: please report)",
        ));
    }
    inputs.copy_from_slice(&p.inputs.concat());
    if let Some(states) = states {
        states.copy_from_slice(&p.states.concat());
    }
    plan.hp = hp;
    plan.slack = p.slack;
    plan.cost = p.cost;
    plan.solve_time_s = p.solve_time.as_secs_f64();
    plan.qp_iterations = p.qp_iterations;
    plan.sqp_iterations = u32::try_from(p.sqp_iterations).unwrap_or(u32::MAX);
    plan.qp_resolves = p.qp_resolves;
    let (status, reason) = match &p.status {
        PlanStatus::RealTimeIteration => (TSR_PLAN_RTI, ""),
        PlanStatus::Converged => (TSR_PLAN_CONVERGED, ""),
        PlanStatus::NotConverged => (TSR_PLAN_NOT_CONVERGED, ""),
        PlanStatus::Fallback(why) => (TSR_PLAN_FALLBACK, why.as_str()),
    };
    plan.status = status;
    write_c_string(reason, &mut plan.reason);
    Ok(())
}

/// An obstacle ellipse (C: `tsr_obstacle`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TsrObstacle {
    /// Centre along the road, m.
    pub s_o: f64,
    /// Centre across the road, m.
    pub y_o: f64,
    /// Semi-axis along, m.
    pub a_o: f64,
    /// Semi-axis across, m.
    pub b_o: f64,
}

/// Plan one step.
///
/// # Safety
/// `xi0` 6 and `u_prev` 3 doubles; `obs` `n_obs` obstacles and `preview` `n_preview` doubles
/// (either NULL when its count is 0); `out`'s buffers as their lengths say.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn tsr_mpc_step(
    mpc: *mut TsrMpc,
    xi0: *const f64,
    u_prev: *const f64,
    obs: *const TsrObstacle,
    n_obs: usize,
    preview: *const f64,
    n_preview: usize,
    out_plan: *mut TsrPlan,
    err: *mut TsrError,
) -> i32 {
    guard_status(err, || {
        step(
            mpc,
            (xi0, u_prev),
            (obs, n_obs),
            (preview, n_preview),
            out_plan,
        )
    })
}

/// Forget the previous plan.
///
/// # Safety
/// Pointers NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn tsr_mpc_reset(mpc: *mut TsrMpc, err: *mut TsrError) -> i32 {
    guard_status(err, || {
        handle_mut(mpc, "mpc")?.mpc.reset();
        Ok(())
    })
}

/// Track `reference` (6 doubles, or NULL for (0, v̄, 0, 0, 0, 0)) from the next step on.
///
/// # Safety
/// Pointers NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn tsr_mpc_set_reference(
    mpc: *mut TsrMpc,
    reference: *const f64,
    err: *mut TsrError,
) -> i32 {
    guard_status(err, || {
        let mpc = &mut handle_mut(mpc, "mpc")?.mpc;
        let r = if reference.is_null() {
            None
        } else {
            Some(array::<6>(reference, "reference")?)
        };
        mpc.set_reference(r).map_err(mpc_failure)
    })
}
