//! The tube set file (`*.tube.ron`, `*.tube.json`): everything a tube MPC needs, written by
//! `tubesynth synth` and read here without the synthesis crate.
//!
//! Matrices are arrays of rows. States are ordered as `state_names`
//! (vy_p, vx_p, yaw_rate, e_psi, e_y, s), inputs as `input_names` (β_xf, β_yf, β_r).
//! Unbounded limits (the distance `s`) are `null` in JSON and `None` in RON.
//! The field-by-field reference is `docs/set-file.md`.

use super::header::{check_header, SchemaFile};
use super::{FileFormat, SchemaError, VehicleFile};
use serde::{Deserialize, Serialize};

/// The `format` field of a tube set file.
pub const TUBE_FORMAT: &str = "tubesynth-tube";
/// The version this build reads and writes. Version 2 dropped `synthesis.seconds` (the
/// wall-clock time, which made files differ between runs); version 1 files are refused —
/// re-run `tubesynth synth` (see `docs/set-file.md`).
pub const TUBE_VERSION: u32 = 2;
/// States of the vehicle model.
pub const N_STATES: usize = 6;
/// Inputs of the vehicle model.
pub const N_INPUTS: usize = 3;

/// The model a tube was built on (field names as in the vehicle file where they overlap).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelRecord {
    /// Sampling time Ts, s.
    pub ts: f64,
    /// Nominal speed v̄, m/s.
    pub v_nominal: f64,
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
    /// (vy_p, vx_p, yaw_rate, e_psi, e_y, s).
    pub state_names: Vec<String>,
    /// (beta_xf, beta_yf, beta_r).
    pub input_names: Vec<String>,
    /// Continuous A (6 × 6) of the split about v̄.
    pub a_cont: Vec<Vec<f64>>,
    /// Continuous B (6 × 3).
    pub b_cont: Vec<Vec<f64>>,
    /// Ad = e^{A Ts} (6 × 6).
    pub ad: Vec<Vec<f64>>,
    /// Bd = Γ B (6 × 3).
    pub bd: Vec<Vec<f64>>,
    /// Γ = ∫₀^{Ts} e^{Aτ} dτ (6 × 6).
    pub gamma: Vec<Vec<f64>>,
}

/// The ancillary gain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainRecord {
    /// K (3 × 6), u = ū + K (ξ − ξ̄).
    pub k: Vec<Vec<f64>>,
    /// `block` (lateral and longitudinal LQR) or `full`.
    pub structure: String,
    /// The LQR state weight (6 × 6; block-diagonal for `block`).
    pub q: Vec<Vec<f64>>,
    /// The LQR input weight (3 × 3).
    pub r: Vec<Vec<f64>>,
}

/// The disturbance W_d.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceRecord {
    /// `PerStep`, `Rate` or `Zonotope`: how the vehicle file gives W.
    pub reading: String,
    /// w_max of the vehicle file (`Zonotope`: the box-hull half-widths of its W).
    pub w_max: Vec<f64>,
    /// Lower corner of W_d's box hull.
    pub w_lo: Vec<f64>,
    /// Upper corner of W_d's box hull.
    pub w_hi: Vec<f64>,
    /// The exact W_d = G [−1, 1]^m the engine uses: G (6 × m; diag(w_max) for `PerStep`,
    /// Γ diag(w_max) for `Rate`, the generators split by the gain's blocks for `Zonotope`).
    pub generators: Vec<Vec<f64>>,
}

/// The bound on the nonlinearity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundRecord {
    /// `componentwise` or `paper`.
    pub mode: String,
    /// |Γ| J̄ (6 × 6): |Γ(g(ξ) − g(ξ̄))| ≤ |Γ| J̄ |ξ − ξ̄|.
    pub jacobian_bound: Vec<Vec<f64>>,
    /// J̄ ≥ sup_Ξ |∂g/∂ξ| (6 × 6).
    pub jbar: Vec<Vec<f64>>,
    /// L_d, the Lipschitz constant of Γ g (the paper mode's bound).
    pub lipschitz: f64,
}

/// A set {x : a x ≤ b}, optionally with a name per row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HRows {
    /// Rows.
    pub a: Vec<Vec<f64>>,
    /// Offsets.
    pub b: Vec<f64>,
    /// Row names (same length as `b`, or empty).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub names: Vec<String>,
}

impl HRows {
    /// The first row with aᵢ x > bᵢ + tol·max(|bᵢ|, 1), if any (`x` has the rows' length). A
    /// NaN anywhere violates the row.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn violated(&self, x: &[f64], tol: f64) -> Option<usize> {
        self.a.iter().zip(&self.b).position(|(a, &b)| {
            let ax: f64 = a.iter().zip(x).map(|(p, q)| p * q).sum();
            !(ax <= b + tol * b.abs().max(1.0))
        })
    }

    /// The name of row `i` (`row i` without names).
    pub fn name(&self, i: usize) -> String {
        self.names
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("row {i}"))
    }
}

/// A constraint set: state rows, input rows and the input-rate box (untightened in
/// `constraints`, tightened in `tightened`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintsRecord {
    /// Ξ (or Ξ̄): the envelope's finite box rows and the two rear-slip rows.
    pub state: HRows,
    /// U (or Ū).
    pub input: HRows,
    /// ΔU lower bounds (per step).
    pub input_rate_lo: Vec<f64>,
    /// ΔU upper bounds (per step).
    pub input_rate_hi: Vec<f64>,
}

/// One block Z_b of the tube.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TubeBlockRecord {
    /// `lateral`, `longitudinal` or `full`.
    pub name: String,
    /// Its states (indices).
    pub states: Vec<usize>,
    /// Centre of the zonotope Z_b (block coordinates).
    pub center: Vec<f64>,
    /// Generators (rows = block states, one column per generator):
    /// Z_b = center ⊕ generators [−1, 1]^m = (1 − α)⁻¹ ⊕_{i<s} A_K^i W̃_b.
    pub generators: Vec<Vec<f64>>,
    /// Terms s of the closing.
    pub s: usize,
    /// α with A_K^s W̃_b ⊆ α W̃_b.
    pub alpha: f64,
    /// Generators of W̃_b = W_d ⊕ B(r̄) (rows = block states).
    pub w_tilde: Vec<Vec<f64>>,
}

/// The certified tube Z = Π_b Z_b.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TubeRecord {
    /// The blocks, with their exact sets.
    pub blocks: Vec<TubeBlockRecord>,
    /// An H-polytope in the 6 error coordinates that contains Z (template directions with
    /// exact support values; bounded row count). An outer bound only.
    pub h: HRows,
    /// Whether `h` is itself robust positively invariant (it is not claimed to be).
    pub h_is_invariant: bool,
    /// Box-hull half-widths of Z.
    pub box_radius: Vec<f64>,
    /// The radii r̄ at which the Lipschitz box is taken.
    pub r_bar: Vec<f64>,
    /// Half-width of Z on s, for (33).
    pub s_z: f64,
    /// Half-width of Z on e_y, for (33).
    pub y_z: f64,
}

/// Tightened constraints Ξ̄ = Ξ ⊖ Z, Ū = U ⊖ K Z, with the rows of the untightened ones; ΔU
/// is not tightened.
pub type TightenedRecord = ConstraintsRecord;

/// How the tube was certified.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CertificateRecord {
    /// `rakovic-zonotope`: W_d ⊕ B(r̄) ⊆ W̃, A_K^s W̃ ⊆ α W̃, Z = (1−α)⁻¹ ⊕ A_K^i W̃, box(Z) ⊆ r̄.
    pub method: String,
    /// The smallest relative slack of those inequalities.
    pub min_slack: f64,
    /// Whether the writer re-checked the file's content before writing it.
    pub checked: bool,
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

/// How the synthesis went. Only deterministic content: the same inputs and tool version
/// give the same record byte for byte (the synthesis time is printed, not stored).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SynthesisRecord {
    /// Iterations of Algorithm 1.
    pub iterations: usize,
    /// `converged` or the limit that stopped Algorithm 1.
    pub iteration_status: String,
    /// The small-gain margin ρ(Σ|A_K^k Γ| J̄) (paper mode: L_d ‖Σ|A_K^k| 𝟙‖₂).
    pub small_gain: f64,
    /// Fixed point r* of the radius recursion.
    pub r_star: Vec<f64>,
    /// Radii of the linear tube (no nonlinear term).
    pub linear_radii: Vec<f64>,
    /// Largest κ (by bisection) for which κ·W_d still gives a certified tube with non-empty
    /// tightened sets.
    pub disturbance_margin: f64,
    /// The tubesynth version that wrote the file.
    pub tool_version: String,
    /// Ω₁, Ω₂, … of Algorithm 1 (for plots).
    pub record: Vec<IterationEntry>,
}

/// A tube set file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TubeFile {
    /// [`TUBE_FORMAT`].
    pub format: String,
    /// [`TUBE_VERSION`].
    pub version: u32,
    /// The full vehicle file it was made from.
    pub vehicle: VehicleFile,
    /// The model.
    pub model: ModelRecord,
    /// K and its weights.
    pub gain: GainRecord,
    /// W_d.
    pub disturbance: DisturbanceRecord,
    /// J̄, |Γ|J̄, L_d.
    pub bound: BoundRecord,
    /// Ξ, U, ΔU.
    pub constraints: ConstraintsRecord,
    /// Z.
    pub tube: TubeRecord,
    /// Ξ̄, Ū, ΔU.
    pub tightened: TightenedRecord,
    /// The certificate.
    pub certificate: CertificateRecord,
    /// The synthesis record.
    pub synthesis: SynthesisRecord,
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
    fn rows(&self, f: &str, h: &HRows, len: usize) -> Result<(), SchemaError> {
        self.matrix(&format!("{f}.a"), &h.a, h.a.len(), len)?;
        self.vector(&format!("{f}.b"), &h.b, h.a.len())?;
        if !h.names.is_empty() && h.names.len() != h.b.len() {
            return Err(SchemaError::invalid(
                self.field(&format!("{f}.names")),
                format!("has {} names for {} rows", h.names.len(), h.b.len()),
            ));
        }
        Ok(())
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

impl SchemaFile for TubeFile {
    /// Header, every dimension, every number's finiteness, and non-empty tightened sets.
    fn validate(&self) -> Result<(), SchemaError> {
        check_header(&self.format, self.version, TUBE_FORMAT, TUBE_VERSION)?;
        let (n, m) = (N_STATES, N_INPUTS);
        let md = &self.model;
        for (f, x) in [
            ("model.ts", md.ts),
            ("model.v_nominal", md.v_nominal),
            ("model.mass", md.mass),
            ("model.yaw_inertia", md.yaw_inertia),
            ("model.a", md.a),
            ("model.b", md.b),
            ("model.cornering_stiffness", md.cornering_stiffness),
            ("model.mu", md.mu),
        ] {
            positive(f, x)?;
        }
        if md.state_names.len() != n || md.input_names.len() != m {
            return Err(SchemaError::invalid(
                "model.state_names",
                format!("expected {n} state and {m} input names"),
            ));
        }
        let c = Check("model.");
        c.matrix("a_cont", &md.a_cont, n, n)?;
        c.matrix("b_cont", &md.b_cont, n, m)?;
        c.matrix("ad", &md.ad, n, n)?;
        c.matrix("bd", &md.bd, n, m)?;
        c.matrix("gamma", &md.gamma, n, n)?;
        let c = Check("gain.");
        c.matrix("k", &self.gain.k, m, n)?;
        c.matrix("q", &self.gain.q, n, n)?;
        c.matrix("r", &self.gain.r, m, m)?;
        if self.gain.structure != "block" && self.gain.structure != "full" {
            return Err(SchemaError::invalid(
                "gain.structure",
                format!(
                    "is {:?}, expected \"block\" or \"full\"",
                    self.gain.structure
                ),
            ));
        }
        let c = Check("disturbance.");
        if super::Reading::from_name(&self.disturbance.reading).is_none() {
            return Err(SchemaError::invalid(
                "disturbance.reading",
                format!(
                    "is {:?}, expected \"PerStep\", \"Rate\" or \"Zonotope\"",
                    self.disturbance.reading
                ),
            ));
        }
        c.vector("w_max", &self.disturbance.w_max, n)?;
        c.vector("w_lo", &self.disturbance.w_lo, n)?;
        c.vector("w_hi", &self.disturbance.w_hi, n)?;
        let wc = self.disturbance.generators.first().map_or(0, Vec::len);
        if wc == 0 {
            return Err(SchemaError::invalid(
                "disturbance.generators",
                "has no generator",
            ));
        }
        c.matrix("generators", &self.disturbance.generators, n, wc)?;
        let c = Check("bound.");
        if self.bound.mode != "componentwise" && self.bound.mode != "paper" {
            return Err(SchemaError::invalid(
                "bound.mode",
                format!(
                    "is {:?}, expected \"componentwise\" or \"paper\"",
                    self.bound.mode
                ),
            ));
        }
        c.matrix("jacobian_bound", &self.bound.jacobian_bound, n, n)?;
        c.matrix("jbar", &self.bound.jbar, n, n)?;
        c.finite("lipschitz", &[self.bound.lipschitz])?;
        let c = Check("constraints.");
        c.rows("state", &self.constraints.state, n)?;
        c.rows("input", &self.constraints.input, m)?;
        c.vector("input_rate_lo", &self.constraints.input_rate_lo, m)?;
        c.vector("input_rate_hi", &self.constraints.input_rate_hi, m)?;
        let c = Check("synthesis.");
        c.vector("r_star", &self.synthesis.r_star, n)?;
        c.vector("linear_radii", &self.synthesis.linear_radii, n)?;
        c.finite("small_gain", &[self.synthesis.small_gain])?;
        c.finite("disturbance_margin", &[self.synthesis.disturbance_margin])?;
        for (i, it) in self.synthesis.record.iter().enumerate() {
            c.vector(&format!("record[{i}].radii"), &it.radii, n)?;
        }
        self.validate_tube()?;
        self.validate_tightened()
    }
}

impl TubeFile {
    fn validate_tube(&self) -> Result<(), SchemaError> {
        let n = N_STATES;
        let t = &self.tube;
        let c = Check("tube.");
        c.vector("box_radius", &t.box_radius, n)?;
        c.vector("r_bar", &t.r_bar, n)?;
        c.finite("s_z", &[t.s_z])?;
        c.finite("y_z", &[t.y_z])?;
        c.rows("h", &t.h, n)?;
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
            c.vector(&format!("{f}.center"), &b.center, nb)?;
            let cols = b.generators.first().map_or(0, |r| r.len());
            c.matrix(&format!("{f}.generators"), &b.generators, nb, cols)?;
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
        Ok(())
    }

    fn validate_tightened(&self) -> Result<(), SchemaError> {
        let (n, m) = (N_STATES, N_INPUTS);
        let t = &self.tightened;
        let c = Check("tightened.");
        c.rows("state", &t.state, n)?;
        c.rows("input", &t.input, m)?;
        c.vector("input_rate_lo", &t.input_rate_lo, m)?;
        c.vector("input_rate_hi", &t.input_rate_hi, m)?;
        // a pair of opposite rows a x ≤ b, −a x ≤ b' with b < −b' is an empty set
        for (rows, what) in [(&t.state, "state"), (&t.input, "input")] {
            for (i, ai) in rows.a.iter().enumerate() {
                for (j, aj) in rows.a.iter().enumerate().skip(i + 1) {
                    let opposite = ai.iter().zip(aj).all(|(x, y)| *x == -*y);
                    if opposite && rows.b[i] < -rows.b[j] {
                        let name = rows
                            .names
                            .get(i)
                            .cloned()
                            .unwrap_or_else(|| format!("row {i}"));
                        return Err(SchemaError::invalid(
                            format!("tightened.{what}.b[{i}]"),
                            format!(
                                "the tightened set is empty in {name}: {} < {}",
                                rows.b[i], -rows.b[j]
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Render in a format (pretty, trailing newline).
    pub fn render(&self, fmt: FileFormat) -> Result<String, SchemaError> {
        fmt.render(self)
    }
}
