//! The largest error set the tube's promise survives: the maximal RPI set of the vehicle's
//! error dynamics, per block, against the tube Z.
//!
//! # What is sound, and why
//!
//! The error e = ξ − ξ̄ obeys e⁺ = A_K e + Γ(g(ξ) − g(ξ̄)) + w. The tube bounds the nonlinear
//! term by a box B(r̄) for ξ, ξ̄ ∈ Ξ and |e| ≤ r̄ componentwise; the certified block Z_b is RPI
//! for the *linear* system e⁺ = A_K,b e + w̃, w̃ ∈ W̃_b ⊇ W_d,b ⊕ B_b(r̄). Any set O ⊆ {|e| ≤ r̄}
//! that is RPI for that linear system is RPI for the nonlinear error as well, by the same
//! argument as for Z. What makes the nominal's tightening Ξ̄ = Ξ ⊖ Z, Ū = U ⊖ KZ and the
//! obstacle widths s_Z, y_Z keep their promise is not e ∈ Z but only
//!
//! ```text
//! aᵀe ≤ h_Z(a)   for every row a of Ξ, every ±Kⱼ (the inputs), ±e_s and ±e_y (the obstacles),
//! ```
//!
//! since then ξ̄ ∈ Ξ̄ gives aᵀξ ≤ b. Blocks do not share a row (A_K, Γ, W_d and K are
//! block-diagonal, the slip row is lateral); a row that spanned blocks is split into its
//! block parts a_b with offsets h_{Z_b}(a_b), whose sum is h_Z(a). So per block
//!
//! ```text
//! E_b = { e : |e| ≤ r̄_b,  a_bᵀ e ≤ h_{Z_b}(a_b)(1 + CERT_MARGIN) for every row a },
//! ```
//!
//! the offsets enlarged as the tightening enlarges them, and the maximal RPI set O_b of
//! (A_K,b, W̃_b) in E_b is the largest set of errors from which every constraint stays met
//! for ever under the tube's premise. Z_b ⊆ E_b and Z_b is RPI, so Z_b ⊆ O_b; that inclusion
//! is checked here by Z_b's exact support function on O_b's rows.
//!
//! E_b contains the box rows ±e_i ≤ h_{Z_b}(e_i) of every state (the envelope box, s and e_y),
//! so O_b lies in Z_b's box hull: the gain over Z is at most box-hull volume over Z volume.
//! `docs/invariant.md` records the measured sizes and what they mean for the runtime.

use super::{
    compute, InvariantError, InvariantOutcome, InvariantSettings, Kind, Problem, Progress,
};
use crate::polytope::{HRep, Polytope, VolumeBracket, Zonotope, ZonotopeLimits};
use crate::tube::{Synthesis, CERT_MARGIN};
use nalgebra::{DMatrix, DVector};

/// Generator subsets (each one dot product) the volume of Z_b may cost before it is bracketed:
/// enough for the paper car's lateral block exactly, C(584, 4) = 4.8·10⁹.
pub const VOLUME_BUDGET: u128 = 10_000_000_000;

/// One block's maximal RPI error set against its tube.
#[derive(Debug, Clone)]
pub struct RecoveryBlock {
    /// The block's name.
    pub name: &'static str,
    /// Its states (indices into ξ).
    pub states: Vec<usize>,
    /// The constraint set E_b (rows as built, before redundancy removal).
    pub constraints: HRep,
    /// The outcome of the maximal RPI computation in E_b.
    pub outcome: InvariantOutcome,
    /// min over O_b's rows of bᵢ − h_{Z_b}(aᵢ) (≥ 0: Z_b ⊆ O_b; scaled like the rows).
    pub z_inclusion_slack: f64,
    /// Volume of O_b (exact, from its vertices).
    pub volume: f64,
    /// Volume of Z_b, exact or bracketed.
    pub z_volume: VolumeBracket,
    /// Volume of Z_b's box hull.
    pub box_volume: f64,
    /// Box-hull half-widths of O_b, per state of the block.
    pub radii: DVector<f64>,
    /// Box-hull half-widths of Z_b.
    pub z_radii: DVector<f64>,
}

impl RecoveryBlock {
    /// vol O_b / vol Z_b as a bracket (lower, upper).
    pub fn volume_ratio(&self) -> (f64, f64) {
        (
            self.volume / self.z_volume.upper,
            self.volume / self.z_volume.lower,
        )
    }
}

fn restrict(a: &DVector<f64>, states: &[usize]) -> DVector<f64> {
    DVector::from_fn(states.len(), |i, _| a[states[i]])
}

/// The six-state directions whose tube support the tightening spends: the rows of Ξ (the
/// envelope box and the slip rows), ±e_i for every state (s_Z, y_Z and the box), ±Kⱼ.
fn spent_directions(syn: &Synthesis) -> Vec<DVector<f64>> {
    let mut dirs: Vec<DVector<f64>> = syn
        .tightened
        .state_rows
        .iter()
        .map(|r| DVector::from_column_slice(&r.a))
        .collect();
    for i in 0..6 {
        let e = DVector::from_fn(6, |j, _| if i == j { 1.0 } else { 0.0 });
        dirs.push(-&e);
        dirs.push(e);
    }
    let k = &syn.design.k;
    for j in 0..k.nrows() {
        let kj = k.row(j).transpose();
        dirs.push(-&kj);
        dirs.push(kj);
    }
    dirs
}

/// E_b: the box |e| ≤ r̄_b and the spent directions restricted to the block at Z_b's support.
fn block_constraints(
    syn: &Synthesis,
    states: &[usize],
    z: &Zonotope,
) -> Result<HRep, InvariantError> {
    let nb = states.len();
    let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
    for (i, &s) in states.iter().enumerate() {
        let e = DVector::from_fn(nb, |j, _| if i == j { 1.0 } else { 0.0 });
        let r = syn.tube.r_bar[s];
        rows.push((-&e, r));
        rows.push((e, r));
    }
    for d in spent_directions(syn) {
        let db = restrict(&d, states);
        let norm = db.norm();
        if norm == 0.0 {
            continue;
        }
        let db = db / norm;
        let h = z.support(&db)?.0 * (1.0 + CERT_MARGIN);
        rows.push((db, h));
    }
    let a = DMatrix::from_fn(rows.len(), nb, |i, j| rows[i].0[j]);
    let b = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
    Ok(HRep::new(a, b)?)
}

/// The maximal RPI error set of every block of a synthesis, against its tube Z_b.
/// `volume_budget` bounds the cost of Z_b's volume ([`VOLUME_BUDGET`] measures it exactly for
/// the paper's car; a smaller one brackets it).
pub fn recovery_sets(
    syn: &Synthesis,
    settings: &InvariantSettings,
    volume_budget: u128,
) -> Result<Vec<RecoveryBlock>, InvariantError> {
    let mut out = Vec::new();
    for block in &syn.tube.blocks {
        let states = &block.states;
        let nb = states.len();
        let ak = DMatrix::from_fn(nb, nb, |i, j| syn.design.ak[(states[i], states[j])]);
        let wt = Zonotope::new(DVector::zeros(nb), block.w_tilde.clone())?
            .to_polytope(&ZonotopeLimits::default())?;
        let constraints = block_constraints(syn, states, &block.z)?;
        let problem = Problem {
            kind: Kind::MrpiMax,
            a: ak,
            b: None,
            k: None,
            x: Polytope::from_hrep(constraints.clone()),
            u: None,
            w: Some(wt),
            target: None,
            steps: 0,
        };
        let outcome = compute(&problem, settings, &mut |_: Progress| {})?;
        let set = outcome
            .set
            .as_ref()
            .filter(|_| outcome.invariant)
            .ok_or_else(|| {
                InvariantError::input(
                    "W",
                    format!(
                        "tube block {}: no certified maximal RPI error set ({})",
                        block.name, outcome.note
                    ),
                )
            })?;
        let h = set.hrep()?;
        let z_support = block.z.support_rows(&h.a)?;
        let z_inclusion_slack = (0..h.n_ineq())
            .map(|i| h.b[i] - z_support[i])
            .fold(f64::INFINITY, f64::min);
        let (lo, hi) = set.box_hull()?;
        let z_radii = block.z.interval_radius();
        let box_volume = z_radii.iter().map(|r| 2.0 * r).product();
        out.push(RecoveryBlock {
            name: block.name,
            states: states.clone(),
            constraints,
            z_inclusion_slack,
            volume: set.volume()?,
            z_volume: block.z.volume_bracket(volume_budget)?,
            box_volume,
            radii: (hi - lo) / 2.0,
            z_radii,
            outcome,
        });
    }
    Ok(out)
}
