//! `tubesynth tune` from Python: the search for the tube gain's weights, with its report as a
//! dict.

use crate::errors::{input, TuneError};
use crate::set::vehicle_of;
use pyo3::prelude::*;
use std::time::Duration;
use tubesynth::io::certified_set_file;
use tubesynth::tune::{
    tune as run_tune, tune_report, tuned_vehicle, tuned_vehicle_text, Optimiser, TuneSettings,
};

/// Tune the tube-gain weights of a vehicle (path, RON string or None) for the disturbance
/// margin κ*. Returns the report of `tubesynth tune --report` as a dict. When the chosen
/// weights certify, it has the tuned vehicle file's RON text under `"tuned_vehicle"`.
#[pyfunction]
#[pyo3(signature = (vehicle = None, budget = 2000, seed = 0, optimiser = "nelder-mead", time_limit = None, max_y_z = None))]
pub fn tune<'py>(
    py: Python<'py>,
    vehicle: Option<&Bound<'py, PyAny>>,
    budget: usize,
    seed: u64,
    optimiser: &str,
    time_limit: Option<f64>,
    max_y_z: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (label, f) = vehicle_of(vehicle)?;
    let optimiser = match optimiser {
        "nelder-mead" => Optimiser::NelderMead,
        "particle-swarm" => Optimiser::ParticleSwarm,
        "hybrid" => Optimiser::Hybrid,
        o => {
            return Err(input(format!(
                "optimiser must be \"nelder-mead\", \"particle-swarm\" or \"hybrid\", is {o:?}"
            )))
        }
    };
    let time_limit = match time_limit {
        Some(t) if !(t.is_finite() && t > 0.0) => {
            return Err(input(format!(
                "time_limit must be a positive number of seconds, is {t}"
            )))
        }
        t => t.map(Duration::from_secs_f64),
    };
    let settings = TuneSettings {
        optimiser,
        budget,
        seed,
        time_limit,
        max_y_z,
        ..TuneSettings::default()
    };
    let fail = |e: String| TuneError::new_err(format!("{label}: {e}"));
    let (r, tuned_text) = py
        .detach(|| {
            let r = run_tune(&f, &settings, &|_| {}).map_err(|e| e.to_string())?;
            let mut text = None;
            if r.after.certifies() {
                let tuned = tuned_vehicle(&f, &r.after);
                if certified_set_file(&tuned, &mut |_| {}).is_ok() {
                    let command = format!(
                        "tubesynth.tune(budget={budget}, seed={seed}, optimiser={:?})",
                        settings.optimiser.name()
                    );
                    text = Some(
                        tuned_vehicle_text(&f, &tuned, &r.before, &r.after, &command)
                            .map_err(|e| e.to_string())?,
                    );
                }
            }
            Ok::<_, String>((r, text))
        })
        .map_err(fail)?;
    let report = tune_report(&f.name, &r, &settings, tuned_text.is_some());
    let json = serde_json::to_string(&report).map_err(|e| fail(e.to_string()))?;
    let dict = py.import("json")?.call_method1("loads", (json,))?;
    if let Some(t) = tuned_text {
        dict.set_item("tuned_vehicle", t)?;
    }
    Ok(dict)
}
