//! Tube families (SPEC §14): one certified tube per cell of a (v̄, μ) grid, made from one
//! template vehicle file, indexed by a family file that a controller schedules at run time
//! (`tubesynth_runtime::family`).
//!
//! Member j is a tube for its own model (v̄_j, μ_j) and its own envelope, vx_p ∈ [v̄_j − Δ,
//! v̄_j + Δ] with Δ = step/2 + M. Neighbouring envelopes overlap by 2M, so the state can be
//! inside the next member's tightened envelope before it leaves the current one — the
//! precondition of a switch, which re-anchors the nominal state (docs/families.md).

mod build;
mod grid;

pub use build::{build_members, BuiltMember, Cell};
pub use grid::{member_name, member_vehicle, parse_mu, parse_speeds, DEFAULT_OVERLAP, MAX_CELLS};

use tubesynth_runtime::schema::{
    FamilyFile, FamilyGrid, FamilyMember, MemberStatus, FAMILY_FORMAT, FAMILY_VERSION,
};

/// Errors of a family build that stop it as a whole (a cell without a tube is not one).
#[derive(Debug, thiserror::Error)]
pub enum FamilyError {
    /// A bad grid.
    #[error("{0}")]
    Grid(String),
    /// Tuning a member could not run.
    #[error("{0}")]
    Tune(String),
}

/// How the members are made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamilySettings {
    /// The grid step in v̄, m/s.
    pub step: f64,
    /// The overlap M, m/s.
    pub overlap: f64,
    /// Keep the template's yaw-rate bound instead of μg/v̄.
    pub fixed_yaw_rate: bool,
    /// Tune every member with this budget.
    pub tune_budget: Option<usize>,
    /// The tuner's seed.
    pub seed: u64,
}

impl FamilySettings {
    /// Half-width Δ = step/2 + M of a member's vx_p envelope.
    pub fn delta(&self) -> f64 {
        self.step / 2.0 + self.overlap
    }

    /// A finite, non-negative overlap.
    pub fn validate(&self) -> Result<(), FamilyError> {
        if !(self.overlap.is_finite() && self.overlap >= 0.0) {
            return Err(FamilyError::Grid(format!(
                "--overlap must be a non-negative number of m/s, is {}",
                self.overlap
            )));
        }
        Ok(())
    }
}

/// The set file of a member, relative to the family file.
pub fn member_file(name: &str) -> String {
    format!("members/{name}.tube.json")
}

/// The family file of built cells.
pub fn family_file(
    template: &crate::vehicle::VehicleFile,
    speeds: &[f64],
    mu: &[f64],
    cells: &[Cell],
) -> FamilyFile {
    let members = cells
        .iter()
        .map(|c| match &c.outcome {
            Ok(m) => FamilyMember {
                v_nominal: c.v_nominal,
                mu: c.mu,
                vx_range: c.vx_range,
                file: Some(member_file(&m.vehicle.name)),
                status: MemberStatus::Certified,
                reason: None,
                margin: Some(m.margin),
                y_z: Some(m.y_z),
            },
            Err(reason) => FamilyMember {
                v_nominal: c.v_nominal,
                mu: c.mu,
                vx_range: c.vx_range,
                file: None,
                status: MemberStatus::Failed,
                reason: Some(reason.clone()),
                margin: None,
                y_z: None,
            },
        })
        .collect();
    FamilyFile {
        format: FAMILY_FORMAT.into(),
        version: FAMILY_VERSION,
        vehicle: template.name.clone(),
        template: template.clone(),
        grid: FamilyGrid {
            speeds: speeds.to_vec(),
            mu: mu.to_vec(),
        },
        members,
    }
}
