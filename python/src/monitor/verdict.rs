//! `MonitorStatus` and `Verdict`: the runtime's status and step verdict, with its indices turned
//! into the set file's names (states, rows of Ξ, of Ξ̄ then Ū, inputs).

use crate::arrays::vector;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tubesynth_runtime::model::{INPUT_NAMES, STATE_NAMES};
use tubesynth_runtime::monitor::{MonitorStatus, StepVerdict, VoidReason};
use tubesynth_runtime::TubeSet;

/// The names a verdict's indices refer to, from one set.
#[derive(Debug, Clone)]
pub(crate) struct RowNames {
    /// Ξ's rows (`constraints.state.names`).
    envelope: Vec<String>,
    /// Ξ̄'s rows, then Ū's (`tightened.input.names`).
    tightened: Vec<String>,
}

impl RowNames {
    pub(crate) fn of(set: &TubeSet) -> Self {
        let f = set.file();
        let mut tightened = set.state_names().to_vec();
        tightened.extend(f.tightened.input.names.iter().cloned());
        Self {
            envelope: f.constraints.state.names.clone(),
            tightened,
        }
    }

    fn row(names: &[String], i: usize) -> String {
        names.get(i).cloned().unwrap_or_else(|| format!("row {i}"))
    }
}

pub(crate) fn state_name(i: usize) -> String {
    STATE_NAMES.get(i).unwrap_or(&"?").to_string()
}

/// The monitor's verdict for the coming steps.
#[pyclass(name = "MonitorStatus", module = "tubesynth", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyMonitorStatus {
    /// Every condition has held since the last re-anchoring: e stays in Z.
    #[pyo3(get)]
    guaranteed: bool,
    /// The step whose condition failed (None when guaranteed).
    #[pyo3(get)]
    since: Option<u64>,
    /// The reason's short name (None when guaranteed): "not_anchored", "slack",
    /// "nominal_outside_tightened", "outside_envelope", "input_clipped",
    /// "disturbance_outside", "nominal_off_model", "no_member" or "error_outside_z".
    #[pyo3(get)]
    reason: Option<String>,
    /// One line for a person ("" when guaranteed).
    #[pyo3(get)]
    text: String,
    /// "disturbance_outside": the state driving the gauge.
    #[pyo3(get)]
    state: Option<String>,
    /// "disturbance_outside": the gauge of w in W_d (> 1).
    #[pyo3(get)]
    gauge: Option<f64>,
    /// "outside_envelope": the row of Ξ; "nominal_outside_tightened": the row of Ξ̄ or Ū.
    #[pyo3(get)]
    row: Option<String>,
    /// The row's index (into Ξ's rows, or into Ξ̄'s rows then Ū's).
    #[pyo3(get)]
    row_index: Option<usize>,
    /// "input_clipped": the input that is not ū + K e.
    #[pyo3(get)]
    input: Option<String>,
}

impl PyMonitorStatus {
    pub(crate) fn new(status: &MonitorStatus, names: &RowNames) -> Self {
        let mut s = Self {
            guaranteed: true,
            since: None,
            reason: None,
            text: String::new(),
            state: None,
            gauge: None,
            row: None,
            row_index: None,
            input: None,
        };
        let MonitorStatus::Void { since, reason } = *status else {
            return s;
        };
        s.guaranteed = false;
        s.since = Some(since);
        s.reason = Some(reason.name().to_string());
        s.text = reason.describe(&names.envelope, &names.tightened);
        match reason {
            VoidReason::DisturbanceOutside { state, gauge } => {
                s.state = Some(state_name(state));
                s.gauge = Some(gauge);
            }
            VoidReason::OutsideEnvelope { row } => {
                s.row = Some(RowNames::row(&names.envelope, row));
                s.row_index = Some(row);
            }
            VoidReason::NominalOutsideTightened { row } => {
                s.row = Some(RowNames::row(&names.tightened, row));
                s.row_index = Some(row);
            }
            VoidReason::InputClipped { input } => {
                s.input = Some(INPUT_NAMES.get(input).unwrap_or(&"?").to_string());
            }
            _ => {}
        }
        s
    }
}

#[pymethods]
impl PyMonitorStatus {
    pub(crate) fn __repr__(&self) -> String {
        match self.since {
            None => "MonitorStatus(guaranteed)".into(),
            Some(k) => format!("MonitorStatus(void since step {k}: {})", self.text),
        }
    }
}

/// The monitor's finding at one step.
#[pyclass(name = "Verdict", module = "tubesynth", frozen)]
pub struct PyVerdict {
    v: StepVerdict,
    status: PyMonitorStatus,
}

impl PyVerdict {
    pub(crate) fn new(v: StepVerdict, names: &RowNames) -> Self {
        Self {
            status: PyMonitorStatus::new(&v.status, names),
            v,
        }
    }
}

#[pymethods]
impl PyVerdict {
    /// The step k (0 for the first observation).
    #[getter]
    fn step(&self) -> u64 {
        self.v.step
    }
    /// e_k was covered by the guarantee (every condition held since the last re-anchoring).
    #[getter]
    fn guaranteed(&self) -> bool {
        self.v.guaranteed
    }
    /// e_k ∈ Z, exactly.
    #[getter]
    fn in_z(&self) -> bool {
        self.v.in_z
    }
    /// Covered, yet outside Z: a soundness failure of the tool (never of the plant).
    #[getter]
    fn soundness_failure(&self) -> bool {
        self.v.soundness_failure
    }
    /// w_k = ξ_{k+1} − f_d(ξ_k, u_k) (6).
    #[getter]
    fn w<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.v.w)
    }
    /// The gauge of w_k in W_d: the smallest λ with w_k ∈ λ W_d (w_k ∈ W_d when ≤ 1).
    #[getter]
    fn gauge(&self) -> f64 {
        self.v.gauge.value
    }
    /// The state driving the gauge.
    #[getter]
    fn gauge_state(&self) -> String {
        state_name(self.v.gauge.state)
    }
    /// The gauge per state (6): the largest share of the generators attributed to it.
    #[getter]
    fn gauge_by_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.v.gauge.by_state)
    }
    /// The conditions of step k that failed, all of them: a dict of six bools.
    #[getter]
    fn failed<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = &self.v.failed;
        let d = PyDict::new(py);
        for (k, v) in [
            ("slack", f.slack),
            ("nominal_outside", f.nominal_outside),
            ("outside_envelope", f.outside_envelope),
            ("clipped", f.clipped),
            ("disturbance", f.disturbance),
            ("off_model", f.off_model),
        ] {
            d.set_item(k, v)?;
        }
        Ok(d)
    }
    /// The status for the coming steps (e_{k+1} onwards).
    #[getter]
    fn status(&self) -> PyMonitorStatus {
        self.status.clone()
    }

    fn __repr__(&self) -> String {
        let py_bool = |b: bool| if b { "True" } else { "False" };
        format!(
            "Verdict(step={}, guaranteed={}, in_z={}, gauge={:.4} ({}), status={})",
            self.v.step,
            py_bool(self.v.guaranteed),
            py_bool(self.v.in_z),
            self.v.gauge.value,
            state_name(self.v.gauge.state),
            self.status.__repr__()
        )
    }
}
