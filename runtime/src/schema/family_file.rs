//! The tube family file (`NAME.family.ron`, `.json`): one certified tube per cell of a grid in
//! nominal speed v̄ and friction μ, made from one template vehicle file by `tubesynth family`.
//!
//! The members' set files live beside it (`members/<name>.tube.json`), each a complete tube set
//! file with its own certificate; the family file only indexes them. A cell without a tube is
//! listed with `status: failed` and the one-line reason, never dropped.

use super::header::{check_header, SchemaFile};
use super::{SchemaError, VehicleFile};
use serde::{Deserialize, Serialize};

/// The `format` field of a family file.
pub const FAMILY_FORMAT: &str = "tubesynth-family";
/// The version this build reads and writes.
pub const FAMILY_VERSION: u32 = 1;

/// The grid the family was built on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FamilyGrid {
    /// Nominal speeds v̄, m/s, increasing.
    pub speeds: Vec<f64>,
    /// Friction coefficients μ, increasing.
    pub mu: Vec<f64>,
}

/// Whether a cell has a tube.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MemberStatus {
    /// A set file that passed `verify`.
    Certified,
    /// No tube: see `reason`.
    Failed,
}

/// One cell of the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FamilyMember {
    /// v̄, m/s.
    pub v_nominal: f64,
    /// μ.
    pub mu: f64,
    /// The member's envelope in vx_p, [v̄ − Δ, v̄ + Δ], m/s.
    pub vx_range: [f64; 2],
    /// The set file, relative to the family file (`members/<name>.tube.json`); none if failed.
    pub file: Option<String>,
    /// Certified or failed.
    pub status: MemberStatus,
    /// Why there is no tube (synth's one-line message); none if certified.
    pub reason: Option<String>,
    /// κ* of the member's tube.
    pub margin: Option<f64>,
    /// y_Z of the member's tube, m.
    pub y_z: Option<f64>,
}

/// A family file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FamilyFile {
    /// Always [`FAMILY_FORMAT`].
    pub format: String,
    /// Always [`FAMILY_VERSION`].
    pub version: u32,
    /// The template's name.
    pub vehicle: String,
    /// The template vehicle record.
    pub template: VehicleFile,
    /// The grid.
    pub grid: FamilyGrid,
    /// One entry per cell, speeds outer, μ inner.
    pub members: Vec<FamilyMember>,
}

fn increasing(field: &'static str, xs: &[f64]) -> Result<(), SchemaError> {
    if xs.is_empty() || xs.iter().any(|x| !x.is_finite() || *x <= 0.0) {
        return Err(SchemaError::invalid(
            field,
            "must be a non-empty list of positive numbers",
        ));
    }
    if xs.windows(2).any(|w| w[1] <= w[0]) {
        return Err(SchemaError::invalid(field, "must be increasing"));
    }
    Ok(())
}

impl SchemaFile for FamilyFile {
    fn validate(&self) -> Result<(), SchemaError> {
        check_header(&self.format, self.version, FAMILY_FORMAT, FAMILY_VERSION)?;
        increasing("grid.speeds", &self.grid.speeds)?;
        increasing("grid.mu", &self.grid.mu)?;
        let cells = self.grid.speeds.len() * self.grid.mu.len();
        if self.members.len() != cells {
            return Err(SchemaError::invalid(
                "members",
                format!(
                    "has {} entries, the grid has {cells} cells",
                    self.members.len()
                ),
            ));
        }
        for (i, m) in self.members.iter().enumerate() {
            let (v, mu) = (
                self.grid.speeds[i / self.grid.mu.len()],
                self.grid.mu[i % self.grid.mu.len()],
            );
            let field = "members";
            if m.v_nominal != v || m.mu != mu {
                return Err(SchemaError::invalid(
                    field,
                    format!(
                        "entry {i} is (v̄ {}, μ {}), the grid's cell is (v̄ {v}, μ {mu})",
                        m.v_nominal, m.mu
                    ),
                ));
            }
            let [lo, hi] = m.vx_range;
            if !(lo.is_finite() && hi.is_finite() && lo < v && v < hi) {
                return Err(SchemaError::invalid(
                    field,
                    format!("entry {i}: vx_range [{lo}, {hi}] must contain v̄ = {v}"),
                ));
            }
            match m.status {
                MemberStatus::Certified if m.file.is_none() => {
                    return Err(SchemaError::invalid(
                        field,
                        format!("entry {i} is certified but names no set file"),
                    ))
                }
                MemberStatus::Failed if m.reason.is_none() => {
                    return Err(SchemaError::invalid(
                        field,
                        format!("entry {i} failed but gives no reason"),
                    ))
                }
                _ => {}
            }
            if let Some(f) = &m.file {
                if f.contains("..") || f.starts_with('/') || f.contains('\\') {
                    return Err(SchemaError::invalid(
                        field,
                        format!("entry {i}: set file {f:?} must lie below the family file"),
                    ));
                }
            }
        }
        Ok(())
    }
}
