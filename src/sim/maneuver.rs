//! Randomised manoeuvres per trial, for logs to identify W from (the paper's §4.3 drove 47
//! trials of straight driving, double lane changes and slaloms).
//!
//! Trial i draws, from the stream of `seed + i` alone, a kind and a speed; its obstacles, start
//! and speed profile follow from them:
//!
//! * **straight**: no obstacle; the reference speed steps from v to two further speeds drawn in
//!   the range, ramping over 2 s each, at 2 s and 6 s;
//! * **double lane change**, after ISO 3888-2's layout: entry lane 12 m, lane change 13.5 m, side
//!   lane 11 m, lane change 12.5 m, exit lane 12 m, the side lane offset to the left. Two
//!   ellipses stand for the cones: one over the entry lane's extension along the side lane, from
//!   e_y = 1.75 m to beyond the right road edge (forcing the move left), one over the side
//!   lane's extension along the exit lane, from e_y = 1.2 m to beyond the left edge (forcing the
//!   return);
//! * **slalom**: five ellipses 18 m apart (ISO's cone spacing), alternately 1 m left and right
//!   of the centre line.
//!
//! The section starts 2 s after the trial starts. Sizes include the car's half-length and
//! half-width, as every scenario obstacle does.

use super::noise::Noise;
use super::scenario_parts::{Friction, Initial, ScenarioObstacle};
use serde::{Deserialize, Serialize};

/// Half the car's length, added to every cone ellipse's semi-axis along the road, m.
pub const HALF_LENGTH: f64 = 2.4;
/// Lead-in before a section, s.
pub const LEAD_IN_S: f64 = 2.0;

/// One kind of manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ManeuverKind {
    /// Straight driving with speed changes.
    Straight,
    /// ISO 3888-2 double lane change.
    DoubleLaneChange,
    /// Slalom through five cones.
    Slalom,
}

impl ManeuverKind {
    /// Its name in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Straight => "straight",
            Self::DoubleLaneChange => "lane_change",
            Self::Slalom => "slalom",
        }
    }
}

/// The scenario key `maneuvers`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Maneuvers {
    /// The kinds drawn from, uniformly.
    pub kinds: Vec<ManeuverKind>,
    /// The speed range, km/h.
    pub speed_kmh: (f64, f64),
    /// The road's μ per trial, drawn uniformly from this list (empty: the scenario's friction).
    #[serde(default)]
    pub mu: Vec<f64>,
}

/// What one trial drives.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSetup {
    /// The manoeuvre (`None`: the scenario's fixed layout).
    pub kind: Option<ManeuverKind>,
    /// Obstacles.
    pub obstacles: Vec<ScenarioObstacle>,
    /// Start.
    pub initial: Initial,
    /// The driver's reference speed.
    pub speed_profile: Vec<(f64, f64)>,
    /// The trial's constant road μ (`None`: the scenario's friction).
    pub mu: Option<f64>,
    /// The trial's drawn friction (`randomise`; `None`: the scenario's).
    pub friction: Option<Friction>,
    /// The factor on the scenario's disturbance scale (`randomise`; 1 otherwise).
    pub w_scale: f64,
}

fn cone(s_o: f64, y_o: f64, a_o: f64, b_o: f64) -> ScenarioObstacle {
    ScenarioObstacle {
        s_o,
        y_o,
        a_o,
        b_o,
        appear_s: 0.0,
    }
}

impl Maneuvers {
    /// The range checks.
    pub fn validate(&self) -> Result<(), String> {
        let (lo, hi) = self.speed_kmh;
        if self.kinds.is_empty() {
            return Err("maneuvers.kinds: name at least one kind".into());
        }
        if !(lo.is_finite() && hi.is_finite() && lo >= 5.0 && lo <= hi && hi <= 250.0) {
            return Err(format!(
                "maneuvers.speed_kmh: ({lo}, {hi}) must be an interval within [5, 250] km/h"
            ));
        }
        if let Some(m) = self
            .mu
            .iter()
            .find(|m| !(m.is_finite() && **m > 0.0 && **m <= 1.5))
        {
            return Err(format!("maneuvers.mu: {m} must lie in (0, 1.5]"));
        }
        Ok(())
    }

    /// Trial `i`'s manoeuvre, from the stream of `seed + i` (a stream of its own, apart from the
    /// disturbance draws).
    pub fn trial(&self, seed: u64, i: usize) -> TrialSetup {
        let mut n = Noise::new(seed.wrapping_add(i as u64) ^ 0x6d61_6e65_7576_7265);
        let kind = self.kinds[(n.next_u64() % self.kinds.len() as u64) as usize];
        let (lo, hi) = (self.speed_kmh.0 / 3.6, self.speed_kmh.1 / 3.6);
        let v = n.uniform(lo, hi);
        // a stream of its own: a list of μ leaves every other draw as it was
        let mut mu_draw = Noise::new(seed.wrapping_add(i as u64) ^ 0x6d75_5f72_6f61_6421);
        let mu = (!self.mu.is_empty())
            .then(|| self.mu[(mu_draw.next_u64() % self.mu.len() as u64) as usize]);
        let start = LEAD_IN_S * v;
        let (obstacles, speed_profile) = match kind {
            ManeuverKind::Straight => {
                let (v1, v2) = (n.uniform(lo, hi), n.uniform(lo, hi));
                let profile = vec![(0.0, v), (2.0, v), (4.0, v1), (6.0, v1), (8.0, v2)];
                (Vec::new(), profile)
            }
            ManeuverKind::DoubleLaneChange => {
                // lane 1 (entry) is centred on the road; lane 3 (side) lies one car width
                // plus 1 m to its left
                let side = start + 12.0 + 13.5;
                let exit = side + 11.0 + 12.5;
                let obstacles = vec![
                    // over lane 1's extension along the side lane, to the right road edge
                    cone(side + 5.5, -1.0, 5.5 + HALF_LENGTH, 2.75),
                    // over the side lane's extension along the exit lane, to the left edge
                    cone(exit + 6.0, 2.5, 6.0 + HALF_LENGTH, 1.3),
                ];
                (obstacles, vec![(0.0, v)])
            }
            ManeuverKind::Slalom => {
                let obstacles = (0..5)
                    .map(|k| {
                        let side = if k % 2 == 0 { 1.0 } else { -1.0 };
                        cone(start + 18.0 * k as f64, side, 0.3 + HALF_LENGTH, 1.3)
                    })
                    .collect();
                (obstacles, vec![(0.0, v)])
            }
        };
        TrialSetup {
            kind: Some(kind),
            obstacles,
            initial: Initial {
                speed: v,
                e_y: 0.0,
                e_psi: 0.0,
            },
            speed_profile,
            mu,
            friction: None,
            w_scale: 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trial_depends_only_on_seed_and_index() {
        let m = Maneuvers {
            kinds: vec![
                ManeuverKind::Straight,
                ManeuverKind::DoubleLaneChange,
                ManeuverKind::Slalom,
            ],
            speed_kmh: (30.0, 90.0),
            mu: vec![],
        };
        assert_eq!(m.trial(3, 5), m.trial(3, 5));
        let kinds: std::collections::HashSet<_> = (0..30)
            .map(|i| m.trial(3, i).kind.unwrap().name())
            .collect();
        assert_eq!(kinds.len(), 3);
        for i in 0..30 {
            let t = m.trial(3, i);
            assert!((30.0 / 3.6..=90.0 / 3.6).contains(&t.initial.speed));
            // every obstacle blocks part of the road around the centre line's neighbourhood
            assert!(t.obstacles.iter().all(|o| o.b_o > 0.0 && o.a_o > 0.0));
        }
        assert!(m.validate().is_ok());
    }
}
