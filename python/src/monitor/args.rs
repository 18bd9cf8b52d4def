//! The arguments of `observe` and of the monitor's settings, checked field by field (every bad
//! one is a `MonitorError` naming it), and the counts and settings as dicts.

use super::monitor_err;
use crate::errors::fixed;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tubesynth_runtime::model::STATE_NAMES;
use tubesynth_runtime::monitor::{MonitorSettings, MonitorStats, StepObservation, REASONS};

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// `N` finite numbers from a sequence or array, or `MonitorError` naming `what`.
pub(crate) fn floats<const N: usize>(v: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; N]> {
    let xs: Vec<f64> = v.extract().map_err(|_| {
        monitor_err(format!(
            "{what} must be a sequence of {N} numbers, is {}",
            type_name(v)
        ))
    })?;
    fixed::<N>(&xs, what, monitor_err)
}

/// A finite number (`default` when absent).
fn number(v: Option<&Bound<'_, PyAny>>, what: &str, default: f64) -> PyResult<f64> {
    let Some(v) = v else {
        return Ok(default);
    };
    let x: f64 = v
        .extract()
        .map_err(|_| monitor_err(format!("{what} must be a number, is {}", type_name(v))))?;
    if !x.is_finite() {
        return Err(monitor_err(format!("{what} is {x} (must be finite)")));
    }
    Ok(x)
}

/// True or False (numpy's bool too), not a number (`default` when absent).
fn flag(v: Option<&Bound<'_, PyAny>>, what: &str, default: bool) -> PyResult<bool> {
    let Some(v) = v else {
        return Ok(default);
    };
    v.extract::<bool>().map_err(|_| {
        monitor_err(format!(
            "{what} must be True or False, is {} {}",
            type_name(v),
            v.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    })
}

/// The arguments of `observe`, checked field by field.
pub(crate) struct ObservationArgs<'a, 'py> {
    pub xi: &'a Bound<'py, PyAny>,
    pub u: &'a Bound<'py, PyAny>,
    pub xi_next: &'a Bound<'py, PyAny>,
    pub xi_bar: &'a Bound<'py, PyAny>,
    pub u_bar: &'a Bound<'py, PyAny>,
    pub slack: Option<&'a Bound<'py, PyAny>>,
    pub psi_dot_d: Option<&'a Bound<'py, PyAny>>,
    pub reanchored: Option<&'a Bound<'py, PyAny>>,
}

impl ObservationArgs<'_, '_> {
    pub(crate) fn parse(&self) -> PyResult<StepObservation> {
        Ok(StepObservation {
            xi: floats::<6>(self.xi, "xi")?,
            u: floats::<3>(self.u, "u")?,
            xi_next: floats::<6>(self.xi_next, "xi_next")?,
            xi_bar: floats::<6>(self.xi_bar, "xi_bar")?,
            u_bar: floats::<3>(self.u_bar, "u_bar")?,
            slack: number(self.slack, "slack", 0.0)?,
            psi_dot_d: number(self.psi_dot_d, "psi_dot_d", 0.0)?,
            reanchored: flag(self.reanchored, "reanchored", false)?,
        })
    }
}

/// The keyword arguments of the monitor's settings, each checked by name; absent ones keep
/// `MonitorSettings::default()`.
pub(crate) struct SettingsArgs<'a, 'py> {
    pub window: Option<&'a Bound<'py, PyAny>>,
    pub slack_tol: Option<&'a Bound<'py, PyAny>>,
    pub nominal_tol: Option<&'a Bound<'py, PyAny>>,
    pub model_tol: Option<&'a Bound<'py, PyAny>>,
    pub input_tol: Option<&'a Bound<'py, PyAny>>,
    pub restart_on_containment: Option<&'a Bound<'py, PyAny>>,
}

impl SettingsArgs<'_, '_> {
    pub(crate) fn parse(&self) -> PyResult<MonitorSettings> {
        let d = MonitorSettings::default();
        let tol = |v: Option<&Bound<'_, PyAny>>, what: &str, default: f64| -> PyResult<f64> {
            let x = number(v, what, default)?;
            if x < 0.0 {
                return Err(monitor_err(format!("{what} is {x} (must be ≥ 0)")));
            }
            Ok(x)
        };
        let window = match self.window {
            None => d.window,
            Some(v) => match v.extract::<i64>() {
                Ok(n) if n >= 1 && !v.is_instance_of::<pyo3::types::PyBool>() => n as usize,
                _ => {
                    return Err(monitor_err(format!(
                        "window must be an integer ≥ 1, is {}",
                        v.repr().map(|r| r.to_string()).unwrap_or_default()
                    )))
                }
            },
        };
        let s = MonitorSettings {
            window,
            slack_tol: tol(self.slack_tol, "slack_tol", d.slack_tol)?,
            nominal_tol: tol(self.nominal_tol, "nominal_tol", d.nominal_tol)?,
            model_tol: tol(self.model_tol, "model_tol", d.model_tol)?,
            input_tol: tol(self.input_tol, "input_tol", d.input_tol)?,
            restart_on_containment: flag(
                self.restart_on_containment,
                "restart_on_containment",
                d.restart_on_containment,
            )?,
        };
        s.validate().map_err(|e| monitor_err(e.to_string()))?;
        Ok(s)
    }
}

/// The settings as a dict.
pub(crate) fn settings_dict<'py>(
    py: Python<'py>,
    s: &MonitorSettings,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("window", s.window)?;
    d.set_item("slack_tol", s.slack_tol)?;
    d.set_item("nominal_tol", s.nominal_tol)?;
    d.set_item("model_tol", s.model_tol)?;
    d.set_item("input_tol", s.input_tol)?;
    d.set_item("restart_on_containment", s.restart_on_containment)?;
    Ok(d)
}

/// The counts as a dict: reasons keyed by name, per-state values by state name.
pub(crate) fn stats_dict<'py>(py: Python<'py>, s: &MonitorStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", s.steps)?;
    d.set_item("guaranteed_steps", s.guaranteed_steps)?;
    d.set_item("guaranteed_in_z", s.guaranteed_in_z)?;
    d.set_item("soundness_failures", s.soundness_failures)?;
    d.set_item("in_z", s.in_z)?;
    d.set_item("reanchors", s.reanchors)?;
    let reasons = PyDict::new(py);
    for (name, n) in REASONS.iter().zip(&s.reason_counts) {
        reasons.set_item(*name, *n)?;
    }
    d.set_item("reason_counts", reasons)?;
    let by_state = |xs: &[f64; 6]| -> PyResult<Bound<'py, PyDict>> {
        let e = PyDict::new(py);
        for (name, x) in STATE_NAMES.iter().zip(xs) {
            e.set_item(*name, *x)?;
        }
        Ok(e)
    };
    let outside = PyDict::new(py);
    for (name, n) in STATE_NAMES.iter().zip(&s.w_outside_by_state) {
        outside.set_item(*name, *n)?;
    }
    d.set_item("w_outside_by_state", outside)?;
    d.set_item("max_gauge", by_state(&s.max_gauge)?)?;
    d.set_item("window_max_gauge", by_state(&s.window_max_gauge)?)?;
    Ok(d)
}
