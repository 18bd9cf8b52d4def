//! The pieces of a scenario that its randomisation ([`super::randomise`]) and its manoeuvres
//! ([`super::maneuver`]) also describe: friction, the start, and obstacles. They live apart from
//! [`super::scenario`], which holds those two as fields, so that neither refers back to it.

use serde::{Deserialize, Serialize};
use tubesynth_runtime::Obstacle;

/// A stretch of road with its own friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionPatch {
    /// Start along the road (m).
    pub from_s: f64,
    /// End along the road (m).
    pub to_s: f64,
    /// μ on it.
    pub mu: f64,
}

/// An obstacle ellipse ((s − s_o)/a_o)² + ((e_y − y_o)/b_o)² ≤ 1 and when it appears.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioObstacle {
    /// Centre along the road (m).
    pub s_o: f64,
    /// Centre offset (m).
    pub y_o: f64,
    /// Semi-axis along the road (m).
    pub a_o: f64,
    /// Semi-axis across (m).
    pub b_o: f64,
    /// The time it becomes visible to the MPC (s).
    #[serde(default)]
    pub appear_s: f64,
}

impl ScenarioObstacle {
    /// As the MPC sees it.
    pub fn obstacle(&self) -> Obstacle {
        Obstacle {
            s_o: self.s_o,
            y_o: self.y_o,
            a_o: self.a_o,
            b_o: self.b_o,
        }
    }
}

/// Start: on the centre line unless offsets are given, at the given speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// vx_p (m/s).
    pub speed: f64,
    /// e_y (m).
    #[serde(default)]
    pub e_y: f64,
    /// e_ψ (rad).
    #[serde(default)]
    pub e_psi: f64,
}

/// The true friction coefficient.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum Friction {
    /// The vehicle file's μ (what the controller assumes).
    #[default]
    Nominal,
    /// A constant μ.
    Constant(f64),
    /// μ uniform in [lo, hi], redrawn every `period_s` (seeded per trial).
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Redraw period (s).
        period_s: f64,
    },
    /// `base` everywhere except on the patches, by position along the road.
    Patches {
        /// μ off the patches.
        base: f64,
        /// The patches.
        patches: Vec<FrictionPatch>,
    },
}

impl Friction {
    /// μ at road position `s` for the position-dependent kinds (`None` for the others).
    pub fn at_position(&self, s: f64) -> Option<f64> {
        match self {
            Self::Patches { base, patches } => Some(
                patches
                    .iter()
                    .find(|p| p.from_s <= s && s < p.to_s)
                    .map_or(*base, |p| p.mu),
            ),
            _ => None,
        }
    }
}
