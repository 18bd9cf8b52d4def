//! The disturbance margin κ* (SPEC §14): the supremum of the κ for which κ·W_d still gives a
//! certified tube with non-empty tightened sets.
//!
//! **Closed form (componentwise mode).** Scaling W_d by κ scales a = Σ|A_K^k G_w|𝟙 by κ and
//! leaves M = Σ|A_K^k Γ| J̄ alone (J̄ depends on the envelope, not on W), so r*(κ) = κ r*(1). The
//! closing then sees W̃(κ) = κ W̃(1): the containment factor α_s of A_K^s W̃ ⊆ α W̃ does not depend
//! on the scale, nor does the acceptance test on the box hull, so the same s is taken and
//! Z(κ) = κ Z(1) exactly, with every certified inequality scaled by κ on both sides. Each
//! support value h_Z(a) is therefore κ times its value at κ = 1, and every emptiness test of the
//! tightening is a linear inequality α − κβ ≥ 0 in κ:
//!
//! * a pair of opposite rows (box bound of a state, an input through K):
//!   κ (h(a) + h(−a)) ≤ b(a) + b(−a);
//! * the rear-slip band |vy − k ψ̇| ≤ sb̄ must meet the tightened (vy, ψ̇) box: with the tightened
//!   slip bound sb − κ h_s, this is sb − κ h_s ≥ 0, ≥ lo(κ) and ≥ −hi(κ), where lo and hi, the ends
//!   of vy − k ψ̇ over the tightened box, are linear in κ.
//!
//! κ* is the smallest α/β over these rows, and the row that attains it is the *binding*
//! constraint. It is defined below 1 too: κ* < 1 says by how much W must shrink. Every κ < κ*
//! certifies; κ* itself leaves a set of zero width. The check
//! `closed_form_margin_brackets_the_synthesis` in `tests/tube_engine.rs` synthesises just below
//! and just above it.
//!
//! **Paper mode.** There the closed form is not claimed; κ* comes from bisection on full
//! syntheses, which is valid because the tube grows monotonically with κ (every set in the chain
//! W_d ⊆ W̃ ⊆ Z grows), so success is monotone in κ.

use super::certificate::check;
use super::certified::{certified_tube, Tube};
use super::small_gain::Mode;
use super::small_gain::SmallGain;
use super::synthesis::{design_and_small_gain, diverges, settings_of, synthesize};
use super::tighten::{tube_needs, TubeNeeds};
use super::TubeError;
use crate::vehicle::{
    Envelope, InputsFile, Interval, TubeDesign, VehicleFile, INPUT_NAMES, STATE_NAMES,
};
use std::time::Instant;

/// Relative width of the final bracket of the bisection (paper mode).
pub const MARGIN_REL_TOL: f64 = 1e-3;
/// Doublings (or halvings) before the bisection gives up: the margin is then reported as
/// "at least 2^k" (or 0).
pub const MAX_DOUBLINGS: usize = 20;

/// One constraint's limit on κ.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginLimit {
    /// `envelope yaw_rate`, `envelope rear slip`, `input beta_yf`, …
    pub constraint: String,
    /// The largest κ this constraint allows (∞ when the tube never reaches it).
    pub kappa: f64,
}

/// κ* and what sets it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedMargin {
    /// κ* = the smallest limit.
    pub kappa: f64,
    /// The constraint that attains it.
    pub binding: String,
    /// Every constraint's limit, in the order of the tightening.
    pub limits: Vec<MarginLimit>,
}

/// The margin analysis of one vehicle file: the small-gain number, the certified tube at the
/// file's W (whose tightened sets may be empty) and κ*.
#[derive(Debug, Clone)]
pub struct MarginAnalysis {
    /// The design the tube was built from.
    pub design: TubeDesign,
    /// ρ(M) (or L_d‖c‖₂), below 1.
    pub small_gain: f64,
    /// The certified tube at κ = 1.
    pub tube: Tube,
    /// Its needs of every constraint at κ = 1.
    pub needs: TubeNeeds,
    /// κ*.
    pub margin: ClosedMargin,
}

/// The limit α/β of α − κβ ≥ 0 for κ ≥ 0.
fn limit(alpha: f64, beta: f64) -> f64 {
    if alpha < 0.0 {
        0.0
    } else if beta > 0.0 {
        alpha / beta
    } else {
        f64::INFINITY
    }
}

/// κ* from the needs of Z(1), by the closed form above.
pub fn closed_form_margin(
    needs: &TubeNeeds,
    env: &Envelope,
    slip_gain: f64,
    inputs: &InputsFile<Interval>,
) -> ClosedMargin {
    let mut limits = Vec::new();
    let row = |a: [f64; 6]| needs.state_rows.iter().find(|r| r.a == a);
    let unit = |i: usize, sign: f64| {
        let mut a = [0.0; 6];
        a[i] = sign;
        a
    };
    for (i, name) in STATE_NAMES.iter().enumerate() {
        if let (Some(hi), Some(lo)) = (row(unit(i, 1.0)), row(unit(i, -1.0))) {
            limits.push(MarginLimit {
                constraint: format!("envelope {name}"),
                kappa: limit(hi.b + lo.b, hi.tube_support + lo.tube_support),
            });
        }
    }
    let sb = env.slip_bound();
    let slip = &needs.state_rows[needs.state_rows.len() - 1];
    if let (Some(vh), Some(vl), Some(rh), Some(rl)) = (
        row(unit(0, 1.0)),
        row(unit(0, -1.0)),
        row(unit(2, 1.0)),
        row(unit(2, -1.0)),
    ) {
        let k = slip_gain;
        // lo(κ) = (vy_lo − k ψ̇_hi) + κ (h_vy⁻ + k h_ψ̇⁺), hi(κ) = (vy_hi − k ψ̇_lo) − κ (h_vy⁺ + k h_ψ̇⁻)
        let (lo0, lo1) = (-vl.b - k * rh.b, vl.tube_support + k * rh.tube_support);
        let (hi0, hi1) = (vh.b + k * rl.b, vh.tube_support + k * rl.tube_support);
        let hs = slip.tube_support;
        let kappa = limit(sb, hs)
            .min(limit(sb - lo0, hs + lo1))
            .min(limit(sb + hi0, hs + hi1));
        limits.push(MarginLimit {
            constraint: "envelope rear slip".into(),
            kappa,
        });
    }
    let u = [inputs.beta_xf, inputs.beta_yf, inputs.beta_r];
    for (j, name) in INPUT_NAMES.iter().enumerate() {
        limits.push(MarginLimit {
            constraint: format!("input {name}"),
            kappa: limit(u[j].1 - u[j].0, needs.input_up[j] + needs.input_down[j]),
        });
    }
    let (kappa, binding) =
        limits
            .iter()
            .fold((f64::INFINITY, String::from("none")), |(k, b), l| {
                if l.kappa < k {
                    (l.kappa, l.constraint.clone())
                } else {
                    (k, b)
                }
            });
    ClosedMargin {
        kappa,
        binding,
        limits,
    }
}

/// The margin analysis of a file, without Algorithm 1's explicit record (which certifies
/// nothing): design → small gain → certified closing → certificate → needs → κ*. A small-gain
/// number ≥ 1 is the error [`TubeError::SmallGain`], as in `synthesize`.
pub fn margin_analysis(f: &VehicleFile) -> Result<MarginAnalysis, TubeError> {
    margin_or_divergence(f)?.map_err(|sg| TubeError::SmallGain(sg.diagnosis()))
}

/// [`margin_analysis`], with a diverging small-gain analysis returned as a value (the tuner
/// ranks such designs by ρ(M), and must not compute it twice).
pub fn margin_or_divergence(
    f: &VehicleFile,
) -> Result<Result<MarginAnalysis, Box<SmallGain>>, TubeError> {
    let started = Instant::now();
    let (settings, design, sg) = design_and_small_gain(f)?;
    if diverges(&sg) {
        return Ok(Err(Box::new(sg)));
    }
    let tube = certified_tube(&design, &sg, &settings, started)?;
    check(&design, &tube)?;
    let slip_gain = design.model.params.p() + design.model.params.b;
    let needs = tube_needs(&tube, &design.envelope, slip_gain, &design.k);
    let margin = match settings.mode {
        Mode::Componentwise => closed_form_margin(&needs, &design.envelope, slip_gain, &f.inputs),
        Mode::Paper => {
            let kappa = bisection_margin(f, &mut |_| {})?;
            let closed = closed_form_margin(&needs, &design.envelope, slip_gain, &f.inputs);
            ClosedMargin {
                kappa,
                binding: closed.binding,
                limits: closed.limits,
            }
        }
    };
    Ok(Ok(MarginAnalysis {
        design,
        small_gain: sg.margin,
        tube,
        needs,
        margin,
    }))
}

/// The file with its W scaled by κ (for checks of the closed form, and the CLI's what-ifs).
pub fn scaled_disturbance(f: &VehicleFile, kappa: f64) -> VehicleFile {
    let mut g = f.clone();
    g.disturbance = f.disturbance.scaled(kappa);
    g
}

/// κ* by bisection on full syntheses: double κ until a synthesis fails (or halve it until one
/// succeeds, when κ = 1 fails), then halve the bracket until it is [`MARGIN_REL_TOL`] wide. The
/// result is the lower end — a κ that was certified — or 0 when none was found.
pub fn bisection_margin(
    f: &VehicleFile,
    progress: &mut dyn FnMut(usize),
) -> Result<f64, TubeError> {
    let ok = |k: f64| match synthesize(&scaled_disturbance(f, k)) {
        Ok(_) => Ok(true),
        Err(TubeError::Input(m)) => Err(TubeError::Input(m)),
        Err(_) => Ok(false),
    };
    let mut step = 0;
    let (mut lo, mut hi);
    if ok(1.0)? {
        (lo, hi) = (1.0, 2.0);
        while ok(hi)? {
            step += 1;
            progress(step);
            lo = hi;
            hi *= 2.0;
            if step >= MAX_DOUBLINGS {
                return Ok(lo);
            }
        }
    } else {
        (lo, hi) = (0.5, 1.0);
        while !ok(lo)? {
            step += 1;
            progress(step);
            hi = lo;
            lo *= 0.5;
            if step >= MAX_DOUBLINGS {
                return Ok(0.0);
            }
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

/// κ* of a file: the closed form in componentwise mode, bisection in paper mode. A file whose
/// small-gain number is ≥ 1 has no tube at any κ > 0 and gets the error.
pub fn disturbance_margin(
    f: &VehicleFile,
    progress: &mut dyn FnMut(usize),
) -> Result<f64, TubeError> {
    match settings_of(f).mode {
        Mode::Componentwise => Ok(margin_analysis(f)?.margin.kappa),
        Mode::Paper => bisection_margin(f, progress),
    }
}
