//! The constraint rows a vehicle record implies (SPEC §5), as set files store them: Ξ as the
//! finite box rows ±eᵢᵀξ ≤ ±bound in state order (upper, then lower), then the two rear-slip
//! rows ±(vy_p − (p+b)ψ̇) ≤ tan(α_max) v_min; U as ±eⱼᵀu ≤ ±bound per input. The synthesis
//! writes these rows and the check requires a file's `constraints` to be exactly them, so that
//! Ξ is the envelope J̄ was computed over.

use crate::model::{INPUT_NAMES, STATE_NAMES};
use crate::schema::{HRows, VehicleFile};

fn unit(i: usize, sign: f64, n: usize) -> Vec<f64> {
    (0..n).map(|j| if j == i { sign } else { 0.0 }).collect()
}

/// Ξ and U of a vehicle record.
pub fn constraint_rows(f: &VehicleFile) -> (HRows, HRows) {
    let env = f.envelope();
    let mut state = HRows {
        a: vec![],
        b: vec![],
        names: vec![],
    };
    for (i, name) in STATE_NAMES.iter().enumerate() {
        if env.hi[i].is_finite() {
            state.a.push(unit(i, 1.0, 6));
            state.b.push(env.hi[i]);
            state.names.push(format!("{name} ≤"));
        }
        if env.lo[i].is_finite() {
            state.a.push(unit(i, -1.0, 6));
            state.b.push(-env.lo[i]);
            state.names.push(format!("{name} ≥"));
        }
    }
    let k = f.vehicle.p() + f.vehicle.b;
    for (sign, name) in [(1.0, "rear slip ≤"), (-1.0, "rear slip ≥")] {
        state.a.push(vec![sign, 0.0, -sign * k, 0.0, 0.0, 0.0]);
        state.b.push(env.slip_bound());
        state.names.push(name.into());
    }
    let u = [f.inputs.beta_xf, f.inputs.beta_yf, f.inputs.beta_r];
    let input = input_rows(&u.map(|x| x.0), &u.map(|x| x.1));
    (state, input)
}

/// The box lo ≤ u ≤ hi as rows, upper then lower bound per input.
pub fn input_rows(lo: &[f64; 3], hi: &[f64; 3]) -> HRows {
    let mut h = HRows {
        a: vec![],
        b: vec![],
        names: vec![],
    };
    for (j, name) in INPUT_NAMES.iter().enumerate() {
        h.a.push(unit(j, 1.0, 3));
        h.b.push(hi[j]);
        h.names.push(format!("{name} ≤"));
        h.a.push(unit(j, -1.0, 3));
        h.b.push(-lo[j]);
        h.names.push(format!("{name} ≥"));
    }
    h
}

/// ΔU of a vehicle record: the per-step rate bound of each input.
pub fn input_rates(f: &VehicleFile) -> [f64; 3] {
    [
        f.input_rates.beta_xf,
        f.input_rates.beta_yf,
        f.input_rates.beta_r,
    ]
}
