//! `tubesynth model [VEHICLE.ron] [--json OUT]`: the derived quantities of a vehicle file.

use super::CliError;
use crate::io::write_atomic;
use crate::tube::{Mode, SmallGain};
use crate::vehicle::{spectral_radius, TubeDesign, VehicleFile, LAT, LON};
use nalgebra::{DMatrix, SMatrix};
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
    /// The componentwise small-gain margin ρ(Σ_k |A_K^k Γ| J̄) (sound series bound; below 1 the
    /// tube exists).
    pub small_gain_margin: f64,
    /// Box radii Σ_k |A_K^k G_w| 𝟙 of the linear tube alone (no nonlinear term).
    pub linear_radii: Vec<f64>,
    /// The fixed point r* = (I − M)⁻¹ a of the radius recursion (null when the margin ≥ 1).
    pub tube_radii: Option<Vec<f64>>,
}

fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
    (0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Derive everything from a parsed vehicle file.
pub fn report(f: &VehicleFile) -> Result<ModelReport, String> {
    let d = TubeDesign::new(f).map_err(|e| e.to_string())?;
    let sg = SmallGain::new(&d, Mode::Componentwise).map_err(|e| e.to_string())?;
    let block = |states: &[usize]| {
        DMatrix::from_fn(states.len(), states.len(), |i, j| {
            d.ak[(states[i], states[j])]
        })
    };
    Ok(ModelReport {
        name: f.name.clone(),
        p: f.vehicle.p(),
        fzf: f.vehicle.fzf(),
        fzr: f.vehicle.fzr(),
        a: rows(&d.model.a),
        b: rows(&d.model.b),
        ad: rows(&d.discrete.ad),
        bd: rows(&d.discrete.bd),
        gamma: rows(&d.discrete.gamma),
        k: d.k
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
        rho_lateral: spectral_radius(&block(&LAT)),
        rho_longitudinal: spectral_radius(&block(&LON)),
        rho_closed_loop: spectral_radius(&d.ak),
        jbar: rows(&d.bounds.jbar),
        jbar_d: rows(&d.bounds.jbar_d),
        lipschitz: d.bounds.lipschitz,
        lipschitz_d: d.bounds.lipschitz_d,
        small_gain_margin: sg.margin,
        linear_radii: sg.a.iter().copied().collect(),
        tube_radii: sg.r_star.map(|r| r.iter().copied().collect()),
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
    let (label, f) = super::synth::load_vehicle(args.vehicle.as_deref())?;
    let fail = |message: String| CliError::Vehicle {
        path: label.clone(),
        message,
    };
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
        "small-gain margin ρ(Σ|A_K^k Γ| J̄) = {:.6} (below 1: the tube exists)",
        r.small_gain_margin
    )?;
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    writeln!(out, "linear tube radii [{}]", fmt(&r.linear_radii))?;
    match &r.tube_radii {
        Some(t) => writeln!(
            out,
            "tube radii r* = [{}]; `tubesynth synth` certifies the tube and tightens the sets",
            fmt(t)
        )?,
        None => writeln!(out, "no tube: the radius recursion diverges")?,
    }
    Ok(())
}
