//! `tubesynth synth [VEHICLE.ron] [-o OUT.tube.ron]` and `tubesynth verify SETFILE`.

use super::CliError;
use crate::io::{to_tube_file, verify, write_atomic};
use crate::tube::{synthesize, IterationStatus, Synthesis};
use crate::vehicle::{VehicleFile, DEFAULT_VEHICLE, INPUT_NAMES, STATE_NAMES};
use std::path::{Path, PathBuf};
use tubesynth_runtime::schema::{FileFormat, TubeFile};

/// Arguments of `tubesynth synth`.
#[derive(Debug, clap::Args)]
pub struct SynthArgs {
    /// Vehicle file (RON); the built-in default car when omitted.
    pub vehicle: Option<PathBuf>,
    /// Output set file (`.tube.ron` or `.tube.json`; the other format is written next to
    /// it). Default: `sets/<name>.tube.ron`.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// Arguments of `tubesynth verify`.
#[derive(Debug, clap::Args)]
pub struct VerifyArgs {
    /// Set file (`.tube.ron` or `.tube.json`).
    pub set: PathBuf,
}

/// Read a vehicle file, or the built-in default.
pub fn load_vehicle(path: Option<&Path>) -> Result<(String, VehicleFile), CliError> {
    let (label, text) = match path {
        Some(p) => {
            let t = std::fs::read_to_string(p).map_err(|e| CliError::Vehicle {
                path: p.display().to_string(),
                message: format!("cannot read: {e}"),
            })?;
            (p.display().to_string(), t)
        }
        None => ("built-in gao2014".to_string(), DEFAULT_VEHICLE.to_string()),
    };
    let f = VehicleFile::parse(&text).map_err(|e| CliError::Vehicle {
        path: label.clone(),
        message: e.to_string(),
    })?;
    Ok((label, f))
}

/// The two paths (RON, JSON) a set file is written to.
pub fn output_paths(output: Option<&Path>, name: &str) -> Result<(PathBuf, PathBuf), CliError> {
    let main = output.map_or_else(
        || PathBuf::from(format!("sets/{name}.tube.ron")),
        Path::to_path_buf,
    );
    let s = main.to_string_lossy().to_string();
    let (stem, _) = s
        .strip_suffix(".ron")
        .map(|x| (x, "ron"))
        .or_else(|| s.strip_suffix(".json").map(|x| (x, "json")))
        .ok_or_else(|| CliError::Usage(format!("{s}: the output must end in .ron or .json")))?;
    Ok((
        PathBuf::from(format!("{stem}.ron")),
        PathBuf::from(format!("{stem}.json")),
    ))
}

fn list(xs: impl Iterator<Item = f64>) -> String {
    xs.map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", ")
}

/// Print the summary of a synthesis.
pub fn summary(s: &Synthesis, out: &mut dyn std::io::Write) -> std::io::Result<()> {
    let sg = &s.small_gain;
    writeln!(
        out,
        "small-gain margin {:.4} ({} bounding); linear tube radii [{}]",
        sg.margin,
        s.settings.mode.name(),
        list(sg.a.iter().copied())
    )?;
    let it = &s.iteration;
    let last = it.record.last().map(|r| r.generators).unwrap_or(0);
    let status = match &it.status {
        IterationStatus::Converged => "converged".to_string(),
        IterationStatus::Limit(m) => format!("stopped: {m}"),
    };
    writeln!(
        out,
        "Algorithm 1: {} iterations, {last} generators, {status}",
        it.record.len()
    )?;
    for b in &s.tube.blocks {
        writeln!(
            out,
            "tube block {:<12} s = {:>4}, α = {:.3e}, {} generators",
            b.name,
            b.s,
            b.alpha,
            b.z.n_generators()
        )?;
    }
    let radii = s.tube.radii();
    writeln!(out, "tube half-widths ({}):", STATE_NAMES.join(", "))?;
    writeln!(out, "  [{}]", list(radii.iter().copied()))?;
    writeln!(
        out,
        "certificate: A_K Z ⊕ W_d ⊕ B(Z) ⊆ Z holds (box hull inside r̄ by {:.2e} relative, \
         max α {:.2e})",
        s.certificate.radius_slack,
        1.0 - s.certificate.alpha_slack
    )?;
    let t = &s.tightened;
    writeln!(out, "tightened envelope Ξ̄ = Ξ ⊖ Z:")?;
    for r in &t.state_rows {
        writeln!(out, "  {:<14} {:>10.4} → {:>10.4}", r.name, r.b, r.b_tight)?;
    }
    writeln!(out, "tightened inputs Ū = U ⊖ K Z:")?;
    for (j, name) in INPUT_NAMES.iter().enumerate() {
        writeln!(
            out,
            "  {:<8} K·Z needs ±{:.4}, leaves [{:.4}, {:.4}]",
            name, t.input_support[j], t.input_lo[j], t.input_hi[j]
        )?;
    }
    writeln!(
        out,
        "s_Z = {:.4} m, y_Z = {:.4} m (obstacle tightening (33))",
        t.s_z, t.y_z
    )?;
    Ok(())
}

/// Run `synth`; returns the RON path written.
pub fn run(args: SynthArgs, out: &mut dyn std::io::Write) -> Result<PathBuf, CliError> {
    let (label, f) = load_vehicle(args.vehicle.as_deref())?;
    let (ron_path, json_path) = output_paths(args.output.as_deref(), &f.name)?;
    writeln!(out, "vehicle {} ({label})", f.name)?;
    let s = synthesize(&f).map_err(|e| CliError::Vehicle {
        path: label.clone(),
        message: e.to_string(),
    })?;
    summary(&s, out)?;
    let tf = to_tube_file(&s, &f, &label);
    // the file is written only after an independent re-check of what it will contain
    verify(&tf).map_err(|e| CliError::Vehicle {
        path: label.clone(),
        message: format!("the set file failed its own verification: {e}"),
    })?;
    for (path, fmt) in [(&ron_path, FileFormat::Ron), (&json_path, FileFormat::Json)] {
        let text = tf.render(fmt).map_err(|e| CliError::Usage(e.to_string()))?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| CliError::Usage(format!("{}: cannot create: {e}", dir.display())))?;
        }
        write_atomic(path, &text)
            .map_err(|e| CliError::Usage(format!("{}: cannot write: {e}", path.display())))?;
    }
    writeln!(
        out,
        "wrote {} and {} (synthesis {:.1} ms)",
        ron_path.display(),
        json_path.display(),
        s.elapsed.as_secs_f64() * 1e3
    )?;
    Ok(ron_path)
}

/// Run `verify`.
pub fn run_verify(args: VerifyArgs, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    let label = args.set.display().to_string();
    let fail = |message: String| CliError::Vehicle {
        path: label.clone(),
        message,
    };
    let tf = TubeFile::load(&args.set).map_err(|e| fail(e.to_string()))?;
    let v = verify(&tf).map_err(|e| fail(e.to_string()))?;
    writeln!(
        out,
        "{label}: certificate holds (radius slack {:.3e}, 1 − α ≥ {:.3e}, disturbance slack {:.3e}); \
         model matrices agree to {:.1e}; tightened sets at least as tight as recomputed",
        v.certificate.radius_slack,
        v.certificate.alpha_slack,
        v.certificate.disturbance_slack,
        v.matrix_difference
    )?;
    Ok(())
}
