//! The disturbance set W of a vehicle file, and the discrete W_d the engine and the certificate
//! use (SPEC §6, §15).
//!
//! Three readings, each a zonotope W_d = G [−1, 1]^m:
//!
//! * `PerStep(w)`: |w_k| ≤ w per step, G = diag(w) — the paper's box;
//! * `Rate(w)`: a constant continuous-time disturbance |w| ≤ w over each step, entering like g,
//!   G = Γ diag(w) — a parallelotope whose box hull is |Γ| w;
//! * `Zonotope(generators)`: G given column by column (one generator per entry, in state
//!   order), for example the parallelotope `tubesynth identify` fits to the residuals' principal
//!   axes.
//!
//! **Blocks.** The engine works per block of the gain (lateral, longitudinal). A generator with
//! entries in both blocks is split into one column per block: W ⊆ proj_lat W × proj_lon W, so
//! the split set contains W and is what the tube is certified for (sound; it is larger only
//! when a generator couples the blocks). `PerStep` and `Rate` never couple them (Γ is
//! block-diagonal), and the split changes nothing. The box hull is the same before and after.

use nalgebra::{DMatrix, DVector, SMatrix};
use serde::{Deserialize, Serialize};

/// The most generators a `Zonotope` disturbance may have: the certificate enumerates the
/// facets of W̃ (C(m, n − 1) candidate normals), which stays small far beyond this.
pub const MAX_W_GENERATORS: usize = 64;

/// How the disturbance is given (SPEC §6, §15).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Disturbance {
    /// |w_k| ≤ w_max per step: W_d is the box itself.
    PerStep(Vec<f64>),
    /// A constant continuous-time disturbance |w| ≤ w_max over each step: W_d = Γ W.
    Rate(Vec<f64>),
    /// W_d = G [−1, 1]^m with the generators G given one per entry (6 numbers each, in state
    /// order), per step.
    Zonotope {
        /// The generators, one per entry.
        generators: Vec<Vec<f64>>,
    },
}

/// The reading of a disturbance, as set files name it (`disturbance.reading`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reading {
    /// `PerStep`.
    PerStep,
    /// `Rate`.
    Rate,
    /// `Zonotope`.
    Zonotope,
}

impl Reading {
    /// The name in set files.
    pub fn name(self) -> &'static str {
        match self {
            Self::PerStep => "PerStep",
            Self::Rate => "Rate",
            Self::Zonotope => "Zonotope",
        }
    }

    /// The reading named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::PerStep, Self::Rate, Self::Zonotope]
            .into_iter()
            .find(|r| r.name() == name)
    }
}

/// W_d as the engine and the certificate use it.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteDisturbance {
    /// The reading.
    pub reading: Reading,
    /// `PerStep`, `Rate`: the file's w_max; `Zonotope`: the box-hull half-widths of W.
    pub w_max: DVector<f64>,
    /// G (6 × m) with W_d = G [−1, 1]^m, split by blocks, zero columns dropped (a `PerStep` or
    /// `Rate` W keeps its six columns, zero ones included, as set files have always stored it).
    pub generators: DMatrix<f64>,
}

impl Disturbance {
    /// The reading.
    pub fn reading(&self) -> Reading {
        match self {
            Self::PerStep(_) => Reading::PerStep,
            Self::Rate(_) => Reading::Rate,
            Self::Zonotope { .. } => Reading::Zonotope,
        }
    }

    /// The generators as given, G (6 × m), before any split: diag(w) for a box, Γ diag(w) for
    /// a rate.
    pub fn given_generators(&self, gamma: &SMatrix<f64, 6, 6>) -> DMatrix<f64> {
        match self {
            Self::PerStep(w) => DMatrix::from_diagonal(&DVector::from_column_slice(w)),
            Self::Rate(w) => {
                DMatrix::from_fn(6, 6, |i, j| gamma[(i, j)]) * DMatrix::from_diagonal(&w_vec(w))
            }
            Self::Zonotope { generators } => {
                DMatrix::from_fn(6, generators.len(), |i, j| generators[j][i])
            }
        }
    }

    /// W_d for the gain's `blocks` (state index sets partitioning 0..6), with `gamma` = Γ of the
    /// file's own model.
    pub fn discrete(&self, gamma: &SMatrix<f64, 6, 6>, blocks: &[&[usize]]) -> DiscreteDisturbance {
        let given = self.given_generators(gamma);
        let (w_max, generators) = match self {
            Self::PerStep(w) | Self::Rate(w) => (w_vec(w), given),
            Self::Zonotope { .. } => (given.abs().column_sum(), split_by_blocks(&given, blocks)),
        };
        DiscreteDisturbance {
            reading: self.reading(),
            w_max,
            generators,
        }
    }

    /// The same W scaled by κ.
    pub fn scaled(&self, kappa: f64) -> Self {
        let s = |w: &[f64]| w.iter().map(|x| x * kappa).collect();
        match self {
            Self::PerStep(w) => Self::PerStep(s(w)),
            Self::Rate(w) => Self::Rate(s(w)),
            Self::Zonotope { generators } => Self::Zonotope {
                generators: generators.iter().map(|g| s(g)).collect(),
            },
        }
    }

    /// Range checks, as (message); the field is `disturbance`.
    pub fn check(&self) -> Result<(), String> {
        let state = |i: usize| crate::model::STATE_NAMES[i];
        match self {
            Self::PerStep(w) | Self::Rate(w) => {
                if w.len() != 6 {
                    return Err(format!(
                        "disturbance: needs 6 entries (one per state), has {}",
                        w.len()
                    ));
                }
                if let Some(i) = w.iter().position(|x| !x.is_finite() || *x < 0.0) {
                    return Err(format!(
                        "disturbance: entry {i} ({}) must be finite and non-negative, is {}",
                        state(i),
                        w[i]
                    ));
                }
            }
            Self::Zonotope { generators } => {
                if generators.is_empty() || generators.len() > MAX_W_GENERATORS {
                    return Err(format!(
                        "disturbance: a zonotope needs 1 to {MAX_W_GENERATORS} generators, has {}",
                        generators.len()
                    ));
                }
                for (j, g) in generators.iter().enumerate() {
                    if g.len() != 6 {
                        return Err(format!(
                            "disturbance: generator {j} needs 6 entries (one per state), has {}",
                            g.len()
                        ));
                    }
                    if let Some(i) = g.iter().position(|x| !x.is_finite()) {
                        return Err(format!(
                            "disturbance: generator {j}, entry {i} ({}) must be finite, is {}",
                            state(i),
                            g[i]
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

fn w_vec(w: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(w)
}

/// Each column of `g` split into its parts on `blocks` (block order within a column, columns in
/// order), zero parts dropped.
pub fn split_by_blocks(g: &DMatrix<f64>, blocks: &[&[usize]]) -> DMatrix<f64> {
    let mut cols: Vec<DVector<f64>> = Vec::new();
    for j in 0..g.ncols() {
        for states in blocks {
            let mut c = DVector::zeros(g.nrows());
            for &s in *states {
                c[s] = g[(s, j)];
            }
            if c.iter().any(|x| *x != 0.0) {
                cols.push(c);
            }
        }
    }
    if cols.is_empty() {
        return DMatrix::zeros(g.nrows(), 0);
    }
    DMatrix::from_columns(&cols)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_coupling_generator_is_split_and_the_box_hull_kept() {
        let lat: &[usize] = &[0, 2, 3, 4];
        let lon: &[usize] = &[1, 5];
        let d = Disturbance::Zonotope {
            generators: vec![
                vec![1.0, 2.0, 0.0, 0.0, 0.5, 0.0],
                vec![0.0, 0.0, 0.3, 0.0, 0.0, 0.0],
            ],
        };
        let w = d.discrete(&SMatrix::identity(), &[lat, lon]);
        assert_eq!(w.reading, Reading::Zonotope);
        assert_eq!(w.generators.ncols(), 3);
        assert_eq!(
            w.generators.column(0).as_slice(),
            &[1.0, 0.0, 0.0, 0.0, 0.5, 0.0]
        );
        assert_eq!(
            w.generators.column(1).as_slice(),
            &[0.0, 2.0, 0.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(w.w_max, w.generators.abs().column_sum());
        assert_eq!(w.w_max.as_slice(), &[1.0, 2.0, 0.3, 0.0, 0.5, 0.0]);
        assert!(d.check().is_ok());
        let bad = Disturbance::Zonotope {
            generators: vec![vec![1.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]],
        };
        assert!(bad
            .check()
            .unwrap_err()
            .contains("generator 0, entry 1 (vx_p)"));
        assert_eq!(Reading::from_name("Zonotope"), Some(Reading::Zonotope));
        assert_eq!(
            d.scaled(2.0).given_generators(&SMatrix::identity())[(1, 0)],
            4.0
        );
    }
}
