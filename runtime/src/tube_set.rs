//! A checked tube set, with its data as nalgebra matrices for a controller.
//!
//! The only way to a [`TubeSet`] is through the full check of [`crate::certificate`]: the
//! schema, every record against the file's vehicle record, the Raković certificate, and
//! Ξ̄ ⊆ Ξ ⊖ Z, Ū ⊆ U ⊖ KZ, s_Z, y_Z and the outer bound. A file that fails is refused with one
//! line naming the field and the inequality. The fields are private, so a checked set cannot
//! be edited into an unchecked one; [`crate::Mpc::new`] takes a `TubeSet`.

use crate::certificate::{check_file, FileCertificate};
use crate::model::{discretise, BicycleModel, Discrete, VehicleParams};
use crate::monitor::TubeMembership;
use crate::schema::{FileFormat, SchemaError, SchemaFile, TubeFile};
use nalgebra::{DMatrix, DVector, SMatrix};
use std::path::Path;
use std::sync::OnceLock;

/// A tube set ready for control: Ξ̄, Ū, ΔU, K, s_Z, y_Z and the prediction model f_d, from a
/// file that has passed the certificate check.
///
/// ```
/// use tubesynth_runtime::TubeSet;
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.json");
/// let set = TubeSet::load(&path).unwrap();
/// assert!(set.input_hi()[1] < set.actuator_hi()[1]); // Ū is strictly inside U
/// ```
///
/// A checked set cannot be edited into an unchecked one:
///
/// ```compile_fail
/// # use tubesynth_runtime::TubeSet;
/// # let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.json");
/// let mut set = TubeSet::load(&path).unwrap();
/// set.y_z = 0.0; // error[E0616]: field `y_z` of struct `TubeSet` is private
/// ```
#[derive(Debug, Clone)]
pub struct TubeSet {
    pub(crate) file: TubeFile,
    pub(crate) certificate: FileCertificate,
    pub(crate) model: Discrete,
    pub(crate) k: SMatrix<f64, 3, 6>,
    pub(crate) state_a: DMatrix<f64>,
    pub(crate) state_b: DVector<f64>,
    pub(crate) state_names: Vec<String>,
    pub(crate) input_lo: [f64; 3],
    pub(crate) input_hi: [f64; 3],
    pub(crate) actuator_lo: [f64; 3],
    pub(crate) actuator_hi: [f64; 3],
    pub(crate) rate: [f64; 3],
    pub(crate) s_z: f64,
    pub(crate) y_z: f64,
    /// The exact e ∈ Z test, built at its first use and shared by the clones made after.
    pub(crate) membership: OnceLock<Result<TubeMembership, String>>,
}

fn box_of(field: &str, a: &[Vec<f64>], b: &[f64]) -> Result<([f64; 3], [f64; 3]), SchemaError> {
    let (mut lo, mut hi) = ([f64::NEG_INFINITY; 3], [f64::INFINITY; 3]);
    for (row, &bi) in a.iter().zip(b) {
        let nz: Vec<usize> = (0..row.len()).filter(|&j| row[j] != 0.0).collect();
        if nz.len() != 1 || row[nz[0]].abs() != 1.0 {
            return Err(SchemaError::invalid(
                format!("{field}.a"),
                "input rows must be ±unit rows (a box)",
            ));
        }
        let j = nz[0];
        if row[j] > 0.0 {
            hi[j] = hi[j].min(bi);
        } else {
            lo[j] = lo[j].max(-bi);
        }
    }
    if lo.iter().chain(&hi).any(|x| !x.is_finite()) {
        return Err(SchemaError::invalid(field, "every input needs two bounds"));
    }
    Ok((lo, hi))
}

impl TubeSet {
    /// Load `.tube.ron` or `.tube.json`, validate it and run the whole certificate check;
    /// a file that fails is refused.
    pub fn load(path: &Path) -> Result<Self, SchemaError> {
        Self::from_file(TubeFile::load(path)?)
    }

    /// Parse text in a format and run the whole check, as [`TubeSet::load`].
    pub fn parse(text: &str, fmt: FileFormat) -> Result<Self, SchemaError> {
        Self::from_file(TubeFile::parse(text, fmt)?)
    }

    /// From a parsed file: validate it and run the whole check, as [`TubeSet::load`].
    pub fn from_file(file: TubeFile) -> Result<Self, SchemaError> {
        file.validate()?;
        let certificate = check_file(&file)?;
        let m = &file.model;
        let params = VehicleParams {
            mass: m.mass,
            yaw_inertia: m.yaw_inertia,
            a: m.a,
            b: m.b,
            cornering_stiffness: m.cornering_stiffness,
            mu: m.mu,
        };
        let bad = |e: crate::model::VehicleError| SchemaError::invalid("model", e.to_string());
        let model = BicycleModel::new(params, m.v_nominal).map_err(bad)?;
        let model = discretise(&model, m.ts).map_err(bad)?;
        let k = SMatrix::<f64, 3, 6>::from_fn(|i, j| file.gain.k[i][j]);
        let t = &file.tightened;
        let state_a = DMatrix::from_fn(t.state.a.len(), 6, |i, j| t.state.a[i][j]);
        let state_b = DVector::from_column_slice(&t.state.b);
        let (input_lo, input_hi) = box_of("tightened.input", &t.input.a, &t.input.b)?;
        let (actuator_lo, actuator_hi) = box_of(
            "constraints.input",
            &file.constraints.input.a,
            &file.constraints.input.b,
        )?;
        let rate = std::array::from_fn(|j| t.input_rate_hi[j].min(-t.input_rate_lo[j]));
        Ok(Self {
            state_names: t.state.names.clone(),
            s_z: file.tube.s_z,
            y_z: file.tube.y_z,
            file,
            certificate,
            model,
            k,
            state_a,
            state_b,
            input_lo,
            input_hi,
            actuator_lo,
            actuator_hi,
            rate,
            membership: OnceLock::new(),
        })
    }

    /// The same set with the *untightened* constraints Ξ and U in place of Ξ̄ and Ū and
    /// s_Z = y_Z = 0: the constraints of a nominal MPC that ignores the tube, for comparison runs
    /// (the paper's nominal controller, u = ū). It carries no robustness guarantee: a
    /// controller on it may leave Ξ and U under any disturbance. Never use it as a robust
    /// controller's set.
    pub fn nominal_untightened(&self) -> Self {
        let mut n = self.clone();
        let c = &self.file.constraints;
        n.state_a = DMatrix::from_fn(c.state.a.len(), 6, |i, j| c.state.a[i][j]);
        n.state_b = DVector::from_column_slice(&c.state.b);
        n.input_lo = self.actuator_lo;
        n.input_hi = self.actuator_hi;
        n.s_z = 0.0;
        n.y_z = 0.0;
        n
    }

    /// The whole checked file: Z's zonotopes, the certificate data, the synthesis record.
    pub fn file(&self) -> &TubeFile {
        &self.file
    }

    /// What the check found (its slacks).
    pub fn certificate(&self) -> &FileCertificate {
        &self.certificate
    }

    /// The discrete model f_d: `model().step(&ξ, &u, ψ̇_d)`; `model().model` is the continuous
    /// split.
    pub fn model(&self) -> &Discrete {
        &self.model
    }

    /// K (3 × 6): u = ū + K (ξ − ξ̄).
    pub fn k(&self) -> &SMatrix<f64, 3, 6> {
        &self.k
    }

    /// Rows of Ξ̄: `state_a()` ξ ≤ `state_b()`.
    pub fn state_a(&self) -> &DMatrix<f64> {
        &self.state_a
    }

    /// Offsets of Ξ̄.
    pub fn state_b(&self) -> &DVector<f64> {
        &self.state_b
    }

    /// Names of Ξ̄'s rows.
    pub fn state_names(&self) -> &[String] {
        &self.state_names
    }

    /// Ū lower bounds.
    pub fn input_lo(&self) -> [f64; 3] {
        self.input_lo
    }

    /// Ū upper bounds.
    pub fn input_hi(&self) -> [f64; 3] {
        self.input_hi
    }

    /// U lower bounds (what the actuators accept; the ancillary law clips to these).
    pub fn actuator_lo(&self) -> [f64; 3] {
        self.actuator_lo
    }

    /// U upper bounds.
    pub fn actuator_hi(&self) -> [f64; 3] {
        self.actuator_hi
    }

    /// ΔU per step: |u_k − u_{k−1}| ≤ rate.
    pub fn rate(&self) -> [f64; 3] {
        self.rate
    }

    /// Half-width of Z on s, for the obstacle constraint (33).
    pub fn s_z(&self) -> f64 {
        self.s_z
    }

    /// Half-width of Z on e_y, for the obstacle constraint (33).
    pub fn y_z(&self) -> f64 {
        self.y_z
    }

    /// Sampling time of the model, s.
    pub fn ts(&self) -> f64 {
        self.file.model.ts
    }

    /// Nominal speed v̄, m/s.
    pub fn v_nominal(&self) -> f64 {
        self.file.model.v_nominal
    }

    /// The exact test e ∈ Z ([`TubeMembership`]: the simulator's and the monitor's), built on
    /// first use (about 20 small LPs) and shared by clones of this set made afterwards.
    pub fn membership(&self) -> Result<&TubeMembership, String> {
        self.membership
            .get_or_init(|| TubeMembership::new(self))
            .as_ref()
            .map_err(Clone::clone)
    }

    /// Whether ξ satisfies every row of Ξ̄ to `tol` (absolute): state_a ξ ≤ state_b + tol.
    pub fn in_tightened_state(&self, xi: &[f64; 6], tol: f64) -> bool {
        let (a, b) = (&self.state_a, &self.state_b);
        (0..a.nrows()).all(|i| (0..6).map(|j| a[(i, j)] * xi[j]).sum::<f64>() <= b[i] + tol)
    }
}
