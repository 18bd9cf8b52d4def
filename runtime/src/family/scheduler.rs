//! The scheduler: one prebuilt [`Mpc`] per family member, the selection rule applied at every
//! re-plan, and the re-anchoring ξ̄ := ξ on a switch (docs/families.md).
//!
//! **What a switch guarantees, in SPEC §14's terms.** Between switches, member k's certificate
//! holds under its own assumptions: ξ̄ ∈ Ξ̄_k and ū ∈ Ū_k (its MPC keeps them), w ∈ W_k, vx_p
//! within the range its J̄ was bounded over, and the true μ within what W_k covers of μ̂. Then
//! e = ξ − ξ̄ stays in Z_k. A switch to member j at time t is a re-anchoring: ξ̄(t) := ξ(t), so
//! e(t) = 0 ∈ Z_j, and the guarantee restarts for j — provided ξ(t) ∈ Ξ̄_j, which the selection
//! rule checks before it enters j. Nothing carries over from k: the tube of k says nothing after
//! the switch, and a μ̂ that is wrong by more than W_j covers voids j's guarantee.
//!
//! **The monitor.** Each member has its [`Monitor`] (its W_j, Z_j, f_d and Ξ̄_j);
//! [`Scheduler::observe`] feeds the active member's, re-anchored at a switch, and voids it with
//! [`VoidReason::NoMember`] while no member applies.

use super::{MemberId, TubeFamily};
use crate::monitor::{
    Monitor, MonitorError, MonitorSettings, MonitorStats, StepObservation, StepVerdict, VoidReason,
};
use crate::mpc::{Mpc, MpcError, MpcSettings, Obstacle, Plan};
use crate::TubeSet;

/// What the scheduler did at a step.
#[derive(Debug, Clone, PartialEq)]
pub enum Schedule {
    /// The current member still applies.
    Kept(MemberId),
    /// A switch (or the first choice, `from: None`): ξ̄ was re-anchored to ξ.
    Switched {
        /// The member before, if any.
        from: Option<MemberId>,
        /// The member now.
        to: MemberId,
    },
    /// No member applies to (ξ, μ̂): no plan; the caller must fall back.
    NoMember,
}

/// One scheduled step.
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledPlan {
    /// What the scheduler did.
    pub schedule: Schedule,
    /// The active member's plan (none with [`Schedule::NoMember`]).
    pub plan: Option<Plan>,
}

/// Members, their controllers and the current choice.
pub struct Scheduler {
    family: TubeFamily,
    controllers: Vec<Mpc>,
    monitors: Vec<Monitor>,
    current: Option<MemberId>,
    /// The member whose monitor observes: the active one, or while none is active the last.
    watched: MemberId,
    /// The active member changed since the last observation: its monitor is re-anchored.
    switched: bool,
    switches: usize,
}

impl Scheduler {
    /// One controller and one monitor per member, all with `settings`, each with its QP
    /// workspace built now ([`Mpc::prepare`]), so that a switch sets nothing up.
    pub fn new(family: TubeFamily, settings: MpcSettings) -> Result<Self, MpcError> {
        let controllers = family
            .members()
            .iter()
            .map(|set| {
                let mut c = Mpc::new(set.clone(), settings.clone())?;
                c.prepare()?;
                Ok(c)
            })
            .collect::<Result<Vec<_>, MpcError>>()?;
        let monitors = family
            .members()
            .iter()
            .map(|set| Monitor::new(set, MonitorSettings::default()))
            .collect::<Result<Vec<_>, MonitorError>>()
            .map_err(|e| MpcError::Input(e.to_string()))?;
        Ok(Self {
            family,
            controllers,
            monitors,
            current: None,
            watched: 0,
            switched: false,
            switches: 0,
        })
    }

    /// Rebuild every member's monitor with `settings` (their counts start again).
    pub fn set_monitor_settings(&mut self, settings: MonitorSettings) -> Result<(), MonitorError> {
        self.monitors = self
            .family
            .members()
            .iter()
            .map(|set| Monitor::new(set, settings))
            .collect::<Result<_, _>>()?;
        Ok(())
    }

    /// The monitor of the member that is watched now (the active one, or the last one).
    pub fn monitor(&self) -> &Monitor {
        &self.monitors[self.watched]
    }

    /// The same, mutable (its exact e ∈ Z test keeps a workspace).
    pub fn monitor_mut(&mut self) -> &mut Monitor {
        &mut self.monitors[self.watched]
    }

    /// Every member's monitor counts, summed ([`MonitorStats::merge`]).
    pub fn monitor_stats(&self) -> MonitorStats {
        let mut s = self.monitors[0].stats();
        for m in &self.monitors[1..] {
            s.merge(&m.stats());
        }
        s
    }

    /// Feed the active member's monitor with step k ([`Monitor::observe`]): re-anchored when the
    /// member has changed since the last observation, voided ([`VoidReason::NoMember`]) while no
    /// member applies. `o` refers to the nominal of the plan in effect.
    pub fn observe(&mut self, o: &StepObservation) -> Result<StepVerdict, MonitorError> {
        let mut o = *o;
        match self.current {
            Some(j) => {
                if j != self.watched {
                    self.watched = j;
                    self.switched = true;
                }
                o.reanchored |= std::mem::take(&mut self.switched);
            }
            None => self.monitors[self.watched].void_next(VoidReason::NoMember),
        }
        self.monitors[self.watched].observe(&o)
    }

    /// The family.
    pub fn family(&self) -> &TubeFamily {
        &self.family
    }

    /// The active member.
    pub fn current(&self) -> Option<MemberId> {
        self.current
    }

    /// The active member's set (its K for u = ū + K(ξ − ξ̄), its Z for containment).
    pub fn active_set(&self) -> Option<&TubeSet> {
        self.current.map(|c| &self.family.members()[c])
    }

    /// Every member tracks `reference` from the next step on ([`Mpc::set_reference`]).
    pub fn set_reference(&mut self, reference: Option<[f64; 6]>) -> Result<(), MpcError> {
        self.controllers
            .iter_mut()
            .try_for_each(|c| c.set_reference(reference))
    }

    /// Every member's controller, in member order.
    pub fn controllers(&self) -> &[Mpc] {
        &self.controllers
    }

    /// After [`Schedule::NoMember`], for a caller that must keep driving: plan from ξ with the
    /// [`TubeFamily::nearest`] member's controller. No member becomes active, nothing is
    /// guaranteed, and the next member the rule selects is entered by a switch (ξ̄ := ξ).
    pub fn plan_without_member(
        &mut self,
        xi: &[f64; 6],
        mu_hat: f64,
        u_prev: &[f64; 3],
        obstacles: &[Obstacle],
        preview: &[f64],
    ) -> Result<(MemberId, Plan), MpcError> {
        if !xi.iter().all(|x| x.is_finite()) || !mu_hat.is_finite() {
            return Err(MpcError::Input("state and μ̂ must be finite".into()));
        }
        self.current = None;
        let j = self.family.nearest(xi, mu_hat);
        let plan = self.controllers[j].step(xi, u_prev, obstacles, preview)?;
        self.watched = j;
        Ok((j, plan))
    }

    /// Switches so far (the first choice not counted).
    pub fn switches(&self) -> usize {
        self.switches
    }

    /// Choose the member for (ξ, μ̂), re-anchor `xi_bar` to `xi` on a switch, and plan from
    /// `xi_bar` with the chosen member's controller.
    pub fn step(
        &mut self,
        xi: &[f64; 6],
        xi_bar: &mut [f64; 6],
        mu_hat: f64,
        u_prev: &[f64; 3],
        obstacles: &[Obstacle],
        preview: &[f64],
    ) -> Result<ScheduledPlan, MpcError> {
        if !xi.iter().chain(xi_bar.iter()).all(|x| x.is_finite()) || !mu_hat.is_finite() {
            return Err(MpcError::Input(
                "state, nominal state and μ̂ must be finite".into(),
            ));
        }
        let Some(to) = self.family.select(xi, mu_hat, self.current) else {
            self.current = None;
            return Ok(ScheduledPlan {
                schedule: Schedule::NoMember,
                plan: None,
            });
        };
        let schedule = if self.current == Some(to) {
            Schedule::Kept(to)
        } else {
            let from = self.current;
            if from.is_some() {
                self.switches += 1;
            }
            *xi_bar = *xi;
            self.controllers[to].reset();
            self.current = Some(to);
            self.watched = to;
            self.switched = true;
            Schedule::Switched { from, to }
        };
        let plan = self.controllers[to].step(xi_bar, u_prev, obstacles, preview)?;
        Ok(ScheduledPlan {
            schedule,
            plan: Some(plan),
        })
    }
}
