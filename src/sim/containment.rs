//! Exact membership e ∈ Z for the closed loop's tube-containment figure (SPEC §11: the box
//! radii or an H outer bound are only necessary conditions and miss real exits).
//!
//! Z is the product of its blocks' zonotopes. Per block, three tests in order of cost:
//! outside the box hull → out (exact: the hull is tight per axis); inside the inscribed box
//! t*·R (found once, from the LP margins of the box's 2ⁿ vertices; a box is the hull of its
//! vertices, so it lies in Z when they do) → in; otherwise the membership LP
//! min ‖λ‖∞ s.t. c + Gλ = e, in when its value is ≤ 1 + [`MEMBERSHIP_TOL`].

use crate::polytope::Zonotope;
use nalgebra::{DMatrix, DVector};
use tubesynth_runtime::TubeSet;

/// Relative tolerance on the LP margin (the LP is solved to about 1e-9).
pub const MEMBERSHIP_TOL: f64 = 1e-9;

/// The inscribed box is shrunk by this factor below the LP's value, so that LP error can
/// never turn an outside point into an "inside" verdict.
const INNER_SAFETY: f64 = 1.0 - 1e-6;

struct Block {
    states: Vec<usize>,
    z: Zonotope,
    radius: DVector<f64>,
    inner: f64,
}

/// Z, ready for many membership queries.
pub struct Containment {
    blocks: Vec<Block>,
}

impl Containment {
    /// From a set file's tube blocks.
    pub fn new(set: &TubeSet) -> Result<Self, String> {
        let mut blocks = Vec::new();
        for b in &set.file().tube.blocks {
            let n = b.states.len();
            let m = b.generators.first().map_or(0, |r| r.len());
            let g = DMatrix::from_fn(n, m, |i, j| b.generators[i][j]);
            let z = Zonotope::new(DVector::from_column_slice(&b.center), g)
                .map_err(|e| format!("tube block {}: {e}", b.name))?;
            let radius = z.interval_radius();
            let mut worst = 0.0f64;
            for corner in 0..(1usize << n) {
                let v = DVector::from_fn(n, |i, _| {
                    let sign = if corner >> i & 1 == 1 { 1.0 } else { -1.0 };
                    b.center[i] + sign * radius[i]
                });
                let margin = z
                    .membership_margin(&v)
                    .map_err(|e| format!("tube block {}: {e}", b.name))?
                    .unwrap_or(f64::INFINITY);
                worst = worst.max(margin);
            }
            let inner = if worst.is_finite() && worst > 0.0 {
                INNER_SAFETY / worst
            } else {
                0.0
            };
            blocks.push(Block {
                states: b.states.clone(),
                z,
                radius,
                inner,
            });
        }
        Ok(Self { blocks })
    }

    /// The scale t* of the largest box t*·R inside each block (R: the box hull's radii).
    pub fn inner_scales(&self) -> Vec<f64> {
        self.blocks.iter().map(|b| b.inner).collect()
    }

    /// max_i |e_i − c_i| / R_i over every state of every block: how far across Z's box hull
    /// the error reaches (> 1: outside Z; ≤ 1 is necessary, not sufficient, for e ∈ Z).
    pub fn box_ratio(&self, e: &[f64; 6]) -> f64 {
        let mut worst = 0.0f64;
        for b in &self.blocks {
            for (i, &s) in b.states.iter().enumerate() {
                if b.radius[i] > 0.0 {
                    worst = worst.max((e[s] - b.z.center()[i]).abs() / b.radius[i]);
                }
            }
        }
        worst
    }

    /// Is the error e = ξ − ξ̄ in Z?
    pub fn contains(&self, e: &[f64; 6]) -> Result<bool, String> {
        for b in &self.blocks {
            let c = b.z.center();
            let d: Vec<f64> = b
                .states
                .iter()
                .enumerate()
                .map(|(i, &s)| e[s] - c[i])
                .collect();
            if d.iter()
                .zip(b.radius.iter())
                .any(|(x, r)| x.abs() > *r * (1.0 + MEMBERSHIP_TOL))
            {
                return Ok(false);
            }
            if d.iter()
                .zip(b.radius.iter())
                .all(|(x, r)| x.abs() <= b.inner * r)
            {
                continue;
            }
            let x = DVector::from_fn(d.len(), |i, _| e[b.states[i]]);
            let margin = b.z.membership_margin(&x).map_err(|e| e.to_string())?;
            if !margin.is_some_and(|t| t <= 1.0 + MEMBERSHIP_TOL) {
                return Ok(false);
            }
        }
        Ok(true)
    }
}
