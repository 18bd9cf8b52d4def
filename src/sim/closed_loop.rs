//! One closed-loop run: the plant, the MPC re-planning every N tube steps, and the ancillary
//! law in between (SPEC §11).
//!
//! Every tube step k (Ts of the set file): measure ξ_k; on a re-plan step solve (37) from the
//! re-plan state; take ξ̄_k, ū_k from the plan in effect; apply u_k = ū_k + K(ξ_k − ξ̄_k)
//! (robust, clipped to U) or u_k = ū_k (nominal); advance the plant by Ts; add w_k.
//!
//! The tube guarantee (Proposition 2.5, SPEC §15) is: if e_k = ξ_k − ξ̄_k ∈ Z, ξ_k ∈ Ξ, ξ̄_k ∈ Ξ̄,
//! ū_k ∈ Ū, no slack, u_k = ū_k + K e_k, the measured w_k = ξ_{k+1} − f_d(ξ_k, u_k) ∈ W_d and the
//! nominal moves by f_d, then e_{k+1} ∈ Z — on any plant. Every run of a tube controller feeds
//! the runtime's monitor after every step, and a step is *guaranteed* when it says so: every
//! condition held since the last re-anchoring. Every guaranteed step must have e_k ∈ Z, on the
//! Pacejka plant as on f_d, and one that does not is a bug.

use super::clearance::{inside, signed_distance};
use super::containment::Containment;
use super::maneuver::TrialSetup;
use super::planner::{generators_of, FamilyRuns, Planner};
use super::plant::{PacejkaPlant, PlantParams};
use super::scenario::{Friction, PlantChoice, ReplanFrom, Scenario};
use super::SimError;
use nalgebra::DMatrix;
use tubesynth_runtime::family::TubeFamily;
use tubesynth_runtime::model::{Input, State};
use tubesynth_runtime::monitor::{MonitorStats, StepObservation};
use tubesynth_runtime::{MonitorSettings, MonitorStatus, MpcSettings, PlanStatus, TubeSet};

/// A plan's slack at or below this (it is normalised by each row's half-width) counts as zero.
pub const SLACK_ZERO: f64 = 1e-6;

/// Collisions and clearance are checked this many times per tube step on the Pacejka plant.
const CHECKS_PER_STEP: usize = 5;

/// A run stops early (and counts as a road departure) when the car is this far off the road
/// or slower than this: the plant has left every regime the scenario is about.
const ABORT_E_Y: f64 = 20.0;
const ABORT_SPEED: f64 = 1.0;

/// Which controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Controller {
    /// u = ū + K(ξ − ξ̄) on the tightened sets.
    Robust,
    /// u = ū on the untightened sets, re-planned from the measured state (with a family: on
    /// its members untightened, scheduled by the same rule).
    Nominal,
    /// A scheduled family: u = ū + K_j(ξ − ξ̄) with the active member j.
    Family,
}

impl Controller {
    /// Its name in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Robust => "robust",
            Self::Nominal => "nominal",
            Self::Family => "family",
        }
    }

    /// It applies u = ū + K(ξ − ξ̄) and has a tube to stay in.
    pub fn has_tube(self) -> bool {
        self != Self::Nominal
    }
}

/// The random draws of one trial, shared by every controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Realisation {
    /// w_k's coefficients λ_k ∈ [−1, 1]^m, already scaled by the scenario's factor: w_k = G λ_k
    /// with G the generators of W_d of the set in effect (members differ in Γ).
    pub w: Vec<Vec<f64>>,
    /// True μ at step k (position-dependent friction is evaluated during the run).
    pub mu: Vec<f64>,
    /// The trial's manoeuvre, obstacles, start and speed profile.
    pub setup: TrialSetup,
}

/// Per-step record of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Time (s).
    pub t: Vec<f64>,
    /// Measured ξ_k.
    pub actual: Vec<[f64; 6]>,
    /// ξ̄_k of the plan in effect.
    pub nominal: Vec<[f64; 6]>,
    /// Applied u_k.
    pub applied: Vec<[f64; 3]>,
    /// ū_k.
    pub planned: Vec<[f64; 3]>,
    /// The CoG's (s, e_y).
    pub cog: Vec<(f64, f64)>,
    /// e_k ∈ Z.
    pub in_tube: Vec<bool>,
    /// The active family member (`None`: a single set, or no member applies).
    pub member: Vec<Option<usize>>,
    /// The driver's reference speed (NaN without a profile).
    pub v_ref: Vec<f64>,
    /// True μ.
    pub mu: Vec<f64>,
    /// The estimate μ̂ the scheduler read.
    pub mu_hat: Vec<f64>,
    /// The slack ε of the plan in effect.
    pub slack: Vec<f64>,
    /// The step is covered by the guarantee (see the module docs).
    pub guaranteed: Vec<bool>,
    /// The monitor's finding (tube controllers).
    pub monitor: Vec<Option<TraceVerdict>>,
}

/// What the monitor said at a step, for `trace.csv` and the figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceVerdict {
    /// The status for the coming steps.
    pub status: MonitorStatus,
    /// The gauge of w_k in W_d.
    pub gauge: f64,
    /// The state driving it.
    pub gauge_state: usize,
}

/// Containment while one family member was active.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MemberRun {
    /// The member's v̄ (m/s).
    pub v_nominal: f64,
    /// Its μ.
    pub mu: f64,
    /// Steps it was active.
    pub steps: usize,
    /// Of them, with e ∈ Z_j.
    pub contained: usize,
    /// Guaranteed steps (Proposition 2.5 since its last re-anchoring) and how many had e ∈ Z_j.
    pub guaranteed: (usize, usize),
}

/// Outcome of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Which controller.
    pub controller: Controller,
    /// Trial index.
    pub trial: usize,
    /// The CoG entered an obstacle ellipse.
    pub collision: bool,
    /// The CoP — the point the model and the MPC's obstacle constraint describe — entered one.
    pub collision_cop: bool,
    /// Smallest signed CoP distance to any obstacle (m).
    pub min_clearance_cop: f64,
    /// The CoG left the road (the envelope's e_y range), or the run was aborted.
    pub road_departure: bool,
    /// Why the run stopped early, if it did.
    pub aborted: Option<String>,
    /// Smallest signed CoG distance to any obstacle (m; +∞ without obstacles).
    pub min_clearance: f64,
    /// Per obstacle, the smallest signed distance.
    pub clearances: Vec<f64>,
    /// The trial's manoeuvre, when the scenario draws them.
    pub maneuver: Option<&'static str>,
    /// max |e_y| of the CoG (m).
    pub max_abs_e_y: f64,
    /// Steps simulated.
    pub steps: usize,
    /// Steps with e_k ∈ Z.
    pub contained: usize,
    /// The largest box ratio max_i |e_i|/R_i of the error over the run (see
    /// [`Containment::box_ratio`]).
    pub max_box_ratio: f64,
    /// Guaranteed steps, and how many of them had e_k ∈ Z.
    pub guaranteed: (usize, usize),
    /// Steps whose plan had a positive slack.
    pub positive_slack_steps: usize,
    /// The largest slack ε of any plan (a fraction of the violated row's half-width).
    pub max_slack: f64,
    /// Re-plans from the measured state because e had left Z (robust, `replan_from: Nominal`).
    pub reanchors: usize,
    /// Steps where the ancillary input was clipped to U.
    pub clipped_steps: usize,
    /// MPC solve times (ms).
    pub solve_ms: Vec<f64>,
    /// Plans that fell back to the shifted previous one.
    pub fallbacks: usize,
    /// QPs that the active-set solver left to its Clarabel safety net.
    pub qp_resolves: usize,
    /// Member switches (a scheduled family; the first choice is not one).
    pub switches: usize,
    /// Steps at which no member applied (the previous plan ran on).
    pub no_member_steps: usize,
    /// Per member that was active, its steps and containment.
    pub per_member: Vec<MemberRun>,
    /// The largest |vx_p − v_ref| (m/s; 0 without a speed profile).
    pub max_speed_error: f64,
    /// The CoG path (s, e_y) per step.
    pub path: Vec<(f64, f64)>,
    /// The full record (when asked for).
    pub trace: Option<Trace>,
    /// The run-time monitor's counts (tube controllers).
    pub monitor: Option<MonitorStats>,
}

/// Everything a run needs that does not change between trials.
pub struct Context {
    /// The scenario.
    pub scenario: Scenario,
    /// The tube set (tightened) for the robust controller.
    pub robust_set: TubeSet,
    /// The same set with the untightened constraints and s_Z = y_Z = 0, for the nominal one.
    pub nominal_set: TubeSet,
    /// Z.
    pub containment: Containment,
    /// The Pacejka plant's parameters.
    pub plant: PlantParams,
    /// MPC settings.
    pub settings: MpcSettings,
    /// The scheduled family, if the scenario has one.
    pub family: Option<FamilyRuns>,
    /// The run-time monitor's settings (every tube controller is monitored).
    pub monitor_settings: MonitorSettings,
    w_generators: DMatrix<f64>,
    steps: usize,
    /// The plant is f_d and every drawn w_k lies in W_d: the monitor must then cover every
    /// step but those its other conditions void.
    guarantee_applies: bool,
}

impl Context {
    /// Prepare a scenario on a set.
    pub fn new(scenario: Scenario, set: TubeSet) -> Result<Self, SimError> {
        let settings = scenario.mpc.settings();
        if scenario.replan_every >= settings.hp {
            return Err(SimError::Scenario(format!(
                "replan_every = {} must be below Hp = {}: the plan must cover the steps between re-plans",
                scenario.replan_every, settings.hp
            )));
        }
        // built once here: the clones the runs make share it
        let containment = set.membership().map_err(SimError::Set)?.clone();
        let w_generators = generators_of(&set);
        let steps = (scenario.duration_s / set.ts()).round() as usize;
        let params = set.model().model.params;
        let guarantee_applies =
            scenario.plant == PlantChoice::Model && scenario.disturbance.scale() <= 1.0;
        Ok(Self {
            guarantee_applies,
            nominal_set: set.nominal_untightened(),
            plant: PlantParams::sedan(params),
            family: None,
            monitor_settings: MonitorSettings::default(),
            robust_set: set,
            containment,
            settings,
            w_generators,
            steps,
            scenario,
        })
    }

    /// Schedule `family` in the runs of [`Controller::Family`] (and of the nominal controller,
    /// on its members untightened). Its members must share the single set's Ts.
    pub fn with_family(mut self, family: TubeFamily) -> Result<Self, SimError> {
        let ts = family.members()[0].ts();
        if (ts - self.robust_set.ts()).abs() > 1e-12 * ts {
            return Err(SimError::Scenario(format!(
                "the family's Ts {ts} differs from the set's {}",
                self.robust_set.ts()
            )));
        }
        // a given W draws the same coefficients whatever the member
        let m = (self.scenario.disturbance.given().is_none()).then(|| self.w_generators.ncols());
        self.family = Some(FamilyRuns::new(family, m)?);
        Ok(self)
    }

    /// Whether the premise w ∈ W_d holds by construction: the plant is f_d and the draws lie in
    /// W_d (on any other plant the monitor measures it).
    pub fn guarantee_applies(&self) -> bool {
        self.guarantee_applies
    }

    /// Tube steps per run.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The draws of trial `i` (seed + i).
    pub fn realisation(&self, trial: usize) -> Realisation {
        let mut noise = super::noise::Noise::new(self.scenario.seed.wrapping_add(trial as u64));
        let setup = self.scenario.trial_setup(trial);
        let scale = self.scenario.disturbance.scale() * setup.w_scale;
        let m = match self.scenario.disturbance.given() {
            Some(d) => d.given_generators(&self.robust_set.model().gamma).ncols(),
            None => self.w_generators.ncols(),
        };
        let w = (0..self.steps)
            .map(|_| (0..m).map(|_| noise.uniform(-1.0, 1.0) * scale).collect())
            .collect();
        let ts = self.robust_set.ts();
        let nominal_mu = self.robust_set.model().model.params.mu;
        let friction = setup.friction.as_ref().unwrap_or(&self.scenario.friction);
        let mu = match (friction, setup.mu) {
            (_, Some(mu)) => vec![mu; self.steps],
            (friction, None) => match friction {
                Friction::Nominal => vec![nominal_mu; self.steps],
                Friction::Patches { base, .. } => vec![*base; self.steps],
                Friction::Constant(mu) => vec![*mu; self.steps],
                &Friction::Uniform { lo, hi, period_s } => {
                    let per = ((period_s / ts).round() as usize).max(1);
                    let mut current = 0.0;
                    (0..self.steps)
                        .map(|k| {
                            if k % per == 0 {
                                current = noise.uniform(lo, hi);
                            }
                            current
                        })
                        .collect()
                }
            },
        };
        Realisation { w, mu, setup }
    }

    /// The planner of `controller`.
    fn planner(&self, controller: Controller) -> Result<Planner<'_>, SimError> {
        let monitor = |monitored: bool| monitored.then_some(&self.monitor_settings);
        let single = |set, monitored| {
            Planner::single(set, &self.w_generators, &self.settings, monitor(monitored))
        };
        match (controller, &self.family) {
            (Controller::Robust, _) => single(&self.robust_set, true),
            (Controller::Nominal, None) => single(&self.nominal_set, false),
            (Controller::Nominal, Some(f)) => Planner::scheduled(f, None, &self.settings),
            (Controller::Family, Some(f)) => {
                Planner::scheduled(f, Some(&self.monitor_settings), &self.settings)
            }
            (Controller::Family, None) => Err(SimError::Scenario(
                "the family controller needs the scenario's `family`".into(),
            )),
        }
    }

    /// Run `controller` on trial `trial` with the draws `real`.
    pub fn run(
        &self,
        controller: Controller,
        trial: usize,
        real: &Realisation,
        keep_trace: bool,
    ) -> Result<RunResult, SimError> {
        let sc = &self.scenario;
        let setup = &real.setup;
        let mut planner = self.planner(controller)?;
        let ts = self.robust_set.ts();
        let xi0 = [
            0.0,
            setup.initial.speed,
            0.0,
            setup.initial.e_psi,
            setup.initial.e_y,
            0.0,
        ];
        let mut plant = Plant::new(sc.plant, self.plant, planner.set(), &xi0);
        let road_lo_hi = self.robust_set.file().vehicle.envelope.e_y;
        let p_cop = self.robust_set.model().model.params.p();
        let n_members = self.family.as_ref().map_or(0, |f| f.family.members().len());
        let mut per_member = vec![(0usize, 0usize, 0usize, 0usize); n_members];
        let mut r = RunResult {
            controller,
            trial,
            collision: false,
            collision_cop: false,
            min_clearance_cop: f64::INFINITY,
            road_departure: false,
            aborted: None,
            min_clearance: f64::INFINITY,
            clearances: vec![f64::INFINITY; setup.obstacles.len()],
            maneuver: setup.kind.map(|k| k.name()),
            max_abs_e_y: 0.0,
            steps: 0,
            contained: 0,
            max_box_ratio: 0.0,
            guaranteed: (0, 0),
            positive_slack_steps: 0,
            max_slack: 0.0,
            reanchors: 0,
            clipped_steps: 0,
            solve_ms: Vec::new(),
            fallbacks: 0,
            qp_resolves: 0,
            switches: 0,
            no_member_steps: 0,
            per_member: Vec::new(),
            max_speed_error: 0.0,
            path: Vec::with_capacity(self.steps),
            trace: keep_trace.then(Trace::default),
            monitor: None,
        };
        let check = |r: &mut RunResult, xi: &[f64; 6]| {
            // the CoG lies p behind the CoP along the body axis
            let (s, ey) = (xi[5] - p_cop * xi[3].cos(), xi[4] - p_cop * xi[3].sin());
            for (i, o) in setup.obstacles.iter().enumerate() {
                r.collision |= inside(o, s, ey);
                let d = signed_distance(o, s, ey);
                r.clearances[i] = r.clearances[i].min(d);
                r.min_clearance = r.min_clearance.min(d);
                r.collision_cop |= inside(o, xi[5], xi[4]);
                r.min_clearance_cop = r.min_clearance_cop.min(signed_distance(o, xi[5], xi[4]));
            }
            r.road_departure |= ey < road_lo_hi.0 || ey > road_lo_hi.1;
            r.max_abs_e_y = r.max_abs_e_y.max(ey.abs());
            (s, ey)
        };
        let mut plan: Option<tubesynth_runtime::Plan> = None;
        // the road heading rate of each step of the plan in effect, as its f_d used it
        let mut plan_preview: Vec<f64> = Vec::new();
        let (mut age, mut u_prev) = (0usize, [0.0; 3]);
        let delay = (sc.mu_estimate_delay_s / ts).round() as usize;
        let mut mu_true = Vec::with_capacity(self.steps);
        let mut no_member = false;
        for k in 0..self.steps {
            let t = k as f64 * ts;
            let xi = plant.model_state();
            if !xi.iter().all(|v| v.is_finite()) || xi[1] < ABORT_SPEED || xi[4].abs() > ABORT_E_Y {
                r.aborted = Some(format!("at t = {t:.2} s the plant state is {xi:?}"));
                r.road_departure = true;
                break;
            }
            let cog = check(&mut r, &xi);
            r.path.push(cog);
            let mu = setup
                .friction
                .as_ref()
                .unwrap_or(&sc.friction)
                .at_position(xi[5])
                .unwrap_or(real.mu[k]);
            mu_true.push(mu);
            // μ̂ reads the true μ `delay` steps ago
            let mu_hat = mu_true[k.saturating_sub(delay)];
            let v_ref = super::scenario::reference_speed(&setup.speed_profile, t);
            if let Some(v) = v_ref {
                r.max_speed_error = r.max_speed_error.max((xi[1] - v).abs());
            }
            let mut reanchored = false;
            if k % sc.replan_every == 0 {
                let mut start = match (controller.has_tube(), sc.replan_from, &plan) {
                    (true, ReplanFrom::Nominal, Some(p)) => {
                        let xi_bar = p.states[age.min(p.states.len() - 1)];
                        if planner.contains(&xi, &xi_bar)? {
                            xi_bar
                        } else {
                            reanchored = true;
                            xi
                        }
                    }
                    _ => xi,
                };
                if let Some(v) = v_ref {
                    planner.set_reference_speed(v)?;
                }
                let visible: Vec<_> = setup
                    .obstacles
                    .iter()
                    .filter(|o| o.appear_s <= t)
                    .map(|o| o.obstacle())
                    .collect();
                let preview = sc.road.preview(start[5], start[1], ts, self.settings.hp);
                // the plan in effect may bridge one period without a member if a member made it
                let bridge =
                    plan.is_some() && !no_member && age + 2 * sc.replan_every <= self.settings.hp;
                let re =
                    planner.replan(&xi, &mut start, mu_hat, bridge, &u_prev, &visible, &preview)?;
                if re.switched {
                    r.switches += usize::from(re.counted_switch);
                }
                if re.switched || (re.no_member && re.plan.is_some()) {
                    // the model plant is the f_d of the member in charge
                    plant.use_model_of(planner.set());
                }
                no_member = re.no_member;
                if let Some(p) = re.plan {
                    // a re-anchoring happened only if a plan from ξ replaced the one in effect
                    r.reanchors += usize::from(reanchored);
                    r.solve_ms.push(p.solve_time.as_secs_f64() * 1e3);
                    r.qp_resolves += p.qp_resolves as usize;
                    if matches!(p.status, PlanStatus::Fallback(_)) {
                        r.fallbacks += 1;
                    }
                    plan = Some(p);
                    plan_preview = preview;
                    age = 0;
                }
            }
            let member = planner.member();
            r.no_member_steps += usize::from(no_member);
            let set = planner.set();
            let p = plan.as_ref().expect("planned at k = 0");
            let at = age.min(p.inputs.len() - 1);
            let (xi_bar, u_bar, slack) = (p.states[at], p.inputs[at], p.slack);
            // ξ̄_k = ξ_k: a plan from the measured state took over at this step
            let anchored = age == 0 && xi_bar == xi;
            let psi_dot_d = plan_preview.get(at).copied().unwrap_or(0.0);
            let e: [f64; 6] = std::array::from_fn(|i| xi[i] - xi_bar[i]);
            r.max_box_ratio = r.max_box_ratio.max(planner.box_ratio(&e)?);
            r.positive_slack_steps += usize::from(slack > SLACK_ZERO);
            r.max_slack = r.max_slack.max(slack);
            let u = if controller.has_tube() {
                let a = set.ancillary(&u_bar, &xi, &xi_bar);
                r.clipped_steps += usize::from(a.clipped.iter().any(|c| *c));
                a.u
            } else {
                std::array::from_fn(|j| u_bar[j].clamp(set.actuator_lo()[j], set.actuator_hi()[j]))
            };
            let given;
            let g = match sc.disturbance.given() {
                Some(d) => {
                    given = d.given_generators(&planner.set().model().gamma);
                    &given
                }
                None => planner.generators(),
            };
            let w: [f64; 6] =
                std::array::from_fn(|i| (0..g.ncols()).map(|j| g[(i, j)] * real.w[k][j]).sum());
            plant.advance(&u, mu, &sc.road, ts, &mut |xi| {
                check(&mut r, xi);
            });
            plant.disturb(&w);
            let xi_next = plant.model_state();
            // the monitor sees what a deployed one would: the measurements, the plan, u
            let verdict = if xi_next.iter().all(|x| x.is_finite()) {
                planner.observe(&StepObservation {
                    xi,
                    u,
                    xi_next,
                    xi_bar,
                    u_bar,
                    slack,
                    psi_dot_d,
                    reanchored: anchored,
                })?
            } else {
                None
            };
            let e_in = match &verdict {
                Some(v) => v.in_z,
                None => planner.contains(&xi, &xi_bar)?,
            };
            let covered = verdict.as_ref().is_some_and(|v| v.guaranteed);
            r.steps += 1;
            r.contained += usize::from(e_in);
            r.guaranteed.0 += usize::from(covered);
            r.guaranteed.1 += usize::from(covered && e_in);
            if let Some(j) = member {
                let m = &mut per_member[j];
                m.0 += 1;
                m.1 += usize::from(e_in);
                m.2 += usize::from(covered);
                m.3 += usize::from(covered && e_in);
            }
            if let Some(tr) = r.trace.as_mut() {
                tr.t.push(t);
                tr.actual.push(xi);
                tr.nominal.push(xi_bar);
                tr.applied.push(u);
                tr.planned.push(u_bar);
                tr.cog.push(cog);
                tr.in_tube.push(e_in);
                tr.member.push(member);
                tr.v_ref.push(v_ref.unwrap_or(f64::NAN));
                tr.mu.push(mu);
                tr.mu_hat.push(mu_hat);
                tr.slack.push(slack);
                tr.guaranteed.push(covered);
                tr.monitor.push(verdict.map(|v| TraceVerdict {
                    status: v.status,
                    gauge: v.gauge.value,
                    gauge_state: v.gauge.state,
                }));
            }
            u_prev = u_bar;
            age += 1;
        }
        r.monitor = planner.monitor_stats();
        if let Some(f) = &self.family {
            r.per_member = per_member
                .iter()
                .enumerate()
                .filter(|(_, m)| m.0 > 0)
                .map(|(j, m)| {
                    let (v_nominal, mu) = f.family.cell(j);
                    MemberRun {
                        v_nominal,
                        mu,
                        steps: m.0,
                        contained: m.1,
                        guaranteed: (m.2, m.3),
                    }
                })
                .collect();
        }
        Ok(r)
    }
}

/// The plant of a run.
enum Plant {
    Pacejka(PacejkaPlant),
    Model {
        model: Box<tubesynth_runtime::model::Discrete>,
        xi: [f64; 6],
    },
}

impl Plant {
    fn new(choice: PlantChoice, params: PlantParams, set: &TubeSet, xi0: &[f64; 6]) -> Self {
        match choice {
            PlantChoice::Pacejka => Self::Pacejka(PacejkaPlant::new(params, xi0)),
            PlantChoice::Model => Self::Model {
                model: Box::new(set.model().clone()),
                xi: *xi0,
            },
        }
    }

    /// On the model plant, f_d becomes `set`'s (a family member's own model after a switch);
    /// the Pacejka plant is one car whatever the controller assumes.
    fn use_model_of(&mut self, set: &TubeSet) {
        if let Self::Model { model, .. } = self {
            **model = set.model().clone();
        }
    }

    fn model_state(&self) -> [f64; 6] {
        match self {
            Self::Pacejka(p) => p.model_state(),
            Self::Model { xi, .. } => *xi,
        }
    }

    /// Advance by `ts`, calling `check` on intermediate states (Pacejka) or the end state.
    fn advance(
        &mut self,
        u: &[f64; 3],
        mu: f64,
        road: &super::road::Road,
        ts: f64,
        check: &mut dyn FnMut(&[f64; 6]),
    ) {
        match self {
            Self::Pacejka(p) => {
                for _ in 0..CHECKS_PER_STEP {
                    p.advance(u, mu, road, ts / CHECKS_PER_STEP as f64);
                    check(&p.model_state());
                }
            }
            Self::Model { model, xi } => {
                // the road heading rate the model sees: κ(s)·vx_p (SPEC §3)
                let r = road.curvature_at(xi[5]) * xi[1];
                let next = model.step(&State::from(*xi), &Input::from(*u), r);
                *xi = std::array::from_fn(|i| next[i]);
                check(xi);
            }
        }
    }

    fn disturb(&mut self, w: &[f64; 6]) {
        match self {
            Self::Pacejka(p) => p.disturb(w),
            Self::Model { xi, .. } => {
                for (x, d) in xi.iter_mut().zip(w) {
                    *x += d;
                }
            }
        }
    }
}
