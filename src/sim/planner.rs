//! What plans in a run: one tube set's MPC, or a family's [`Scheduler`] that picks a member per
//! re-plan (docs/families.md). Both answer the same questions for the loop: the plan from a
//! re-plan state, and the set whose K, Z, Ξ̄ and Ū apply now.

use super::containment::Containment;
use super::SimError;
use nalgebra::DMatrix;
use tubesynth_runtime::family::{Schedule, Scheduler, TubeFamily};
use tubesynth_runtime::{Mpc, MpcSettings, Obstacle, Plan, TubeSet};

/// A family prepared for runs: the members, the same members untightened (for the scheduled
/// nominal controller), each member's exact Z test and its disturbance generators.
pub struct FamilyRuns {
    /// The certified members.
    pub family: TubeFamily,
    /// The same members with the untightened constraints.
    pub untightened: TubeFamily,
    /// e ∈ Z_j per member.
    pub containments: Vec<Containment>,
    /// W_d's generators per member (6 × m): w_d = G_j λ with λ ∈ [−1, 1]^m.
    pub generators: Vec<DMatrix<f64>>,
}

impl FamilyRuns {
    /// Prepare `family`; its members' W must have `m` generators, as the single set's has.
    pub fn new(family: TubeFamily, m: usize) -> Result<Self, SimError> {
        let mut containments = Vec::new();
        let mut generators = Vec::new();
        for set in family.members() {
            containments.push(Containment::new(set).map_err(SimError::Set)?);
            let g = generators_of(set);
            if g.ncols() != m {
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
            containments,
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
        /// Its Z.
        containment: &'a Containment,
        /// Its W_d generators.
        generators: &'a DMatrix<f64>,
    },
    /// A scheduled family.
    Scheduled {
        /// The scheduler.
        scheduler: Box<Scheduler>,
        /// Z_j per member.
        containments: &'a [Containment],
        /// W_d's generators per member.
        generators: &'a [DMatrix<f64>],
        /// The member whose set applies while none is active (the one planned with).
        last: usize,
    },
}

impl<'a> Planner<'a> {
    /// One set's planner.
    pub fn single(
        set: &'a TubeSet,
        containment: &'a Containment,
        generators: &'a DMatrix<f64>,
        settings: &MpcSettings,
    ) -> Result<Self, SimError> {
        Ok(Self::Single {
            mpc: Box::new(Mpc::new(set.clone(), settings.clone()).map_err(SimError::Mpc)?),
            set,
            containment,
            generators,
        })
    }

    /// A family's planner, on the tightened members or (`untightened`) on the nominal ones.
    pub fn scheduled(
        runs: &'a FamilyRuns,
        untightened: bool,
        settings: &MpcSettings,
    ) -> Result<Self, SimError> {
        let family = if untightened {
            &runs.untightened
        } else {
            &runs.family
        };
        Ok(Self::Scheduled {
            scheduler: Box::new(
                Scheduler::new(family.clone(), settings.clone()).map_err(SimError::Mpc)?,
            ),
            containments: &runs.containments,
            generators: &runs.generators,
            last: 0,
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

    /// Z of the set that applies now.
    pub fn containment(&self) -> &Containment {
        match self {
            Self::Single { containment, .. } => containment,
            Self::Scheduled {
                scheduler,
                containments,
                last,
                ..
            } => &containments[scheduler.current().unwrap_or(*last)],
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
