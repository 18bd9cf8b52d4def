//! Building the members: one certified tube per cell, in parallel (rayon), each verified before
//! it may be written; with `tune`, each member's weights are tuned first, seeded with those of a
//! neighbour that certified.

use super::grid::member_vehicle;
use super::{FamilyError, FamilySettings};
use crate::io::certified_set_file;
use crate::tune::{tune, TuneSettings};
use crate::vehicle::VehicleFile;
use rayon::prelude::*;
use tubesynth_runtime::schema::TubeFile;

/// A member that certified.
#[derive(Debug, Clone)]
pub struct BuiltMember {
    /// Its vehicle file (tuned weights when tuning).
    pub vehicle: VehicleFile,
    /// Its verified set file.
    pub set: TubeFile,
    /// κ*.
    pub margin: f64,
    /// y_Z, m.
    pub y_z: f64,
}

/// One cell's outcome.
#[derive(Debug, Clone)]
pub struct Cell {
    /// v̄, m/s.
    pub v_nominal: f64,
    /// μ.
    pub mu: f64,
    /// The member's vx_p range.
    pub vx_range: [f64; 2],
    /// The member, or synth's one-line reason.
    pub outcome: Result<BuiltMember, String>,
}

fn build_one(f: VehicleFile) -> Result<BuiltMember, String> {
    let (s, margin, set) = certified_set_file(&f, &mut |_| {}).map_err(|e| e.to_string())?;
    Ok(BuiltMember {
        vehicle: f,
        set,
        margin,
        y_z: s.tightened.y_z,
    })
}

/// Build every cell; `progress` is called once per finished cell (from several threads).
pub fn build_members(
    template: &VehicleFile,
    speeds: &[f64],
    mu: &[f64],
    settings: &FamilySettings,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Cell>, FamilyError> {
    let delta = settings.delta();
    let cell_file = |v: f64, m: f64| member_vehicle(template, v, m, delta, settings.fixed_yaw_rate);
    let cells: Vec<(f64, f64)> = speeds
        .iter()
        .flat_map(|&v| mu.iter().map(move |&m| (v, m)))
        .collect();
    let finish = |(v, m): (f64, f64), outcome| {
        progress();
        Cell {
            v_nominal: v,
            mu: m,
            vx_range: [v - delta, v + delta],
            outcome,
        }
    };
    let Some(budget) = settings.tune_budget else {
        return Ok(cells
            .into_par_iter()
            .map(|c| finish(c, build_one(cell_file(c.0, c.1))))
            .collect());
    };
    // tuned: speeds in order, each μ column seeded from the previous speed's member, or the
    // previous μ at the same speed; the tuner runs its own evaluations in parallel
    let mut out: Vec<Cell> = Vec::with_capacity(cells.len());
    for (i, &(v, m)) in cells.iter().enumerate() {
        let mut f = cell_file(v, m);
        let neighbour = [i.checked_sub(mu.len()), (i % mu.len() > 0).then(|| i - 1)]
            .into_iter()
            .flatten()
            .find_map(|j| out[j].outcome.as_ref().ok());
        if let Some(n) = neighbour {
            f.tube_gain = n.vehicle.tube_gain.clone();
        }
        let tuned = tune(
            &f,
            &TuneSettings {
                budget,
                seed: settings.seed,
                ..TuneSettings::default()
            },
            &|_| {},
        )
        .map_err(|e| FamilyError::Tune(format!("{}: {e}", f.name)))?;
        let outcome = if tuned.after.certifies() {
            f.tube_gain = tuned.after.gain.clone();
            build_one(f)
        } else {
            // the tuner's verdict is the more useful reason: the best any weights reached
            build_one(f.clone()).map_err(|e| format!("{e} (tuned: {})", tuned.after.verdict()))
        };
        out.push(finish((v, m), outcome));
    }
    Ok(out)
}
