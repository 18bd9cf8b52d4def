//! One-step prediction errors (the paper's §4.3, SPEC §15): e_k = ξ_{k+1} − f_d(ξ_k, u_k) with
//! the vehicle file's own f_d (the runtime's discretisation, the one the tube is built on and
//! the MPC predicts with), at the row's road heading rate ψ̇_d.
//!
//! W must cover the mismatch only where the tube claims anything: a sample counts only when
//! ξ_k ∈ Ξ and u_k ∈ U. The others are counted per file and left out.

use super::log::Logs;
use super::IdentifyError;
use crate::vehicle::VehicleFile;
use rayon::prelude::*;
use tubesynth_runtime::certificate::constraint_rows;
use tubesynth_runtime::model::{discretise, Input, State};

/// The residuals of every trial, in trial order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Residuals {
    /// e_k per residual.
    pub e: Vec<[f64; 6]>,
    /// t_k − (the trial's first t), s.
    pub t: Vec<f64>,
    /// The trial of each residual (index into [`Logs::trials`]).
    pub trial: Vec<u32>,
    /// Residuals of each trial: `e[ranges[i].0..ranges[i].1]` for trial i.
    pub ranges: Vec<(usize, usize)>,
}

/// Per file: residuals taken, and samples left out because (ξ_k, u_k) ∉ Ξ × U.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Counts {
    /// Residuals taken.
    pub residuals: usize,
    /// Samples outside the envelope or the input box.
    pub outside: usize,
}

/// The residuals of `logs` against `f`'s model, with the per-file counts.
pub fn residuals(f: &VehicleFile, logs: &Logs) -> Result<(Residuals, Vec<Counts>), IdentifyError> {
    let model = f
        .model()
        .and_then(|m| discretise(&m, f.ts))
        .map_err(|e| IdentifyError::Input(format!("vehicle: {e}")))?;
    let (xi_rows, u_rows) = constraint_rows(f);
    // exact membership: a sample on a bound is inside, one a rounding error past it is not
    let inside = |xi: &[f64; 6], u: &[f64; 3]| {
        xi_rows.violated(xi, 0.0).is_none() && u_rows.violated(u, 0.0).is_none()
    };
    type TrialOut = (Vec<[f64; 6]>, Vec<f64>, usize);
    let per_trial: Vec<TrialOut> = logs
        .trials
        .par_iter()
        .map(|trial| {
            let rows = &logs.rows[trial.file];
            let t0 = trial.segments.first().map_or(0.0, |s| rows[s.first].t);
            let (mut e, mut t, mut outside) = (Vec::new(), Vec::new(), 0usize);
            for seg in &trial.segments {
                for j in 0..seg.count.saturating_sub(1) {
                    let (now, next) = (&rows[seg.row(j)], &rows[seg.row(j + 1)]);
                    if !inside(&now.xi, &now.u) {
                        outside += 1;
                        continue;
                    }
                    let pred = model.step(&State::from(now.xi), &Input::from(now.u), now.psi_dot_d);
                    e.push(std::array::from_fn(|i| next.xi[i] - pred[i]));
                    t.push(now.t - t0);
                }
            }
            (e, t, outside)
        })
        .collect();
    let mut out = Residuals::default();
    let mut counts = vec![Counts::default(); logs.files.len()];
    for (i, (e, t, outside)) in per_trial.into_iter().enumerate() {
        let c = &mut counts[logs.trials[i].file];
        c.residuals += e.len();
        c.outside += outside;
        let start = out.e.len();
        out.trial.extend(std::iter::repeat_n(i as u32, e.len()));
        out.e.extend(e);
        out.t.extend(t);
        out.ranges.push((start, out.e.len()));
    }
    // a log without residuals is refused when nothing else gives any (among several logs it
    // is reported with 0 residuals: a maneuver at another speed is no error)
    if out.e.is_empty() {
        let (c, file) = (&counts[0], &logs.files[0]);
        let what = if logs.files.len() == 1 {
            file.file.clone()
        } else {
            format!("{} and the {} other logs", file.file, logs.files.len() - 1)
        };
        let outside: usize = counts.iter().map(|c| c.outside).sum();
        return Err(IdentifyError::File {
            file: what,
            problem: if outside > 0 {
                format!(
                    "none of the {} samples lies in the envelope Ξ × U of the vehicle file \
                     (the tube claims nothing outside it)",
                    if logs.files.len() == 1 {
                        c.outside
                    } else {
                        outside
                    }
                )
            } else {
                "no two consecutive rows one Ts apart: no residual".into()
            },
        });
    }
    Ok((out, counts))
}
