//! A loaded tube set file, with its data as nalgebra matrices for a controller.

use crate::model::{discretise, BicycleModel, Discrete, VehicleParams};
use crate::schema::{SchemaError, SchemaFile, TubeFile};
use nalgebra::{DMatrix, DVector, SMatrix};
use std::path::Path;

/// Relative agreement required between the stored Ad, Bd, Γ and the ones recomputed from the
/// model record (a file whose matrices do not belong to its model is refused).
pub const MODEL_AGREEMENT: f64 = 1e-9;

/// A tube set ready for control: Ξ̄, Ū, ΔU, K, s_Z, y_Z and the prediction model f_d.
#[derive(Debug, Clone)]
pub struct TubeSet {
    /// The file as read.
    pub file: TubeFile,
    /// The discrete model f_d (recomputed from `model`, checked against the stored matrices).
    pub model: Discrete,
    /// K (3 × 6): u = ū + K (ξ − ξ̄).
    pub k: SMatrix<f64, 3, 6>,
    /// Rows of Ξ̄: `state_a` ξ ≤ `state_b`.
    pub state_a: DMatrix<f64>,
    /// Offsets of Ξ̄.
    pub state_b: DVector<f64>,
    /// Names of Ξ̄'s rows.
    pub state_names: Vec<String>,
    /// Ū lower bounds.
    pub input_lo: [f64; 3],
    /// Ū upper bounds.
    pub input_hi: [f64; 3],
    /// U lower bounds (what the actuators accept; the ancillary law clips to these).
    pub actuator_lo: [f64; 3],
    /// U upper bounds.
    pub actuator_hi: [f64; 3],
    /// ΔU per step: |u_k − u_{k−1}| ≤ rate.
    pub rate: [f64; 3],
    /// Half-width of Z on s.
    pub s_z: f64,
    /// Half-width of Z on e_y.
    pub y_z: f64,
}

fn box_of(a: &[Vec<f64>], b: &[f64]) -> Result<([f64; 3], [f64; 3]), SchemaError> {
    let (mut lo, mut hi) = ([f64::NEG_INFINITY; 3], [f64::INFINITY; 3]);
    for (row, &bi) in a.iter().zip(b) {
        let nz: Vec<usize> = (0..row.len()).filter(|&j| row[j] != 0.0).collect();
        if nz.len() != 1 || row[nz[0]].abs() != 1.0 {
            return Err(SchemaError::invalid(
                "tightened.input.a",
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
        return Err(SchemaError::invalid(
            "tightened.input",
            "every input needs two bounds",
        ));
    }
    Ok((lo, hi))
}

impl TubeSet {
    /// Load and validate `.tube.ron` or `.tube.json`.
    pub fn load(path: &Path) -> Result<Self, SchemaError> {
        Self::from_file(TubeFile::load(path)?)
    }

    /// From a validated file.
    pub fn from_file(file: TubeFile) -> Result<Self, SchemaError> {
        file.validate()?;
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
        let agree = |name: &str, stored: &[Vec<f64>], get: &dyn Fn(usize, usize) -> f64| {
            let scale = stored
                .iter()
                .flatten()
                .fold(0.0f64, |s, x| s.max(x.abs()))
                .max(1e-300);
            for (i, row) in stored.iter().enumerate() {
                for (j, &x) in row.iter().enumerate() {
                    if (x - get(i, j)).abs() > MODEL_AGREEMENT * scale {
                        return Err(SchemaError::invalid(
                            format!("model.{name}[{i}][{j}]"),
                            "does not match the matrix recomputed from the model record",
                        ));
                    }
                }
            }
            Ok(())
        };
        agree("ad", &m.ad, &|i, j| model.ad[(i, j)])?;
        agree("bd", &m.bd, &|i, j| model.bd[(i, j)])?;
        agree("gamma", &m.gamma, &|i, j| model.gamma[(i, j)])?;
        let k = SMatrix::<f64, 3, 6>::from_fn(|i, j| file.gain.k[i][j]);
        let t = &file.tightened;
        let state_a = DMatrix::from_fn(t.state.a.len(), 6, |i, j| t.state.a[i][j]);
        let state_b = DVector::from_column_slice(&t.state.b);
        let (input_lo, input_hi) = box_of(&t.input.a, &t.input.b)?;
        let (actuator_lo, actuator_hi) =
            box_of(&file.constraints.input.a, &file.constraints.input.b)?;
        let rate = std::array::from_fn(|j| t.input_rate_hi[j].min(-t.input_rate_lo[j]));
        Ok(Self {
            state_names: t.state.names.clone(),
            s_z: file.tube.s_z,
            y_z: file.tube.y_z,
            file,
            model,
            k,
            state_a,
            state_b,
            input_lo,
            input_hi,
            actuator_lo,
            actuator_hi,
            rate,
        })
    }

    /// Sampling time of the model, s.
    pub fn ts(&self) -> f64 {
        self.file.model.ts
    }

    /// Nominal speed v̄, m/s.
    pub fn v_nominal(&self) -> f64 {
        self.file.model.v_nominal
    }
}
