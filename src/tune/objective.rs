//! The tuner's objective: the disturbance margin κ* of one weight design, through the real
//! certified path ([`crate::tube::margin_or_divergence`]: LQR, small gain, certified closing,
//! certificate check, the tube's needs, κ* in closed form).
//!
//! The ranking is total and continuous across feasibility:
//!
//! 1. designs with a certified Z(1), by κ* (larger first) — κ* < 1 is ranked too, so a search can
//!    climb out of an infeasible start;
//! 2. then designs whose closing stopped at a limit (or whose certificate failed);
//! 3. last, designs whose small-gain number ρ(M) is ≥ 1, by ρ(M) (smaller first).
//!
//! As a number to minimise: −κ* in case 1, [`LIMIT_COST`] in case 2, ρ(M) ≥ 1 in case 3.

use crate::tube::{margin_or_divergence, TubeError};
use crate::vehicle::{TubeGain, VehicleFile};

/// The cost of a design whose closing hit a limit: above every certified design (−κ* ≤ 0) and
/// below every small-gain failure (ρ ≥ 1).
pub const LIMIT_COST: f64 = 0.5;
/// κ* is capped here, so that a design no constraint binds still gives a finite cost.
pub const KAPPA_CAP: f64 = 1e6;

/// The figures of a design with a certified tube at the file's W.
#[derive(Debug, Clone, PartialEq)]
pub struct Figures {
    /// κ*, the engine's disturbance margin.
    pub margin: f64,
    /// What the tuner maximises: κ*, or min(κ*, y_cap / y_Z) under a cap y_Z ≤ y_cap (the
    /// cap is one more constraint on the scaled tube, y_Z(κ) = κ y_Z(1)).
    pub objective: f64,
    /// ρ(M).
    pub small_gain: f64,
    /// Half-width of Z on e_y, m.
    pub y_z: f64,
    /// Half-width of Z on s, m.
    pub s_z: f64,
    /// 2 h_{KZ}(±eⱼ) / range of input j (0 for a held input).
    pub input_share: [f64; 3],
    /// The constraint that sets the objective (`obstacle y_Z cap` when the cap does).
    pub binding: String,
}

/// What one design gave.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A certified Z(1) and its κ* (which may be below 1).
    Margin(Figures),
    /// The closing hit a limit or the certificate failed: the one-line reason.
    Failed(String),
    /// ρ(M) ≥ 1: no tube at any scale of W.
    SmallGain(f64),
}

/// One evaluated design.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The weights.
    pub gain: TubeGain,
    /// What they gave.
    pub outcome: Outcome,
}

impl Evaluation {
    /// The number the optimiser minimises.
    pub fn cost(&self) -> f64 {
        match &self.outcome {
            Outcome::Margin(fig) => -fig.objective.min(KAPPA_CAP),
            Outcome::Failed(_) => LIMIT_COST,
            Outcome::SmallGain(rho) => rho.max(1.0),
        }
    }

    /// κ* (0 without a certified Z(1)).
    pub fn margin(&self) -> f64 {
        match &self.outcome {
            Outcome::Margin(fig) => fig.margin,
            _ => 0.0,
        }
    }

    /// The objective (0 without a certified Z(1)).
    pub fn objective(&self) -> f64 {
        match &self.outcome {
            Outcome::Margin(fig) => fig.objective,
            _ => 0.0,
        }
    }

    /// The figures, when Z(1) certified.
    pub fn figures(&self) -> Option<&Figures> {
        match &self.outcome {
            Outcome::Margin(fig) => Some(fig),
            _ => None,
        }
    }

    /// A design that certifies at the file's W, within the y_Z cap if there is one: its
    /// objective exceeds 1. (κ* = 1 exactly leaves zero-width sets; the tightening reports that
    /// as empty, so equality does not count.)
    pub fn certifies(&self) -> bool {
        self.objective() > 1.0
    }

    /// One line: κ* and the binding constraint, or why there is no tube.
    pub fn verdict(&self) -> String {
        match &self.outcome {
            Outcome::Margin(fig) if fig.objective < fig.margin => format!(
                "objective {:.4} ({} binds), κ* = {:.4}",
                fig.objective, fig.binding, fig.margin
            ),
            Outcome::Margin(fig) => format!("κ* = {:.4}, {} binds", fig.margin, fig.binding),
            Outcome::Failed(m) => format!("no certified tube: {m}"),
            Outcome::SmallGain(rho) => format!("small-gain ρ(M) = {rho:.4} ≥ 1"),
        }
    }
}

/// The binding name of the y_Z cap.
pub const Y_CAP_BINDING: &str = "obstacle y_Z cap";

/// Evaluate the file with its tube gain replaced by `gain`, under an optional cap on y_Z (m).
/// Errors of the input itself (which no weights can fix) are returned; every other outcome is
/// an [`Outcome`].
pub fn evaluate(
    f: &VehicleFile,
    gain: &TubeGain,
    max_y_z: Option<f64>,
) -> Result<Evaluation, TubeError> {
    let mut g = f.clone();
    g.tube_gain = gain.clone();
    let outcome = match margin_or_divergence(&g) {
        Ok(Ok(m)) => {
            let u = [f.inputs.beta_xf, f.inputs.beta_yf, f.inputs.beta_r];
            let input_share = std::array::from_fn(|j| {
                let range = u[j].1 - u[j].0;
                if range > 0.0 {
                    (m.needs.input_up[j] + m.needs.input_down[j]) / range
                } else {
                    0.0
                }
            });
            let capped = max_y_z.map_or(f64::INFINITY, |cap| cap / m.needs.y_z);
            let (objective, binding) = if capped < m.margin.kappa {
                (capped, Y_CAP_BINDING.to_string())
            } else {
                (m.margin.kappa, m.margin.binding)
            };
            Outcome::Margin(Figures {
                margin: m.margin.kappa,
                objective,
                small_gain: m.small_gain,
                y_z: m.needs.y_z,
                s_z: m.needs.s_z,
                input_share,
                binding,
            })
        }
        Ok(Err(sg)) => Outcome::SmallGain(sg.margin),
        Err(e @ (TubeError::Input(_) | TubeError::Polytope(_))) => return Err(e),
        Err(e) => Outcome::Failed(e.to_string()),
    };
    Ok(Evaluation {
        gain: gain.clone(),
        outcome,
    })
}
