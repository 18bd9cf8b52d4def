//! The gain structure a vehicle record implies: its LQR weights as full matrices (as set files
//! store them in `gain.q`, `gain.r`) and the blocks of the error dynamics (`tube.blocks`).

use crate::model::{LAT, LAT_INPUT, LON, LON_INPUTS};
use crate::schema::{TubeGain, VehicleFile};
use nalgebra::{DMatrix, DVector};

/// The LQR weights of a vehicle record as full matrices (block-diagonal for `BlockDiagonal`),
/// with the structure's name (`block` or `full`).
pub fn gain_weights(f: &VehicleFile) -> (String, DMatrix<f64>, DMatrix<f64>) {
    let (mut q, mut r) = (DMatrix::zeros(6, 6), DMatrix::zeros(3, 3));
    match &f.tube_gain {
        TubeGain::BlockDiagonal {
            lateral,
            longitudinal,
        } => {
            for (states, inputs, w) in [
                (&LAT[..], &LAT_INPUT[..], lateral),
                (&LON[..], &LON_INPUTS[..], longitudinal),
            ] {
                for (i, &s) in states.iter().enumerate() {
                    q[(s, s)] = w.q.get(i).copied().unwrap_or(f64::NAN);
                }
                for (i, &u) in inputs.iter().enumerate() {
                    r[(u, u)] = w.r.get(i).copied().unwrap_or(f64::NAN);
                }
            }
            ("block".into(), q, r)
        }
        TubeGain::Full(w) => (
            "full".into(),
            DMatrix::from_diagonal(&DVector::from_column_slice(&w.q)),
            DMatrix::from_diagonal(&DVector::from_column_slice(&w.r)),
        ),
    }
}

/// The blocks a gain structure implies: `(name, states)`.
pub fn structure_blocks(structure: &str) -> Vec<(&'static str, Vec<usize>)> {
    if structure == "full" {
        vec![("full", (0..6).collect())]
    } else {
        vec![("lateral", LAT.to_vec()), ("longitudinal", LON.to_vec())]
    }
}
