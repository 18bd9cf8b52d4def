//! Tube set files: from a [`Synthesis`] to the runtime schema [`TubeFile`], and `verify`,
//! which re-derives everything it can from the vehicle record embedded in the file instead of
//! trusting the stored matrices.

use crate::polytope::Zonotope;
use crate::tube::{check, tighten, BlockTube, Certificate, Mode, Synthesis, Tube, TubeError};
use crate::tube::{IterationStatus, CERT_MARGIN};
use crate::vehicle::{
    Bounding, Disturbance, TubeDesign, TubeGain, VehicleFile, INPUT_NAMES, LAT, LAT_INPUT, LON,
    LON_INPUTS, STATE_NAMES,
};
use nalgebra::{DMatrix, DVector};
use tubesynth_runtime::schema::{
    BoundRecord, CertificateRecord, ConstraintsRecord, DisturbanceRecord, GainRecord, HRows,
    IterationEntry, ModelRecord, SchemaFile, SynthesisRecord, TightenedRecord, TubeBlockRecord,
    TubeFile, TubeRecord, TUBE_FORMAT, TUBE_VERSION,
};

/// Relative agreement required between stored and recomputed matrices.
pub const MATRIX_AGREEMENT: f64 = 1e-9;
/// Certificate method name in the set file.
pub const CERTIFICATE_METHOD: &str = "rakovic-zonotope";

fn rows<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn matrix(r: &[Vec<f64>]) -> DMatrix<f64> {
    let c = r.first().map_or(0, |x| x.len());
    DMatrix::from_fn(r.len(), c, |i, j| r[i][j])
}

/// The LQR weights of a vehicle file as full matrices (block-diagonal for `BlockDiagonal`).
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
                    q[(s, s)] = w.q[i];
                }
                for (i, &u) in inputs.iter().enumerate() {
                    r[(u, u)] = w.r[i];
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

/// Ξ as rows (finite box bounds, then the two rear-slip rows) and U as rows.
pub fn constraint_rows(d: &TubeDesign, f: &VehicleFile) -> (HRows, HRows) {
    let mut state = HRows {
        a: vec![],
        b: vec![],
        names: vec![],
    };
    let unit = |i: usize, sign: f64, n: usize| {
        (0..n)
            .map(|j| if j == i { sign } else { 0.0 })
            .collect::<Vec<f64>>()
    };
    for (i, name) in STATE_NAMES.iter().enumerate() {
        if d.envelope.hi[i].is_finite() {
            state.a.push(unit(i, 1.0, 6));
            state.b.push(d.envelope.hi[i]);
            state.names.push(format!("{name} ≤"));
        }
        if d.envelope.lo[i].is_finite() {
            state.a.push(unit(i, -1.0, 6));
            state.b.push(-d.envelope.lo[i]);
            state.names.push(format!("{name} ≥"));
        }
    }
    let k = d.model.params.p() + d.model.params.b;
    for (sign, name) in [(1.0, "rear slip ≤"), (-1.0, "rear slip ≥")] {
        state.a.push(vec![sign, 0.0, -sign * k, 0.0, 0.0, 0.0]);
        state.b.push(d.envelope.slip_bound());
        state.names.push(name.into());
    }
    let u = [f.inputs.beta_xf, f.inputs.beta_yf, f.inputs.beta_r];
    let input = input_rows(&u.map(|x| x.0), &u.map(|x| x.1));
    (state, input)
}

fn input_rows(lo: &[f64; 3], hi: &[f64; 3]) -> HRows {
    let mut h = HRows {
        a: vec![],
        b: vec![],
        names: vec![],
    };
    for (j, name) in INPUT_NAMES.iter().enumerate() {
        let e = |s: f64| {
            (0..3)
                .map(|i| if i == j { s } else { 0.0 })
                .collect::<Vec<f64>>()
        };
        h.a.push(e(1.0));
        h.b.push(hi[j]);
        h.names.push(format!("{name} ≤"));
        h.a.push(e(-1.0));
        h.b.push(-lo[j]);
        h.names.push(format!("{name} ≥"));
    }
    h
}

/// The set file of a synthesis of `f` (whose `bounding` is the mode used).
pub fn to_tube_file(s: &Synthesis, f: &VehicleFile, disturbance_margin: f64) -> TubeFile {
    let d = &s.design;
    let p = &d.model.params;
    let t = &s.tightened;
    let (structure, q, r) = gain_weights(f);
    let (state, input) = constraint_rows(d, f);
    let w_radius = d.w_generators.abs().column_sum();
    let rates = [
        f.input_rates.beta_xf,
        f.input_rates.beta_yf,
        f.input_rates.beta_r,
    ];
    TubeFile {
        format: TUBE_FORMAT.into(),
        version: TUBE_VERSION,
        vehicle: f.clone(),
        model: ModelRecord {
            ts: f.ts,
            v_nominal: d.model.v_nominal,
            mass: p.mass,
            yaw_inertia: p.yaw_inertia,
            a: p.a,
            b: p.b,
            cornering_stiffness: p.cornering_stiffness,
            mu: p.mu,
            state_names: STATE_NAMES.iter().map(|s| s.to_string()).collect(),
            input_names: INPUT_NAMES.iter().map(|s| s.to_string()).collect(),
            a_cont: rows(&d.model.a),
            b_cont: rows(&d.model.b),
            ad: rows(&d.ad),
            bd: rows(&d.bd),
            gamma: rows(&d.gamma),
        },
        gain: GainRecord {
            k: rows(&d.k),
            structure,
            q: rows(&q),
            r: rows(&r),
        },
        disturbance: DisturbanceRecord {
            reading: if d.w_is_rate { "Rate" } else { "PerStep" }.into(),
            w_max: d.w_max.iter().copied().collect(),
            w_lo: w_radius.iter().map(|x| -x).collect(),
            w_hi: w_radius.iter().copied().collect(),
            generators: rows(&d.w_generators),
        },
        bound: BoundRecord {
            mode: s.settings.mode.name().into(),
            jacobian_bound: rows(&d.bounds.jbar_d),
            jbar: rows(&d.bounds.jbar),
            lipschitz: d.bounds.lipschitz_d,
        },
        constraints: ConstraintsRecord {
            state: state.clone(),
            input: input.clone(),
            input_rate_lo: rates.iter().map(|x| -x).collect(),
            input_rate_hi: rates.to_vec(),
        },
        tube: TubeRecord {
            blocks: s
                .tube
                .blocks
                .iter()
                .map(|b| TubeBlockRecord {
                    name: b.name.into(),
                    states: b.states.clone(),
                    center: b.z.center().iter().copied().collect(),
                    generators: rows(b.z.generators()),
                    s: b.s,
                    alpha: b.alpha,
                    w_tilde: rows(&b.w_tilde),
                })
                .collect(),
            h: HRows {
                a: rows(&s.outer.0),
                b: s.outer.1.iter().copied().collect(),
                names: vec![],
            },
            h_is_invariant: false,
            box_radius: s.tube.radii().iter().copied().collect(),
            r_bar: s.tube.r_bar.iter().copied().collect(),
            s_z: t.s_z,
            y_z: t.y_z,
        },
        tightened: TightenedRecord {
            state: HRows {
                a: state.a.clone(),
                b: t.state_rows.iter().map(|r| r.b_tight).collect(),
                names: state.names.clone(),
            },
            input: input_rows(&t.input_lo, &t.input_hi),
            input_rate_lo: rates.iter().map(|x| -x).collect(),
            input_rate_hi: rates.to_vec(),
        },
        certificate: CertificateRecord {
            method: CERTIFICATE_METHOD.into(),
            min_slack: s.certificate.min_slack(),
            checked: true,
        },
        synthesis: SynthesisRecord {
            iterations: s.iteration.record.len(),
            iteration_status: match &s.iteration.status {
                IterationStatus::Converged => "converged".into(),
                IterationStatus::Limit(m) => m.clone(),
            },
            small_gain: s.small_gain.margin,
            r_star: s
                .small_gain
                .r_star
                .as_ref()
                .map_or(vec![], |r| r.iter().copied().collect()),
            linear_radii: s.small_gain.a.iter().copied().collect(),
            disturbance_margin,
            seconds: s.elapsed.as_secs_f64(),
            tool_version: env!("CARGO_PKG_VERSION").into(),
            record: s
                .iteration
                .record
                .iter()
                .map(|r| IterationEntry {
                    radii: r.radii.clone(),
                    step: r.step,
                    generators: r.generators,
                })
                .collect(),
        },
    }
}

/// What `verify` found.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// The re-checked certificate.
    pub certificate: Certificate,
    /// Largest relative difference between stored and recomputed matrices (model, K, W_d).
    pub matrix_difference: f64,
}

fn block_name(s: &str) -> Result<&'static str, TubeError> {
    match s {
        "lateral" => Ok("lateral"),
        "longitudinal" => Ok("longitudinal"),
        "full" => Ok("full"),
        other => Err(TubeError::Input(format!(
            "tube.blocks: unknown block {other:?}"
        ))),
    }
}

fn rel_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    if a.shape() != b.shape() {
        return f64::INFINITY;
    }
    (a - b).amax() / a.amax().max(b.amax()).max(f64::MIN_POSITIVE)
}

fn fail(m: String) -> TubeError {
    TubeError::Certificate(m)
}

/// Re-check a set file from its data alone: rebuild the design (model, discretisation, the
/// LQR gain from the stored weights, J̄ over the envelope, W_d) from the embedded vehicle
/// record and require the stored matrices to agree; re-run the certificate on the stored
/// tube; recompute Ξ, U, Ξ̄, Ū, s_Z, y_Z and require the stored ones to be no looser; check
/// that the stored outer bound does not cut into Z.
pub fn verify(tf: &TubeFile) -> Result<Verification, TubeError> {
    tf.validate()
        .map_err(|e| TubeError::Input(format!("invalid set file: {e}")))?;
    let f = &tf.vehicle;
    let mode = match tf.bound.mode.as_str() {
        "componentwise" => Mode::Componentwise,
        _ => Mode::Paper,
    };
    let file_mode = match f.bounding {
        Bounding::Componentwise => Mode::Componentwise,
        Bounding::Paper => Mode::Paper,
    };
    if mode != file_mode {
        return Err(fail(format!(
            "bound.mode {:?} differs from the vehicle record's bounding",
            tf.bound.mode
        )));
    }
    let d = TubeDesign::new(f)?;
    let (structure, q, r) = gain_weights(f);
    let w_radius = d.w_generators.abs().column_sum();
    let m = &tf.model;
    let mut matrix_difference: f64 = 0.0;
    for (name, stored, recomputed) in [
        (
            "model.a_cont",
            matrix(&m.a_cont),
            DMatrix::from_fn(6, 6, |i, j| d.model.a[(i, j)]),
        ),
        (
            "model.b_cont",
            matrix(&m.b_cont),
            DMatrix::from_fn(6, 3, |i, j| d.model.b[(i, j)]),
        ),
        ("model.ad", matrix(&m.ad), d.ad.clone()),
        ("model.bd", matrix(&m.bd), d.bd.clone()),
        ("model.gamma", matrix(&m.gamma), d.gamma.clone()),
        ("gain.k", matrix(&tf.gain.k), d.k.clone()),
        ("gain.q", matrix(&tf.gain.q), q),
        ("gain.r", matrix(&tf.gain.r), r),
        (
            "disturbance.generators",
            matrix(&tf.disturbance.generators),
            d.w_generators.clone(),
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
        let diff = rel_diff(&stored, &recomputed);
        if diff > MATRIX_AGREEMENT {
            return Err(fail(format!(
                "{name} differs from the value recomputed from the vehicle record (relative {diff:.2e})"
            )));
        }
        matrix_difference = matrix_difference.max(diff);
    }
    let scalars = [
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
    ];
    for (name, stored, record) in scalars {
        if stored != record {
            return Err(fail(format!(
                "{name} = {stored} differs from the vehicle record's {record}"
            )));
        }
    }
    if tf.gain.structure != structure {
        return Err(fail(
            "gain.structure differs from the vehicle record".into(),
        ));
    }
    let w_max: Vec<f64> = match &f.disturbance {
        Disturbance::PerStep(w) | Disturbance::Rate(w) => w.clone(),
    };
    if tf.disturbance.w_max != w_max {
        return Err(fail(
            "disturbance.w_max differs from the vehicle record".into(),
        ));
    }
    for (name, stored, need) in [
        (
            "bound.jbar",
            matrix(&tf.bound.jbar),
            DMatrix::from_fn(6, 6, |i, j| d.bounds.jbar[(i, j)]),
        ),
        (
            "bound.jacobian_bound",
            matrix(&tf.bound.jacobian_bound),
            DMatrix::from_fn(6, 6, |i, j| d.bounds.jbar_d[(i, j)]),
        ),
    ] {
        for i in 0..6 {
            for j in 0..6 {
                if stored[(i, j)] < need[(i, j)] {
                    return Err(fail(format!(
                        "{name}[{i}][{j}] = {} is below the bound {} recomputed over the envelope",
                        stored[(i, j)],
                        need[(i, j)]
                    )));
                }
            }
        }
    }
    let tube = Tube {
        mode,
        r_bar: DVector::from_column_slice(&tf.tube.r_bar),
        blocks: tf
            .tube
            .blocks
            .iter()
            .map(|b| {
                Ok(BlockTube {
                    name: block_name(&b.name)?,
                    states: b.states.clone(),
                    z: Zonotope::new(DVector::from_column_slice(&b.center), matrix(&b.generators))?,
                    s: b.s,
                    alpha: b.alpha,
                    w_tilde: matrix(&b.w_tilde),
                })
            })
            .collect::<Result<Vec<_>, TubeError>>()?,
    };
    let blocks: Vec<_> = tube
        .blocks
        .iter()
        .map(|b| (b.name, b.states.clone()))
        .collect();
    let expected: Vec<_> = d
        .blocks
        .iter()
        .map(|b| (b.name, b.states.clone()))
        .collect();
    if blocks != expected {
        return Err(fail(
            "tube.blocks do not match the gain's block structure".into(),
        ));
    }
    let certificate = check(&d, &tube)?;
    verify_sets(tf, &d, f, &tube)?;
    Ok(Verification {
        certificate,
        matrix_difference,
    })
}

fn verify_sets(
    tf: &TubeFile,
    d: &TubeDesign,
    f: &VehicleFile,
    tube: &Tube,
) -> Result<(), TubeError> {
    let tol = |x: f64| CERT_MARGIN * x.abs().max(1.0);
    let (state, input) = constraint_rows(d, f);
    if tf.constraints.state != state || tf.constraints.input != input {
        return Err(fail(
            "constraints differ from the vehicle record's envelope and inputs".into(),
        ));
    }
    let slip_gain = d.model.params.p() + d.model.params.b;
    let t = tighten(tube, &d.envelope, slip_gain, &f.inputs, &d.k)?;
    let ts = &tf.tightened.state;
    if ts.a != state.a || ts.b.len() != t.state_rows.len() {
        return Err(fail(
            "tightened.state does not have the rows of constraints.state".into(),
        ));
    }
    for (i, r) in t.state_rows.iter().enumerate() {
        if ts.b[i] > r.b_tight + tol(r.b_tight) {
            return Err(fail(format!(
                "tightened.state row {:?}: stored offset {} is looser than the recomputed {}",
                r.name, ts.b[i], r.b_tight
            )));
        }
    }
    let ti = input_rows(&t.input_lo, &t.input_hi);
    let si = &tf.tightened.input;
    if si.a != ti.a {
        return Err(fail(
            "tightened.input does not have the rows of constraints.input".into(),
        ));
    }
    for i in 0..ti.b.len() {
        if si.b[i] > ti.b[i] + tol(ti.b[i]) {
            return Err(fail(format!(
                "tightened.input row {:?}: stored offset {} is looser than the recomputed {}",
                ti.names[i], si.b[i], ti.b[i]
            )));
        }
    }
    if tf.tube.s_z < t.s_z - tol(t.s_z) || tf.tube.y_z < t.y_z - tol(t.y_z) {
        return Err(fail(format!(
            "tube.s_z, y_z ({}, {}) are below Z's half-widths ({}, {})",
            tf.tube.s_z, tf.tube.y_z, t.s_z, t.y_z
        )));
    }
    let radii = tube.radii();
    for i in 0..6 {
        if (tf.tube.box_radius[i] - radii[i]).abs() > tol(radii[i]) {
            return Err(fail(format!(
                "tube.box_radius[{i}] = {} is not Z's half-width {}",
                tf.tube.box_radius[i], radii[i]
            )));
        }
    }
    for (i, (a, b)) in tf.tube.h.a.iter().zip(&tf.tube.h.b).enumerate() {
        let h = tube.support(&DVector::from_column_slice(a));
        if h > *b + tol(*b) {
            return Err(fail(format!(
                "tube.h row {i} cuts into Z (h_Z = {h:.6e}, offset {b:.6e})"
            )));
        }
    }
    Ok(())
}
