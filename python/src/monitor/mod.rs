//! `Monitor`, the runtime's watch over a tube's guarantee (runtime/src/monitor/), with its
//! `Verdict` per step and its `MonitorStatus`.
//!
//! Every condition the guarantee rests on is checked by the runtime's [`Monitor`]; this layer
//! converts the arguments (naming the field of a bad one), and turns the verdict's indices into
//! the set file's names: states, rows of Ξ, of Ξ̄ then Ū, inputs.
//!
//! `observe` keeps the GIL. A step is about 5 µs from Python, argument conversion included (a
//! 6 × 6 product for a box or parallelotope W, the exact e ∈ Z test decided by its cheap bounds
//! first): no other Python thread could do anything useful in that window, and keeping the GIL
//! means the lock around the monitor is never contended, since nothing here runs without it.

mod args;
mod verdict;

pub(crate) use args::{stats_dict, ObservationArgs, SettingsArgs};
pub(crate) use verdict::{PyMonitorStatus, PyVerdict, RowNames};

use crate::errors::MonitorError;
use crate::set::PyTubeSet;
use args::{floats, settings_dict};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;
use tubesynth_runtime::monitor::{Monitor, MonitorSettings};

pub(crate) fn monitor_err(m: String) -> PyErr {
    MonitorError::new_err(m)
}

/// The guarantee of one tube set, watched step by step:
/// `Monitor(set, window=200, slack_tol=1e-6, nominal_tol=1e-6, model_tol=1e-9, input_tol=1e-8,
/// restart_on_containment=False)`.
#[pyclass(name = "Monitor", module = "tubesynth", frozen)]
pub struct PyMonitor {
    monitor: Mutex<Monitor>,
    settings: MonitorSettings,
    names: RowNames,
}

impl PyMonitor {
    fn lock(&self) -> std::sync::MutexGuard<'_, Monitor> {
        self.monitor.lock().unwrap_or_else(|p| p.into_inner())
    }
}

#[pymethods]
impl PyMonitor {
    #[new]
    #[pyo3(signature = (set, window = None, slack_tol = None, nominal_tol = None, model_tol = None, input_tol = None, restart_on_containment = None))]
    fn new(
        set: &PyTubeSet,
        window: Option<&Bound<'_, PyAny>>,
        slack_tol: Option<&Bound<'_, PyAny>>,
        nominal_tol: Option<&Bound<'_, PyAny>>,
        model_tol: Option<&Bound<'_, PyAny>>,
        input_tol: Option<&Bound<'_, PyAny>>,
        restart_on_containment: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let settings = SettingsArgs {
            window,
            slack_tol,
            nominal_tol,
            model_tol,
            input_tol,
            restart_on_containment,
        }
        .parse()?;
        let monitor = Monitor::new(&set.set, settings)
            .map_err(|e| monitor_err(format!("{}: {e}", set.label)))?;
        Ok(Self {
            monitor: Mutex::new(monitor),
            settings,
            names: RowNames::of(&set.set),
        })
    }

    /// Step k: the measured ξ_k, the applied u_k, the measured ξ_{k+1}, the plan's ξ̄_k and
    /// ū_k, its slack ε, the road heading rate ψ̇_d its f_d used, and whether ξ̄_k was set to
    /// ξ_k at this step.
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
        let v = self
            .lock()
            .observe(&o)
            .map_err(|e| monitor_err(e.to_string()))?;
        Ok(PyVerdict::new(v, &self.names))
    }

    /// The status for the coming steps.
    #[getter]
    fn status(&self) -> PyMonitorStatus {
        PyMonitorStatus::new(&self.lock().status(), &self.names)
    }

    /// The counts since construction or `reset()`, as a dict.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.lock().stats();
        stats_dict(py, &s)
    }

    /// Forget everything: the next observation must be a re-anchoring to be guaranteed.
    fn reset(&self) {
        self.lock().reset();
    }

    /// e ∈ Z, exactly (the simulator's test).
    fn contains(&self, e: &Bound<'_, PyAny>) -> PyResult<bool> {
        let e = floats::<6>(e, "e")?;
        self.lock()
            .contains(&e)
            .map_err(|m| monitor_err(m.to_string()))
    }

    /// Whether the gauge of w is exact arithmetic on a basis of W_d (no LP).
    #[getter]
    fn exact_gauge(&self) -> bool {
        self.lock().exact_gauge()
    }

    /// The settings in effect, as a dict.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        settings_dict(py, &self.settings)
    }

    fn __repr__(&self) -> String {
        let m = self.lock();
        format!(
            "Monitor(window={}, steps={}, status={})",
            self.settings.window,
            m.stats().steps,
            PyMonitorStatus::new(&m.status(), &self.names).__repr__()
        )
    }
}
