//! `TubeSet` (a set file that has passed the whole check), `Certificate`, and the functions
//! that make them: `load_set`, `verify`, `synth`.

use crate::arrays::{dmatrix, rows, smatrix, vector};
use crate::errors::{fixed, input, CertificateError, SchemaError, SynthesisError};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use std::path::PathBuf;
use std::sync::OnceLock;
use tubesynth::io::{certified_set_file, verify as verify_file, write_atomic};
use tubesynth::sim::containment::Containment;
use tubesynth::tube::TubeError;
use tubesynth::vehicle::{Bounding, VehicleFile, DEFAULT_VEHICLE};
use tubesynth_runtime::certificate::Certificate as RtCertificate;
use tubesynth_runtime::model::{Input, State};
use tubesynth_runtime::schema::{FileFormat, SchemaError as RtSchemaError, SchemaFile, TubeFile};
use tubesynth_runtime::TubeSet as RtTubeSet;

/// The exception of a set file that failed to load: the check's failures are
/// `CertificateError`, the rest `SchemaError`.
pub fn schema_error(label: &str, e: &RtSchemaError) -> PyErr {
    let message = format!("{label}: {e}");
    match e {
        RtSchemaError::Certificate(_) => CertificateError::new_err(message),
        _ => SchemaError::new_err(message),
    }
}

fn tube_error(label: &str, e: &TubeError) -> PyErr {
    let message = format!("{label}: {e}");
    match e {
        TubeError::Input(_) => SchemaError::new_err(message),
        _ => CertificateError::new_err(message),
    }
}

/// The slacks of a set file's certificate (all positive when it holds).
#[pyclass(name = "Certificate", module = "tubesynth", frozen)]
#[derive(Clone)]
pub struct PyCertificate {
    /// min_j (r̄_j − radius_j(Z)) / r̄_j: how far Z's box hull is inside the Lipschitz box.
    #[pyo3(get)]
    pub radius_slack: f64,
    /// min_b (1 − α_b): how far each closing is from α = 1.
    #[pyo3(get)]
    pub alpha_slack: f64,
    /// min over blocks and facets of (b_i − h_{W_d ⊕ B(r̄)}(a_i)) / b_i.
    #[pyo3(get)]
    pub disturbance_slack: f64,
    /// Largest relative difference between stored and recomputed matrices.
    #[pyo3(get)]
    pub matrix_difference: f64,
}

impl PyCertificate {
    fn new(c: &RtCertificate, matrix_difference: f64) -> Self {
        Self {
            radius_slack: c.radius_slack,
            alpha_slack: c.alpha_slack,
            disturbance_slack: c.disturbance_slack,
            matrix_difference,
        }
    }
}

#[pymethods]
impl PyCertificate {
    /// The smallest of the three slacks.
    #[getter]
    fn min_slack(&self) -> f64 {
        self.radius_slack
            .min(self.alpha_slack)
            .min(self.disturbance_slack)
    }

    fn __repr__(&self) -> String {
        format!(
            "Certificate(radius_slack={:.3e}, alpha_slack={:.3e}, disturbance_slack={:.3e}, \
             matrix_difference={:.1e})",
            self.radius_slack, self.alpha_slack, self.disturbance_slack, self.matrix_difference
        )
    }
}

/// A tube set whose file has passed the whole check: Ξ̄, Ū, K, s_Z, y_Z, the model and Z.
#[pyclass(name = "TubeSet", module = "tubesynth", frozen)]
pub struct PyTubeSet {
    pub(crate) set: RtTubeSet,
    pub(crate) label: String,
    containment: OnceLock<Result<Containment, String>>,
}

impl PyTubeSet {
    pub(crate) fn new(set: RtTubeSet, label: String) -> Self {
        Self {
            set,
            label,
            containment: OnceLock::new(),
        }
    }
}

/// `(u, clipped)` of [`PyTubeSet::ancillary`].
type Ancillary<'py> = (Bound<'py, PyArray1<f64>>, (bool, bool, bool));

fn json_to_py<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| input(format!("to JSON: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl PyTubeSet {
    /// The gain K (3 × 6): u = ū + K (ξ − ξ̄).
    #[getter]
    fn k<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        smatrix(py, self.set.k())
    }
    /// Ad (6 × 6) of f_d(ξ, u) = Ad ξ + Bd u + Γ (g(ξ) + g_road).
    #[getter]
    fn ad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        smatrix(py, &self.set.model().ad)
    }
    /// Bd (6 × 3).
    #[getter]
    fn bd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        smatrix(py, &self.set.model().bd)
    }
    /// Γ (6 × 6).
    #[getter]
    fn gamma<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        smatrix(py, &self.set.model().gamma)
    }
    /// Rows of Ξ̄: state_a ξ ≤ state_b.
    #[getter]
    fn state_a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        dmatrix(py, self.set.state_a())
    }
    /// Right-hand sides of Ξ̄.
    #[getter]
    fn state_b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.set.state_b().as_slice())
    }
    /// Names of Ξ̄'s rows.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.set.state_names().to_vec()
    }
    /// Ū's lower corner.
    #[getter]
    fn input_lo<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.set.input_lo())
    }
    /// Ū's upper corner.
    #[getter]
    fn input_hi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.set.input_hi())
    }
    /// U's lower corner (the actuator bounds the ancillary law clips to).
    #[getter]
    fn actuator_lo<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.set.actuator_lo())
    }
    /// U's upper corner.
    #[getter]
    fn actuator_hi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.set.actuator_hi())
    }
    /// The input rate bound per step.
    #[getter]
    fn rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.set.rate())
    }
    /// Z's half-width in s, m (obstacle margin (33)).
    #[getter]
    fn s_z(&self) -> f64 {
        self.set.s_z()
    }
    /// Z's half-width in e_y, m (obstacle margin (33)).
    #[getter]
    fn y_z(&self) -> f64 {
        self.set.y_z()
    }
    /// The sample time Ts, s.
    #[getter]
    fn ts(&self) -> f64 {
        self.set.ts()
    }
    /// The nominal speed v̄, m/s.
    #[getter]
    fn v_nominal(&self) -> f64 {
        self.set.v_nominal()
    }
    /// Z's blocks' generator matrices (rows: the block's states), one array per block:
    /// Z_b = center_b ⊕ G_b [−1, 1]^m.
    #[getter]
    fn generators<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let blocks = &self.set.file().tube.blocks;
        PyList::new(py, blocks.iter().map(|b| rows(py, &b.generators, 0)))
    }
    /// Each block's states (indices into ξ).
    #[getter]
    fn block_states(&self) -> Vec<Vec<usize>> {
        self.set
            .file()
            .tube
            .blocks
            .iter()
            .map(|b| b.states.clone())
            .collect()
    }
    /// Each block's name.
    #[getter]
    fn block_names(&self) -> Vec<String> {
        self.set
            .file()
            .tube
            .blocks
            .iter()
            .map(|b| b.name.clone())
            .collect()
    }
    /// Z's H outer bound: rows a with a e ≤ b for every e ∈ Z (an outer bound only).
    #[getter]
    fn z_outer<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let h = &self.set.file().tube.h;
        PyTuple::new(
            py,
            [rows(py, &h.a, 6).into_any(), vector(py, &h.b).into_any()],
        )
    }
    /// W_d's generators G (6 × m): W_d = G [−1, 1]^m.
    #[getter]
    fn w_generators<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, &self.set.file().disturbance.generators, 6)
    }
    /// The vehicle record, as a dict.
    #[getter]
    fn vehicle<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.set.file().vehicle)
    }
    /// The whole file, as a dict (the JSON twin's content).
    #[getter]
    fn raw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, self.set.file())
    }
    /// The certificate's slacks, as the check found them.
    #[getter]
    fn certificate(&self) -> PyCertificate {
        let c = self.set.certificate();
        PyCertificate::new(&c.certificate, c.matrix_difference)
    }

    /// u = ū + K (ξ − ξ̄), clipped to U: `(u, clipped)` with `clipped[j]` when input j was
    /// cut back.
    fn ancillary<'py>(
        &self,
        py: Python<'py>,
        u_bar: Vec<f64>,
        xi: Vec<f64>,
        xi_bar: Vec<f64>,
    ) -> PyResult<Ancillary<'py>> {
        let u_bar = fixed::<3>(&u_bar, "u_bar", input_err)?;
        let xi = fixed::<6>(&xi, "xi", input_err)?;
        let xi_bar = fixed::<6>(&xi_bar, "xi_bar", input_err)?;
        let a = self.set.ancillary(&u_bar, &xi, &xi_bar);
        Ok((vector(py, &a.u), (a.clipped[0], a.clipped[1], a.clipped[2])))
    }

    /// Whether the error e = ξ − ξ̄ is in Z: the exact test on Z's zonotope blocks (box hull,
    /// inscribed box, then an LP), not the outer bound.
    fn contains_error(&self, py: Python<'_>, e: Vec<f64>) -> PyResult<bool> {
        let e = fixed::<6>(&e, "e", input_err)?;
        let c = self
            .containment
            .get_or_init(|| Containment::new(&self.set))
            .as_ref()
            .map_err(|m| input(format!("{}: {m}", self.label)))?;
        py.detach(|| c.contains(&e)).map_err(input)
    }

    /// Whether ξ satisfies state_a ξ ≤ state_b + tol.
    #[pyo3(signature = (xi, tol = 0.0))]
    fn in_tightened_state(&self, xi: Vec<f64>, tol: f64) -> PyResult<bool> {
        let xi = fixed::<6>(&xi, "xi", input_err)?;
        if !(tol.is_finite() && tol >= 0.0) {
            return Err(input(format!("tol is {tol}, must be finite and ≥ 0")));
        }
        Ok(self.set.in_tightened_state(&xi, tol))
    }

    /// ξ⁺ = f_d(ξ, u) with road heading rate ψ̇_d: the MPC's prediction model.
    #[pyo3(signature = (xi, u, psi_dot_d = 0.0))]
    fn step_model<'py>(
        &self,
        py: Python<'py>,
        xi: Vec<f64>,
        u: Vec<f64>,
        psi_dot_d: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let xi = fixed::<6>(&xi, "xi", input_err)?;
        let u = fixed::<3>(&u, "u", input_err)?;
        if !psi_dot_d.is_finite() {
            return Err(input("psi_dot_d must be finite"));
        }
        let next = self
            .set
            .model()
            .step(&State::from(xi), &Input::from(u), psi_dot_d);
        Ok(vector(py, next.as_slice()))
    }

    /// Write the set file to `path` (`.ron` or `.json`), through a temporary file.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        let fmt = FileFormat::from_path(&path)
            .map_err(|e| SchemaError::new_err(format!("{}: {e}", path.display())))?;
        let text = self
            .set
            .file()
            .render(fmt)
            .map_err(|e| SchemaError::new_err(format!("{}: {e}", path.display())))?;
        write_atomic(&path, &text)
            .map_err(|e| SchemaError::new_err(format!("{}: cannot write: {e}", path.display())))
    }

    fn __repr__(&self) -> String {
        format!(
            "TubeSet(vehicle={:?}, v_nominal={}, s_z={:.4}, y_z={:.4}, source={:?})",
            self.set.file().vehicle.name,
            self.set.v_nominal(),
            self.set.s_z(),
            self.set.y_z(),
            self.label
        )
    }
}

fn input_err(m: String) -> PyErr {
    input(m)
}

/// Load a `.tube.ron` or `.tube.json` set file and run the whole check; raises
/// `CertificateError` when the check fails and `SchemaError` when the file cannot be read.
#[pyfunction]
pub fn load_set(path: PathBuf) -> PyResult<PyTubeSet> {
    let label = path.display().to_string();
    let set = RtTubeSet::load(&path).map_err(|e| schema_error(&label, &e))?;
    Ok(PyTubeSet::new(set, label))
}

/// `tubesynth verify PATH`: re-derive the model, K and W_d from the vehicle record and re-check
/// the certificate; the slacks, or `CertificateError` / `SchemaError`.
#[pyfunction]
pub fn verify(py: Python<'_>, path: PathBuf) -> PyResult<PyCertificate> {
    let label = path.display().to_string();
    let tf = TubeFile::load(&path).map_err(|e| schema_error(&label, &e))?;
    let v = py
        .detach(|| verify_file(&tf))
        .map_err(|e| tube_error(&label, &e))?;
    Ok(PyCertificate::new(&v.certificate, v.matrix_difference))
}

/// A vehicle file from a path, a RON string, or (None) the built-in default car; the label
/// errors name it by.
pub fn vehicle_of(vehicle: Option<&Bound<'_, PyAny>>) -> PyResult<(String, VehicleFile)> {
    let (label, text) = match vehicle {
        None => ("built-in gao2014".to_string(), DEFAULT_VEHICLE.to_string()),
        Some(v) => {
            let as_str = v.extract::<String>().ok();
            match as_str {
                Some(s) if s.trim_start().starts_with('(') || s.contains('\n') => {
                    ("vehicle RON string".to_string(), s)
                }
                _ => {
                    let p: PathBuf = v.extract().map_err(|_| {
                        input("vehicle must be a path, a RON string, or None for the default car")
                    })?;
                    let t = std::fs::read_to_string(&p).map_err(|e| {
                        SchemaError::new_err(format!("{}: cannot read: {e}", p.display()))
                    })?;
                    (p.display().to_string(), t)
                }
            }
        }
    };
    let f = VehicleFile::parse(&text).map_err(|e| SchemaError::new_err(format!("{label}: {e}")))?;
    Ok((label, f))
}

/// `tubesynth synth`: synthesise the certified tube of a vehicle (a path, a RON string, or
/// None for the built-in default car); `mode` is "componentwise" or "paper" (default: the
/// file's). The set is re-checked before it is returned.
#[pyfunction]
#[pyo3(signature = (vehicle = None, mode = None))]
pub fn synth(
    py: Python<'_>,
    vehicle: Option<&Bound<'_, PyAny>>,
    mode: Option<&str>,
) -> PyResult<PyTubeSet> {
    let (label, mut f) = vehicle_of(vehicle)?;
    match mode {
        None => {}
        Some("componentwise") => f.bounding = Bounding::Componentwise,
        Some("paper") => f.bounding = Bounding::Paper,
        Some(other) => {
            return Err(input(format!(
                "mode must be \"componentwise\" or \"paper\", is {other:?}"
            )))
        }
    }
    let (_, _, tf) = py
        .detach(|| certified_set_file(&f, &mut |_| {}))
        .map_err(|e| SynthesisError::new_err(format!("{label}: {e}")))?;
    let set = RtTubeSet::from_file(tf).map_err(|e| schema_error(&label, &e))?;
    Ok(PyTubeSet::new(set, label))
}
