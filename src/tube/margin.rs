//! The disturbance margin: the largest κ such that κ·W_d still gives a certified tube with
//! non-empty tightened sets. The tube grows monotonically with κ (every set in the chain
//! W_d ⊆ W̃ ⊆ Z grows), so success is monotone in κ and bisection applies: double κ until a
//! synthesis fails, then halve the bracket until it is [`MARGIN_REL_TOL`] wide. The result
//! is the lower end — a κ that was actually certified.

use super::synthesis::synthesize;
use super::TubeError;
use crate::vehicle::{Disturbance, VehicleFile};

/// Relative width of the final bracket.
pub const MARGIN_REL_TOL: f64 = 1e-3;
/// Doublings before the margin is reported as "at least 2^k".
pub const MAX_DOUBLINGS: usize = 20;

fn scaled(f: &VehicleFile, kappa: f64) -> VehicleFile {
    let mut g = f.clone();
    g.disturbance = match &f.disturbance {
        Disturbance::PerStep(w) => Disturbance::PerStep(w.iter().map(|x| x * kappa).collect()),
        Disturbance::Rate(w) => Disturbance::Rate(w.iter().map(|x| x * kappa).collect()),
    };
    g
}

/// κ* ≥ 1 for a file that synthesises; `progress(step)` is called after every trial.
pub fn disturbance_margin(
    f: &VehicleFile,
    progress: &mut dyn FnMut(usize),
) -> Result<f64, TubeError> {
    let ok = |k: f64| match synthesize(&scaled(f, k)) {
        Ok(_) => Ok(true),
        Err(TubeError::Input(m)) => Err(TubeError::Input(m)),
        Err(_) => Ok(false),
    };
    if !ok(1.0)? {
        return Ok(0.0);
    }
    let (mut lo, mut hi) = (1.0, 2.0);
    let mut step = 0;
    while ok(hi)? {
        step += 1;
        progress(step);
        lo = hi;
        hi *= 2.0;
        if step >= MAX_DOUBLINGS {
            return Ok(lo);
        }
    }
    while hi - lo > MARGIN_REL_TOL * lo {
        step += 1;
        progress(step);
        let mid = 0.5 * (lo + hi);
        if ok(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}
