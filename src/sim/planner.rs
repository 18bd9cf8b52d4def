//! What plans in a run: one tube set's MPC, or a family's [`Scheduler`] that picks a member per
//! re-plan (docs/families.md). Both answer the same questions for the loop: the plan from a
//! re-plan state, the set whose K, Z, Ξ̄ and Ū apply now, and — for a tube controller — the
//! run-time [`Monitor`] of that set, fed every step.

use super::SimError;
use nalgebra::DMatrix;
use tubesynth_runtime::family::{Schedule, Scheduler, TubeFamily};
use tubesynth_runtime::monitor::{MonitorStats, StepObservation, StepVerdict};
use tubesynth_runtime::{Monitor, MonitorSettings, Mpc, MpcSettings, Obstacle, Plan, TubeSet};

/// A family prepared for runs: the members, the same members untightened (for the scheduled
/// nominal controller), and each member's disturbance generators; each member's exact Z test
/// is built here once, and every clone of the family shares it.
pub struct FamilyRuns {
    /// The certified members.
    pub family: TubeFamily,
    /// The same members with the untightened constraints.
    pub untightened: TubeFamily,
    /// W_d's generators per member (6 × m): w_d = G_j λ with λ ∈ [−1, 1]^m.
    pub generators: Vec<DMatrix<f64>>,
}

impl FamilyRuns {
    /// Prepare `family`; its members' W must have `m` generators, as the single set's has (when
    /// the draws are made in the set's W: `Some(m)`).
    pub fn new(family: TubeFamily, m: Option<usize>) -> Result<Self, SimError> {
        let mut generators = Vec::new();
        for set in family.members() {
            set.membership().map_err(SimError::Set)?;
            let g = generators_of(set);
            if let Some(m) = m.filter(|&m| g.ncols() != m) {
                return Err(SimError::Scenario(format!(
                    "the family's W has {} generators, the single set's {m}: they must come from one template",
                    g.ncols()
                )));
            }
            generators.push(g);
        }
        Ok(Self {
            untightened: family.untightened(),
            family,
            generators,
        })
    }
}

/// W_d's generators of a set, 6 × m.
pub fn generators_of(set: &TubeSet) -> DMatrix<f64> {
    let d = &set.file().disturbance;
    let m = d.generators.first().map_or(0, |r| r.len());
    DMatrix::from_fn(6, m, |i, j| d.generators[i][j])
}

/// The outcome of one re-plan.
pub struct Replanned {
    /// The plan (`None`: no member applied and the plan in effect runs on for one more
    /// re-plan period, as the caller allowed).
    pub plan: Option<Plan>,
    /// The plan starts from a re-anchored ξ̄ := ξ because the member changed (or was first
    /// chosen).
    pub switched: bool,
    /// The member changed from another one (the first choice is not a switch).
    pub counted_switch: bool,
    /// No member applied: the plan in effect runs on, or the plan is the nearest member's from
    /// ξ; either way with no guarantee.
    pub no_member: bool,
}

/// The planner of one run.
pub enum Planner<'a> {
    /// One set's MPC.
    Single {
        /// Its controller.
        mpc: Box<Mpc>,
        /// The set.
        set: &'a TubeSet,
        /// Its W_d generators.
        generators: &'a DMatrix<f64>,
        /// Its monitor (a tube controller's; `None` for the nominal controller, u = ū).
        monitor: Option<Box<Monitor>>,
    },
    /// A scheduled family.
    Scheduled {
        /// The scheduler (its monitors watch the active member).
        scheduler: Box<Scheduler>,
        /// W_d's generators per member.
        generators: &'a [DMatrix<f64>],
        /// The member whose set applies while none is active (the one planned with).
        last: usize,
        /// Whether the monitors are fed (not for the untightened, nominal family).
        monitored: bool,
    },
}

impl<'a> Planner<'a> {
    /// One set's planner, with a monitor of those settings for a tube controller.
    pub fn single(
        set: &'a TubeSet,
        generators: &'a DMatrix<f64>,
        settings: &MpcSettings,
        monitor: Option<&MonitorSettings>,
    ) -> Result<Self, SimError> {
        let monitor = match monitor {
            Some(m) => Some(Box::new(
                Monitor::new(set, *m).map_err(|e| SimError::Set(e.to_string()))?,
            )),
            None => None,
        };
        Ok(Self::Single {
            mpc: Box::new(Mpc::new(set.clone(), settings.clone()).map_err(SimError::Mpc)?),
            set,
            generators,
            monitor,
        })
    }

    /// A family's planner: on the tightened members, monitored with those settings, or (with
    /// `None`) on the untightened ones for the nominal controller, unmonitored.
    pub fn scheduled(
        runs: &'a FamilyRuns,
        monitor: Option<&MonitorSettings>,
        settings: &MpcSettings,
    ) -> Result<Self, SimError> {
        let family = match monitor {
            Some(_) => &runs.family,
            None => &runs.untightened,
        };
        let mut scheduler =
            Scheduler::new(family.clone(), settings.clone()).map_err(SimError::Mpc)?;
        if let Some(m) = monitor {
            scheduler
                .set_monitor_settings(*m)
                .map_err(|e| SimError::Set(e.to_string()))?;
        }
        Ok(Self::Scheduled {
            scheduler: Box::new(scheduler),
            generators: &runs.generators,
            last: 0,
            monitored: monitor.is_some(),
        })
    }

    /// The active member (always `None` for a single set).
    pub fn member(&self) -> Option<usize> {
        match self {
            Self::Single { .. } => None,
            Self::Scheduled { scheduler, .. } => scheduler.current(),
        }
    }

    /// The set that applies now: the single one, the active member, or while none is active
    /// the one the plan was made with.
    pub fn set(&self) -> &TubeSet {
        match self {
            Self::Single { set, .. } => set,
            Self::Scheduled {
                scheduler, last, ..
            } => &scheduler.family().members()[scheduler.current().unwrap_or(*last)],
        }
    }

    /// Whether the monitor is fed.
    pub fn monitored(&self) -> bool {
        match self {
            Self::Single { monitor, .. } => monitor.is_some(),
            Self::Scheduled { monitored, .. } => *monitored,
        }
    }

    /// ξ − ξ̄ ∈ Z of the set that applies now (the monitor's test, and its cached answer).
    pub fn contains(&mut self, xi: &[f64; 6], xi_bar: &[f64; 6]) -> Result<bool, SimError> {
        let e: [f64; 6] = std::array::from_fn(|i| xi[i] - xi_bar[i]);
        let set_error = |e: String| SimError::Set(e);
        match self {
            Self::Single {
                monitor: Some(m), ..
            } => m.contains(&e).map_err(|e| set_error(e.to_string())),
            Self::Scheduled {
                scheduler,
                monitored: true,
                ..
            } => scheduler
                .monitor_mut()
                .contains(&e)
                .map_err(|e| set_error(e.to_string())),
            _ => self
                .set()
                .membership()
                .map_err(set_error)?
                .contains(&e)
                .map_err(set_error),
        }
    }

    /// Z's box ratio of e in the set that applies now.
    pub fn box_ratio(&self, e: &[f64; 6]) -> Result<f64, SimError> {
        Ok(self.set().membership().map_err(SimError::Set)?.box_ratio(e))
    }

    /// Feed the monitor with a step (`None` when it is not fed).
    pub fn observe(&mut self, o: &StepObservation) -> Result<Option<StepVerdict>, SimError> {
        let err = |e: tubesynth_runtime::monitor::MonitorError| SimError::Set(e.to_string());
        match self {
            Self::Single {
                monitor: Some(m), ..
            } => m.observe(o).map(Some).map_err(err),
            Self::Scheduled {
                scheduler,
                monitored: true,
                ..
            } => scheduler.observe(o).map(Some).map_err(err),
            _ => Ok(None),
        }
    }

    /// The monitors' counts (summed over a family's members), when fed.
    pub fn monitor_stats(&self) -> Option<MonitorStats> {
        match self {
            Self::Single {
                monitor: Some(m), ..
            } => Some(m.stats()),
            Self::Scheduled {
                scheduler,
                monitored: true,
                ..
            } => Some(scheduler.monitor_stats()),
            _ => None,
        }
    }

    /// W_d's generators of the set that applies now.
    pub fn generators(&self) -> &DMatrix<f64> {
        match self {
            Self::Single { generators, .. } => generators,
            Self::Scheduled {
                scheduler,
                generators,
                last,
                ..
            } => &generators[scheduler.current().unwrap_or(*last)],
        }
    }

    /// Track the reference speed `v` (m/s) from the next plan on.
    pub fn set_reference_speed(&mut self, v: f64) -> Result<(), SimError> {
        let r = Some([0.0, v, 0.0, 0.0, 0.0, 0.0]);
        match self {
            Self::Single { mpc, .. } => mpc.set_reference(r),
            Self::Scheduled { scheduler, .. } => scheduler.set_reference(r),
        }
        .map_err(SimError::Mpc)
    }

    /// Plan from `start` (the measured ξ, or ξ̄ of the plan in effect); a scheduled planner
    /// first picks the member for (ξ, μ̂) and re-anchors `start` := ξ on a switch. When no
    /// member applies, `bridge` lets the plan in effect run on (no plan is returned); without
    /// it the nearest member plans from ξ.
    #[allow(clippy::too_many_arguments)]
    pub fn replan(
        &mut self,
        xi: &[f64; 6],
        start: &mut [f64; 6],
        mu_hat: f64,
        bridge: bool,
        u_prev: &[f64; 3],
        obstacles: &[Obstacle],
        preview: &[f64],
    ) -> Result<Replanned, SimError> {
        match self {
            Self::Single { mpc, .. } => Ok(Replanned {
                plan: Some(
                    mpc.step(start, u_prev, obstacles, preview)
                        .map_err(SimError::Mpc)?,
                ),
                switched: false,
                counted_switch: false,
                no_member: false,
            }),
            Self::Scheduled {
                scheduler, last, ..
            } => {
                let s = scheduler
                    .step(xi, start, mu_hat, u_prev, obstacles, preview)
                    .map_err(SimError::Mpc)?;
                let (switched, counted_switch) = match s.schedule {
                    Schedule::Switched { from, .. } => (true, from.is_some()),
                    Schedule::Kept(_) | Schedule::NoMember => (false, false),
                };
                let plan = match s.plan {
                    Some(p) => Some(p),
                    // a short gap (μ̂ has just changed, or ξ is briefly outside every Ξ̄): the
                    // plan in effect, made by a member, bridges it
                    None if bridge => None,
                    None => {
                        // a longer one: keep driving on the nearest member, re-planned from ξ
                        *start = *xi;
                        let (j, p) = scheduler
                            .plan_without_member(xi, mu_hat, u_prev, obstacles, preview)
                            .map_err(SimError::Mpc)?;
                        *last = j;
                        Some(p)
                    }
                };
                if let Some(c) = scheduler.current() {
                    *last = c;
                }
                Ok(Replanned {
                    no_member: scheduler.current().is_none(),
                    plan,
                    switched,
                    counted_switch,
                })
            }
        }
    }
}
