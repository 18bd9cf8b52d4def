//! `Mpc`, the runtime's tube MPC on a `TubeSet`, and its `Plan`.

use crate::arrays::rows;
use crate::errors::{fixed, MpcError};
use crate::set::PyTubeSet;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;
use tubesynth_runtime::{
    Mpc, MpcSettings, Obstacle, Plan, PlanStatus, QpSolver, SqpMode, WarmStart,
};

pub(crate) fn mpc_err(m: String) -> PyErr {
    MpcError::new_err(m)
}

/// A nominal plan: `inputs` (Hp × 3), `states` (Hp+1 × 6), the slack ε, the status, and the
/// step's time.
#[pyclass(name = "Plan", module = "tubesynth", frozen)]
pub struct PyPlan {
    pub(crate) plan: Plan,
}

#[pymethods]
impl PyPlan {
    /// ū_0 … ū_{Hp−1} (Hp × 3).
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let r: Vec<Vec<f64>> = self.plan.inputs.iter().map(|u| u.to_vec()).collect();
        rows(py, &r, 3)
    }
    /// ξ̄_0 … ξ̄_Hp (Hp+1 × 6).
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let r: Vec<Vec<f64>> = self.plan.states.iter().map(|x| x.to_vec()).collect();
        rows(py, &r, 6)
    }
    /// The slack ε ≥ 0 (0 when every soft constraint holds).
    #[getter]
    fn slack(&self) -> f64 {
        self.plan.slack
    }
    /// "rti", "converged", "not_converged" or "fallback" (see `reason`).
    #[getter]
    fn status(&self) -> &'static str {
        match self.plan.status {
            PlanStatus::RealTimeIteration => "rti",
            PlanStatus::Converged => "converged",
            PlanStatus::NotConverged => "not_converged",
            PlanStatus::Fallback(_) => "fallback",
        }
    }
    /// Why the QP failed, for a fallback plan; None otherwise.
    #[getter]
    fn reason(&self) -> Option<String> {
        match &self.plan.status {
            PlanStatus::Fallback(why) => Some(why.clone()),
            _ => None,
        }
    }
    /// The step's wall-clock time, s (inside the runtime).
    #[getter]
    fn solve_time(&self) -> f64 {
        self.plan.solve_time.as_secs_f64()
    }
    /// The cost of (37) on the nonlinear prediction, λε included.
    #[getter]
    fn cost(&self) -> f64 {
        self.plan.cost
    }
    /// QPs solved.
    #[getter]
    fn sqp_iterations(&self) -> usize {
        self.plan.sqp_iterations
    }
    /// Inner QP iterations, summed.
    #[getter]
    fn qp_iterations(&self) -> u32 {
        self.plan.qp_iterations
    }
    /// QPs the active-set solver handed to Clarabel.
    #[getter]
    fn qp_resolves(&self) -> u32 {
        self.plan.qp_resolves
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan(hp={}, status={:?}, slack={:.3e}, cost={:.6e}, solve_time={:.3e})",
            self.plan.inputs.len(),
            self.status(),
            self.plan.slack,
            self.plan.cost,
            self.plan.solve_time.as_secs_f64()
        )
    }
}

/// The tube MPC (37) on a checked set: `Mpc(set, preset="table1", **overrides)`.
#[pyclass(name = "Mpc", module = "tubesynth", frozen)]
pub struct PyMpc {
    mpc: Mutex<Mpc>,
}

fn vector_of(v: &Bound<'_, PyAny>, key: &str) -> PyResult<Vec<f64>> {
    v.extract::<Vec<f64>>()
        .map_err(|_| mpc_err(format!("{key} must be a sequence of numbers")))
}

/// The preset with `overrides` applied; unknown keys and bad values are refused by name.
pub(crate) fn settings_of(
    preset: &str,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<MpcSettings> {
    let mut s = match preset {
        "table1" => MpcSettings::default(),
        "table2" => MpcSettings::table2(),
        other => {
            return Err(mpc_err(format!(
                "preset must be \"table1\" or \"table2\", is {other:?}"
            )))
        }
    };
    let Some(overrides) = overrides else {
        return Ok(s);
    };
    for (k, v) in overrides.iter() {
        let key: String = k.extract()?;
        let num = |v: &Bound<'_, PyAny>| -> PyResult<f64> {
            v.extract::<f64>()
                .map_err(|_| mpc_err(format!("{key} must be a number")))
        };
        let count = |v: &Bound<'_, PyAny>| -> PyResult<usize> {
            v.extract::<usize>()
                .map_err(|_| mpc_err(format!("{key} must be a non-negative integer")))
        };
        let word = |v: &Bound<'_, PyAny>| -> PyResult<String> {
            v.extract::<String>()
                .map_err(|_| mpc_err(format!("{key} must be a string")))
        };
        match key.as_str() {
            "hp" => s.hp = count(&v)?,
            "hc" => s.hc = count(&v)?,
            "hi" => s.hi = count(&v)?,
            "q" => s.q = fixed::<6>(&vector_of(&v, "q")?, "q", mpc_err)?,
            "r" => s.r = fixed::<3>(&vector_of(&v, "r")?, "r", mpc_err)?,
            "s" => s.s = fixed::<3>(&vector_of(&v, "s")?, "s", mpc_err)?,
            "lambda" | "lambda_" => s.lambda = num(&v)?,
            "reference" => {
                s.reference = if v.is_none() {
                    None
                } else {
                    Some(fixed::<6>(
                        &vector_of(&v, "reference")?,
                        "reference",
                        mpc_err,
                    )?)
                }
            }
            "max_obstacles" => s.max_obstacles = count(&v)?,
            "max_sqp_iterations" => s.max_sqp_iterations = count(&v)?,
            "sqp_tol" => s.sqp_tol = num(&v)?,
            "qp_max_iter" => {
                s.qp_max_iter = v
                    .extract::<u32>()
                    .map_err(|_| mpc_err("qp_max_iter must be a non-negative integer".into()))?
            }
            "mode" => {
                s.mode = match word(&v)?.as_str() {
                    "rti" => SqpMode::RealTime,
                    "converged" => SqpMode::Converged,
                    m => {
                        return Err(mpc_err(format!(
                            "mode must be \"rti\" or \"converged\", is {m:?}"
                        )))
                    }
                }
            }
            "qp_solver" => {
                s.qp_solver = match word(&v)?.as_str() {
                    "dual_active_set" => QpSolver::DualActiveSet,
                    "clarabel" => QpSolver::Clarabel,
                    m => {
                        return Err(mpc_err(format!(
                            "qp_solver must be \"dual_active_set\" or \"clarabel\", is {m:?}"
                        )))
                    }
                }
            }
            "warm_start" => {
                s.warm_start = match word(&v)?.as_str() {
                    "shifted" => WarmStart::Shifted,
                    "previous" => WarmStart::Previous,
                    "cold" => WarmStart::Cold,
                    m => {
                        return Err(mpc_err(format!(
                            "warm_start must be \"shifted\", \"previous\" or \"cold\", is {m:?}"
                        )))
                    }
                }
            }
            other => return Err(mpc_err(format!("unknown MPC setting {other:?}"))),
        }
    }
    s.validate().map_err(|e| mpc_err(e.to_string()))?;
    Ok(s)
}

pub(crate) fn obstacles_of(obstacles: Option<Vec<Vec<f64>>>) -> PyResult<Vec<Obstacle>> {
    obstacles
        .unwrap_or_default()
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let [s_o, y_o, a_o, b_o] =
                fixed::<4>(o, &format!("obstacles[{i}] (s_o, y_o, a_o, b_o)"), mpc_err)?;
            Ok(Obstacle { s_o, y_o, a_o, b_o })
        })
        .collect()
}

#[pymethods]
impl PyMpc {
    #[new]
    #[pyo3(signature = (set, preset = "table1", **overrides))]
    fn new(set: &PyTubeSet, preset: &str, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let settings = settings_of(preset, overrides)?;
        let mpc = Mpc::new(set.set.clone(), settings).map_err(|e| mpc_err(e.to_string()))?;
        Ok(Self {
            mpc: Mutex::new(mpc),
        })
    }

    /// Plan from `xi0` with the previously applied input `u_prev`, obstacles
    /// `[(s_o, y_o, a_o, b_o), …]` and the road's heading-rate preview ψ̇_d per step.
    #[pyo3(signature = (xi0, u_prev, obstacles = None, preview = None))]
    fn step(
        &self,
        py: Python<'_>,
        xi0: Vec<f64>,
        u_prev: Vec<f64>,
        obstacles: Option<Vec<Vec<f64>>>,
        preview: Option<Vec<f64>>,
    ) -> PyResult<PyPlan> {
        let xi0 = fixed::<6>(&xi0, "xi0", mpc_err)?;
        let u_prev = fixed::<3>(&u_prev, "u_prev", mpc_err)?;
        let obstacles = obstacles_of(obstacles)?;
        let preview = preview.unwrap_or_default();
        // the lock is taken without the GIL, so a thread waiting for it never blocks Python
        let plan = py
            .detach(|| {
                let mut mpc = self.mpc.lock().unwrap_or_else(|p| p.into_inner());
                mpc.step(&xi0, &u_prev, &obstacles, &preview)
            })
            .map_err(|e| mpc_err(e.to_string()))?;
        Ok(PyPlan { plan })
    }

    /// Forget the previous plan: the next step starts cold.
    fn reset(&self) {
        self.mpc.lock().unwrap_or_else(|p| p.into_inner()).reset();
    }

    /// Track `reference` (6 numbers) from the next step on; None: (0, v̄, 0, 0, 0, 0).
    #[pyo3(signature = (reference = None))]
    fn set_reference(&self, reference: Option<Vec<f64>>) -> PyResult<()> {
        let r = reference
            .map(|r| fixed::<6>(&r, "reference", mpc_err))
            .transpose()?;
        self.mpc
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .set_reference(r)
            .map_err(|e| mpc_err(e.to_string()))
    }

    /// The prediction horizon Hp.
    #[getter]
    fn hp(&self) -> usize {
        self.mpc
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .settings()
            .hp
    }

    fn __repr__(&self) -> String {
        let m = self.mpc.lock().unwrap_or_else(|p| p.into_inner());
        let s = m.settings();
        format!(
            "Mpc(hp={}, hc={}, hi={}, mode={:?}, qp_solver={:?})",
            s.hp, s.hc, s.hi, s.mode, s.qp_solver
        )
    }
}
