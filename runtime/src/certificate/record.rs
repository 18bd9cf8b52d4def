//! The records of a set file against its own vehicle record.
//!
//! A set file embeds the vehicle file it was made from: the car, v̄, Ts, the envelope Ξ, the
//! inputs U and rates ΔU, W and its reading, the gain weights and the bounding mode. Everything
//! the certificate rests on is recomputed from that record — never taken from the stored
//! matrices — and the stored copies must agree:
//!
//! * the model (A, B, Ad, Bd, Γ to [`MATRIX_AGREEMENT`]; the scalars exactly), so that the
//!   prediction model a controller builds from `model` is the one the tube is for;
//! * W_d (its generators and box hull), the LQR weights, the gain structure and the blocks;
//! * J̄, |Γ|J̄ and L_d no smaller than the sound bounds recomputed over the envelope (a larger
//!   stored value is a looser, still sound, bound; a last-bit difference is allowed, see
//!   [`BOUND_AGREEMENT`]);
//! * Ξ and U exactly the rows the envelope and inputs imply, ΔU exactly the record's rates,
//!   and the tightened sets on the same rows, with rates no looser.
//!
//! The result is the [`ErrorDynamics`] the closing is checked against: A_K = Ad + Bd K with
//! the stored K (any K: the certificate is about the K the controller applies), Γ and W_d of
//! the recomputed model, and the recomputed J̄ and L_d.

use super::constraints::{constraint_rows, input_rates};
use super::tolerance::{BOUND_AGREEMENT, MATRIX_AGREEMENT};
use super::weights::{gain_weights, structure_blocks};
use super::{BoundMode, CertificateError, ErrorDynamics};
use crate::model::{discretise, nonlinearity_bounds, INPUT_NAMES, STATE_NAMES};
use crate::schema::{Bounding, HRows, TubeFile};
use nalgebra::DMatrix;

pub(crate) fn matrix(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let c = rows.first().map_or(0, |x| x.len());
    DMatrix::from_fn(rows.len(), c, |i, j| {
        rows[i].get(j).copied().unwrap_or(f64::NAN)
    })
}

/// The stored matrix agrees with the recomputed one to [`MATRIX_AGREEMENT`] relative to the
/// larger of their largest entries; returns that relative difference.
fn agree(
    field: &str,
    stored: &DMatrix<f64>,
    recomputed: &DMatrix<f64>,
) -> Result<f64, CertificateError> {
    if stored.shape() != recomputed.shape() {
        return Err(CertificateError::record(
            field,
            format!(
                "is {}×{}, the vehicle record implies {}×{}",
                stored.nrows(),
                stored.ncols(),
                recomputed.nrows(),
                recomputed.ncols()
            ),
        ));
    }
    let scale = stored.amax().max(recomputed.amax()).max(f64::MIN_POSITIVE);
    let mut worst = (0.0f64, 0, 0);
    for i in 0..stored.nrows() {
        for j in 0..stored.ncols() {
            let d = (stored[(i, j)] - recomputed[(i, j)]).abs() / scale;
            if !(d <= worst.0) {
                worst = (if d.is_nan() { f64::INFINITY } else { d }, i, j);
            }
        }
    }
    let (diff, i, j) = worst;
    if diff > MATRIX_AGREEMENT {
        let at = if stored.nrows() == 1 {
            format!("{field}[{j}]")
        } else {
            format!("{field}[{i}][{j}]")
        };
        return Err(CertificateError::record(
            at,
            format!(
                "differs from the value recomputed from the vehicle record by {diff:.2e} relative \
                 (stored {}, recomputed {}; allowed {MATRIX_AGREEMENT:.0e})",
                stored[(i, j)],
                recomputed[(i, j)]
            ),
        ));
    }
    Ok(diff)
}

/// Every stored entry is at least the recomputed bound (to [`BOUND_AGREEMENT`]).
fn no_smaller(
    field: &str,
    stored: &DMatrix<f64>,
    need: &DMatrix<f64>,
) -> Result<(), CertificateError> {
    for i in 0..need.nrows() {
        for j in 0..need.ncols() {
            if !(stored[(i, j)] >= need[(i, j)] * (1.0 - BOUND_AGREEMENT)) {
                return Err(CertificateError::record(
                    format!("{field}[{i}][{j}]"),
                    format!(
                        "{} is below the bound {} recomputed over the envelope",
                        stored[(i, j)],
                        need[(i, j)]
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// `stored` has exactly the rows (and offsets, if `offsets`) of `expected`.
fn same_rows(
    field: &str,
    stored: &HRows,
    expected: &HRows,
    offsets: bool,
) -> Result<(), CertificateError> {
    if stored.a.len() != expected.a.len() {
        return Err(CertificateError::record(
            format!("{field}.a"),
            format!(
                "has {} rows, the vehicle record implies {}",
                stored.a.len(),
                expected.a.len()
            ),
        ));
    }
    for i in 0..expected.a.len() {
        if stored.a[i] != expected.a[i] {
            return Err(CertificateError::record(
                format!("{field}.a[{i}]"),
                format!(
                    "is not the row {:?} of the vehicle record",
                    expected.names[i]
                ),
            ));
        }
        if offsets && stored.b[i] != expected.b[i] {
            return Err(CertificateError::record(
                format!("{field}.b[{i}]"),
                format!(
                    "is {}, the vehicle record's {:?} bound is {}",
                    stored.b[i], expected.names[i], expected.b[i]
                ),
            ));
        }
    }
    if stored.names != expected.names {
        return Err(CertificateError::record(
            format!("{field}.names"),
            "are not the row names of the vehicle record",
        ));
    }
    Ok(())
}

fn rates(tf: &TubeFile) -> Result<(), CertificateError> {
    let rate = input_rates(&tf.vehicle);
    let (c, t) = (&tf.constraints, &tf.tightened);
    for j in 0..3 {
        let name = INPUT_NAMES[j];
        if c.input_rate_hi[j] != rate[j] || c.input_rate_lo[j] != -rate[j] {
            return Err(CertificateError::record(
                format!("constraints.input_rate_hi[{j}]"),
                format!("ΔU of {name} is not the vehicle record's ±{}", rate[j]),
            ));
        }
        if !(t.input_rate_hi[j] <= rate[j] && t.input_rate_hi[j] >= 0.0) {
            return Err(CertificateError::record(
                format!("tightened.input_rate_hi[{j}]"),
                format!(
                    "{} is outside [0, {}], the vehicle record's rate of {name}",
                    t.input_rate_hi[j], rate[j]
                ),
            ));
        }
        if !(t.input_rate_lo[j] >= -rate[j] && t.input_rate_lo[j] <= 0.0) {
            return Err(CertificateError::record(
                format!("tightened.input_rate_lo[{j}]"),
                format!(
                    "{} is outside [−{}, 0], the vehicle record's rate of {name}",
                    t.input_rate_lo[j], rate[j]
                ),
            ));
        }
    }
    Ok(())
}

/// Check every record of a (schema-valid) set file against its vehicle record and build the
/// error dynamics; returns them with the largest relative matrix difference found.
pub fn error_dynamics(tf: &TubeFile) -> Result<(ErrorDynamics, f64), CertificateError> {
    let f = &tf.vehicle;
    f.check_ranges()
        .map_err(|m| CertificateError::record("vehicle", m))?;
    let mode = BoundMode::from_name(&tf.bound.mode).ok_or_else(|| {
        CertificateError::record("bound.mode", format!("unknown mode {:?}", tf.bound.mode))
    })?;
    let record_mode = match f.bounding {
        Bounding::Componentwise => BoundMode::Componentwise,
        Bounding::Paper => BoundMode::Paper,
    };
    if mode != record_mode {
        return Err(CertificateError::record(
            "bound.mode",
            format!(
                "{:?} differs from the vehicle record's bounding",
                tf.bound.mode
            ),
        ));
    }
    let bad = |e: crate::model::VehicleError| CertificateError::record("vehicle", e.to_string());
    let model = f.model().map_err(bad)?;
    let discrete = discretise(&model, f.ts).map_err(bad)?;
    let envelope = f.envelope();
    let bounds = nonlinearity_bounds(&model, &envelope, &discrete.gamma).map_err(bad)?;
    let dyn6 = |m: &dyn Fn(usize, usize) -> f64, c: usize| DMatrix::from_fn(6, c, m);
    let ad = dyn6(&|i, j| discrete.ad[(i, j)], 6);
    let bd = dyn6(&|i, j| discrete.bd[(i, j)], 3);
    let gamma = dyn6(&|i, j| discrete.gamma[(i, j)], 6);
    let (structure, q, r) = gain_weights(f);
    let expected_blocks = structure_blocks(&structure);
    let block_states: Vec<&[usize]> = expected_blocks.iter().map(|(_, s)| s.as_slice()).collect();
    let wd = f.disturbance.discrete(&discrete.gamma, &block_states);
    let w_generators = wd.generators.clone();
    let w_radius = w_generators.abs().column_sum();
    let m = &tf.model;
    let mut difference: f64 = 0.0;
    for (field, stored, recomputed) in [
        (
            "model.a_cont",
            matrix(&m.a_cont),
            dyn6(&|i, j| model.a[(i, j)], 6),
        ),
        (
            "model.b_cont",
            matrix(&m.b_cont),
            dyn6(&|i, j| model.b[(i, j)], 3),
        ),
        ("model.ad", matrix(&m.ad), ad.clone()),
        ("model.bd", matrix(&m.bd), bd.clone()),
        ("model.gamma", matrix(&m.gamma), gamma.clone()),
        ("gain.q", matrix(&tf.gain.q), q),
        ("gain.r", matrix(&tf.gain.r), r),
        (
            "disturbance.generators",
            matrix(&tf.disturbance.generators),
            w_generators.clone(),
        ),
        (
            "disturbance.w_hi",
            DMatrix::from_row_slice(1, 6, &tf.disturbance.w_hi),
            DMatrix::from_row_slice(1, 6, w_radius.as_slice()),
        ),
        (
            "disturbance.w_lo",
            DMatrix::from_row_slice(1, 6, &tf.disturbance.w_lo),
            -DMatrix::from_row_slice(1, 6, w_radius.as_slice()),
        ),
    ] {
        difference = difference.max(agree(field, &stored, &recomputed)?);
    }
    for (field, stored, record) in [
        ("model.ts", m.ts, f.ts),
        ("model.v_nominal", m.v_nominal, f.v_nominal),
        ("model.mass", m.mass, f.vehicle.mass),
        ("model.yaw_inertia", m.yaw_inertia, f.vehicle.yaw_inertia),
        ("model.a", m.a, f.vehicle.a),
        ("model.b", m.b, f.vehicle.b),
        (
            "model.cornering_stiffness",
            m.cornering_stiffness,
            f.vehicle.cornering_stiffness,
        ),
        ("model.mu", m.mu, f.vehicle.mu),
    ] {
        if stored != record {
            return Err(CertificateError::record(
                field,
                format!("{stored} differs from the vehicle record's {record}"),
            ));
        }
    }
    if m.state_names != STATE_NAMES || m.input_names != INPUT_NAMES {
        return Err(CertificateError::record(
            "model.state_names",
            "are not the model's state and input names",
        ));
    }
    if tf.gain.structure != structure {
        return Err(CertificateError::record(
            "gain.structure",
            format!(
                "{:?} differs from the vehicle record's {structure:?}",
                tf.gain.structure
            ),
        ));
    }
    if tf.disturbance.reading != wd.reading.name() || tf.disturbance.w_max != wd.w_max.as_slice() {
        return Err(CertificateError::record(
            "disturbance.w_max",
            "differs from the vehicle record's disturbance",
        ));
    }
    let blocks: Vec<(&str, &[usize])> = tf
        .tube
        .blocks
        .iter()
        .map(|b| (b.name.as_str(), b.states.as_slice()))
        .collect();
    let expected: Vec<(&str, &[usize])> = expected_blocks
        .iter()
        .map(|(n, s)| (*n, s.as_slice()))
        .collect();
    if blocks != expected {
        return Err(CertificateError::record(
            "tube.blocks",
            format!("do not match the gain's block structure {structure:?}"),
        ));
    }
    let jbar = dyn6(&|i, j| bounds.jbar[(i, j)], 6);
    no_smaller("bound.jbar", &matrix(&tf.bound.jbar), &jbar)?;
    no_smaller(
        "bound.jacobian_bound",
        &matrix(&tf.bound.jacobian_bound),
        &dyn6(&|i, j| bounds.jbar_d[(i, j)], 6),
    )?;
    if !(tf.bound.lipschitz >= bounds.lipschitz_d * (1.0 - BOUND_AGREEMENT)) {
        return Err(CertificateError::record(
            "bound.lipschitz",
            format!(
                "{} is below the bound {} recomputed over the envelope",
                tf.bound.lipschitz, bounds.lipschitz_d
            ),
        ));
    }
    let (state, input) = constraint_rows(f);
    same_rows("constraints.state", &tf.constraints.state, &state, true)?;
    same_rows("constraints.input", &tf.constraints.input, &input, true)?;
    same_rows("tightened.state", &tf.tightened.state, &state, false)?;
    same_rows("tightened.input", &tf.tightened.input, &input, false)?;
    rates(tf)?;
    if tf.tube.h_is_invariant {
        return Err(CertificateError::record(
            "tube.h_is_invariant",
            "the outer bound is checked to contain Z, not to be invariant: it must be false",
        ));
    }
    let k = matrix(&tf.gain.k);
    Ok((
        ErrorDynamics {
            mode,
            ak: &ad + &bd * &k,
            gamma,
            w_generators,
            w_max: wd.w_max,
            reading: wd.reading,
            jbar,
            lipschitz_d: bounds.lipschitz_d,
        },
        difference,
    ))
}
