//! The tube set file (`*.tube.ron`, `*.tube.json`): everything a tube MPC needs, written by
//! `tubesynth synth` and read here without the synthesis crate.
//!
//! Matrices are arrays of rows. States are ordered as `state_names`
//! (vy_p, vx_p, yaw_rate, e_psi, e_y, s), inputs as `input_names` (β_xf, β_yf, β_r).
//! Unbounded limits (the distance `s`) are `null` in JSON and `None` in RON.
//! The field-by-field reference is `docs/set-file.md`.

use super::{FileFormat, HFile, SchemaError, ZFile};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of a tube set file.
pub const TUBE_FORMAT: &str = "tubesynth-tube";
/// The version this build reads and writes.
pub const TUBE_VERSION: u32 = 1;
/// States of the vehicle model.
pub const N_STATES: usize = 6;
/// Inputs of the vehicle model.
pub const N_INPUTS: usize = 3;

/// The vehicle and the operating point (field names as in the vehicle file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelRecord {
    /// m, kg.
    pub mass: f64,
    /// I_z, kg m².
    pub yaw_inertia: f64,
    /// CoG to front axle, m.
    pub a: f64,
    /// CoG to rear axle, m.
    pub b: f64,
    /// C_α per tyre, N/rad.
    pub cornering_stiffness: f64,
    /// Friction coefficient μ the controller assumes.
    pub mu: f64,
    /// Nominal speed v̄, m/s.
    pub v_nominal: f64,
    /// Sampling time Ts, s.
    pub ts: f64,
}

/// The disturbance set W_d = G [−1, 1]^6.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceRecord {
    /// `PerStep` or `Rate`.
    pub reading: String,
    /// w_max of the vehicle file.
    pub w_max: Vec<f64>,
    /// G (6 × 6).
    pub generators: Vec<Vec<f64>>,
}

/// The envelope Ξ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeRecord {
    /// Lower state bounds (`None`: unbounded).
    pub lo: Vec<Option<f64>>,
    /// Upper state bounds.
    pub hi: Vec<Option<f64>>,
    /// α_max, rad.
    pub alpha_max: f64,
    /// k = p + b in the slip rows |vy_p − k ψ̇| ≤ slip_bound.
    pub slip_gain: f64,
    /// tan(α_max) · v_min.
    pub slip_bound: f64,
}

/// Input bounds U and rate bounds ΔU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputsRecord {
    /// Lower bounds.
    pub lo: Vec<f64>,
    /// Upper bounds.
    pub hi: Vec<f64>,
    /// |u_k − u_{k−1}| ≤ rate (per step).
    pub rate: Vec<f64>,
}

/// The discrete model and the gain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatricesRecord {
    /// Ad (6 × 6).
    pub ad: Vec<Vec<f64>>,
    /// Bd (6 × 3).
    pub bd: Vec<Vec<f64>>,
    /// Γ (6 × 6).
    pub gamma: Vec<Vec<f64>>,
    /// K (3 × 6), u = ū + K (ξ − ξ̄).
    pub k: Vec<Vec<f64>>,
    /// A_K = Ad + Bd K (6 × 6).
    pub ak: Vec<Vec<f64>>,
}

/// Bounds of the nonlinearity over Ξ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NonlinearityRecord {
    /// `componentwise` or `paper`.
    pub mode: String,
    /// J̄ ≥ sup |∂g/∂ξ| (6 × 6).
    pub jbar: Vec<Vec<f64>>,
    /// |Γ| J̄ (6 × 6).
    pub jbar_d: Vec<Vec<f64>>,
    /// L ≥ sup ‖∂g/∂ξ‖₂.
    pub lipschitz: f64,
    /// L_d, the Lipschitz constant of Γ g.
    pub lipschitz_d: f64,
}

/// One iteration of Algorithm 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IterationEntry {
    /// Box-hull half-widths of Ω_i.
    pub radii: Vec<f64>,
    /// Relative change of the radii.
    pub step: f64,
    /// Generator count of Ω_i.
    pub generators: usize,
}

/// The small-gain analysis and the Algorithm-1 record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisRecord {
    /// ρ(Σ|A_K^k Γ| J̄) (or L_d ‖Σ|A_K^k|𝟙‖₂): below 1.
    pub small_gain_margin: f64,
    /// Fixed point r* of the radius recursion.
    pub r_star: Vec<f64>,
    /// Radii of the linear tube (no nonlinear term).
    pub linear_radii: Vec<f64>,
    /// `converged` or the limit that stopped Algorithm 1.
    pub iteration_status: String,
    /// Ω₁, Ω₂, … of Algorithm 1.
    pub iterations: Vec<IterationEntry>,
}

/// One block Z_b of the tube with its Raković closing data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TubeBlockRecord {
    /// `lateral`, `longitudinal` or `full`.
    pub name: String,
    /// Its states (indices).
    pub states: Vec<usize>,
    /// Z_b = (1 − α)⁻¹ ⊕_{i<s} A_K^i W̃_b, in the block's coordinates.
    pub zonotope: ZFile,
    /// Terms s.
    pub s: usize,
    /// α with A_K^s W̃ ⊆ α W̃.
    pub alpha: f64,
    /// Generators of W̃_b = W_d ⊕ B(r̄) (rows = block states).
    pub w_tilde: Vec<Vec<f64>>,
}

/// The certified tube Z = Π_b Z_b.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TubeRecord {
    /// Radii r̄ at which the Lipschitz box is taken.
    pub r_bar: Vec<f64>,
    /// Box-hull half-widths of Z.
    pub radii: Vec<f64>,
    /// Half-width of Z on s, for (33).
    pub s_z: f64,
    /// Half-width of Z on e_y, for (33).
    pub y_z: f64,
    /// The blocks.
    pub blocks: Vec<TubeBlockRecord>,
    /// An H-polytope that contains Z (bounded size, 6-D).
    pub outer: HFile,
    /// Smallest relative slack of the certificate.
    pub certificate_slack: f64,
}

/// One row aᵀξ ≤ b of Ξ and its tightened offset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RowRecord {
    /// E.g. `e_y ≤`, `rear slip ≥`.
    pub name: String,
    /// a.
    pub a: Vec<f64>,
    /// b of Ξ.
    pub b: f64,
    /// b̄ of Ξ̄ = Ξ ⊖ Z.
    pub b_tight: f64,
}

/// Ξ̄, Ū, ΔU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TightenedRecord {
    /// Ξ̄ as rows (box rows, then the slip rows).
    pub state_rows: Vec<RowRecord>,
    /// The box part of Ξ̄, lower bounds.
    pub state_lo: Vec<Option<f64>>,
    /// The box part of Ξ̄, upper bounds.
    pub state_hi: Vec<Option<f64>>,
    /// Ū lower bounds.
    pub input_lo: Vec<f64>,
    /// Ū upper bounds.
    pub input_hi: Vec<f64>,
    /// ΔU (not tightened).
    pub input_rate: Vec<f64>,
}

/// A tube set file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TubeFile {
    /// [`TUBE_FORMAT`].
    pub format: String,
    /// [`TUBE_VERSION`].
    pub version: u32,
    /// The vehicle file's name.
    pub name: String,
    /// The vehicle file it came from.
    pub source: String,
    /// State names.
    pub state_names: Vec<String>,
    /// Input names.
    pub input_names: Vec<String>,
    /// The vehicle.
    pub model: ModelRecord,
    /// W_d.
    pub disturbance: DisturbanceRecord,
    /// Ξ.
    pub envelope: EnvelopeRecord,
    /// U and ΔU.
    pub inputs: InputsRecord,
    /// Ad, Bd, Γ, K, A_K.
    pub matrices: MatricesRecord,
    /// J̄, L.
    pub nonlinearity: NonlinearityRecord,
    /// Small gain and Algorithm 1.
    pub analysis: AnalysisRecord,
    /// Z.
    pub tube: TubeRecord,
    /// Ξ̄, Ū, ΔU.
    pub tightened: TightenedRecord,
}

struct Check<'a>(&'a str);

impl Check<'_> {
    fn field(&self, f: &str) -> String {
        format!("{}{f}", self.0)
    }
    fn finite(&self, f: &str, xs: &[f64]) -> Result<(), SchemaError> {
        match xs.iter().position(|x| !x.is_finite()) {
            Some(j) => Err(SchemaError::invalid(
                format!("{}[{j}]", self.field(f)),
                format!("is {}, not a finite number", xs[j]),
            )),
            None => Ok(()),
        }
    }
    fn vector(&self, f: &str, xs: &[f64], len: usize) -> Result<(), SchemaError> {
        if xs.len() != len {
            return Err(SchemaError::invalid(
                self.field(f),
                format!("has {} entries, expected {len}", xs.len()),
            ));
        }
        self.finite(f, xs)
    }
    fn matrix(&self, f: &str, m: &[Vec<f64>], rows: usize, cols: usize) -> Result<(), SchemaError> {
        if m.len() != rows {
            return Err(SchemaError::invalid(
                self.field(f),
                format!("has {} rows, expected {rows}", m.len()),
            ));
        }
        for (i, r) in m.iter().enumerate() {
            self.vector(&format!("{f}[{i}]"), r, cols)?;
        }
        Ok(())
    }
    fn optional(&self, f: &str, xs: &[Option<f64>], len: usize) -> Result<(), SchemaError> {
        if xs.len() != len {
            return Err(SchemaError::invalid(
                self.field(f),
                format!("has {} entries, expected {len}", xs.len()),
            ));
        }
        let v: Vec<f64> = xs.iter().flatten().copied().collect();
        self.finite(f, &v)
    }
}

fn positive(field: &str, x: f64) -> Result<(), SchemaError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(SchemaError::invalid(
            field,
            format!("must be positive, is {x}"),
        ))
    }
}

impl TubeFile {
    /// Read and validate a `.tube.ron` or `.tube.json` file.
    pub fn load(path: &Path) -> Result<Self, SchemaError> {
        let fmt = FileFormat::from_path(path)?;
        let text = std::fs::read_to_string(path)?;
        Self::parse(&text, fmt)
    }

    /// Parse and validate text.
    pub fn parse(text: &str, fmt: FileFormat) -> Result<Self, SchemaError> {
        let f: Self = fmt.parse(text)?;
        f.validate()?;
        Ok(f)
    }

    /// Header, every dimension, every number's finiteness, and non-empty tightened sets.
    pub fn validate(&self) -> Result<(), SchemaError> {
        if self.format != TUBE_FORMAT {
            return Err(SchemaError::invalid(
                "format",
                format!("is {:?}, expected {TUBE_FORMAT:?}", self.format),
            ));
        }
        if self.version != TUBE_VERSION {
            return Err(SchemaError::invalid(
                "version",
                format!(
                    "is {}, this build reads version {TUBE_VERSION}",
                    self.version
                ),
            ));
        }
        let (n, m) = (N_STATES, N_INPUTS);
        if self.state_names.len() != n {
            return Err(SchemaError::invalid(
                "state_names",
                format!("expected {n} names"),
            ));
        }
        if self.input_names.len() != m {
            return Err(SchemaError::invalid(
                "input_names",
                format!("expected {m} names"),
            ));
        }
        let md = &self.model;
        for (f, x) in [
            ("model.mass", md.mass),
            ("model.yaw_inertia", md.yaw_inertia),
            ("model.a", md.a),
            ("model.b", md.b),
            ("model.cornering_stiffness", md.cornering_stiffness),
            ("model.mu", md.mu),
            ("model.v_nominal", md.v_nominal),
            ("model.ts", md.ts),
        ] {
            positive(f, x)?;
        }
        let c = Check("disturbance.");
        if self.disturbance.reading != "PerStep" && self.disturbance.reading != "Rate" {
            return Err(SchemaError::invalid(
                "disturbance.reading",
                format!(
                    "is {:?}, expected \"PerStep\" or \"Rate\"",
                    self.disturbance.reading
                ),
            ));
        }
        c.vector("w_max", &self.disturbance.w_max, n)?;
        c.matrix("generators", &self.disturbance.generators, n, n)?;
        let c = Check("envelope.");
        c.optional("lo", &self.envelope.lo, n)?;
        c.optional("hi", &self.envelope.hi, n)?;
        c.finite("alpha_max", &[self.envelope.alpha_max])?;
        c.finite("slip_gain", &[self.envelope.slip_gain])?;
        c.finite("slip_bound", &[self.envelope.slip_bound])?;
        let c = Check("inputs.");
        c.vector("lo", &self.inputs.lo, m)?;
        c.vector("hi", &self.inputs.hi, m)?;
        c.vector("rate", &self.inputs.rate, m)?;
        let c = Check("matrices.");
        c.matrix("ad", &self.matrices.ad, n, n)?;
        c.matrix("bd", &self.matrices.bd, n, m)?;
        c.matrix("gamma", &self.matrices.gamma, n, n)?;
        c.matrix("k", &self.matrices.k, m, n)?;
        c.matrix("ak", &self.matrices.ak, n, n)?;
        let c = Check("nonlinearity.");
        c.matrix("jbar", &self.nonlinearity.jbar, n, n)?;
        c.matrix("jbar_d", &self.nonlinearity.jbar_d, n, n)?;
        c.finite("lipschitz", &[self.nonlinearity.lipschitz])?;
        c.finite("lipschitz_d", &[self.nonlinearity.lipschitz_d])?;
        let c = Check("analysis.");
        c.vector("r_star", &self.analysis.r_star, n)?;
        c.vector("linear_radii", &self.analysis.linear_radii, n)?;
        for (i, it) in self.analysis.iterations.iter().enumerate() {
            c.vector(&format!("iterations[{i}].radii"), &it.radii, n)?;
        }
        self.validate_tube()?;
        self.validate_tightened()
    }

    fn validate_tube(&self) -> Result<(), SchemaError> {
        let n = N_STATES;
        let t = &self.tube;
        let c = Check("tube.");
        c.vector("r_bar", &t.r_bar, n)?;
        c.vector("radii", &t.radii, n)?;
        c.finite("s_z", &[t.s_z])?;
        c.finite("y_z", &[t.y_z])?;
        let mut covered = [false; N_STATES];
        for (k, b) in t.blocks.iter().enumerate() {
            let f = format!("blocks[{k}]");
            let nb = b.states.len();
            for &s in &b.states {
                if s >= n || covered[s] {
                    return Err(SchemaError::invalid(
                        format!("tube.{f}.states"),
                        format!("state {s} is out of range or in two blocks"),
                    ));
                }
                covered[s] = true;
            }
            c.vector(&format!("{f}.zonotope.center"), &b.zonotope.center, nb)?;
            let g = &b.zonotope.generators;
            let cols = g.first().map_or(0, |r| r.len());
            c.matrix(&format!("{f}.zonotope.generators"), g, nb, cols)?;
            let wc = b.w_tilde.first().map_or(0, |r| r.len());
            c.matrix(&format!("{f}.w_tilde"), &b.w_tilde, nb, wc)?;
            if !(b.alpha >= 0.0 && b.alpha < 1.0) {
                return Err(SchemaError::invalid(
                    format!("tube.{f}.alpha"),
                    format!("must lie in [0, 1), is {}", b.alpha),
                ));
            }
        }
        if covered.iter().any(|c| !c) {
            return Err(SchemaError::invalid(
                "tube.blocks",
                "do not cover every state",
            ));
        }
        let h = &t.outer;
        c.matrix("outer.a", &h.a, h.a.len(), n)?;
        c.vector("outer.b", &h.b, h.a.len())?;
        Ok(())
    }

    fn validate_tightened(&self) -> Result<(), SchemaError> {
        let (n, m) = (N_STATES, N_INPUTS);
        let t = &self.tightened;
        let c = Check("tightened.");
        for (i, r) in t.state_rows.iter().enumerate() {
            c.vector(&format!("state_rows[{i}].a"), &r.a, n)?;
            c.finite(&format!("state_rows[{i}].b"), &[r.b, r.b_tight])?;
        }
        c.optional("state_lo", &t.state_lo, n)?;
        c.optional("state_hi", &t.state_hi, n)?;
        c.vector("input_lo", &t.input_lo, m)?;
        c.vector("input_hi", &t.input_hi, m)?;
        c.vector("input_rate", &t.input_rate, m)?;
        for i in 0..n {
            if let (Some(lo), Some(hi)) = (t.state_lo[i], t.state_hi[i]) {
                if lo > hi {
                    return Err(SchemaError::invalid(
                        format!("tightened.state_lo[{i}]"),
                        format!(
                            "the tightened {} range [{lo}, {hi}] is empty",
                            self.state_names[i]
                        ),
                    ));
                }
            }
        }
        for j in 0..m {
            if t.input_lo[j] > t.input_hi[j] {
                return Err(SchemaError::invalid(
                    format!("tightened.input_lo[{j}]"),
                    format!(
                        "the tightened {} range [{}, {}] is empty",
                        self.input_names[j], t.input_lo[j], t.input_hi[j]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Render in a format (pretty, trailing newline).
    pub fn render(&self, fmt: FileFormat) -> Result<String, SchemaError> {
        fmt.render(self)
    }
}
