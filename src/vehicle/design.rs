//! Everything a tube is built from, derived from a vehicle file: the discrete model, the
//! ancillary gain K (LQR per block, or one full design), the closed loop A_K = Ad + Bd K, the
//! bounds of the nonlinearity over the envelope and the disturbance set W_d.
//!
//! W_d is held as a generator matrix, W_d = G_w [−1, 1]^m: `PerStep(w)` gives G_w = diag(w),
//! `Rate(w)` — a disturbance constant over the step entering like g — gives G_w = Γ diag(w), the
//! exact parallelotope (its box hull |Γ| w is what a box reading would use), and
//! `Zonotope(generators)` gives its generators, split by the gain's blocks
//! ([`tubesynth_runtime::schema::Disturbance::discrete`], the one definition the certificate
//! uses too).

use super::{
    discretise, nonlinearity_bounds, solve_dare, BicycleModel, Discrete, Envelope,
    NonlinearityBounds, TubeGain, VehicleError, VehicleFile, Weights, LAT, LAT_INPUT, LON,
    LON_INPUTS,
};
use nalgebra::{DMatrix, DVector};
use tubesynth_runtime::certificate::{BoundMode, ErrorDynamics};
use tubesynth_runtime::schema::{DiscreteDisturbance, Reading};

/// The derived quantities of one vehicle file.
#[derive(Debug, Clone)]
pub struct TubeDesign {
    /// The continuous model split about v̄.
    pub model: BicycleModel,
    /// Its zero-order-hold discretisation.
    pub discrete: Discrete,
    /// The envelope Ξ.
    pub envelope: Envelope,
    /// Ad (6 × 6).
    pub ad: DMatrix<f64>,
    /// Bd (6 × 3).
    pub bd: DMatrix<f64>,
    /// Γ (6 × 6).
    pub gamma: DMatrix<f64>,
    /// The ancillary gain K (3 × 6), u = ū + K e.
    pub k: DMatrix<f64>,
    /// A_K = Ad + Bd K.
    pub ak: DMatrix<f64>,
    /// J̄, |Γ| J̄, L, L_d over Ξ.
    pub bounds: NonlinearityBounds,
    /// The disturbance bound w_max of the file (`Zonotope`: the box-hull half-widths of W).
    pub w_max: DVector<f64>,
    /// How the file gives W.
    pub reading: Reading,
    /// Generators of W_d (6 × m; zero columns allowed for `PerStep` and `Rate`).
    pub w_generators: DMatrix<f64>,
    /// The state partition in which A_K, Γ and W_d are block-diagonal: the lateral and the
    /// longitudinal block for a block-diagonal gain, one block of all six states otherwise.
    pub blocks: Vec<Block>,
}

/// One diagonal block of the error dynamics.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Block {
    /// `lateral`, `longitudinal` or `full`.
    pub name: &'static str,
    /// Its states (indices into ξ).
    pub states: Vec<usize>,
}

const ALL_STATES: [usize; 6] = [0, 1, 2, 3, 4, 5];
const ALL_INPUTS: [usize; 3] = [0, 1, 2];

fn sub(m: &DMatrix<f64>, r: &[usize], c: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(r.len(), c.len(), |i, j| m[(r[i], c[j])])
}

fn diag(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&DVector::from_column_slice(v))
}

impl TubeDesign {
    /// Derive the design of a parsed (and validated) vehicle file.
    pub fn new(f: &VehicleFile) -> Result<Self, VehicleError> {
        let model = f.model()?;
        let discrete = discretise(&model, f.ts)?;
        let ad = DMatrix::from_fn(6, 6, |i, j| discrete.ad[(i, j)]);
        let bd = DMatrix::from_fn(6, 3, |i, j| discrete.bd[(i, j)]);
        let (k, blocks) = gain(f, &ad, &bd)?;
        let states: Vec<&[usize]> = blocks.iter().map(|b| b.states.as_slice()).collect();
        let w = f.disturbance.discrete(&discrete.gamma, &states);
        Self::from_parts(model, f.ts, f.envelope(), k, w, blocks)
    }

    /// The design of a given gain (as a set file stores it): discretisation, closed loop,
    /// bounds and disturbance generators are recomputed from the model.
    pub fn from_parts(
        model: BicycleModel,
        ts: f64,
        envelope: Envelope,
        k: DMatrix<f64>,
        w: DiscreteDisturbance,
        blocks: Vec<Block>,
    ) -> Result<Self, VehicleError> {
        if k.shape() != (3, 6) || w.w_max.len() != 6 || w.generators.nrows() != 6 {
            return Err(VehicleError::Dimension(format!(
                "K is {}×{} (expected 3×6), w_max has {} entries and W_d {} rows (expected 6)",
                k.nrows(),
                k.ncols(),
                w.w_max.len(),
                w.generators.nrows()
            )));
        }
        if w.w_max
            .iter()
            .chain(w.generators.iter())
            .any(|x| !x.is_finite())
            || w.w_max.iter().any(|x| *x < 0.0)
        {
            return Err(VehicleError::Parameter {
                field: "disturbance",
                problem: "every bound must be finite and ≥ 0".into(),
            });
        }
        let discrete = discretise(&model, ts)?;
        let ad = DMatrix::from_fn(6, 6, |i, j| discrete.ad[(i, j)]);
        let bd = DMatrix::from_fn(6, 3, |i, j| discrete.bd[(i, j)]);
        let gamma = DMatrix::from_fn(6, 6, |i, j| discrete.gamma[(i, j)]);
        let ak = &ad + &bd * &k;
        let bounds = nonlinearity_bounds(&model, &envelope, &discrete.gamma)?;
        Ok(Self {
            model,
            discrete,
            envelope,
            ad,
            bd,
            gamma,
            k,
            ak,
            bounds,
            w_max: w.w_max,
            reading: w.reading,
            w_generators: w.generators,
            blocks,
        })
    }

    /// The half-widths of W_d's box hull, per state.
    pub fn w_radius(&self) -> Vec<f64> {
        self.w_generators
            .abs()
            .column_sum()
            .iter()
            .copied()
            .collect()
    }

    /// J̄ as a dynamic matrix.
    pub fn jbar(&self) -> DMatrix<f64> {
        DMatrix::from_fn(6, 6, |i, j| self.bounds.jbar[(i, j)])
    }

    /// The error dynamics e⁺ = A_K e + Γ(g(ξ) − g(ξ̄)) + w with the bound of `mode`, as the
    /// runtime's certificate check sees them.
    pub fn dynamics(&self, mode: BoundMode) -> ErrorDynamics {
        ErrorDynamics {
            mode,
            ak: self.ak.clone(),
            gamma: self.gamma.clone(),
            w_generators: self.w_generators.clone(),
            w_max: self.w_max.clone(),
            reading: self.reading,
            jbar: self.jbar(),
            lipschitz_d: self.bounds.lipschitz_d,
        }
    }
}

/// K per block by LQR. Inputs whose bounds have zero width (e.g. no throttle: β ≤ 0 and ≥ 0)
/// are held fixed and get no feedback.
fn gain(
    f: &VehicleFile,
    ad: &DMatrix<f64>,
    bd: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, Vec<Block>), VehicleError> {
    let u_bounds = [f.inputs.beta_xf, f.inputs.beta_yf, f.inputs.beta_r];
    let movable: Vec<bool> = u_bounds.iter().map(|&(lo, hi)| hi > lo).collect();
    let designs: Vec<(&[usize], &[usize], &Weights, &'static str)> = match &f.tube_gain {
        TubeGain::BlockDiagonal {
            lateral,
            longitudinal,
        } => vec![
            (&LAT[..], &LAT_INPUT[..], lateral, "lateral"),
            (&LON[..], &LON_INPUTS[..], longitudinal, "longitudinal"),
        ],
        TubeGain::Full(w) => vec![(&ALL_STATES[..], &ALL_INPUTS[..], w, "full")],
    };
    let mut k = DMatrix::<f64>::zeros(3, 6);
    let mut blocks = Vec::new();
    for (states, all_inputs, w, name) in designs {
        let keep: Vec<usize> = (0..all_inputs.len())
            .filter(|&i| movable[all_inputs[i]])
            .collect();
        if keep.is_empty() {
            return Err(VehicleError::Parameter {
                field: "tube_gain",
                problem: format!("{name} block: every input is held fixed"),
            });
        }
        let inputs: Vec<usize> = keep.iter().map(|&i| all_inputs[i]).collect();
        let r: Vec<f64> = keep.iter().map(|&i| w.r[i]).collect();
        let s = solve_dare(
            &sub(ad, states, states),
            &sub(bd, states, &inputs),
            &diag(&w.q),
            &diag(&r),
        )
        .map_err(|e| VehicleError::Parameter {
            field: "tube_gain",
            problem: format!("{name} block: {e}"),
        })?;
        for (i, &u) in inputs.iter().enumerate() {
            for (j, &x) in states.iter().enumerate() {
                k[(u, x)] = s.k[(i, j)];
            }
        }
        blocks.push(Block {
            name,
            states: states.to_vec(),
        });
    }
    Ok((k, blocks))
}
