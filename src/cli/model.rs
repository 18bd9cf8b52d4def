//! `tubesynth model [VEHICLE.ron] [--json OUT]`: the derived quantities of a vehicle file.

use super::CliError;
use crate::io::write_atomic;
use crate::vehicle::{
    discretise, nonlinearity_bounds, solve_dare, spectral_radius, Disturbance, TubeGain,
    VehicleFile, Weights, DEFAULT_VEHICLE, LAT, LAT_INPUT, LON, LON_INPUTS,
};
use nalgebra::{DMatrix, DVector, SMatrix};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Arguments of `tubesynth model`.
#[derive(Debug, clap::Args)]
pub struct ModelArgs {
    /// Vehicle file (RON); the built-in default car when omitted.
    pub vehicle: Option<PathBuf>,
    /// Also write the quantities as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// What `tubesynth model` reports (matrices as arrays of rows).
#[derive(Debug, Serialize)]
pub struct ModelReport {
    /// The file's name field.
    pub name: String,
    /// CoG → centre of percussion, m.
    pub p: f64,
    /// Static front normal load per tyre, N.
    pub fzf: f64,
    /// Static rear normal load per tyre, N.
    pub fzr: f64,
    /// Continuous A.
    pub a: Vec<Vec<f64>>,
    /// Continuous B.
    pub b: Vec<Vec<f64>>,
    /// e^{A Ts}.
    pub ad: Vec<Vec<f64>>,
    /// Γ B.
    pub bd: Vec<Vec<f64>>,
    /// Γ = ∫₀^{Ts} e^{Aτ}dτ.
    pub gamma: Vec<Vec<f64>>,
    /// Tube gain K (3 × 6, u = ū + K e).
    pub k: Vec<Vec<f64>>,
    /// Spectral radius of Ad + Bd K on the lateral block.
    pub rho_lateral: f64,
    /// … on the longitudinal block.
    pub rho_longitudinal: f64,
    /// … on the whole 6-D loop.
    pub rho_closed_loop: f64,
    /// J̄ ≥ sup |∂g/∂ξ| over the envelope.
    pub jbar: Vec<Vec<f64>>,
    /// |Γ| J̄.
    pub jbar_d: Vec<Vec<f64>>,
    /// L ≥ sup ‖∂g/∂ξ‖₂.
    pub lipschitz: f64,
    /// L_d ≥ Lip(Γ g).
    pub lipschitz_d: f64,
    /// Estimate of the componentwise small-gain margin ρ(Σ_k |A_K^k| |Γ| J̄) from the series
    /// truncated where ‖A_K^k‖ < 1e-14 (an estimate; the tube engine computes it soundly).
    pub small_gain_estimate: f64,
    /// Radii Σ|A_K^k| w_d of the linear tube alone (no nonlinear term), an estimate.
    pub linear_radii_estimate: Vec<f64>,
    /// (|K| r)ᵢ of the linear tube alone: the input it needs, an estimate.
    pub linear_input_need_estimate: Vec<f64>,
    /// Estimate of the tube's box radii r* = (I − M)⁻¹ Σ|A_K^k| w_d (null when ρ(M) ≥ 1).
    pub tube_radii_estimate: Option<Vec<f64>>,
    /// Half-width of each bounded envelope interval (vy_p … e_y) minus r*: room left for the
    /// nominal state (negative: the tightened set would be empty).
    pub state_margin_estimate: Option<Vec<f64>>,
    /// Half-width of each input interval minus (|K| r*)ᵢ (negative: empty tightened input).
    pub input_margin_estimate: Option<Vec<f64>>,
}

fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
    (0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect())
        .collect()
}

fn block(m: &DMatrix<f64>, r: &[usize], c: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(r.len(), c.len(), |i, j| m[(r[i], c[j])])
}

fn diag(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(v))
}

/// The tube gain K (3 × 6): one LQR per block, or one 6-D LQR. An input held fixed
/// (zero-width bounds, e.g. β_r = 0 without throttle) gets no feedback, since a tube gain
/// through it would leave an empty tightened input set.
fn tube_gain(
    f: &VehicleFile,
    ad: &DMatrix<f64>,
    bd: &DMatrix<f64>,
) -> Result<DMatrix<f64>, String> {
    let u_bounds = [f.inputs.beta_xf, f.inputs.beta_yf, f.inputs.beta_r];
    let movable: Vec<bool> = u_bounds.iter().map(|&(lo, hi)| hi > lo).collect();
    let blocks: Vec<(&[usize], &[usize], &Weights, &str)> = match &f.tube_gain {
        TubeGain::BlockDiagonal {
            lateral,
            longitudinal,
        } => {
            vec![
                (&LAT[..], &LAT_INPUT[..], lateral, "lateral block"),
                (
                    &LON[..],
                    &LON_INPUTS[..],
                    longitudinal,
                    "longitudinal block",
                ),
            ]
        }
        TubeGain::Full(w) => vec![(&ALL_STATES[..], &ALL_INPUTS[..], w, "full design")],
    };
    let mut k = DMatrix::<f64>::zeros(3, 6);
    for (states, all_inputs, w, what) in blocks {
        let keep: Vec<usize> = (0..all_inputs.len())
            .filter(|&i| movable[all_inputs[i]])
            .collect();
        if keep.is_empty() {
            return Err(format!(
                "tube gain of the {what}: every input is held fixed"
            ));
        }
        let inputs: Vec<usize> = keep.iter().map(|&i| all_inputs[i]).collect();
        let r: Vec<f64> = keep.iter().map(|&i| w.r[i]).collect();
        let s = solve_dare(
            &block(ad, states, states),
            &block(bd, states, &inputs),
            &diag(&w.q),
            &diag(&r),
        )
        .map_err(|e| format!("tube gain of the {what}: {e}"))?;
        for (i, &u) in inputs.iter().enumerate() {
            for (j, &x) in states.iter().enumerate() {
                k[(u, x)] = s.k[(i, j)];
            }
        }
    }
    Ok(k)
}

const ALL_STATES: [usize; 6] = [0, 1, 2, 3, 4, 5];
const ALL_INPUTS: [usize; 3] = [0, 1, 2];

/// Derive everything from a parsed vehicle file.
pub fn report(f: &VehicleFile) -> Result<ModelReport, String> {
    let model = f.model().map_err(|e| e.to_string())?;
    let d = discretise(&model, f.ts).map_err(|e| e.to_string())?;
    let ad = DMatrix::from_fn(6, 6, |i, j| d.ad[(i, j)]);
    let bd = DMatrix::from_fn(6, 3, |i, j| d.bd[(i, j)]);
    let k = tube_gain(f, &ad, &bd)?;
    let ak = &ad + &bd * &k;
    let bounds = nonlinearity_bounds(&model, &f.envelope(), &d.gamma).map_err(|e| e.to_string())?;
    // truncated series S = Σ |A_K^k| (an estimate for choosing parameters; see the field docs)
    let mut power = DMatrix::<f64>::identity(6, 6);
    let mut sum = DMatrix::<f64>::zeros(6, 6);
    for _ in 0..100_000 {
        sum += power.abs();
        power = &ak * &power;
        if power.amax() < 1e-14 {
            break;
        }
    }
    let jd = DMatrix::from_fn(6, 6, |i, j| bounds.jbar_d[(i, j)]);
    let wd: DVector<f64> = match &f.disturbance {
        Disturbance::PerStep(w) => DVector::from_column_slice(w),
        Disturbance::Rate(w) => {
            DMatrix::from_fn(6, 6, |i, j| d.gamma[(i, j)].abs()) * DVector::from_column_slice(w)
        }
    };
    let m = &sum * jd;
    let rho_m = spectral_radius(&m);
    // r* = (I − M)⁻¹ S w_d and the room it leaves in the envelope and the inputs
    let (mut tube_radii, mut state_margin, mut input_margin) = (None, None, None);
    if rho_m < 1.0 {
        if let Some(r_star) = (DMatrix::<f64>::identity(6, 6) - &m)
            .lu()
            .solve(&(&sum * &wd))
        {
            let env = f.envelope();
            let u = [f.inputs.beta_xf, f.inputs.beta_yf, f.inputs.beta_r];
            let ku = k.abs() * &r_star;
            state_margin = Some(
                (0..5)
                    .map(|i| (env.hi[i] - env.lo[i]) / 2.0 - r_star[i])
                    .collect(),
            );
            input_margin = Some((0..3).map(|i| (u[i].1 - u[i].0) / 2.0 - ku[i]).collect());
            tube_radii = Some(r_star.iter().copied().collect());
        }
    }
    let r_lin = &sum * &wd;
    let need_lin = k.abs() * &r_lin;
    Ok(ModelReport {
        linear_radii_estimate: r_lin.iter().copied().collect(),
        linear_input_need_estimate: need_lin.iter().copied().collect(),
        name: f.name.clone(),
        p: f.vehicle.p(),
        fzf: f.vehicle.fzf(),
        fzr: f.vehicle.fzr(),
        a: rows(&model.a),
        b: rows(&model.b),
        ad: rows(&d.ad),
        bd: rows(&d.bd),
        gamma: rows(&d.gamma),
        k: k.row_iter().map(|r| r.iter().copied().collect()).collect(),
        rho_lateral: spectral_radius(&block(&ak, &LAT, &LAT)),
        rho_longitudinal: spectral_radius(&block(&ak, &LON, &LON)),
        rho_closed_loop: spectral_radius(&ak),
        jbar: rows(&bounds.jbar),
        jbar_d: rows(&bounds.jbar_d),
        lipschitz: bounds.lipschitz,
        lipschitz_d: bounds.lipschitz_d,
        small_gain_estimate: rho_m,
        tube_radii_estimate: tube_radii,
        state_margin_estimate: state_margin,
        input_margin_estimate: input_margin,
    })
}

fn print_matrix(out: &mut dyn std::io::Write, name: &str, m: &[Vec<f64>]) -> std::io::Result<()> {
    writeln!(out, "{name} =")?;
    for r in m {
        let cells: Vec<String> = r.iter().map(|x| format!("{x:>12.5e}")).collect();
        writeln!(out, "  [{}]", cells.join(" "))?;
    }
    Ok(())
}

/// Run `tubesynth model`.
pub fn run(args: ModelArgs, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    let (label, text) = match &args.vehicle {
        Some(p) => {
            let t = std::fs::read_to_string(p).map_err(|e| CliError::Vehicle {
                path: p.display().to_string(),
                message: format!("cannot read: {e}"),
            })?;
            (p.display().to_string(), t)
        }
        None => ("built-in gao2014".to_string(), DEFAULT_VEHICLE.to_string()),
    };
    let fail = |message: String| CliError::Vehicle {
        path: label.clone(),
        message,
    };
    let f = VehicleFile::parse(&text).map_err(|e| fail(e.to_string()))?;
    let r = report(&f).map_err(fail)?;
    if let Some(json) = &args.json {
        if json.extension().is_none_or(|e| e != "json") {
            return Err(CliError::Usage(format!(
                "{}: the --json output must end in .json",
                json.display()
            )));
        }
        let text =
            serde_json::to_string_pretty(&r).map_err(|e| CliError::Usage(e.to_string()))? + "\n";
        write_atomic(Path::new(json), &text)
            .map_err(|e| CliError::Usage(format!("{}: cannot write: {e}", json.display())))?;
    }
    writeln!(out, "vehicle {} ({label})", r.name)?;
    writeln!(
        out,
        "p = {:.6} m, Fzf = {:.2} N, Fzr = {:.2} N (per tyre)",
        r.p, r.fzf, r.fzr
    )?;
    for (name, m) in [
        ("A", &r.a),
        ("B", &r.b),
        ("Ad", &r.ad),
        ("Bd", &r.bd),
        ("Gamma", &r.gamma),
        ("K", &r.k),
        ("Jbar", &r.jbar),
        ("|Gamma| Jbar", &r.jbar_d),
    ] {
        print_matrix(out, name, m)?;
    }
    writeln!(
        out,
        "closed-loop spectral radius: lateral {:.6}, longitudinal {:.6}, whole {:.6}",
        r.rho_lateral, r.rho_longitudinal, r.rho_closed_loop
    )?;
    writeln!(out, "L = {:.6}, L_d = {:.6}", r.lipschitz, r.lipschitz_d)?;
    writeln!(
        out,
        "small-gain margin ρ(Σ|A_K^k||Γ|J̄) ≈ {:.6} (estimate; < 1 is needed)",
        r.small_gain_estimate
    )?;
    let fmt = |v: &Option<Vec<f64>>| {
        v.as_ref().map_or("—".to_string(), |v| {
            v.iter()
                .map(|x| format!("{x:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        })
    };
    writeln!(
        out,
        "tube radii r* ≈ [{}] (estimate)",
        fmt(&r.tube_radii_estimate)
    )?;
    writeln!(
        out,
        "room left in the envelope (vy_p, vx_p, yaw_rate, e_psi, e_y) ≈ [{}]",
        fmt(&r.state_margin_estimate)
    )?;
    writeln!(
        out,
        "room left in the inputs (beta_xf, beta_yf, beta_r) ≈ [{}]",
        fmt(&r.input_margin_estimate)
    )?;
    let (lin, need) = (
        Some(r.linear_radii_estimate.clone()),
        Some(r.linear_input_need_estimate.clone()),
    );
    writeln!(
        out,
        "linear tube alone (no nonlinear term): radii ≈ [{}], input needed |K| r ≈ [{}]",
        fmt(&lin),
        fmt(&need)
    )?;
    Ok(())
}
