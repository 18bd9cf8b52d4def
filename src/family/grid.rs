//! The grid of a family and the member files it implies.
//!
//! Member (v̄, μ) is the template with v̄ and μ replaced and its vx_p envelope moved to
//! [v̄ − Δ, v̄ + Δ], Δ = step/2 + overlap. The yaw-rate bound follows μg/v̄ (what the road can
//! give: a larger yaw rate needs more lateral acceleration than μg), unless the template's bound
//! is kept with `fixed_yaw_rate`. Everything else — U, ΔU, W, the other envelope rows, the
//! weights — is the template's.

use super::FamilyError;
use crate::vehicle::{VehicleFile, GRAVITY};

/// Default overlap M, m/s: neighbours share 2M = 1 m/s of vx_p. A switch needs the state inside
/// the new member's *tightened* envelope, Δ − h_Z(vx_p) from its v̄; with the tubes of the
/// default car (h_Z(vx_p) ≈ 0.12 m/s) a 1 m/s overlap leaves room for that and for the
/// hysteresis band of the selection.
pub const DEFAULT_OVERLAP: f64 = 0.5;
/// Most cells a family may have.
pub const MAX_CELLS: usize = 10_000;

/// `LO:HI:STEP` as the speeds LO, LO + STEP, … up to HI (inclusive, to 10⁻⁹ of STEP).
pub fn parse_speeds(text: &str) -> Result<(Vec<f64>, f64), FamilyError> {
    let bad = |why: &str| FamilyError::Grid(format!("--speeds {text:?}: {why}"));
    let parts: Vec<f64> = text
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad("expected LO:HI:STEP with three numbers"))?;
    let [lo, hi, step] = parts[..] else {
        return Err(bad("expected LO:HI:STEP with three numbers"));
    };
    if !(lo.is_finite() && hi.is_finite() && step.is_finite()) || lo <= 1.0 || step <= 0.0 {
        return Err(bad("LO must exceed 1 m/s and STEP must be positive"));
    }
    if hi < lo {
        return Err(bad("HI must not be below LO"));
    }
    let n = ((hi - lo) / step + 1e-9).floor() as usize + 1;
    if n > MAX_CELLS {
        return Err(bad("too many speeds"));
    }
    Ok(((0..n).map(|i| lo + i as f64 * step).collect(), step))
}

/// A comma-separated list of μ, each in (0, 1.5], made increasing.
pub fn parse_mu(text: &str) -> Result<Vec<f64>, FamilyError> {
    let bad = |why: &str| FamilyError::Grid(format!("--mu {text:?}: {why}"));
    let mut mu: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad("expected a comma-separated list of numbers"))?;
    if mu.iter().any(|m| !(m.is_finite() && *m > 0.0 && *m <= 1.5)) {
        return Err(bad("every μ must lie in (0, 1.5]"));
    }
    mu.sort_by(f64::total_cmp);
    mu.dedup();
    Ok(mu)
}

/// A file-name-safe number: `12.5` → `12p5`.
fn tag(x: f64) -> String {
    let t = format!("{x:.3}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    t.replace('.', "p")
}

/// The member's name: `<template>_v<v̄>_mu<μ>`, e.g. `gao2014_v12p5_mu0p3`.
pub fn member_name(template: &str, v: f64, mu: f64) -> String {
    format!("{template}_v{}_mu{}", tag(v), tag(mu))
}

/// The member file of cell (v̄, μ) with half-width Δ in vx_p.
pub fn member_vehicle(
    template: &VehicleFile,
    v: f64,
    mu: f64,
    delta: f64,
    fixed_yaw_rate: bool,
) -> VehicleFile {
    let mut f = template.clone();
    f.name = member_name(&template.name, v, mu);
    f.v_nominal = v;
    f.vehicle.mu = mu;
    f.envelope.vx_p = (v - delta, v + delta);
    if !fixed_yaw_rate {
        let r = mu * GRAVITY / v;
        f.envelope.yaw_rate = (-r, r);
    }
    f
}
