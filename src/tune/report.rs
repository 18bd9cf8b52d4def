//! The `--report` JSON of a tuning run:
//! `{"vehicle", "objective": "margin", "before": D, "after": D, "evaluations", "seconds", "seed",
//! "optimiser", "max_y_z", "certified"}` with D = `{"margin", "objective", "small_gain", "y_z",
//! "s_z", "input_share": [3], "binding", "weights"}`. Figures a design does not have (no tube) are `null`.

use super::objective::{Evaluation, Outcome};
use super::tuner::{TuneResult, TuneSettings};
use crate::vehicle::{TubeGain, Weights};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One design in the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignReport {
    /// κ* (0 without a certified tube at any scale).
    pub margin: f64,
    /// The tuner's objective: κ*, or min(κ*, cap / y_Z) under `--max-y-z`.
    pub objective: f64,
    /// ρ(M), when known.
    pub small_gain: Option<f64>,
    /// Half-width of Z on e_y, m.
    pub y_z: Option<f64>,
    /// Half-width of Z on s, m.
    pub s_z: Option<f64>,
    /// K·Z share of each input's range (β_xf, β_yf, β_r).
    pub input_share: Option<[f64; 3]>,
    /// The constraint that sets κ*, or `small gain`, or `closing`.
    pub binding: String,
    /// The weights: `{"lateral": {"q", "r"}, "longitudinal": {"q", "r"}}` or `{"full": …}`.
    pub weights: BTreeMap<String, Weights>,
}

/// The report of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneReport {
    /// Vehicle name.
    pub vehicle: String,
    /// Always `margin`.
    pub objective: String,
    /// The file's own weights.
    pub before: DesignReport,
    /// The chosen weights.
    pub after: DesignReport,
    /// Evaluations made.
    pub evaluations: usize,
    /// Wall-clock time of the search, s.
    pub seconds: f64,
    /// The seed.
    pub seed: u64,
    /// The optimiser.
    pub optimiser: String,
    /// The y_Z cap, m, if one was set.
    pub max_y_z: Option<f64>,
    /// Whether the chosen design certifies at the file's W and its set file verified.
    pub certified: bool,
}

/// The weights of a gain design as the report names them.
pub fn weights_map(g: &TubeGain) -> BTreeMap<String, Weights> {
    match g {
        TubeGain::BlockDiagonal {
            lateral,
            longitudinal,
        } => BTreeMap::from([
            ("lateral".to_string(), lateral.clone()),
            ("longitudinal".to_string(), longitudinal.clone()),
        ]),
        TubeGain::Full(w) => BTreeMap::from([("full".to_string(), w.clone())]),
    }
}

/// One design of the report.
pub fn design_report(e: &Evaluation) -> DesignReport {
    let weights = weights_map(&e.gain);
    match &e.outcome {
        Outcome::Margin(f) => DesignReport {
            margin: f.margin,
            objective: f.objective,
            small_gain: Some(f.small_gain),
            y_z: Some(f.y_z),
            s_z: Some(f.s_z),
            input_share: Some(f.input_share),
            binding: f.binding.clone(),
            weights,
        },
        Outcome::Failed(_) => DesignReport {
            margin: 0.0,
            objective: 0.0,
            small_gain: None,
            y_z: None,
            s_z: None,
            input_share: None,
            binding: "closing".into(),
            weights,
        },
        Outcome::SmallGain(rho) => DesignReport {
            margin: 0.0,
            objective: 0.0,
            small_gain: Some(*rho),
            y_z: None,
            s_z: None,
            input_share: None,
            binding: "small gain".into(),
            weights,
        },
    }
}

/// The report of a run; `certified` says whether the chosen set file was written.
pub fn tune_report(
    vehicle: &str,
    r: &TuneResult,
    settings: &TuneSettings,
    certified: bool,
) -> TuneReport {
    TuneReport {
        vehicle: vehicle.to_string(),
        objective: "margin".into(),
        before: design_report(&r.before),
        after: design_report(&r.after),
        evaluations: r.evaluations,
        seconds: r.elapsed.as_secs_f64(),
        seed: settings.seed,
        optimiser: settings.optimiser.name().into(),
        max_y_z: settings.max_y_z,
        certified,
    }
}
