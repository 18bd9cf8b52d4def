//! Scenario files (RON): road, obstacles, start, disturbance, friction, controller, plant and
//! horizon of one closed-loop experiment. `docs/results.md` documents every key; the shipped
//! files in `examples/scenarios/` say in comments which choices the paper left open.

use super::maneuver::{Maneuvers, TrialSetup};
use super::randomise::Randomise;
use super::road::Road;
pub use super::scenario_parts::{Friction, FrictionPatch, Initial, ScenarioObstacle};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use tubesynth_runtime::schema::Disturbance as VehicleDisturbance;
use tubesynth_runtime::{MpcSettings, QpSolver, SqpMode};

/// One closed-loop experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name (used in outputs).
    pub name: String,
    /// Vehicle file, relative to the scenario file; the tube is synthesised from it unless
    /// `set` (or `--set`) gives a set file.
    pub vehicle: PathBuf,
    /// Set file, relative to the scenario file.
    #[serde(default)]
    pub set: Option<PathBuf>,
    /// The road's centre line.
    #[serde(default = "Road::straight")]
    pub road: Road,
    /// Obstacles; each ellipse already includes the car's half-length and half-width.
    #[serde(default)]
    pub obstacles: Vec<ScenarioObstacle>,
    /// Initial state.
    pub initial: Initial,
    /// The disturbance added to the plant every tube step.
    #[serde(default)]
    pub disturbance: Disturbance,
    /// The true road friction.
    #[serde(default)]
    pub friction: Friction,
    /// Which controllers to run.
    #[serde(default)]
    pub controller: ControllerChoice,
    /// Which plant.
    #[serde(default)]
    pub plant: PlantChoice,
    /// The MPC re-plans every N tube steps; the ancillary law runs every step.
    pub replan_every: usize,
    /// Where the robust controller re-plans from.
    #[serde(default)]
    pub replan_from: ReplanFrom,
    /// Horizon and weights.
    pub mpc: MpcChoice,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Monte-Carlo trials (`--trials` overrides).
    #[serde(default = "one")]
    pub trials: usize,
    /// Seed of trial 0 (trial i uses seed + i).
    #[serde(default)]
    pub seed: u64,
    /// The driver's reference speed over time, `[(t s, vx_p m/s), …]`, linear in between and
    /// held beyond the ends; the MPC tracks (0, v_ref(t), 0, 0, 0, 0). Empty: the set's v̄.
    #[serde(default)]
    pub speed_profile: Vec<(f64, f64)>,
    /// The friction estimate μ̂ a scheduled family reads lags the true μ by this long (s).
    #[serde(default)]
    pub mu_estimate_delay_s: f64,
    /// A tube family to schedule (the `Family` controller, and the nominal one on the same
    /// members), made from `vehicle` as its template or read from a family file.
    #[serde(default)]
    pub family: Option<FamilySource>,
    /// Draw each trial's manoeuvre, speed and obstacles ([`super::maneuver`]) instead of the
    /// fixed `obstacles`, `initial` and `speed_profile`.
    #[serde(default)]
    pub maneuvers: Option<Maneuvers>,
    /// Draw each trial's obstacles, start, speed, friction and disturbance scale
    /// ([`super::randomise`]): a validation campaign over the scenario space.
    #[serde(default)]
    pub randomise: Option<Randomise>,
}

/// Where a scenario's tube family comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum FamilySource {
    /// Built by `tubesynth family` from the scenario's vehicle file into `OUT/family/`.
    Build {
        /// `LO:HI:STEP` of v̄ (m/s).
        speeds: String,
        /// Comma-separated μ.
        mu: String,
        /// Tune every member with this many evaluations.
        #[serde(default)]
        tune_budget: Option<usize>,
    },
    /// A family file, relative to the scenario file.
    File(PathBuf),
}

fn one() -> usize {
    1
}

/// The disturbance added to the plant's model-coordinate state after every tube step.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum Disturbance {
    /// None.
    #[default]
    None,
    /// Uniform in the set file's W_d scaled by the factor (coefficients uniform in [−f, f] on
    /// each of its generators: `Rate`: w_d = Γ w; `PerStep`: w_d = w), so that with factor ≤ 1 it
    /// lies in W_d.
    Uniform(f64),
    /// Uniform in a W given as a vehicle file gives it (`Within(Rate([…]))`), whatever the set
    /// in charge: the same draws for a tube with an identified W as for the paper's (a `Rate` W
    /// is mapped through the Γ of the set in charge).
    Within(VehicleDisturbance),
}

impl Disturbance {
    /// The factor on W_d (0 for none, 1 for a given W).
    pub fn scale(&self) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Uniform(f) => *f,
            Self::Within(_) => 1.0,
        }
    }

    /// The given W of `Within`.
    pub fn given(&self) -> Option<&VehicleDisturbance> {
        match self {
            Self::Within(d) => Some(d),
            _ => None,
        }
    }
}

/// Which controllers a run compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ControllerChoice {
    /// u = ū + K(ξ − ξ̄) on the tightened sets.
    Robust,
    /// u = ū on the untightened sets.
    Nominal,
    /// Both, on the same realisations.
    #[default]
    Both,
    /// The scheduled family, u = ū + K_j(ξ − ξ̄) with the active member j.
    Family,
    /// The family, the single tube and the nominal controller, on the same realisations.
    All,
}

/// The plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PlantChoice {
    /// The four-wheel Pacejka plant of [`super::plant`].
    #[default]
    Pacejka,
    /// f_d itself: the model-consistent check of Proposition 2.5.
    Model,
}

/// The robust controller's re-plan state (SPEC §11). The nominal controller always re-plans
/// from the measured state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ReplanFrom {
    /// From the nominal state ξ̄_t while ξ(t) − ξ̄_t ∈ Z (tube MPC), from the measured state
    /// when it has left Z.
    #[default]
    Nominal,
    /// Always from the measured state.
    Measured,
}

/// The paper's presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Preset {
    /// Table 1 (simulation).
    #[default]
    Table1,
    /// Table 2 (experiment).
    Table2,
}

/// The MPC's settings: a preset with overrides.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MpcChoice {
    /// The preset.
    #[serde(default)]
    pub preset: Preset,
    /// Hp.
    #[serde(default)]
    pub hp: Option<usize>,
    /// Hc.
    #[serde(default)]
    pub hc: Option<usize>,
    /// Hi.
    #[serde(default)]
    pub hi: Option<usize>,
    /// diag(Q).
    #[serde(default)]
    pub q: Option<[f64; 6]>,
    /// Converged SQP instead of one real-time iteration per re-plan.
    #[serde(default)]
    pub converged: bool,
    /// The QP solver of each SQP iteration.
    #[serde(default)]
    pub solver: SolverChoice,
}

/// The runtime crate's QP solvers ([`tubesynth_runtime::QpSolver`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SolverChoice {
    /// Clarabel on the sparse multiple-shooting QP.
    Clarabel,
    /// The dual active-set method on the condensed QP, with Clarabel as its safety net (the
    /// runtime's default).
    #[default]
    DualActiveSet,
}

/// The driver's reference speed at time `t` (`None` without a profile).
pub fn reference_speed(profile: &[(f64, f64)], t: f64) -> Option<f64> {
    let (first, last) = (profile.first()?, profile.last()?);
    if t <= first.0 {
        return Some(first.1);
    }
    if t >= last.0 {
        return Some(last.1);
    }
    let i = profile.partition_point(|p| p.0 <= t);
    let ((t0, v0), (t1, v1)) = (profile[i - 1], profile[i]);
    Some(v0 + (v1 - v0) * (t - t0) / (t1 - t0))
}

impl MpcChoice {
    /// The runtime settings.
    pub fn settings(&self) -> MpcSettings {
        let mut s = match self.preset {
            Preset::Table1 => MpcSettings::default(),
            Preset::Table2 => MpcSettings::table2(),
        };
        s.hp = self.hp.unwrap_or(s.hp);
        s.hc = self.hc.unwrap_or(s.hc);
        s.hi = self.hi.unwrap_or(s.hi);
        s.q = self.q.unwrap_or(s.q);
        s.qp_solver = match self.solver {
            SolverChoice::Clarabel => QpSolver::Clarabel,
            SolverChoice::DualActiveSet => QpSolver::DualActiveSet,
        };
        s.mode = if self.converged {
            SqpMode::Converged
        } else {
            SqpMode::RealTime
        };
        s
    }
}

/// A scenario that cannot be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// Unreadable or malformed.
    #[error("{0}")]
    Parse(String),
    /// A value out of range.
    #[error("{field}: {problem}")]
    Invalid {
        /// The key.
        field: String,
        /// Why.
        problem: String,
    },
}

fn invalid(field: &str, problem: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

impl Scenario {
    /// What trial `i` drives: its drawn manoeuvre, or the scenario's fixed layout.
    pub fn trial_setup(&self, i: usize) -> TrialSetup {
        match &self.maneuvers {
            Some(m) => m.trial(self.seed, i),
            None => match &self.randomise {
                None => TrialSetup {
                    kind: None,
                    obstacles: self.obstacles.clone(),
                    initial: self.initial,
                    speed_profile: self.speed_profile.clone(),
                    mu: None,
                    friction: None,
                    w_scale: 1.0,
                },
                Some(r) => {
                    let d = r.trial(self.seed, i, self.initial, &self.speed_profile);
                    TrialSetup {
                        kind: None,
                        obstacles: d.obstacles.unwrap_or_else(|| self.obstacles.clone()),
                        initial: d.initial,
                        speed_profile: d.speed_profile,
                        mu: None,
                        friction: d.friction,
                        w_scale: d.w_scale,
                    }
                }
            },
        }
    }

    /// Parse RON text.
    pub fn parse(text: &str) -> Result<Self, ScenarioError> {
        let s: Scenario = ron::from_str(text).map_err(|e| ScenarioError::Parse(e.to_string()))?;
        s.validate()?;
        Ok(s)
    }

    /// Read a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ScenarioError::Parse(format!("cannot read: {e}")))?;
        Self::parse(&text)
    }

    /// Every value in range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.road.validate().map_err(|e| invalid("road", e))?;
        for (i, o) in self.obstacles.iter().enumerate() {
            let ok = [o.s_o, o.y_o, o.appear_s].iter().all(|x| x.is_finite())
                && o.a_o.is_finite()
                && o.b_o.is_finite()
                && o.a_o > 0.0
                && o.b_o > 0.0
                && o.appear_s >= 0.0;
            if !ok {
                return Err(invalid(
                    &format!("obstacles[{i}]"),
                    "needs finite centre, positive semi-axes and appear_s ≥ 0",
                ));
            }
        }
        let i = &self.initial;
        if !(i.speed.is_finite() && i.speed > 1.0 && i.e_y.is_finite() && i.e_psi.is_finite()) {
            return Err(invalid(
                "initial",
                "speed must exceed 1 m/s; offsets finite",
            ));
        }
        match &self.disturbance {
            Disturbance::Uniform(f) if !(f.is_finite() && *f >= 0.0) => {
                return Err(invalid("disturbance", "the scale must be finite and ≥ 0"));
            }
            Disturbance::Within(d) => d.check().map_err(|e| invalid("disturbance", e))?,
            _ => {}
        }
        let mu_ok = |mu: f64| mu.is_finite() && mu > 0.0 && mu <= 1.5;
        match &self.friction {
            Friction::Patches { base, patches }
                if mu_ok(*base)
                    && patches.iter().all(|p| {
                        mu_ok(p.mu)
                            && p.from_s.is_finite()
                            && p.to_s.is_finite()
                            && p.from_s < p.to_s
                    }) => {}
            Friction::Nominal => {}
            Friction::Constant(mu) if mu_ok(*mu) => {}
            Friction::Uniform { lo, hi, period_s }
                if mu_ok(*lo)
                    && mu_ok(*hi)
                    && lo <= hi
                    && period_s.is_finite()
                    && *period_s > 0.0 => {}
            f => {
                return Err(invalid(
                    "friction",
                    format!("{f:?}: μ must lie in (0, 1.5], patches need from_s < to_s"),
                ))
            }
        }
        if self.replan_every == 0 {
            return Err(invalid("replan_every", "must be at least 1"));
        }
        if !(self.duration_s.is_finite() && self.duration_s > 0.0 && self.duration_s <= 600.0) {
            return Err(invalid("duration_s", "must lie in (0, 600] s"));
        }
        let mut last_t = f64::NEG_INFINITY;
        for &(t, v) in &self.speed_profile {
            if !(t.is_finite() && t > last_t && v.is_finite() && v > 1.0) {
                return Err(invalid(
                    "speed_profile",
                    "needs increasing finite times and speeds above 1 m/s",
                ));
            }
            last_t = t;
        }
        if !(self.mu_estimate_delay_s.is_finite() && self.mu_estimate_delay_s >= 0.0) {
            return Err(invalid("mu_estimate_delay_s", "must be finite and ≥ 0"));
        }
        if matches!(
            self.controller,
            ControllerChoice::Family | ControllerChoice::All
        ) && self.family.is_none()
        {
            return Err(invalid("controller", "Family and All need a `family`"));
        }
        if self.trials == 0 {
            return Err(invalid("trials", "must be at least 1"));
        }
        if let Some(m) = &self.maneuvers {
            m.validate().map_err(|e| invalid("maneuvers", e))?;
        }
        if let Some(r) = &self.randomise {
            if self.maneuvers.is_some() {
                return Err(invalid(
                    "randomise",
                    "give either `maneuvers` or `randomise`, not both",
                ));
            }
            // the message already starts with `randomise.<key>:`
            r.validate().map_err(ScenarioError::Parse)?;
        }
        self.mpc
            .settings()
            .validate()
            .map_err(|e| invalid("mpc", e.to_string()))
    }
}
