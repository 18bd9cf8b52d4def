//! `simulate --log DIR`: every run as a driving log in the format `tubesynth identify` reads
//! (docs/logs.md): per tube step, t, the plant's measured state in the model's coordinates,
//! the command applied over the step, and the trial label; the road heading rate ψ̇_d = κ(s)·vx
//! at the measured state; and, as columns `identify` ignores, the true μ, the estimate μ̂ and
//! the manoeuvre. The scenarios have no sensor noise: the state is the plant's own.

use super::closed_loop::{Context, RunResult};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The log file of a run in `dir`.
pub fn log_path(dir: &Path, run: &RunResult) -> PathBuf {
    dir.join(format!("{}-{:04}.csv", run.controller.name(), run.trial))
}

/// The log of a run with a trace (`None` without one).
pub fn log_csv(ctx: &Context, run: &RunResult) -> Option<String> {
    let tr = run.trace.as_ref()?;
    let mut s = String::from(
        "t,vy_p,vx_p,yaw_rate,e_psi,e_y,s,beta_xf,beta_yf,beta_r,trial,psi_dot_d,mu,mu_hat,maneuver\n",
    );
    let label = format!("{}-{}", run.controller.name(), run.trial);
    let kind = run.maneuver.unwrap_or("fixed");
    for k in 0..tr.t.len() {
        let (x, u) = (&tr.actual[k], &tr.applied[k]);
        let psi = ctx.scenario.road.curvature_at(x[5]) * x[1];
        // shortest round-trip digits: identify reads back exactly what ran
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{label},{psi},{},{},{kind}",
            tr.t[k], x[0], x[1], x[2], x[3], x[4], x[5], u[0], u[1], u[2], tr.mu[k], tr.mu_hat[k]
        );
    }
    Some(s)
}
