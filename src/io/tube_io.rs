//! Tube set files: from a [`Synthesis`] to the runtime schema [`TubeFile`], and `verify`,
//! which re-derives everything from the vehicle record embedded in the file instead of
//! trusting the stored matrices. The check itself is the runtime crate's
//! ([`tubesynth_runtime::certificate`], the one `TubeSet::load` runs); `verify` adds only the
//! Riccati solve that confirms K.

use crate::tube::{IterationStatus, Synthesis, TubeError};
use crate::vehicle::{TubeDesign, VehicleFile, INPUT_NAMES, STATE_NAMES};
use nalgebra::DMatrix;
use tubesynth_runtime::certificate::{check_file, Certificate};
pub use tubesynth_runtime::certificate::{
    constraint_rows, gain_weights, input_rows, MATRIX_AGREEMENT,
};
use tubesynth_runtime::schema::{
    BoundRecord, CertificateRecord, ConstraintsRecord, DisturbanceRecord, GainRecord, HRows,
    IterationEntry, ModelRecord, SchemaFile, SynthesisRecord, TightenedRecord, TubeBlockRecord,
    TubeFile, TubeRecord, TUBE_FORMAT, TUBE_VERSION,
};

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

/// The set file of a synthesis of `f` (whose `bounding` is the mode used).
pub fn to_tube_file(s: &Synthesis, f: &VehicleFile, disturbance_margin: f64) -> TubeFile {
    let d = &s.design;
    let p = &d.model.params;
    let t = &s.tightened;
    let (structure, q, r) = gain_weights(f);
    let (state, input) = constraint_rows(f);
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
            reading: d.reading.name().into(),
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
    /// Largest relative difference between stored and recomputed matrices (model, K, W_d, the
    /// LQR weights).
    pub matrix_difference: f64,
}

fn rel_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    if a.shape() != b.shape() {
        return f64::INFINITY;
    }
    (a - b).amax() / a.amax().max(b.amax()).max(f64::MIN_POSITIVE)
}

/// Re-check a set file from its data alone: everything `TubeSet::load` checks (the runtime's
/// [`check_file`]: the records against the embedded vehicle record, the certificate, the
/// tightened sets, s_Z, y_Z and the outer bound), and in addition what needs the synthesis
/// crate: that K is the LQR gain of the stored weights (a Riccati solve).
pub fn verify(tf: &TubeFile) -> Result<Verification, TubeError> {
    tf.validate()
        .map_err(|e| TubeError::Input(format!("invalid set file: {e}")))?;
    let f = &tf.vehicle;
    f.check_ranges()
        .map_err(|m| TubeError::Input(format!("vehicle: {m}")))?;
    let d = TubeDesign::new(f)?;
    let k_difference = rel_diff(&matrix(&tf.gain.k), &d.k);
    if k_difference.is_nan() || k_difference > MATRIX_AGREEMENT {
        return Err(TubeError::Certificate(format!(
            "gain.k differs from the value recomputed from the vehicle record (relative \
             {k_difference:.2e})"
        )));
    }
    let checked = check_file(tf).map_err(|e| TubeError::Certificate(e.to_string()))?;
    Ok(Verification {
        certificate: checked.certificate,
        matrix_difference: checked.matrix_difference.max(k_difference),
    })
}
