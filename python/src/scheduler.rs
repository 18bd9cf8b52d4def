//! `Scheduler`: the runtime's scheduler over a `TubeFamily` — one prebuilt MPC and one
//! monitor per member, the selection rule at every re-plan, ξ̄ := ξ on a switch
//! (runtime/src/family/scheduler.rs).

use crate::arrays::vector;
use crate::errors::fixed;
use crate::family::PyTubeFamily;
use crate::monitor::{
    monitor_err, stats_dict, ObservationArgs, PyMonitorStatus, PyVerdict, RowNames, SettingsArgs,
};
use crate::mpc::{mpc_err, obstacles_of, settings_of, PyPlan};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Mutex, MutexGuard};
use tubesynth_runtime::{MemberId, Schedule, Scheduler};

/// The runtime's scheduler and the member whose monitor observes (the runtime's rule: the
/// active member, or while none is active the last one), for the names of its rows.
struct State {
    scheduler: Scheduler,
    watched: MemberId,
}

/// What the scheduler did at a step, and the plan.
#[pyclass(name = "ScheduledPlan", module = "tubesynth", frozen)]
pub struct PyScheduledPlan {
    /// "kept", "switched" or "no_member".
    #[pyo3(get)]
    kind: &'static str,
    /// The active member before the step (None at the first choice, or while none was).
    #[pyo3(get)]
    from_: Option<MemberId>,
    /// The active member after it (None with "no_member").
    #[pyo3(get)]
    to: Option<MemberId>,
    /// The active member's plan (None with "no_member": the caller must fall back, e.g. to
    /// `plan_without_member`).
    #[pyo3(get)]
    plan: Option<Py<PyPlan>>,
    xi_bar: [f64; 6],
}

#[pymethods]
impl PyScheduledPlan {
    /// ξ̄ after the step: re-anchored to ξ on a switch, the argument otherwise. Plan from it,
    /// apply u = ū + K (ξ − ξ̄) with the member's K, and observe with it.
    #[getter]
    fn xi_bar<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.xi_bar)
    }

    fn __repr__(&self) -> String {
        format!(
            "ScheduledPlan(kind={:?}, from_={:?}, to={:?})",
            self.kind, self.from_, self.to
        )
    }
}

/// The scheduler over a family: `Scheduler(family, preset="table1", **mpc_overrides)`, the
/// overrides being `Mpc`'s.
#[pyclass(name = "Scheduler", module = "tubesynth", frozen)]
pub struct PyScheduler {
    state: Mutex<State>,
    family: Py<PyTubeFamily>,
    names: Vec<RowNames>,
}

fn lock(m: &Mutex<State>) -> MutexGuard<'_, State> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

fn state_of(xi: Vec<f64>, what: &str) -> PyResult<[f64; 6]> {
    fixed::<6>(&xi, what, mpc_err)
}

fn mu_hat_of(mu_hat: f64) -> PyResult<f64> {
    if !mu_hat.is_finite() {
        return Err(mpc_err(format!("mu_hat is {mu_hat} (must be finite)")));
    }
    Ok(mu_hat)
}

#[pymethods]
impl PyScheduler {
    #[new]
    #[pyo3(signature = (family, preset = "table1", **overrides))]
    fn new(
        family: Bound<'_, PyTubeFamily>,
        preset: &str,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let settings = settings_of(preset, overrides)?;
        let f = family.get();
        let names = f.family.members().iter().map(RowNames::of).collect();
        let scheduler =
            Scheduler::new(f.family.clone(), settings).map_err(|e| mpc_err(e.to_string()))?;
        Ok(Self {
            state: Mutex::new(State {
                scheduler,
                watched: 0,
            }),
            family: family.unbind(),
            names,
        })
    }

    /// Choose the member for (ξ, μ̂), re-anchor ξ̄ to ξ on a switch, and plan from ξ̄ with the
    /// chosen member's controller; obstacles `[(s_o, y_o, a_o, b_o), …]` and the heading-rate
    /// preview as `Mpc.step`.
    #[pyo3(signature = (xi, xi_bar, mu_hat, u_prev, obstacles = None, preview = None))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        py: Python<'_>,
        xi: Vec<f64>,
        xi_bar: Vec<f64>,
        mu_hat: f64,
        u_prev: Vec<f64>,
        obstacles: Option<Vec<Vec<f64>>>,
        preview: Option<Vec<f64>>,
    ) -> PyResult<PyScheduledPlan> {
        let xi = state_of(xi, "xi")?;
        let mut xi_bar = state_of(xi_bar, "xi_bar")?;
        let mu_hat = mu_hat_of(mu_hat)?;
        let u_prev = fixed::<3>(&u_prev, "u_prev", mpc_err)?;
        let obstacles = obstacles_of(obstacles)?;
        let preview = preview.unwrap_or_default();
        // the lock is taken without the GIL, so a thread waiting for it never blocks Python
        let (from, sp) = py
            .detach(|| {
                let mut s = lock(&self.state);
                let from = s.scheduler.current();
                let sp =
                    s.scheduler
                        .step(&xi, &mut xi_bar, mu_hat, &u_prev, &obstacles, &preview)?;
                if let Some(c) = s.scheduler.current() {
                    s.watched = c;
                }
                Ok((from, sp))
            })
            .map_err(|e: tubesynth_runtime::MpcError| mpc_err(e.to_string()))?;
        let (kind, to) = match sp.schedule {
            Schedule::Kept(id) => ("kept", Some(id)),
            Schedule::Switched { to, .. } => ("switched", Some(to)),
            Schedule::NoMember => ("no_member", None),
        };
        let plan = sp
            .plan
            .map(|plan| Py::new(py, PyPlan { plan }))
            .transpose()?;
        Ok(PyScheduledPlan {
            kind,
            from_: from,
            to,
            plan,
            xi_bar,
        })
    }

    /// After "no_member", for a caller that must keep driving: plan from ξ with the nearest
    /// member's controller; `(member, plan)`. Nothing is guaranteed, and the next member the
    /// rule selects is entered by a switch.
    #[pyo3(signature = (xi, mu_hat, u_prev, obstacles = None, preview = None))]
    fn plan_without_member(
        &self,
        py: Python<'_>,
        xi: Vec<f64>,
        mu_hat: f64,
        u_prev: Vec<f64>,
        obstacles: Option<Vec<Vec<f64>>>,
        preview: Option<Vec<f64>>,
    ) -> PyResult<(MemberId, PyPlan)> {
        let xi = state_of(xi, "xi")?;
        let mu_hat = mu_hat_of(mu_hat)?;
        let u_prev = fixed::<3>(&u_prev, "u_prev", mpc_err)?;
        let obstacles = obstacles_of(obstacles)?;
        let preview = preview.unwrap_or_default();
        let (j, plan) = py
            .detach(|| {
                let mut s = lock(&self.state);
                let r = s
                    .scheduler
                    .plan_without_member(&xi, mu_hat, &u_prev, &obstacles, &preview)?;
                s.watched = r.0;
                Ok(r)
            })
            .map_err(|e: tubesynth_runtime::MpcError| mpc_err(e.to_string()))?;
        Ok((j, PyPlan { plan }))
    }

    /// Feed the active member's monitor with step k, as `Monitor.observe`: re-anchored when the
    /// member changed since the last observation, voided ("no_member") while none applies.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (xi, u, xi_next, xi_bar, u_bar, slack = None, psi_dot_d = None, reanchored = None))]
    fn observe(
        &self,
        xi: &Bound<'_, PyAny>,
        u: &Bound<'_, PyAny>,
        xi_next: &Bound<'_, PyAny>,
        xi_bar: &Bound<'_, PyAny>,
        u_bar: &Bound<'_, PyAny>,
        slack: Option<&Bound<'_, PyAny>>,
        psi_dot_d: Option<&Bound<'_, PyAny>>,
        reanchored: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyVerdict> {
        let o = ObservationArgs {
            xi,
            u,
            xi_next,
            xi_bar,
            u_bar,
            slack,
            psi_dot_d,
            reanchored,
        }
        .parse()?;
        // with the GIL, as `Monitor.observe` (microseconds); the lock waits only for a step of
        // the same scheduler in another thread
        let mut s = lock(&self.state);
        if let Some(c) = s.scheduler.current() {
            s.watched = c;
        }
        let v = s
            .scheduler
            .observe(&o)
            .map_err(|e| monitor_err(e.to_string()))?;
        Ok(PyVerdict::new(v, &self.names[s.watched]))
    }

    /// The status of the watched member's monitor (the active one, or the last one).
    #[getter]
    fn status(&self) -> PyMonitorStatus {
        let s = lock(&self.state);
        PyMonitorStatus::new(&s.scheduler.monitor().status(), &self.names[s.watched])
    }

    /// Every member's monitor counts, summed, as `Monitor.stats()`.
    fn monitor_stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = lock(&self.state).scheduler.monitor_stats();
        stats_dict(py, &s)
    }

    /// Rebuild every member's monitor with these settings (`Monitor`'s; their counts start
    /// again).
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (window = None, slack_tol = None, nominal_tol = None, model_tol = None, input_tol = None, restart_on_containment = None))]
    fn set_monitor_settings(
        &self,
        py: Python<'_>,
        window: Option<&Bound<'_, PyAny>>,
        slack_tol: Option<&Bound<'_, PyAny>>,
        nominal_tol: Option<&Bound<'_, PyAny>>,
        model_tol: Option<&Bound<'_, PyAny>>,
        input_tol: Option<&Bound<'_, PyAny>>,
        restart_on_containment: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let settings = SettingsArgs {
            window,
            slack_tol,
            nominal_tol,
            model_tol,
            input_tol,
            restart_on_containment,
        }
        .parse()?;
        py.detach(|| lock(&self.state).scheduler.set_monitor_settings(settings))
            .map_err(|e| monitor_err(e.to_string()))
    }

    /// Every member tracks `reference` (6 numbers) from the next step on; None: (0, v̄, 0, 0,
    /// 0, 0) of each member.
    #[pyo3(signature = (reference = None))]
    fn set_reference(&self, reference: Option<Vec<f64>>) -> PyResult<()> {
        let r = reference
            .map(|r| fixed::<6>(&r, "reference", mpc_err))
            .transpose()?;
        lock(&self.state)
            .scheduler
            .set_reference(r)
            .map_err(|e| mpc_err(e.to_string()))
    }

    /// The active member (None before the first step and while no member applies).
    #[getter]
    fn current(&self) -> Option<MemberId> {
        lock(&self.state).scheduler.current()
    }

    /// Switches so far (the first choice not counted).
    #[getter]
    fn switches(&self) -> usize {
        lock(&self.state).scheduler.switches()
    }

    /// The family.
    #[getter]
    fn family(&self, py: Python<'_>) -> Py<PyTubeFamily> {
        self.family.clone_ref(py)
    }

    fn __repr__(&self) -> String {
        let s = lock(&self.state);
        let (current, switches) = (s.scheduler.current(), s.scheduler.switches());
        format!(
            "Scheduler(members={}, current={current:?}, switches={switches})",
            self.names.len()
        )
    }
}
