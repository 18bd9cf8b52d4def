//! One-step prediction errors (the paper's §4.3, SPEC §15): e_k = ξ_{k+1} − f_d(ξ_k, u_k) with
//! the vehicle file's own f_d (the runtime's discretisation, the one the tube is built on and
//! the MPC predicts with), at the row's road heading rate ψ̇_d.
//!
//! W must cover the mismatch only where the tube claims anything: a sample counts only when
//! ξ_k ∈ Ξ and u_k ∈ U. The others are counted per file and left out.
//!
//! **Families.** For the members of a (v̄, μ) grid made from one template, each sample is taken
//! against the member that would be in charge of it: of the μ the scheduler's rule picks for the
//! log's estimate μ̂ (the largest member μ not above it), the member whose vx_p range holds the
//! sample, the nearest v̄ when two do; with that member's f_d and envelope.

use super::log::{Logs, Sample};
use super::IdentifyError;
use crate::vehicle::VehicleFile;
use rayon::prelude::*;
use tubesynth_runtime::certificate::constraint_rows;
use tubesynth_runtime::model::{discretise, Discrete, Input, State};
use tubesynth_runtime::schema::HRows;

/// One model the residuals are taken against: a vehicle file's f_d and its Ξ × U.
#[derive(Debug, Clone)]
pub struct Member {
    /// The vehicle file.
    pub vehicle: VehicleFile,
    /// Its f_d.
    pub model: Discrete,
    xi_rows: HRows,
    u_rows: HRows,
}

impl Member {
    /// The member of a vehicle file.
    pub fn new(f: &VehicleFile) -> Result<Self, IdentifyError> {
        let model = f
            .model()
            .and_then(|m| discretise(&m, f.ts))
            .map_err(|e| IdentifyError::Input(format!("{}: {e}", f.name)))?;
        let (xi_rows, u_rows) = constraint_rows(f);
        Ok(Self {
            vehicle: f.clone(),
            model,
            xi_rows,
            u_rows,
        })
    }

    /// (ξ, u) ∈ Ξ × U, exactly: a sample on a bound is inside, one a rounding error past it
    /// is not.
    fn inside(&self, xi: &[f64; 6], u: &[f64; 3]) -> bool {
        self.xi_rows.violated(xi, 0.0).is_none() && self.u_rows.violated(u, 0.0).is_none()
    }
}

/// Which member a sample is taken against (`None`: none is in charge of it).
pub type Assign<'a> = dyn Fn(&Sample) -> Option<usize> + Sync + 'a;

/// The member of a family grid in charge of a sample, by the scheduler's rule (module docs);
/// `members[i]` has cell `cells[i] = (v̄, μ)`.
pub fn family_assignment<'a>(
    cells: &'a [(f64, f64)],
    members: &'a [Member],
) -> impl Fn(&Sample) -> Option<usize> + Sync + 'a {
    move |s: &Sample| {
        let mu = cells
            .iter()
            .map(|c| c.1)
            .filter(|&m| m <= s.mu_hat)
            .fold(None, |b: Option<f64>, m| Some(b.map_or(m, |b| b.max(m))))?;
        (0..cells.len())
            .filter(|&i| {
                let (lo, hi) = members[i].vehicle.envelope.vx_p;
                cells[i].1 == mu && s.xi[1] >= lo && s.xi[1] <= hi
            })
            .min_by(|&a, &b| {
                (cells[a].0 - s.xi[1])
                    .abs()
                    .total_cmp(&(cells[b].0 - s.xi[1]).abs())
            })
    }
}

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
    /// The member each residual was taken against (0 for a single vehicle).
    pub member: Vec<u16>,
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
    residuals_of(&[Member::new(f)?], &|_| Some(0), logs)
}

/// The residuals of `logs`, each sample against the member `assign` gives it (samples without
/// one, or outside their member's Ξ × U, are counted as outside), with the per-file counts.
pub fn residuals_of(
    members: &[Member],
    assign: &Assign,
    logs: &Logs,
) -> Result<(Residuals, Vec<Counts>), IdentifyError> {
    type TrialOut = (Vec<[f64; 6]>, Vec<f64>, Vec<u16>, usize);
    let per_trial: Vec<TrialOut> = logs
        .trials
        .par_iter()
        .map(|trial| {
            let rows = &logs.rows[trial.file];
            let t0 = trial.segments.first().map_or(0.0, |s| rows[s.first].t);
            let (mut e, mut t, mut who, mut outside) = (Vec::new(), Vec::new(), Vec::new(), 0);
            for seg in &trial.segments {
                for j in 0..seg.count.saturating_sub(1) {
                    let (now, next) = (&rows[seg.row(j)], &rows[seg.row(j + 1)]);
                    let Some(m) = assign(now).filter(|&m| members[m].inside(&now.xi, &now.u))
                    else {
                        outside += 1;
                        continue;
                    };
                    let pred = members[m].model.step(
                        &State::from(now.xi),
                        &Input::from(now.u),
                        now.psi_dot_d,
                    );
                    e.push(std::array::from_fn(|i| next.xi[i] - pred[i]));
                    t.push(now.t - t0);
                    who.push(m as u16);
                }
            }
            (e, t, who, outside)
        })
        .collect();
    let mut out = Residuals::default();
    let mut counts = vec![Counts::default(); logs.files.len()];
    for (i, (e, t, who, outside)) in per_trial.into_iter().enumerate() {
        let c = &mut counts[logs.trials[i].file];
        c.residuals += e.len();
        c.outside += outside;
        let start = out.e.len();
        out.trial.extend(std::iter::repeat_n(i as u32, e.len()));
        out.e.extend(e);
        out.t.extend(t);
        out.member.extend(who);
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
                    "none of the {} samples lies in the envelope Ξ × U of the vehicle file (of any \
                     member) (the tube claims nothing outside it)",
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
