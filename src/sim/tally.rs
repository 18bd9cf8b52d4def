//! The mergeable record of one controller's trials: counts, sums, extrema and histograms, from
//! which [`super::monte_carlo::ControllerSummary`] is read.
//!
//! Every field merges exactly — counts and sums of integers add, extrema take the extremum,
//! histograms add their buckets — so trials tallied in any grouping, in any order, on any
//! machine, give the same tally, and the summary read from it is the same to the last byte. The
//! one field that differs between two runs of the same trials is the solve-time histogram,
//! because it measures the machine.

use super::closed_loop::{MemberRun, RunResult};
use super::histogram::{Quantised, Signed};
use serde::{Deserialize, Serialize};

/// Solve times are recorded in µs.
pub const SOLVE_UNITS_PER_MS: f64 = 1000.0;
/// Clearances are recorded in µm.
pub const CLEARANCE_UNITS_PER_M: f64 = 1e6;

/// One controller's trials, tallied.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    /// Trials.
    pub trials: u64,
    /// Trials with a CoG collision.
    pub collisions: u64,
    /// Trials with a CoP collision.
    pub collisions_cop: u64,
    /// Trials that left the road or were aborted.
    pub road_departures: u64,
    /// Trials stopped early.
    pub aborted: u64,
    /// Trials with e ∈ Z at every step.
    pub contained_trials: u64,
    /// Smallest CoG clearance (m).
    pub min_clearance: Option<f64>,
    /// Smallest CoP clearance (m).
    pub min_clearance_cop: Option<f64>,
    /// Per obstacle index, the smallest clearance (m).
    pub min_clearance_per_obstacle: Vec<Option<f64>>,
    /// Largest |e_y| (m).
    #[serde(with = "lossless")]
    pub max_abs_e_y: f64,
    /// Largest box ratio of the error.
    #[serde(with = "lossless")]
    pub max_box_ratio: f64,
    /// Largest slack.
    #[serde(with = "lossless")]
    pub max_slack: f64,
    /// Largest |vx_p − v_ref| (m/s).
    #[serde(with = "lossless")]
    pub max_speed_error: f64,
    /// Steps.
    pub steps: u64,
    /// Steps with e ∈ Z.
    pub contained: u64,
    /// Guaranteed steps.
    pub guaranteed_steps: u64,
    /// Of them, with e ∈ Z.
    pub guaranteed_contained: u64,
    /// Steps with a positive slack.
    pub positive_slack_steps: u64,
    /// Re-anchorings.
    pub reanchors: u64,
    /// Steps with the input clipped.
    pub clipped_steps: u64,
    /// Fallback plans.
    pub fallbacks: u64,
    /// QPs left to Clarabel.
    pub qp_resolves: u64,
    /// Member switches.
    pub switches: u64,
    /// Steps without a member.
    pub no_member_steps: u64,
    /// The monitor's soundness failures.
    pub soundness_failures: u64,
    /// Steps with w ∉ W_d, by state.
    pub w_outside_by_state: [u64; 6],
    /// The largest gauge per state.
    #[serde(with = "lossless_array")]
    pub max_gauge: [f64; 6],
    /// Steps per failed condition, in the order of the monitor's `REASONS`.
    pub reason_counts: [u64; 9],
    /// Per member, summed, in first-seen order (sorted when read).
    pub per_member: Vec<MemberRun>,
    /// Every MPC solve time (ms).
    pub solve_time_ms: Quantised,
    /// Every trial's smallest CoG clearance (m; trials without obstacles are not recorded).
    pub min_clearance_m: Signed,
}

impl Default for Tally {
    fn default() -> Self {
        Self {
            trials: 0,
            collisions: 0,
            collisions_cop: 0,
            road_departures: 0,
            aborted: 0,
            contained_trials: 0,
            min_clearance: None,
            min_clearance_cop: None,
            min_clearance_per_obstacle: Vec::new(),
            max_abs_e_y: 0.0,
            max_box_ratio: 0.0,
            max_slack: 0.0,
            max_speed_error: 0.0,
            steps: 0,
            contained: 0,
            guaranteed_steps: 0,
            guaranteed_contained: 0,
            positive_slack_steps: 0,
            reanchors: 0,
            clipped_steps: 0,
            fallbacks: 0,
            qp_resolves: 0,
            switches: 0,
            no_member_steps: 0,
            soundness_failures: 0,
            w_outside_by_state: [0; 6],
            max_gauge: [0.0; 6],
            reason_counts: [0; 9],
            per_member: Vec::new(),
            solve_time_ms: Quantised::new(SOLVE_UNITS_PER_MS),
            min_clearance_m: Signed::new(CLEARANCE_UNITS_PER_M),
        }
    }
}

/// The smaller of two optional minima.
fn min_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, None) => a,
        (None, b) => b,
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Tally {
    /// Of `runs`, in order.
    pub fn of<'a>(runs: impl IntoIterator<Item = &'a RunResult>) -> Self {
        let mut t = Self::default();
        for r in runs {
            t.add(r);
        }
        t
    }

    /// Count one run.
    pub fn add(&mut self, r: &RunResult) {
        let mut one = Self {
            trials: 1,
            collisions: r.collision.into(),
            collisions_cop: r.collision_cop.into(),
            road_departures: r.road_departure.into(),
            aborted: r.aborted.is_some().into(),
            contained_trials: (r.contained == r.steps).into(),
            min_clearance: finite(r.min_clearance),
            min_clearance_cop: finite(r.min_clearance_cop),
            min_clearance_per_obstacle: r.clearances.iter().map(|&c| finite(c)).collect(),
            max_abs_e_y: r.max_abs_e_y,
            max_box_ratio: r.max_box_ratio,
            max_slack: r.max_slack,
            max_speed_error: r.max_speed_error,
            steps: r.steps as u64,
            contained: r.contained as u64,
            guaranteed_steps: r.guaranteed.0 as u64,
            guaranteed_contained: r.guaranteed.1 as u64,
            positive_slack_steps: r.positive_slack_steps as u64,
            reanchors: r.reanchors as u64,
            clipped_steps: r.clipped_steps as u64,
            fallbacks: r.fallbacks as u64,
            qp_resolves: r.qp_resolves as u64,
            switches: r.switches as u64,
            no_member_steps: r.no_member_steps as u64,
            per_member: r.per_member.clone(),
            ..Self::default()
        };
        if let Some(m) = &r.monitor {
            one.soundness_failures = m.soundness_failures;
            one.w_outside_by_state = m.w_outside_by_state;
            one.max_gauge = m.max_gauge;
            one.reason_counts = m.reason_counts;
        }
        self.merge(&one);
        // into the tally's own histograms: `one`'s stay unallocated
        for &ms in &r.solve_ms {
            self.solve_time_ms.record(ms);
        }
        self.min_clearance_m.record(r.min_clearance);
    }

    /// Add `other`'s trials.
    pub fn merge(&mut self, o: &Self) {
        self.trials += o.trials;
        self.collisions += o.collisions;
        self.collisions_cop += o.collisions_cop;
        self.road_departures += o.road_departures;
        self.aborted += o.aborted;
        self.contained_trials += o.contained_trials;
        self.min_clearance = min_opt(self.min_clearance, o.min_clearance);
        self.min_clearance_cop = min_opt(self.min_clearance_cop, o.min_clearance_cop);
        let n = self
            .min_clearance_per_obstacle
            .len()
            .max(o.min_clearance_per_obstacle.len());
        self.min_clearance_per_obstacle.resize(n, None);
        for (a, &b) in self
            .min_clearance_per_obstacle
            .iter_mut()
            .zip(&o.min_clearance_per_obstacle)
        {
            *a = min_opt(*a, b);
        }
        self.max_abs_e_y = self.max_abs_e_y.max(o.max_abs_e_y);
        self.max_box_ratio = self.max_box_ratio.max(o.max_box_ratio);
        self.max_slack = self.max_slack.max(o.max_slack);
        self.max_speed_error = self.max_speed_error.max(o.max_speed_error);
        self.steps += o.steps;
        self.contained += o.contained;
        self.guaranteed_steps += o.guaranteed_steps;
        self.guaranteed_contained += o.guaranteed_contained;
        self.positive_slack_steps += o.positive_slack_steps;
        self.reanchors += o.reanchors;
        self.clipped_steps += o.clipped_steps;
        self.fallbacks += o.fallbacks;
        self.qp_resolves += o.qp_resolves;
        self.switches += o.switches;
        self.no_member_steps += o.no_member_steps;
        self.soundness_failures += o.soundness_failures;
        for i in 0..6 {
            self.w_outside_by_state[i] += o.w_outside_by_state[i];
            self.max_gauge[i] = self.max_gauge[i].max(o.max_gauge[i]);
        }
        for i in 0..9 {
            self.reason_counts[i] += o.reason_counts[i];
        }
        for m in &o.per_member {
            match self
                .per_member
                .iter_mut()
                .find(|p| p.v_nominal == m.v_nominal && p.mu == m.mu)
            {
                Some(p) => {
                    p.steps += m.steps;
                    p.contained += m.contained;
                    p.guaranteed.0 += m.guaranteed.0;
                    p.guaranteed.1 += m.guaranteed.1;
                }
                None => self.per_member.push(m.clone()),
            }
        }
        self.solve_time_ms.merge(&o.solve_time_ms);
        self.min_clearance_m.merge(&o.min_clearance_m);
    }
}

/// f64 in JSON, with ±∞ and NaN written as the strings "inf", "-inf" and "NaN".
mod lossless {
    use serde::{Deserialize, Deserializer, Serializer};

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Num {
        F(f64),
        S(String),
    }

    pub fn to_f64<E: serde::de::Error>(n: NumOrText) -> Result<f64, E> {
        match n.0 {
            Num::F(x) => Ok(x),
            Num::S(s) => s
                .parse()
                .map_err(|_| E::custom(format!("not a number: {s:?}"))),
        }
    }

    #[derive(Deserialize)]
    #[serde(transparent)]
    pub struct NumOrText(Num);

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_finite() {
            s.serialize_f64(*x)
        } else {
            s.serialize_str(&x.to_string())
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        to_f64(NumOrText::deserialize(d)?)
    }
}

/// [`lossless`] for the six per-state values.
mod lossless_array {
    use super::lossless::{to_f64, NumOrText};
    use serde::ser::SerializeTuple;
    use serde::{Deserialize, Deserializer, Serializer};

    struct One(f64);

    impl serde::Serialize for One {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            super::lossless::serialize(&self.0, s)
        }
    }

    pub fn serialize<S: Serializer>(x: &[f64; 6], s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(6)?;
        for v in x {
            t.serialize_element(&One(*v))?;
        }
        t.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 6], D::Error> {
        let v: [NumOrText; 6] = Deserialize::deserialize(d)?;
        let mut out = [0.0; 6];
        for (o, n) in out.iter_mut().zip(v) {
            *o = to_f64(n)?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_values_survive_json() {
        let t = Tally {
            max_abs_e_y: f64::INFINITY,
            max_gauge: [1.0, f64::NAN, f64::NEG_INFINITY, 0.5, 0.0, 2.0],
            ..Tally::default()
        };
        let text = serde_json::to_string(&t).unwrap();
        let back: Tally = serde_json::from_str(&text).unwrap();
        assert_eq!(back.max_abs_e_y, f64::INFINITY);
        assert!(back.max_gauge[1].is_nan());
        assert_eq!(back.max_gauge[2], f64::NEG_INFINITY);
        assert_eq!(back.max_gauge[5], 2.0);
    }
}
