//! The MPC controller: one call per re-plan, returning a plan (never panicking on a failed QP).

use super::condensed::{condense, CondensedQp};
use super::dual_active_set::{self as das, DasStatus};
use super::error::MpcError;
use super::obstacle::Obstacle;
use super::problem::{assemble, inputs, row_scales, simulate, Layout};
use super::qp::{Qp, QpResult};
use super::settings::{MpcSettings, QpSolver, SqpMode, WarmStart};
use crate::model::{Input, State};
use crate::tube_set::TubeSet;
use nalgebra::DVector;
use std::time::{Duration, Instant};

/// How a plan was obtained.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanStatus {
    /// One real-time iteration (one QP) solved.
    RealTimeIteration,
    /// SQP converged (step below `sqp_tol`).
    Converged,
    /// SQP hit `max_sqp_iterations` before converging; the last iterate is returned.
    NotConverged,
    /// The QP failed; the plan is the shifted previous one (or u held), and this says why.
    Fallback(String),
}

/// A nominal plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// ξ̄_0 … ξ̄_Hp (ξ̄_0 is the state planned from).
    pub states: Vec<[f64; 6]>,
    /// ū_0 … ū_{Hp−1}.
    pub inputs: Vec<[f64; 3]>,
    /// The slack ε ≥ 0: 0 when every soft constraint holds.
    pub slack: f64,
    /// Outcome.
    pub status: PlanStatus,
    /// Interior-point iterations, summed over the QPs.
    pub qp_iterations: u32,
    /// QPs solved.
    pub sqp_iterations: usize,
    /// QPs of this step that the active-set solver did not solve (step limit, or a reported
    /// infeasibility), or whose solution the step returns and that failed the check against
    /// their KKT conditions to [`das::KKT_TOL`], and that Clarabel re-solved: the safety net
    /// of [`QpSolver::DualActiveSet`].
    pub qp_resolves: u32,
    /// Wall-clock time of the step.
    pub solve_time: Duration,
    /// The cost of (37) on the nonlinear prediction, λε included.
    pub cost: f64,
}

/// The nominal MPC on a tube set.
pub struct Mpc {
    set: TubeSet,
    settings: MpcSettings,
    layout: Layout,
    scales: Vec<f64>,
    qp: Option<Qp>,
    previous: Option<Plan>,
    /// The dual active-set solver's last active rows, and the number of obstacle rows per step
    /// of the QP they belong to: the next solve starts from them.
    active_guess: Vec<usize>,
    guess_obstacles: usize,
}

/// The SQP step's size: the largest change of an input increment between the iterate `z`
/// and a QP's solution `znew` (both in the layout z = (Δv, ε); ε is not an input). NaN if
/// any change is NaN, so that such a step never counts as converged (`f64::max` would drop it).
fn input_step(znew: &[f64], z: &DVector<f64>) -> f64 {
    let n = z.len();
    (0..n - 1)
        .map(|i| (znew[i] - z[i]).abs())
        .fold(0.0, |m, d| if d > m || d.is_nan() { d } else { m })
}

fn finite(xs: &[f64]) -> bool {
    xs.iter().all(|x| x.is_finite())
}

/// The condensed QP's rows `rows` (with `old_obs` obstacle rows per step) moved `shift` steps
/// earlier onto a QP with `new_obs` obstacle rows per step. The rows are, in order: per step
/// k = 1..Hp the state rows then the obstacle rows; per step k = 0..Hp−1 the input rows (2 per
/// input); per block the rate rows (2 per input); ε ≥ 0. State, obstacle and input rows move
/// by `shift` steps, rate rows by the whole blocks in it; rows that fall off the front are
/// dropped. Obstacle rows are kept only when the obstacle count is unchanged (their order is
/// then the same).
fn shift_rows(
    rows: &[usize],
    lay: &Layout,
    shift: (usize, usize),
    old_obs: usize,
    new_obs: usize,
) -> Vec<usize> {
    let (hp, nb, ns) = (lay.hp, lay.nb, lay.ns);
    let (hi, blocks) = shift;
    let (per_old, per_new) = (ns + old_obs, ns + new_obs);
    let (inputs_old, inputs_new) = (hp * per_old, hp * per_new);
    let (rates_old, rates_new) = (inputs_old + 6 * hp, inputs_new + 6 * hp);
    rows.iter()
        .filter_map(|&r| {
            if r < inputs_old {
                let (k, i) = (r / per_old, r % per_old);
                let keep = k >= hi && (i < ns || old_obs == new_obs);
                keep.then(|| (k - hi) * per_new + i)
            } else if r < rates_old {
                let (k, i) = ((r - inputs_old) / 6, (r - inputs_old) % 6);
                (k >= hi).then(|| inputs_new + 6 * (k - hi) + i)
            } else if r < rates_old + 6 * nb {
                let (j, i) = ((r - rates_old) / 6, (r - rates_old) % 6);
                (j >= blocks).then(|| rates_new + 6 * (j - blocks) + i)
            } else {
                Some(rates_new + 6 * nb)
            }
        })
        .collect()
}

/// The sparse multiple-shooting QP at the iterate (inputs `u`, trajectory `traj`) by
/// Clarabel, its workspace `qp` built on first use and updated in place after.
fn clarabel(
    qp: &mut Option<Qp>,
    (set, st, lay, scales): (&TubeSet, &MpcSettings, &Layout, &[f64]),
    u: &[Input],
    traj: &[State],
    u_prev: &Input,
    obstacles: &[Obstacle],
) -> Result<QpResult, String> {
    let data = assemble(set, st, lay, scales, u, traj, u_prev, obstacles);
    match qp.as_mut() {
        Some(qp) => qp.update_and_solve(&data),
        None => Qp::new(&data, st.qp_max_iter).map(|mut new| {
            let r = new.solve();
            *qp = Some(new);
            r
        }),
    }
}

impl Mpc {
    /// A controller for `set`.
    pub fn new(set: TubeSet, settings: MpcSettings) -> Result<Self, MpcError> {
        settings.validate()?;
        let layout = Layout::new(&set, &settings);
        let scales = row_scales(&set);
        Ok(Self {
            set,
            settings,
            layout,
            scales,
            qp: None,
            previous: None,
            active_guess: Vec::new(),
            guess_obstacles: 0,
        })
    }

    /// The set it plans on.
    pub fn set(&self) -> &TubeSet {
        &self.set
    }

    /// The settings.
    pub fn settings(&self) -> &MpcSettings {
        &self.settings
    }

    /// Track `reference` from the next step on (`None`: (0, v̄, 0, 0, 0, 0)), e.g. a driver's
    /// speed that changes over time; the QP workspace is kept.
    pub fn set_reference(&mut self, reference: Option<[f64; 6]>) -> Result<(), MpcError> {
        if reference.is_some_and(|r| !finite(&r)) {
            return Err(MpcError::Settings("the reference must be finite".into()));
        }
        self.settings.reference = reference;
        Ok(())
    }

    /// Build Clarabel's workspace now (its solver and factorisation pattern, set up by one
    /// solve at (0, v̄, 0, 0, 0, 0)) instead of on first use, then forget that plan. Clarabel is
    /// the solver of [`QpSolver::Clarabel`] and the safety net of [`QpSolver::DualActiveSet`],
    /// so either way nothing is set up inside the loop later, not even on a switch to this
    /// controller.
    pub fn prepare(&mut self) -> Result<(), MpcError> {
        if self.qp.is_none() {
            let solver = self.settings.qp_solver;
            self.settings.qp_solver = QpSolver::Clarabel;
            let xi0 = [0.0, self.set.v_nominal(), 0.0, 0.0, 0.0, 0.0];
            let r = self.step(&xi0, &[0.0; 3], &[], &[]);
            self.settings.qp_solver = solver;
            r?;
        }
        self.reset();
        Ok(())
    }

    /// Whether Clarabel's workspace exists (after [`Mpc::prepare`], or a first Clarabel solve).
    pub fn is_prepared(&self) -> bool {
        self.qp.is_some()
    }

    /// Forget the previous plan (the next step starts from zero increments, and the
    /// active-set solver from no active row).
    pub fn reset(&mut self) {
        self.previous = None;
        self.active_guess.clear();
    }

    /// Plan from state `xi0` with the previously applied input `u_prev`, the obstacles in view
    /// and the road heading-rate preview ψ̇_d over the horizon (missing entries: 0).
    pub fn step(
        &mut self,
        xi0: &[f64; 6],
        u_prev: &[f64; 3],
        obstacles: &[Obstacle],
        preview: &[f64],
    ) -> Result<Plan, MpcError> {
        let started = Instant::now();
        let (xi0, u_prev, obstacles) = self.checked(xi0, u_prev, obstacles, preview)?;
        let n_obs = obstacles.len().min(self.layout.no);
        let mut guess = match self.settings.warm_start {
            WarmStart::Cold => Vec::new(),
            WarmStart::Previous if n_obs == self.guess_obstacles => self.active_guess.clone(),
            WarmStart::Previous => Vec::new(),
            // one block: measured, fewer active-set changes than a shift by one step, though a
            // loop that re-plans every step has moved by one step (docs/performance.md)
            WarmStart::Shifted => shift_rows(
                &self.active_guess,
                &self.layout,
                (self.settings.hi, 1),
                self.guess_obstacles,
                n_obs,
            ),
        };
        let (st, lay) = (&self.settings, &self.layout);
        let mut z = self.initial_guess(&u_prev);
        let iterations = match st.mode {
            SqpMode::RealTime => 1,
            SqpMode::Converged => st.max_sqp_iterations,
        };
        let (mut qp_iterations, mut sqp_iterations, mut qp_resolves) = (0, 0, 0);
        let mut status = PlanStatus::NotConverged;
        for iteration in 0..iterations {
            let u = inputs(st, lay, &z, &u_prev);
            let traj = simulate(&self.set.model, &xi0, &u, preview);
            let result = match st.qp_solver {
                QpSolver::Clarabel => clarabel(
                    &mut self.qp,
                    (&self.set, st, lay, &self.scales),
                    &u,
                    &traj,
                    &u_prev,
                    &obstacles,
                ),
                QpSolver::DualActiveSet => {
                    let c = condense(
                        &self.set,
                        st,
                        lay,
                        &self.scales,
                        &z,
                        &traj,
                        &u_prev,
                        &obstacles,
                    );
                    // each row enters at most a few times; far above what a solve needs
                    let limit = 4 * (c.d.len() as u32 + lay.nz as u32);
                    let s =
                        das::solve_from(&c.h, &c.g, &c.ct, &c.d, Some(&c.support), &guess, limit);
                    let znew = CondensedQp::to_layout(&s.x);
                    // the check guards the plan, so it runs on the QP whose solution the step
                    // returns (the last: converged, one real-time iteration, or the iteration
                    // limit); an earlier QP's solution only chooses the next linearisation point
                    // and the next guess, where an error costs iterations, not the result.
                    // Checking every QP was about 10 % of the converged step at Hp 32.
                    let returned = st.mode == SqpMode::RealTime
                        || iteration + 1 == iterations
                        || input_step(&znew, &z) <= st.sqp_tol;
                    let accepted = s.status == DasStatus::Solved
                        && finite(&znew)
                        && (!returned
                            || das::kkt_residuals(&c.h, &c.g, &c.ct, &c.d, &s).worst()
                                <= das::KKT_TOL);
                    if accepted {
                        guess = s.active.iter().map(|a| a.0).collect();
                        Ok(QpResult {
                            z: Some(znew),
                            status: "Solved".into(),
                            iterations: s.iterations,
                        })
                    } else {
                        // the safety net: the same subproblem by Clarabel, in this step
                        qp_resolves += 1;
                        guess.clear();
                        clarabel(
                            &mut self.qp,
                            (&self.set, st, lay, &self.scales),
                            &u,
                            &traj,
                            &u_prev,
                            &obstacles,
                        )
                        .map(|r| QpResult {
                            iterations: r.iterations + s.iterations,
                            status: format!(
                                "active set {:?}, then Clarabel {}",
                                s.status, r.status
                            ),
                            ..r
                        })
                    }
                }
            };
            sqp_iterations += 1;
            let r = match result {
                Ok(r) => r,
                Err(e) => {
                    return Ok(self.fallback(&xi0, &u_prev, preview, e, started, qp_resolves))
                }
            };
            qp_iterations += r.iterations;
            let Some(znew) = r.z else {
                let why = format!("QP {:?} after {} iterations", r.status, r.iterations);
                return Ok(self.fallback(&xi0, &u_prev, preview, why, started, qp_resolves));
            };
            let step = input_step(&znew, &z);
            z = DVector::from_column_slice(&znew[..lay.nz]);
            if st.mode == SqpMode::RealTime {
                status = PlanStatus::RealTimeIteration;
            } else if step <= st.sqp_tol {
                status = PlanStatus::Converged;
                break;
            }
        }
        self.active_guess = guess;
        self.guess_obstacles = n_obs;
        let (st, lay) = (&self.settings, &self.layout);
        let u = inputs(st, lay, &z, &u_prev);
        let traj = simulate(&self.set.model, &xi0, &u, preview);
        let slack = z[lay.eps()].max(0.0);
        let plan = Plan {
            cost: self.cost(&traj, &u, &u_prev, slack),
            states: traj.iter().map(|x| std::array::from_fn(|i| x[i])).collect(),
            inputs: u.iter().map(|x| std::array::from_fn(|i| x[i])).collect(),
            slack,
            status,
            qp_iterations,
            sqp_iterations,
            qp_resolves,
            solve_time: started.elapsed(),
        };
        self.previous = Some(plan.clone());
        Ok(plan)
    }

    /// The condensed QP that [`QpSolver::DualActiveSet`] solves first at this step (linearised
    /// along the shifted previous plan), for inspection and testing; nothing is solved and the
    /// controller is unchanged.
    pub fn condensed_qp(
        &self,
        xi0: &[f64; 6],
        u_prev: &[f64; 3],
        obstacles: &[Obstacle],
        preview: &[f64],
    ) -> Result<CondensedQp, MpcError> {
        let (xi0, u_prev, obstacles) = self.checked(xi0, u_prev, obstacles, preview)?;
        let (st, lay) = (&self.settings, &self.layout);
        let z = self.initial_guess(&u_prev);
        let u = inputs(st, lay, &z, &u_prev);
        let traj = simulate(&self.set.model, &xi0, &u, preview);
        Ok(condense(
            &self.set,
            st,
            lay,
            &self.scales,
            &z,
            &traj,
            &u_prev,
            &obstacles,
        ))
    }

    /// A step's arguments, checked (finite, valid obstacles), as the model's types, with the
    /// obstacles in view.
    fn checked(
        &self,
        xi0: &[f64; 6],
        u_prev: &[f64; 3],
        obstacles: &[Obstacle],
        preview: &[f64],
    ) -> Result<(State, Input, Vec<Obstacle>), MpcError> {
        if !finite(xi0) || !finite(u_prev) || !finite(preview) {
            return Err(MpcError::Input(
                "state, previous input and preview must be finite".into(),
            ));
        }
        if let Some(o) = obstacles.iter().find(|o| !o.is_valid()) {
            return Err(MpcError::Input(format!("invalid obstacle {o:?}")));
        }
        let xi0 = State::from_column_slice(xi0);
        let obstacles = self.in_view(&xi0, obstacles);
        Ok((xi0, Input::from_column_slice(u_prev), obstacles))
    }

    /// The obstacles the QP has slots for: the nearest ones not yet passed.
    fn in_view(&self, xi0: &State, obstacles: &[Obstacle]) -> Vec<Obstacle> {
        let mut v: Vec<Obstacle> = obstacles
            .iter()
            .filter(|o| o.s_o + o.a_o + self.set.s_z >= xi0[5])
            .copied()
            .collect();
        v.sort_by(|a, b| (a.s_o - xi0[5]).abs().total_cmp(&(b.s_o - xi0[5]).abs()));
        v.truncate(self.layout.no);
        v
    }

    /// The previous plan's inputs shifted by one step, as block increments from `u_prev`.
    fn initial_guess(&self, u_prev: &Input) -> DVector<f64> {
        let (st, lay) = (&self.settings, &self.layout);
        let mut z = DVector::zeros(lay.nz);
        let Some(prev) = &self.previous else {
            return z;
        };
        let shifted: Vec<[f64; 3]> = (0..lay.hp)
            .map(|k| prev.inputs[(k + 1).min(prev.inputs.len() - 1)])
            .collect();
        for j in 0..lay.nb {
            let steps: Vec<usize> = (j * st.hi..((j + 1) * st.hi).min(st.hc)).collect();
            for i in 0..3 {
                let mean = steps
                    .iter()
                    .map(|&k| shifted[k][i] - if k == 0 { u_prev[i] } else { shifted[k - 1][i] })
                    .sum::<f64>()
                    / steps.len() as f64;
                z[3 * j + i] = mean.clamp(-self.set.rate[i], self.set.rate[i]);
            }
        }
        z
    }

    fn cost(&self, traj: &[State], u: &[Input], u_prev: &Input, slack: f64) -> f64 {
        let st = &self.settings;
        let r = st
            .reference
            .unwrap_or([0.0, self.set.v_nominal(), 0.0, 0.0, 0.0, 0.0]);
        let mut c = st.lambda * slack;
        let mut last = *u_prev;
        for k in 0..st.hp {
            c += (0..6)
                .map(|i| st.q[i] * (traj[k][i] - r[i]).powi(2))
                .sum::<f64>();
            c += (0..3).map(|i| st.r[i] * u[k][i].powi(2)).sum::<f64>();
            c += (0..3)
                .map(|i| st.s[i] * (u[k][i] - last[i]).powi(2))
                .sum::<f64>();
            last = u[k];
        }
        c
    }

    fn fallback(
        &mut self,
        xi0: &State,
        u_prev: &Input,
        preview: &[f64],
        why: String,
        started: Instant,
        qp_resolves: u32,
    ) -> Plan {
        let hp = self.settings.hp;
        let u: Vec<Input> = match &self.previous {
            Some(p) => (0..hp)
                .map(|k| Input::from_column_slice(&p.inputs[(k + 1).min(p.inputs.len() - 1)]))
                .collect(),
            None => vec![*u_prev; hp],
        };
        let traj = simulate(&self.set.model, xi0, &u, preview);
        let plan = Plan {
            cost: self.cost(&traj, &u, u_prev, 0.0),
            states: traj.iter().map(|x| std::array::from_fn(|i| x[i])).collect(),
            inputs: u.iter().map(|x| std::array::from_fn(|i| x[i])).collect(),
            slack: 0.0,
            status: PlanStatus::Fallback(why),
            qp_iterations: 0,
            sqp_iterations: 0,
            qp_resolves,
            solve_time: started.elapsed(),
        };
        self.previous = Some(plan.clone());
        plan
    }
}
