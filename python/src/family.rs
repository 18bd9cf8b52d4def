//! Tube families from Python: `family` builds one as `tubesynth family` does (the synthesis
//! crate's `build_members` and `family_file`, the same files in the same order), and
//! `load_family` loads one through the runtime's `TubeFamily::load`, which checks every member.

use crate::errors::{fixed, input, SchemaError, SynthesisError, TuneError};
use crate::set::{schema_error, vehicle_of, PyTubeSet};
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::path::{Path, PathBuf};
use tubesynth::family::{
    build_members, family_file, member_file, parse_mu, parse_speeds, Cell, FamilyError,
    FamilySettings, DEFAULT_OVERLAP,
};
use tubesynth::io::write_atomic;
use tubesynth::plot::{family_figure::family_figure, render_svg};
use tubesynth_runtime::schema::{FileFormat, MemberStatus};
use tubesynth_runtime::TubeFamily as RtTubeFamily;

fn write(path: &Path, text: &str) -> PyResult<()> {
    write_atomic(path, text)
        .map_err(|e| SchemaError::new_err(format!("{}: cannot write: {e}", path.display())))
}

/// The grid's speeds and step: `"LO:HI:STEP"` as the CLI reads it, or evenly spaced speeds
/// (`step` needed for a single one), turned into the same `LO:HI:STEP` so that the speeds are
/// the CLI's to the bit.
fn speeds_of(speeds: &Bound<'_, PyAny>, step: Option<f64>) -> PyResult<(Vec<f64>, f64)> {
    let grid = |e: FamilyError| input(e.to_string());
    if let Ok(text) = speeds.extract::<String>() {
        if step.is_some() {
            return Err(input(
                "step is given by \"LO:HI:STEP\"; pass one or the other",
            ));
        }
        return parse_speeds(&text).map_err(grid);
    }
    let list: Vec<f64> = speeds
        .extract()
        .map_err(|_| input("speeds must be \"LO:HI:STEP\" or a list of evenly spaced speeds"))?;
    let (Some(&lo), Some(&hi)) = (list.first(), list.last()) else {
        return Err(input("speeds is empty"));
    };
    let spacing = (list.len() > 1).then(|| (hi - lo) / (list.len() - 1) as f64);
    let step = match (spacing, step) {
        (Some(s), None) => s,
        (None, Some(s)) => s,
        (None, None) => return Err(input("a single speed needs step= (the grid step, m/s)")),
        (Some(s), Some(t)) if (s - t).abs() <= 1e-9 * t.abs() => t,
        (Some(s), Some(t)) => {
            return Err(input(format!("step is {t}, the speeds are spaced by {s}")))
        }
    };
    let (grid_speeds, step) = parse_speeds(&format!("{lo}:{hi}:{step}")).map_err(grid)?;
    let even = grid_speeds.len() == list.len()
        && grid_speeds
            .iter()
            .zip(&list)
            .all(|(a, b)| (a - b).abs() <= 1e-9 * step);
    if !even {
        return Err(input(format!(
            "speeds {list:?} are not evenly spaced from {lo} to {hi} by {step}"
        )));
    }
    Ok((grid_speeds, step))
}

fn mu_of(mu: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let text = match mu.extract::<String>() {
        Ok(t) => t,
        Err(_) => {
            let list: Vec<f64> = mu
                .extract()
                .map_err(|_| input("mu must be a list of numbers or \"M1,M2,…\""))?;
            list.iter()
                .map(|m| m.to_string())
                .collect::<Vec<_>>()
                .join(",")
        }
    };
    parse_mu(&text).map_err(|e| input(e.to_string()))
}

/// `tubesynth family`: one certified tube per (v̄, μ) cell of a template vehicle (a path, a
/// RON string, or None for the built-in default car). Writes
/// `OUT_DIR/members/<member>.tube.{ron,json}` for every cell that certified, the heat maps
/// `OUT_DIR/NAME.family.svg` and `OUT_DIR/NAME.family.{ron,json}`; returns the RON family
/// file's path. Raises `SynthesisError` when no cell certified (the family file, written
/// anyway, lists why).
#[pyfunction]
#[pyo3(signature = (vehicle = None, *, speeds, mu, out_dir = PathBuf::from("families"), step = None, tune = false, tune_budget = 500, overlap = DEFAULT_OVERLAP, fixed_yaw_rate = false, seed = 0))]
#[allow(clippy::too_many_arguments)]
pub fn family(
    py: Python<'_>,
    vehicle: Option<&Bound<'_, PyAny>>,
    speeds: &Bound<'_, PyAny>,
    mu: &Bound<'_, PyAny>,
    out_dir: PathBuf,
    step: Option<f64>,
    tune: bool,
    tune_budget: usize,
    overlap: f64,
    fixed_yaw_rate: bool,
    seed: u64,
) -> PyResult<PathBuf> {
    let (label, template) = vehicle_of(vehicle)?;
    let (speeds, step) = speeds_of(speeds, step)?;
    let mu = mu_of(mu)?;
    let settings = FamilySettings {
        step,
        overlap,
        fixed_yaw_rate,
        tune_budget: tune.then_some(tune_budget),
        seed,
    };
    settings.validate().map_err(|e| input(e.to_string()))?;
    let n = speeds.len() * mu.len();
    let cells: Vec<Cell> = py
        .detach(|| build_members(&template, &speeds, &mu, &settings, &|| {}))
        .map_err(|e| TuneError::new_err(format!("{label}: {e}")))?;
    let members_dir = out_dir.join("members");
    std::fs::create_dir_all(&members_dir).map_err(|e| {
        SchemaError::new_err(format!("{}: cannot create: {e}", members_dir.display()))
    })?;
    for c in &cells {
        if let Ok(m) = &c.outcome {
            let json_path = out_dir.join(member_file(&m.vehicle.name));
            let ron_path = json_path.with_extension("ron");
            for (path, fmt) in [(&ron_path, FileFormat::Ron), (&json_path, FileFormat::Json)] {
                let text = m
                    .set
                    .render(fmt)
                    .map_err(|e| SchemaError::new_err(format!("{}: {e}", path.display())))?;
                write(path, &text)?;
            }
        }
    }
    let ff = family_file(&template, &speeds, &mu, &cells);
    let base = out_dir.join(format!("{}.family", template.name));
    let svg = render_svg(&family_figure(&ff)).map_err(|e| input(e.to_string()))?;
    write(&base.with_extension("family.svg"), &svg)?;
    let ron_path = base.with_extension("family.ron");
    for (path, fmt) in [
        (ron_path.clone(), FileFormat::Ron),
        (base.with_extension("family.json"), FileFormat::Json),
    ] {
        let text = fmt
            .render(&ff)
            .map_err(|e| SchemaError::new_err(format!("{}: {e}", path.display())))?;
        write(&path, &text)?;
    }
    if cells.iter().all(|c| c.outcome.is_err()) {
        return Err(SynthesisError::new_err(format!(
            "{label}: no member of the {n} cells certified; the family file lists why"
        )));
    }
    Ok(ron_path)
}

/// The certified members of a family file, each checked as `load_set` checks a set file.
#[pyclass(name = "TubeFamily", module = "tubesynth", frozen)]
pub struct PyTubeFamily {
    pub(crate) family: RtTubeFamily,
    members: Vec<Py<PyTubeSet>>,
    pub(crate) label: String,
}

impl PyTubeFamily {
    fn check_xi(xi: Vec<f64>, mu_hat: f64) -> PyResult<[f64; 6]> {
        let xi = fixed::<6>(&xi, "xi", input_err)?;
        if !mu_hat.is_finite() {
            return Err(input(format!("mu_hat is {mu_hat} (must be finite)")));
        }
        Ok(xi)
    }

    /// The member's index, or `InputError` naming `what`.
    pub(crate) fn check_id(&self, id: usize, what: &str) -> PyResult<usize> {
        let n = self.family.members().len();
        if id >= n {
            return Err(input(format!("{what} is {id}, the family has {n} members")));
        }
        Ok(id)
    }
}

fn input_err(m: String) -> PyErr {
    input(m)
}

#[pymethods]
impl PyTubeFamily {
    /// The checked members (`TubeSet`s), in the family file's order (speeds outer, μ inner).
    #[getter]
    fn members<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.members.iter().map(|m| m.clone_ref(py)))
    }
    /// (v̄, μ) of each member.
    #[getter]
    fn cells(&self) -> Vec<(f64, f64)> {
        (0..self.family.members().len())
            .map(|i| self.family.cell(i))
            .collect()
    }
    /// The grid's speeds v̄, m/s (every cell, certified or not).
    #[getter]
    fn speeds(&self) -> Vec<f64> {
        self.family.file().grid.speeds.clone()
    }
    /// The grid's friction coefficients μ.
    #[getter]
    fn mu(&self) -> Vec<f64> {
        self.family.file().grid.mu.clone()
    }
    /// Each member's vx_p envelope [v̄ − Δ, v̄ + Δ], m/s.
    #[getter]
    fn vx_ranges(&self) -> Vec<(f64, f64)> {
        self.family
            .file()
            .members
            .iter()
            .filter(|m| m.status == MemberStatus::Certified)
            .map(|m| (m.vx_range[0], m.vx_range[1]))
            .collect()
    }
    /// The cells without a tube: (v̄, μ, synth's one-line reason).
    #[getter]
    fn failed(&self) -> Vec<(f64, f64, String)> {
        self.family
            .file()
            .members
            .iter()
            .filter(|m| m.status == MemberStatus::Failed)
            .map(|m| (m.v_nominal, m.mu, m.reason.clone().unwrap_or_default()))
            .collect()
    }
    /// The template vehicle's name.
    #[getter]
    fn vehicle(&self) -> String {
        self.family.file().vehicle.clone()
    }
    /// The whole family file, as a dict.
    #[getter]
    fn raw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(self.family.file())
            .map_err(|e| input(format!("to JSON: {e}")))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// The member for state ξ and friction estimate μ̂, staying with `current` while it still
    /// applies; None when no member applies (docs/families.md's rule).
    #[pyo3(signature = (xi, mu_hat, current = None))]
    fn select(&self, xi: Vec<f64>, mu_hat: f64, current: Option<usize>) -> PyResult<Option<usize>> {
        let xi = Self::check_xi(xi, mu_hat)?;
        let current = current.map(|c| self.check_id(c, "current")).transpose()?;
        Ok(self.family.select(&xi, mu_hat, current))
    }

    /// The member to plan with when `select` finds none (nothing is guaranteed for it).
    fn nearest(&self, xi: Vec<f64>, mu_hat: f64) -> PyResult<usize> {
        let xi = Self::check_xi(xi, mu_hat)?;
        Ok(self.family.nearest(&xi, mu_hat))
    }

    /// The μ the rule picks for an estimate: the largest member μ not above μ̂ (None below all).
    fn mu_for(&self, mu_hat: f64) -> PyResult<Option<f64>> {
        if !mu_hat.is_finite() {
            return Err(input(format!("mu_hat is {mu_hat} (must be finite)")));
        }
        Ok(self.family.mu_for(mu_hat))
    }

    fn __len__(&self) -> usize {
        self.family.members().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "TubeFamily(vehicle={:?}, members={}, failed={}, source={:?})",
            self.family.file().vehicle,
            self.family.members().len(),
            self.family.file().members.len() - self.family.members().len(),
            self.label
        )
    }
}

/// Load a `.family.ron` or `.family.json` file and every certified member through the whole
/// check; `SchemaError` (naming the member) when the file or a member fails.
#[pyfunction]
pub fn load_family(py: Python<'_>, path: PathBuf) -> PyResult<PyTubeFamily> {
    let label = path.display().to_string();
    let family = py
        .detach(|| RtTubeFamily::load(&path))
        .map_err(|e| schema_error(&label, &e))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let certified = family
        .file()
        .members
        .iter()
        .filter(|m| m.status == MemberStatus::Certified);
    let members = family
        .members()
        .iter()
        .zip(certified)
        .map(|(set, m)| {
            let file = dir.join(m.file.as_deref().unwrap_or_default());
            Py::new(py, PyTubeSet::new(set.clone(), file.display().to_string()))
        })
        .collect::<PyResult<_>>()?;
    Ok(PyTubeFamily {
        family,
        members,
        label,
    })
}
