//! Vehicle parameter files (RON): the car, the operating point, the constraint sets, the
//! disturbance and the tube design. Field by field, with units: `docs/vehicle-file.md`.
//!
//! Parsing errors carry RON's line and column; a value that parses but is out of range is
//! reported with the field's path and the line and column where that field is written.

use super::Disturbance;
use crate::model::{BicycleModel, Envelope, VehicleError, VehicleParams};
use serde::{Deserialize, Serialize};

/// A closed interval `(lo, hi)`.
pub type Interval = (f64, f64);

/// The state envelope Ξ as written in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeFile {
    /// Lateral velocity of the centre of percussion, m/s.
    pub vy_p: Interval,
    /// Longitudinal velocity, m/s (the lower bound must be positive).
    pub vx_p: Interval,
    /// Yaw rate, rad/s.
    pub yaw_rate: Interval,
    /// Heading error, rad.
    pub e_psi: Interval,
    /// Lateral offset from the centre line (the road bounds), m.
    pub e_y: Interval,
    /// Distance along the road, m; `None` = unbounded.
    #[serde(default)]
    pub s: Option<Interval>,
    /// Rear slip-angle bound α_max, degrees.
    pub alpha_max_deg: f64,
}

/// Bounds per input (normalised forces β, dimensionless).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputsFile<T> {
    /// Front longitudinal force β_xf.
    pub beta_xf: T,
    /// Front lateral force β_yf.
    pub beta_yf: T,
    /// Rear longitudinal force β_r.
    pub beta_r: T,
}

/// LQR weights of one block (diagonals of positive definite Q_K and R_K).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weights {
    /// Diagonal of Q_K.
    pub q: Vec<f64>,
    /// Diagonal of R_K.
    pub r: Vec<f64>,
}

/// The tube gain design (SPEC §8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TubeGain {
    /// One LQR per block (the paper's design): lateral (4 states, 1 input), longitudinal (2, 2).
    BlockDiagonal {
        /// Weights of the lateral block (vy_p, yaw_rate, e_psi, e_y; β_yf).
        lateral: Weights,
        /// Weights of the longitudinal block (vx_p, s; β_xf, β_r).
        longitudinal: Weights,
    },
    /// One 6-D LQR (6 state weights, 3 input weights).
    Full(Weights),
}

/// How the nonlinearity is bounded (SPEC §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Bounding {
    /// The componentwise matrix J̄ (default).
    #[default]
    Componentwise,
    /// The paper's single Lipschitz constant.
    Paper,
}

/// Settings of the tube synthesis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SynthesisFile {
    /// Accuracy ε of the outer approximation.
    pub epsilon: f64,
    /// Iteration limit of Algorithm 1.
    pub max_iterations: usize,
    /// Vertex (and facet) limit of explicit polytopes made from the tube.
    pub max_vertices: usize,
    /// Generator limit of the zonotopes (iterates of Algorithm 1 and the tube).
    pub max_generators: usize,
    /// Wall-clock limit of the synthesis, s.
    pub time_limit_s: f64,
}

impl Default for SynthesisFile {
    fn default() -> Self {
        Self {
            epsilon: 1e-3,
            max_iterations: 1000,
            max_vertices: 200_000,
            max_generators: 200_000,
            time_limit_s: 120.0,
        }
    }
}

/// A vehicle parameter file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    /// A short name, used in outputs.
    pub name: String,
    /// The car.
    pub vehicle: VehicleParams,
    /// Nominal speed v̄, m/s.
    pub v_nominal: f64,
    /// Tube sampling time Ts, s.
    pub ts: f64,
    /// State envelope Ξ.
    pub envelope: EnvelopeFile,
    /// Input bounds U.
    pub inputs: InputsFile<Interval>,
    /// Input rate bounds ΔU: |u_k − u_{k−1}| per step.
    pub input_rates: InputsFile<f64>,
    /// The disturbance set W and its reading.
    pub disturbance: Disturbance,
    /// Tube gain design.
    pub tube_gain: TubeGain,
    /// Bounding mode of the nonlinearity.
    #[serde(default)]
    pub bounding: Bounding,
    /// Synthesis settings.
    #[serde(default)]
    pub synthesis: SynthesisFile,
}

/// A file's error: the message, with the position where known.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", position.map(|(l, c)| format!("line {l}, column {c}: ")).unwrap_or_default())]
pub struct VehicleFileError {
    /// (line, column), 1-based.
    pub position: Option<(usize, usize)>,
    /// What is wrong, naming the field.
    pub message: String,
}

impl VehicleFile {
    /// Parse and validate RON text.
    pub fn parse(text: &str) -> Result<Self, VehicleFileError> {
        let f: VehicleFile = ron::from_str(text).map_err(|e| VehicleFileError {
            position: Some((e.span.start.line, e.span.start.col)),
            message: e.code.to_string(),
        })?;
        f.validate().map_err(|(path, message)| VehicleFileError {
            position: locate(text, &path),
            message,
        })?;
        Ok(f)
    }

    /// The continuous model at the nominal speed.
    pub fn model(&self) -> Result<BicycleModel, VehicleError> {
        BicycleModel::new(self.vehicle, self.v_nominal)
    }

    /// The envelope Ξ in state order.
    pub fn envelope(&self) -> Envelope {
        let e = &self.envelope;
        let s = e.s.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        Envelope {
            lo: [e.vy_p.0, e.vx_p.0, e.yaw_rate.0, e.e_psi.0, e.e_y.0, s.0],
            hi: [e.vy_p.1, e.vx_p.1, e.yaw_rate.1, e.e_psi.1, e.e_y.1, s.1],
            alpha_max: e.alpha_max_deg.to_radians(),
        }
    }

    /// The range checks of [`VehicleFile::parse`] on a record that is already parsed, such
    /// as the one a set file embeds; the message names the field.
    pub fn check_ranges(&self) -> Result<(), String> {
        self.validate().map_err(|(_, message)| message)
    }

    /// Every range check, as (field path, message).
    fn validate(&self) -> Result<(), (Vec<&'static str>, String)> {
        let bad = |path: Vec<&'static str>, m: String| Err((path, m));
        let positive =
            |path: Vec<&'static str>, v: f64| -> Result<(), (Vec<&'static str>, String)> {
                if v.is_finite() && v > 0.0 {
                    Ok(())
                } else {
                    Err((
                        path.clone(),
                        format!("{}: must be finite and positive, is {v}", path.join(".")),
                    ))
                }
            };
        if let Err(VehicleError::Parameter { field, problem }) = self.vehicle.validate() {
            return bad(
                vec!["vehicle", field],
                format!("vehicle.{field}: {problem}"),
            );
        }
        positive(vec!["v_nominal"], self.v_nominal)?;
        positive(vec!["ts"], self.ts)?;
        if self.ts > 1.0 {
            return bad(
                vec!["ts"],
                format!(
                    "ts: a tube sampling time of {} s is implausible (≤ 1 s expected)",
                    self.ts
                ),
            );
        }
        let env = self.envelope();
        if let Err(VehicleError::Parameter { field, problem }) = env.validate() {
            let key: &'static str = if field == "alpha_max" {
                "alpha_max_deg"
            } else {
                field
            };
            return bad(vec!["envelope", key], format!("envelope.{key}: {problem}"));
        }
        if self.v_nominal < env.lo[1] || self.v_nominal > env.hi[1] {
            return bad(
                vec!["v_nominal"],
                format!(
                    "v_nominal: {} m/s is outside the envelope's vx_p range [{}, {}]",
                    self.v_nominal, env.lo[1], env.hi[1]
                ),
            );
        }
        let inputs = [
            ("beta_xf", self.inputs.beta_xf),
            ("beta_yf", self.inputs.beta_yf),
            ("beta_r", self.inputs.beta_r),
        ];
        for (name, (lo, hi)) in inputs {
            if !(lo.is_finite() && hi.is_finite())
                || lo > hi
                || lo > 0.0
                || hi < 0.0
                || lo < -1.0
                || hi > 1.0
            {
                return bad(vec!["inputs", name], format!("inputs.{name}: [{lo}, {hi}] must be a finite interval within the friction limit [-1, 1] that contains 0"));
            }
        }
        let rates = [
            ("beta_xf", self.input_rates.beta_xf),
            ("beta_yf", self.input_rates.beta_yf),
            ("beta_r", self.input_rates.beta_r),
        ];
        for (name, v) in rates {
            positive(vec!["input_rates", name], v)?;
        }
        self.disturbance
            .check()
            .or_else(|m| bad(vec!["disturbance"], m))?;
        let check_weights = |block: &'static str,
                             wts: &Weights,
                             nq: usize,
                             nr: usize|
         -> Result<(), (Vec<&'static str>, String)> {
            for (key, v, n) in [("q", &wts.q, nq), ("r", &wts.r, nr)] {
                if v.len() != n {
                    return Err((
                        vec!["tube_gain", block, key],
                        format!(
                            "tube_gain.{block}.{key}: needs {n} diagonal entries, has {}",
                            v.len()
                        ),
                    ));
                }
                if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                    return Err((vec!["tube_gain", block, key], format!("tube_gain.{block}.{key}: every entry must be positive (positive definite weight), found {x}")));
                }
            }
            Ok(())
        };
        match &self.tube_gain {
            TubeGain::BlockDiagonal {
                lateral,
                longitudinal,
            } => {
                check_weights("lateral", lateral, 4, 1)?;
                check_weights("longitudinal", longitudinal, 2, 2)?;
            }
            TubeGain::Full(w) => check_weights("Full", w, 6, 3)?,
        }
        let s = &self.synthesis;
        if !(s.epsilon > 0.0 && s.epsilon < 1.0) {
            return bad(
                vec!["synthesis", "epsilon"],
                format!("synthesis.epsilon: must lie in (0, 1), is {}", s.epsilon),
            );
        }
        if s.max_iterations == 0 || s.max_vertices == 0 || s.max_generators == 0 {
            return bad(
                vec!["synthesis"],
                "synthesis: max_iterations, max_vertices and max_generators must be at least 1"
                    .into(),
            );
        }
        if !(s.time_limit_s.is_finite() && s.time_limit_s > 0.0) {
            return bad(
                vec!["synthesis", "time_limit_s"],
                format!(
                    "synthesis.time_limit_s: must be positive, is {}",
                    s.time_limit_s
                ),
            );
        }
        Ok(())
    }
}

/// Line and column (1-based) of the field `path` (e.g. ["envelope", "vx_p"]): each key is
/// searched for as `key:` after the previous one.
fn locate(text: &str, path: &[&str]) -> Option<(usize, usize)> {
    // search in a copy with the `//` comments blanked out, byte for byte
    let mut masked = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        let body = line.strip_suffix('\n').unwrap_or(line);
        match body.find("//") {
            Some(i) => {
                masked.push_str(&body[..i]);
                masked.extend(std::iter::repeat_n(' ', body.len() - i));
            }
            None => masked.push_str(body),
        }
        if line.ends_with('\n') {
            masked.push('\n');
        }
    }
    let text = masked.as_str();
    let mut from = 0;
    let mut at = None;
    for key in path {
        let pat = format!("{key}:");
        let mut search = from;
        let found = loop {
            let i = text[search..].find(&pat)? + search;
            let before = text[..i].chars().next_back();
            if before.is_none_or(|c| !(c.is_alphanumeric() || c == '_')) {
                break i;
            }
            search = i + pat.len();
        };
        at = Some(found);
        from = found + pat.len();
    }
    let i = at?;
    let line = text[..i].matches('\n').count() + 1;
    let col = i - text[..i].rfind('\n').map_or(0, |p| p + 1) + 1;
    Some((line, col))
}
