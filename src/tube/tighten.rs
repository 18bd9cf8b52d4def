//! Tightened constraints (SPEC §10): Ξ̄ = Ξ ⊖ Z and Ū = U ⊖ K Z by support functions,
//! b̄ᵢ = bᵢ − h_Z(aᵢ) for every row aᵢᵀx ≤ bᵢ of Ξ and b̄ = b − h_Z(Kᵀaᵢ) for U, and the
//! half-widths s_Z, y_Z of Z's projections on s and e_y for the obstacle constraint (33).
//! Each support value is enlarged by [`CERT_MARGIN`] so the tightening stays sound under
//! rounding. An empty set is an error naming the constraint and the overshoot.

use super::certified::{Tube, CERT_MARGIN};
use super::TubeError;
use crate::vehicle::{Envelope, InputsFile, Interval, INPUT_NAMES, STATE_NAMES};
use nalgebra::{DMatrix, DVector};

/// One row aᵀξ ≤ b of the envelope with its tightened offset.
#[derive(Debug, Clone, PartialEq)]
pub struct TightRow {
    /// Row name, e.g. `vy_p ≤` or `rear slip ≥`.
    pub name: String,
    /// Normal a (six states).
    pub a: [f64; 6],
    /// Offset b of Ξ.
    pub b: f64,
    /// h_Z(a), enlarged by the margin.
    pub tube_support: f64,
    /// b̄ = b − h_Z(a).
    pub b_tight: f64,
}

/// Ξ̄, Ū, s_Z and y_Z.
#[derive(Debug, Clone, PartialEq)]
pub struct Tightened {
    /// The rows of Ξ and Ξ̄ (box rows of the finite bounds, then the two slip rows).
    pub state_rows: Vec<TightRow>,
    /// Ū lower bounds.
    pub input_lo: [f64; 3],
    /// Ū upper bounds.
    pub input_hi: [f64; 3],
    /// h_{KZ}(eⱼ) per input (Z is symmetric, so also h_{KZ}(−eⱼ)).
    pub input_support: [f64; 3],
    /// Half-width of Z's projection on s.
    pub s_z: f64,
    /// Half-width of Z's projection on e_y.
    pub y_z: f64,
}

fn unit(i: usize) -> [f64; 6] {
    let mut a = [0.0; 6];
    a[i] = 1.0;
    a
}

/// What the tube needs of every constraint, before any is checked for emptiness: the rows of Ξ
/// with h_Z(a) and b − h_Z(a), and h_{KZ}(±eⱼ) per input. Shared by [`tighten`] and the closed
/// form of the disturbance margin, which scales these needs by κ.
#[derive(Debug, Clone, PartialEq)]
pub struct TubeNeeds {
    /// The rows of Ξ (box rows of the finite bounds, then the two slip rows).
    pub state_rows: Vec<TightRow>,
    /// h_{KZ}(eⱼ) per input, enlarged by the margin.
    pub input_up: [f64; 3],
    /// h_{KZ}(−eⱼ) per input, enlarged by the margin.
    pub input_down: [f64; 3],
    /// Half-width of Z's projection on s.
    pub s_z: f64,
    /// Half-width of Z's projection on e_y.
    pub y_z: f64,
}

/// The needs of `tube` in the envelope (with the slip gain p + b) and in the inputs through K.
pub fn tube_needs(tube: &Tube, env: &Envelope, slip_gain: f64, k: &DMatrix<f64>) -> TubeNeeds {
    let h = |a: &[f64; 6]| tube.support(&DVector::from_column_slice(a)) * (1.0 + CERT_MARGIN);
    let mut rows = Vec::new();
    for (i, name) in STATE_NAMES.iter().enumerate() {
        if env.hi[i].is_finite() {
            rows.push((format!("{name} ≤"), unit(i), env.hi[i]));
        }
        if env.lo[i].is_finite() {
            rows.push((format!("{name} ≥"), unit(i).map(|x| -x), -env.lo[i]));
        }
    }
    let mut slip = [0.0; 6];
    slip[0] = 1.0;
    slip[2] = -slip_gain;
    let sb = env.slip_bound();
    rows.push(("rear slip ≤".into(), slip, sb));
    rows.push(("rear slip ≥".into(), slip.map(|x| -x), sb));
    let state_rows = rows
        .into_iter()
        .map(|(name, a, b)| {
            let t = h(&a);
            TightRow {
                name,
                a,
                b,
                tube_support: t,
                b_tight: b - t,
            }
        })
        .collect();
    let (mut input_up, mut input_down) = ([0.0; 3], [0.0; 3]);
    for j in 0..3 {
        let kj: [f64; 6] = std::array::from_fn(|i| k[(j, i)]);
        input_up[j] = h(&kj);
        input_down[j] = h(&kj.map(|x| -x));
    }
    TubeNeeds {
        state_rows,
        input_up,
        input_down,
        s_z: h(&unit(5)),
        y_z: h(&unit(4)),
    }
}

/// Tighten the envelope (with the slip gain p + b) and the inputs by the tube.
pub fn tighten(
    tube: &Tube,
    env: &Envelope,
    slip_gain: f64,
    inputs: &InputsFile<Interval>,
    k: &DMatrix<f64>,
) -> Result<Tightened, TubeError> {
    let needs = tube_needs(tube, env, slip_gain, k);
    let state_rows = needs.state_rows;
    let sb = env.slip_bound();
    let mut empty: Vec<String> = Vec::new();
    for (i, name) in STATE_NAMES.iter().enumerate() {
        let hi = state_rows.iter().find(|r| r.a == unit(i));
        let lo = state_rows.iter().find(|r| r.a == unit(i).map(|x| -x));
        if let (Some(hi), Some(lo)) = (hi, lo) {
            if hi.b_tight < -lo.b_tight {
                empty.push(format!(
                    "envelope {name}: the tube's half-width {:.4} exceeds the half-width {:.4} \
                     by {:.4}",
                    hi.tube_support,
                    (hi.b + lo.b) / 2.0,
                    hi.tube_support - (hi.b + lo.b) / 2.0
                ));
            }
        }
    }
    let slip_tight = state_rows[state_rows.len() - 1].b_tight;
    let tight_bound = |i: usize, upper: bool| {
        let a = if upper { unit(i) } else { unit(i).map(|x| -x) };
        state_rows
            .iter()
            .find(|r| r.a == a)
            .map(|r| if upper { r.b_tight } else { -r.b_tight })
    };
    // the slip band |vy − k ψ̇| ≤ sb̄ must meet the tightened (vy, ψ̇) box
    let (vy_lo, vy_hi) = (tight_bound(0, false), tight_bound(0, true));
    let (r_lo, r_hi) = (tight_bound(2, false), tight_bound(2, true));
    if let (Some(vl), Some(vh), Some(rl), Some(rh)) = (vy_lo, vy_hi, r_lo, r_hi) {
        let (lo, hi) = (vl - slip_gain * rh, vh - slip_gain * rl);
        let dist = if lo > 0.0 {
            lo
        } else if hi < 0.0 {
            -hi
        } else {
            0.0
        };
        if slip_tight < dist {
            empty.push(format!(
                "envelope rear slip: the bound {sb:.4} leaves {slip_tight:.4} after the tube, less \
                 than the {dist:.4} the tightened (vy_p, yaw_rate) box needs"
            ));
        }
    }
    let u = [inputs.beta_xf, inputs.beta_yf, inputs.beta_r];
    let (mut input_lo, mut input_hi, mut input_support) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    for (j, name) in INPUT_NAMES.iter().enumerate() {
        let (up, down) = (needs.input_up[j], needs.input_down[j]);
        input_lo[j] = u[j].0 + down;
        input_hi[j] = u[j].1 - up;
        input_support[j] = up.max(down);
        if input_lo[j] > input_hi[j] {
            empty.push(format!(
                "input {name}: K·Z needs ±{:.4} of the range [{}, {}] (half-width {:.4}), {:.4} \
                 too much",
                input_support[j],
                u[j].0,
                u[j].1,
                (u[j].1 - u[j].0) / 2.0,
                input_support[j] - (u[j].1 - u[j].0) / 2.0
            ));
        }
    }
    if !empty.is_empty() {
        return Err(TubeError::Empty(format!(
            "the tightened sets are empty — {}",
            empty.join("; ")
        )));
    }
    Ok(Tightened {
        state_rows,
        input_lo,
        input_hi,
        input_support,
        s_z: needs.s_z,
        y_z: needs.y_z,
    })
}
