//! Tube set files: from a [`Synthesis`] to the runtime schema [`TubeFile`], and back to a
//! design and a tube for `tubesynth verify`, which re-derives everything it can from the
//! vehicle parameters in the file rather than trusting the stored matrices.

use crate::polytope::Zonotope;
use crate::tube::{
    check, tighten, BlockTube, Certificate, Mode, Synthesis, Tube, TubeError, CERT_MARGIN,
};
use crate::vehicle::{
    BicycleModel, Block, Envelope, InputsFile, TubeDesign, VehicleFile, VehicleParams, INPUT_NAMES,
    STATE_NAMES,
};
use nalgebra::{DMatrix, DVector};
use tubesynth_runtime::schema::{
    AnalysisRecord, DisturbanceRecord, EnvelopeRecord, HFile, InputsRecord, IterationEntry,
    MatricesRecord, ModelRecord, NonlinearityRecord, RowRecord, TightenedRecord, TubeBlockRecord,
    TubeFile, TubeRecord, ZFile, TUBE_FORMAT, TUBE_VERSION,
};

/// Relative agreement required between stored and recomputed model matrices.
pub const MATRIX_AGREEMENT: f64 = 1e-9;

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn matrix(r: &[Vec<f64>]) -> DMatrix<f64> {
    let c = r.first().map_or(0, |x| x.len());
    DMatrix::from_fn(r.len(), c, |i, j| r[i][j])
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The set file of a synthesis.
pub fn to_tube_file(s: &Synthesis, f: &VehicleFile, source: &str) -> TubeFile {
    let d = &s.design;
    let p = &d.model.params;
    let t = &s.tightened;
    let tight = |i: usize, upper: bool| {
        let mut a = [0.0; 6];
        a[i] = if upper { 1.0 } else { -1.0 };
        t.state_rows
            .iter()
            .find(|r| r.a == a)
            .map(|r| if upper { r.b_tight } else { -r.b_tight })
    };
    TubeFile {
        format: TUBE_FORMAT.into(),
        version: TUBE_VERSION,
        name: f.name.clone(),
        source: source.into(),
        state_names: STATE_NAMES.iter().map(|s| s.to_string()).collect(),
        input_names: INPUT_NAMES.iter().map(|s| s.to_string()).collect(),
        model: ModelRecord {
            mass: p.mass,
            yaw_inertia: p.yaw_inertia,
            a: p.a,
            b: p.b,
            cornering_stiffness: p.cornering_stiffness,
            mu: p.mu,
            v_nominal: d.model.v_nominal,
            ts: f.ts,
        },
        disturbance: DisturbanceRecord {
            reading: if d.w_is_rate { "Rate" } else { "PerStep" }.into(),
            w_max: d.w_max.iter().copied().collect(),
            generators: rows(&d.w_generators),
        },
        envelope: EnvelopeRecord {
            lo: d.envelope.lo.iter().map(|&x| finite(x)).collect(),
            hi: d.envelope.hi.iter().map(|&x| finite(x)).collect(),
            alpha_max: d.envelope.alpha_max,
            slip_gain: p.p() + p.b,
            slip_bound: d.envelope.slip_bound(),
        },
        inputs: InputsRecord {
            lo: vec![f.inputs.beta_xf.0, f.inputs.beta_yf.0, f.inputs.beta_r.0],
            hi: vec![f.inputs.beta_xf.1, f.inputs.beta_yf.1, f.inputs.beta_r.1],
            rate: vec![
                f.input_rates.beta_xf,
                f.input_rates.beta_yf,
                f.input_rates.beta_r,
            ],
        },
        matrices: MatricesRecord {
            ad: rows(&d.ad),
            bd: rows(&d.bd),
            gamma: rows(&d.gamma),
            k: rows(&d.k),
            ak: rows(&d.ak),
        },
        nonlinearity: NonlinearityRecord {
            mode: s.settings.mode.name().into(),
            jbar: rows(&d.jbar()),
            jbar_d: rows(&DMatrix::from_fn(6, 6, |i, j| d.bounds.jbar_d[(i, j)])),
            lipschitz: d.bounds.lipschitz,
            lipschitz_d: d.bounds.lipschitz_d,
        },
        analysis: AnalysisRecord {
            small_gain_margin: s.small_gain.margin,
            r_star: s
                .small_gain
                .r_star
                .as_ref()
                .map_or(vec![], |r| r.iter().copied().collect()),
            linear_radii: s.small_gain.a.iter().copied().collect(),
            iteration_status: match &s.iteration.status {
                crate::tube::IterationStatus::Converged => "converged".into(),
                crate::tube::IterationStatus::Limit(m) => m.clone(),
            },
            iterations: s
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
        tube: TubeRecord {
            r_bar: s.tube.r_bar.iter().copied().collect(),
            radii: s.tube.radii().iter().copied().collect(),
            s_z: t.s_z,
            y_z: t.y_z,
            blocks: s
                .tube
                .blocks
                .iter()
                .map(|b| TubeBlockRecord {
                    name: b.name.into(),
                    states: b.states.clone(),
                    zonotope: ZFile {
                        center: b.z.center().iter().copied().collect(),
                        generators: rows(b.z.generators()),
                    },
                    s: b.s,
                    alpha: b.alpha,
                    w_tilde: rows(&b.w_tilde),
                })
                .collect(),
            outer: HFile {
                a: rows(&s.outer.0),
                b: s.outer.1.iter().copied().collect(),
                ae: vec![],
                be: vec![],
            },
            certificate_slack: s.certificate.min_slack(),
        },
        tightened: TightenedRecord {
            state_rows: t
                .state_rows
                .iter()
                .map(|r| RowRecord {
                    name: r.name.clone(),
                    a: r.a.to_vec(),
                    b: r.b,
                    b_tight: r.b_tight,
                })
                .collect(),
            state_lo: (0..6).map(|i| tight(i, false)).collect(),
            state_hi: (0..6).map(|i| tight(i, true)).collect(),
            input_lo: t.input_lo.to_vec(),
            input_hi: t.input_hi.to_vec(),
            input_rate: vec![
                f.input_rates.beta_xf,
                f.input_rates.beta_yf,
                f.input_rates.beta_r,
            ],
        },
    }
}

/// What `verify` found.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// The re-checked certificate.
    pub certificate: Certificate,
    /// Largest relative difference between stored and recomputed model matrices.
    pub matrix_difference: f64,
    /// Smallest margin by which the stored tightened offsets are at least as tight as the
    /// recomputed ones (≥ 0).
    pub tightening_margin: f64,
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

/// Re-check a set file from its data alone: recompute Ad, Bd, Γ, J̄ and W_d from the vehicle
/// parameters, the envelope and the disturbance; check the stored ones agree and that J̄ is
/// not below the recomputed bound; re-run the certificate; recompute Ξ̄ and Ū and check the
/// stored ones are no looser.
pub fn verify(tf: &TubeFile) -> Result<Verification, TubeError> {
    tf.validate()
        .map_err(|e| TubeError::Input(format!("invalid set file: {e}")))?;
    let m = &tf.model;
    let params = VehicleParams {
        mass: m.mass,
        yaw_inertia: m.yaw_inertia,
        a: m.a,
        b: m.b,
        cornering_stiffness: m.cornering_stiffness,
        mu: m.mu,
    };
    let model = BicycleModel::new(params, m.v_nominal)?;
    let inf = |x: Option<f64>, s: f64| x.unwrap_or(s * f64::INFINITY);
    let envelope = Envelope {
        lo: std::array::from_fn(|i| inf(tf.envelope.lo[i], -1.0)),
        hi: std::array::from_fn(|i| inf(tf.envelope.hi[i], 1.0)),
        alpha_max: tf.envelope.alpha_max,
    };
    let blocks = tf
        .tube
        .blocks
        .iter()
        .map(|b| {
            Ok(Block {
                name: block_name(&b.name)?,
                states: b.states.clone(),
            })
        })
        .collect::<Result<Vec<_>, TubeError>>()?;
    let rate = tf.disturbance.reading == "Rate";
    let design = TubeDesign::from_parts(
        model,
        m.ts,
        envelope,
        matrix(&tf.matrices.k),
        DVector::from_column_slice(&tf.disturbance.w_max),
        rate,
        blocks.clone(),
    )?;
    let mut matrix_difference: f64 = 0.0;
    for (name, stored, recomputed) in [
        ("ad", &tf.matrices.ad, &design.ad),
        ("bd", &tf.matrices.bd, &design.bd),
        ("gamma", &tf.matrices.gamma, &design.gamma),
        ("ak", &tf.matrices.ak, &design.ak),
        (
            "disturbance.generators",
            &tf.disturbance.generators,
            &design.w_generators,
        ),
    ] {
        let diff = rel_diff(&matrix(stored), recomputed);
        if diff > MATRIX_AGREEMENT {
            return Err(TubeError::Certificate(format!(
                "matrices.{name} differs from the one recomputed from the model (relative {diff:.2e})"
            )));
        }
        matrix_difference = matrix_difference.max(diff);
    }
    let jbar = matrix(&tf.nonlinearity.jbar);
    let need = design.jbar();
    for i in 0..6 {
        for j in 0..6 {
            if jbar[(i, j)] < need[(i, j)] {
                return Err(TubeError::Certificate(format!(
                    "nonlinearity.jbar[{i}][{j}] = {} is below the bound {} recomputed over the envelope",
                    jbar[(i, j)],
                    need[(i, j)]
                )));
            }
        }
    }
    let mode = match tf.nonlinearity.mode.as_str() {
        "componentwise" => Mode::Componentwise,
        "paper" => Mode::Paper,
        other => {
            return Err(TubeError::Input(format!(
                "nonlinearity.mode: unknown {other:?}"
            )))
        }
    };
    let tube = Tube {
        mode,
        r_bar: DVector::from_column_slice(&tf.tube.r_bar),
        blocks: tf
            .tube
            .blocks
            .iter()
            .zip(&blocks)
            .map(|(b, blk)| {
                Ok(BlockTube {
                    name: blk.name,
                    states: b.states.clone(),
                    z: Zonotope::new(
                        DVector::from_column_slice(&b.zonotope.center),
                        matrix(&b.zonotope.generators),
                    )?,
                    s: b.s,
                    alpha: b.alpha,
                    w_tilde: matrix(&b.w_tilde),
                })
            })
            .collect::<Result<Vec<_>, TubeError>>()?,
    };
    let certificate = check(&design, &tube)?;
    let inputs = InputsFile {
        beta_xf: (tf.inputs.lo[0], tf.inputs.hi[0]),
        beta_yf: (tf.inputs.lo[1], tf.inputs.hi[1]),
        beta_r: (tf.inputs.lo[2], tf.inputs.hi[2]),
    };
    let slip_gain = design.model.params.p() + design.model.params.b;
    let t = tighten(&tube, &design.envelope, slip_gain, &inputs, &design.k)?;
    let mut tightening_margin = f64::INFINITY;
    let tol = |x: f64| CERT_MARGIN * x.abs().max(1.0);
    for r in &t.state_rows {
        let stored = tf
            .tightened
            .state_rows
            .iter()
            .find(|s| s.a == r.a && s.name == r.name)
            .ok_or_else(|| {
                TubeError::Certificate(format!("tightened row {:?} is missing", r.name))
            })?;
        let margin = r.b_tight - stored.b_tight;
        if margin < -tol(r.b_tight) {
            return Err(TubeError::Certificate(format!(
                "tightened row {:?}: stored offset {} is looser than the recomputed {}",
                r.name, stored.b_tight, r.b_tight
            )));
        }
        tightening_margin = tightening_margin.min(margin);
    }
    for (j, name) in INPUT_NAMES.iter().enumerate() {
        let (lo, hi) = (tf.tightened.input_lo[j], tf.tightened.input_hi[j]);
        if lo < t.input_lo[j] - tol(lo) || hi > t.input_hi[j] + tol(hi) {
            return Err(TubeError::Certificate(format!(
                "tightened {} range [{lo}, {hi}] is looser than the recomputed [{}, {}]",
                name, t.input_lo[j], t.input_hi[j]
            )));
        }
        tightening_margin = tightening_margin
            .min(t.input_hi[j] - hi)
            .min(lo - t.input_lo[j]);
    }
    for (i, (a, b)) in tf.tube.outer.a.iter().zip(&tf.tube.outer.b).enumerate() {
        let h = tube.support(&DVector::from_column_slice(a));
        if h > *b + tol(*b) {
            return Err(TubeError::Certificate(format!(
                "tube.outer row {i} cuts into Z (h_Z = {h}, offset {b})"
            )));
        }
    }
    Ok(Verification {
        certificate,
        matrix_difference,
        tightening_margin: tightening_margin.max(0.0),
    })
}
