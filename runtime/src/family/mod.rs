//! Tube families at run time: the certified members of a family file, each checked as
//! [`TubeSet::load`] checks a set file, and the rule that picks the member a state and a friction
//! estimate call for (docs/families.md).
//!
//! **Selection.** Member k applies to (ξ, μ̂) when
//!
//! 1. its μ_k is the largest μ of the grid not above μ̂ (see below), and
//! 2. for a member to be entered: ξ lies in its tightened envelope Ξ̄_k, with the vx_p rows
//!    pulled in by [`ENTRY_MARGIN`]; for the current member to be kept: vx_p is still within
//!    its envelope's range [v̄ − Δ, v̄ + Δ], and no member that can be entered has its v̄
//!    nearer vx_p by more than [`SWITCH_HYSTERESIS`].
//!
//! Entry is what a switch needs: the switch re-anchors ξ̄ := ξ, so the new member's guarantee
//! restarts exactly when its nominal plan starts in Ξ̄_k. Keeping is weaker on purpose, because
//! while a member is active the true state is ξ̄ ⊕ Z around a nominal ξ̄ ∈ Ξ̄, which may lie
//! outside Ξ̄ but inside Ξ; what the member's model needs is vx_p inside the range its J̄ was
//! bounded over. Among several members to enter, the one whose v̄ is nearest vx_p wins.
//!
//! **Why "nearer by more than a margin", not "until the range ends".** While member k's tube
//! holds, vx_p never leaves [v̄_k − Δ, v̄_k + Δ]: the plan keeps ξ̄ in Ξ̄_k, whose vx_p rows are
//! the range pulled in by Z's half-width, and e ∈ Z covers the rest. A rule that kept k until
//! vx_p left its range would therefore never switch while the guarantee holds, and a driver's
//! speed change would stall at the edge of the first member. Switching to the nearer member is
//! what lets the speed move on; the margin is the hysteresis, so that a state halfway between
//! two v̄ does not switch back and forth. It needs the overlap: with grid step h and overlap M,
//! the plan reaches v̄_k + h/2 + M − z_vx, and the switch happens at v̄_k + h/2 +
//! SWITCH_HYSTERESIS/2, so SWITCH_HYSTERESIS < 2(M − z_vx) (0.25 < 2(0.5 − 0.17) for the
//! paper's car).
//!
//! **Why the largest μ not above μ̂.** In this model the inputs are force ratios β = F/(μ F_z):
//! the nominal plan's forces, its tyre bounds and the yaw-rate bound μg/v̄ all scale with the μ
//! the member assumes. A member built for μ_k ≤ μ̂ asks the road for at most what μ̂ says it can
//! give. One built for μ_k > μ̂ would plan turns the road may not carry, a model error the tube
//! does not bound. The difference μ̂ − μ_k, and any error in μ̂ itself, enter as model error: they
//! are covered only as far as the member's W covers them (the paper's W is said to cover
//! |Δμ| ≤ 0.2). Nothing more is claimed. μ̂ below every member's μ selects nothing.

mod scheduler;

pub use scheduler::{Schedule, ScheduledPlan, Scheduler};

use crate::schema::{FamilyFile, MemberStatus, SchemaError, SchemaFile};
use crate::TubeSet;
use std::path::Path;

/// How far inside a new member's tightened vx_p bounds a state must be to enter it, m/s.
pub const ENTRY_MARGIN: f64 = 0.1;
/// A valid current member is left for one whose v̄ is nearer vx_p by more than this, m/s.
pub const SWITCH_HYSTERESIS: f64 = 0.25;
/// Parameters of two members may differ by this relative amount and still count as the same
/// vehicle (they are copied from one template, so they agree exactly unless edited).
const SAME_VEHICLE_REL: f64 = 1e-12;

/// The index of a member in [`TubeFamily::members`].
pub type MemberId = usize;

/// The checked members of a family file.
#[derive(Debug, Clone)]
pub struct TubeFamily {
    file: FamilyFile,
    members: Vec<TubeSet>,
    /// v̄ and μ of each member.
    cells: Vec<(f64, f64)>,
    /// The envelope's vx_p range of each member.
    vx_ranges: Vec<[f64; 2]>,
}

fn vx_bounds(set: &TubeSet) -> (f64, f64) {
    let (a, b) = (set.state_a(), set.state_b());
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..a.nrows() {
        let only_vx = (0..6).all(|j| j == 1 || a[(i, j)] == 0.0);
        if only_vx && a[(i, 1)] > 0.0 {
            hi = hi.min(b[i] / a[(i, 1)]);
        } else if only_vx && a[(i, 1)] < 0.0 {
            lo = lo.max(b[i] / a[(i, 1)]);
        }
    }
    (lo, hi)
}

impl TubeFamily {
    /// Load a family file and every certified member through [`TubeSet::load`]. The members
    /// must share the state and input layout and the vehicle, apart from μ; a failed cell is
    /// kept in the file but has no member.
    pub fn load(path: &Path) -> Result<Self, SchemaError> {
        let file = FamilyFile::load(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let (mut members, mut cells, mut vx_ranges) = (Vec::new(), Vec::new(), Vec::new());
        for (i, m) in file.members.iter().enumerate() {
            if m.status != MemberStatus::Certified {
                continue;
            }
            let rel = m.file.as_deref().unwrap_or_default();
            let set = TubeSet::load(&dir.join(rel)).map_err(|e| {
                SchemaError::invalid(format!("members[{i}] ({rel})"), e.to_string())
            })?;
            let model = &set.file().model;
            if model.v_nominal != m.v_nominal || model.mu != m.mu {
                return Err(SchemaError::invalid(
                    format!("members[{i}] ({rel})"),
                    format!(
                        "the set file is for v̄ {} and μ {}, the family lists v̄ {} and μ {}",
                        model.v_nominal, model.mu, m.v_nominal, m.mu
                    ),
                ));
            }
            if let Some(first) = members.first() {
                same_layout(first, &set)
                    .map_err(|p| SchemaError::invalid(format!("members[{i}] ({rel})"), p))?;
            }
            cells.push((m.v_nominal, m.mu));
            vx_ranges.push(m.vx_range);
            members.push(set);
        }
        if members.is_empty() {
            return Err(SchemaError::invalid(
                "members",
                "no member is certified: the family has nothing to schedule",
            ));
        }
        Ok(Self {
            file,
            members,
            cells,
            vx_ranges,
        })
    }

    /// The family file.
    pub fn file(&self) -> &FamilyFile {
        &self.file
    }

    /// The checked members.
    pub fn members(&self) -> &[TubeSet] {
        &self.members
    }

    /// v̄ and μ of member `id`.
    pub fn cell(&self, id: MemberId) -> (f64, f64) {
        self.cells[id]
    }

    /// The μ the rule picks for an estimate: the largest member μ not above μ̂.
    pub fn mu_for(&self, mu_hat: f64) -> Option<f64> {
        self.cells
            .iter()
            .map(|c| c.1)
            .filter(|&m| m <= mu_hat)
            .fold(None, |best: Option<f64>, m| {
                Some(best.map_or(m, |b| b.max(m)))
            })
    }

    /// The member for state ξ and estimate μ̂, staying with `current` while it still applies
    /// (the rule above); `None` when nothing applies.
    pub fn select(
        &self,
        xi: &[f64; 6],
        mu_hat: f64,
        current: Option<MemberId>,
    ) -> Option<MemberId> {
        let mu = self.mu_for(mu_hat)?;
        let inside = |id: MemberId, margin: f64| {
            let set = &self.members[id];
            let x = nalgebra::DVector::from_column_slice(xi);
            let slack = set.state_b() - set.state_a() * &x;
            let (lo, hi) = vx_bounds(set);
            slack.iter().all(|&s| s >= 0.0) && xi[1] >= lo + margin && xi[1] <= hi - margin
        };
        let distance = |id: MemberId| (self.cells[id].0 - xi[1]).abs();
        let entry = (0..self.members.len())
            .filter(|&id| self.cells[id].1 == mu && inside(id, ENTRY_MARGIN))
            .min_by(|&a, &b| distance(a).total_cmp(&distance(b)));
        if let Some(c) = current.filter(|&c| c < self.members.len()) {
            let [lo, hi] = self.vx_ranges[c];
            let valid = self.cells[c].1 == mu && xi[1] >= lo && xi[1] <= hi;
            let nearer = entry.filter(|&j| distance(j) + SWITCH_HYSTERESIS < distance(c));
            if valid && nearer.is_none() {
                return Some(c);
            }
        }
        entry
    }

    /// The member a caller can plan with when [`TubeFamily::select`] finds none: the one of the
    /// μ that μ̂ calls for (the smallest μ when μ̂ is below them all) whose v̄ is nearest vx_p.
    /// Nothing is guaranteed for it: ξ may lie outside its envelope, which is why the rule
    /// refused it.
    pub fn nearest(&self, xi: &[f64; 6], mu_hat: f64) -> MemberId {
        let lowest = self.cells.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
        let mu = self.mu_for(mu_hat).unwrap_or(lowest);
        let distance = |id: MemberId| (self.cells[id].0 - xi[1]).abs();
        (0..self.members.len())
            .filter(|&id| self.cells[id].1 == mu)
            .min_by(|&a, &b| distance(a).total_cmp(&distance(b)))
            .unwrap_or(0)
    }

    /// The same members with their untightened constraints and s_Z = y_Z = 0, for a scheduled
    /// nominal controller (u = ū, no tube) to compare against.
    pub fn untightened(&self) -> Self {
        Self {
            file: self.file.clone(),
            members: self
                .members
                .iter()
                .map(TubeSet::nominal_untightened)
                .collect(),
            cells: self.cells.clone(),
            vx_ranges: self.vx_ranges.clone(),
        }
    }
}

fn same_layout(a: &TubeSet, b: &TubeSet) -> Result<(), String> {
    let (ma, mb) = (&a.file().model, &b.file().model);
    if ma.state_names != mb.state_names || ma.input_names != mb.input_names {
        return Err("its state or input layout differs from the first member's".into());
    }
    let close = |x: f64, y: f64| (x - y).abs() <= SAME_VEHICLE_REL * x.abs().max(y.abs());
    for (name, x, y) in [
        ("mass", ma.mass, mb.mass),
        ("yaw_inertia", ma.yaw_inertia, mb.yaw_inertia),
        ("a", ma.a, mb.a),
        ("b", ma.b, mb.b),
        (
            "cornering_stiffness",
            ma.cornering_stiffness,
            mb.cornering_stiffness,
        ),
        ("ts", ma.ts, mb.ts),
    ] {
        if !close(x, y) {
            return Err(format!(
                "its {name} is {y}, the first member's is {x}: members may differ only in v̄ and μ"
            ));
        }
    }
    Ok(())
}
