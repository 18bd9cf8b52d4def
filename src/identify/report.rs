//! The identification report (`--report R.json`): what was read, what was fitted, what it
//! covers, with what confidence, and whether the car then has a tube.

use super::log::LogSummary;
use super::stats::StateStats;
use serde::Serialize;

/// One log as identification used it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogReport {
    /// What the reader found (trials, rows, splits, bad rows, decimation, ignored columns).
    #[serde(flatten)]
    pub read: LogSummary,
    /// Residuals taken (ξ_k ∈ Ξ, u_k ∈ U).
    pub residuals: usize,
    /// Samples left out because (ξ_k, u_k) ∉ Ξ × U.
    pub outside_envelope: usize,
}

/// A W as a vehicle file gives it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WReport {
    /// `PerStep`, `Rate` or `Zonotope`.
    pub reading: String,
    /// w (PerStep, Rate).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub w: Option<Vec<f64>>,
    /// The generators, one per entry (Zonotope).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub generators: Option<Vec<Vec<f64>>>,
    /// Half-widths of W_d's box hull, per state.
    pub w_d_radius: Vec<f64>,
}

/// κ* of the car with the identified W and the file's tube gain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MarginReport {
    /// κ* (`None` when no tube exists at any scale: the small-gain test fails, or a synthesis
    /// error).
    pub kappa: Option<f64>,
    /// The binding constraint, or why there is no κ*.
    pub binding: String,
}

/// The confidence of one sampling unit (docs/identification.md).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnitConfidence {
    /// `trials` or `thinned residuals`.
    pub unit: String,
    /// Independent samples the bound counts.
    pub samples: usize,
    /// Of them, discarded (counted as violated).
    pub discarded: usize,
    /// The decorrelation lag (thinned residuals only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lag: Option<usize>,
    /// ε with P(a new residual ∉ W) ≤ ε at confidence 1 − β (`None`: too few samples).
    pub epsilon: Option<f64>,
    /// What ε assumes.
    pub assumes: String,
}

/// The report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdentifyReport {
    /// The vehicle's name.
    pub vehicle: String,
    /// Per log.
    pub logs: Vec<LogReport>,
    /// `box`, `rate` or `zonotope`.
    pub form: String,
    /// w (box, rate).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub w: Option<Vec<f64>>,
    /// The generators (zonotope).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub generators: Option<Vec<Vec<f64>>>,
    /// Half-widths of the identified W_d's box hull, per state.
    pub w_d_radius: Vec<f64>,
    /// Per state: mean, std, max |e| and where, percentiles, and the centred box.
    pub stats: Vec<StateStats>,
    /// The W the vehicle file had.
    pub file_w: WReport,
    /// Trials used for the fit, and held out.
    pub trials: (usize, usize),
    /// Residuals used for the fit, and held out.
    pub residuals: (usize, usize),
    /// Share of the training residuals inside W (below 1 only with discards).
    pub coverage_train: f64,
    /// Share of the held-out residuals inside W (`None` without a hold-out).
    pub coverage_holdout: Option<f64>,
    /// ε of the trial unit (the headline; see `confidence_by_unit`).
    pub epsilon: Option<f64>,
    /// 1 − β.
    pub confidence: f64,
    /// Residuals discarded from the fit (`--discard`).
    pub discarded: usize,
    /// Per sampling unit, the scenario bound.
    pub confidence_by_unit: Vec<UnitConfidence>,
    /// Trials whose residuals chose the zonotope's directions (and are left out of ε).
    pub direction_trials: usize,
    /// The most correlated pair of states and their correlation.
    pub most_correlated: (String, String, f64),
    /// Volume of W_d over the volume of the box fit (1 for the box).
    pub volume_ratio_to_box: f64,
    /// κ* with the identified W and the file's tube gain (a family: its weakest member's).
    pub margin: MarginReport,
    /// A family's members and their κ* (empty for one vehicle).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub members: Vec<(String, MarginReport)>,
    /// A certified tube with non-empty tightened sets exists (κ* > 1, for every member of a
    /// family; with `--synth`, the synthesis succeeded).
    pub certified: bool,
}
