//! The search space of the tuner: the diagonal LQR weights of the tube gain, in log₁₀, within
//! [`LOG10_LO`, `LOG10_HI`].
//!
//! Only the weights are free. The envelope, U, ΔU and W are the user's safety specification
//! (SPEC §14) and are copied from the file unchanged. A weight that acts on nothing — the R entry
//! of an input the file holds fixed (`beta_r: (0.0, 0.0)`) — is left out of the space, so the
//! search does not spend evaluations on flat directions.
//!
//! Scaling Q and R of one block by the same factor leaves its LQR gain unchanged. Each block
//! thus has one redundant direction. It is kept, because the issue's space is the weights
//! themselves and the redundancy costs Nelder–Mead little, but the bounds are wide enough
//! (seven decades) that the redundancy never pins a ratio against a bound.

use super::TuneError;
use crate::vehicle::{TubeGain, VehicleFile, Weights};

/// Smallest weight, log₁₀: 10⁻³.
pub const LOG10_LO: f64 = -3.0;
/// Largest weight, log₁₀: 10⁴.
pub const LOG10_HI: f64 = 4.0;

/// One free weight: which block, Q or R, which diagonal entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slot {
    /// 0: lateral (or full), 1: longitudinal.
    pub block: usize,
    /// R (true) or Q (false).
    pub input: bool,
    /// Diagonal index within the block's Q or R.
    pub index: usize,
}

/// The free weights of one file and the map between them and a point x ∈ ℝⁿ.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSpace {
    template: TubeGain,
    slots: Vec<Slot>,
}

/// Input indices of each block's R, in the file's order (LAT_INPUT, LON_INPUTS, or all three).
fn block_inputs(gain: &TubeGain) -> Vec<Vec<usize>> {
    match gain {
        TubeGain::BlockDiagonal { .. } => vec![vec![1], vec![0, 2]],
        TubeGain::Full(_) => vec![vec![0, 1, 2]],
    }
}

fn blocks(gain: &TubeGain) -> Vec<&Weights> {
    match gain {
        TubeGain::BlockDiagonal {
            lateral,
            longitudinal,
        } => vec![lateral, longitudinal],
        TubeGain::Full(w) => vec![w],
    }
}

fn blocks_mut(gain: &mut TubeGain) -> Vec<&mut Weights> {
    match gain {
        TubeGain::BlockDiagonal {
            lateral,
            longitudinal,
        } => vec![lateral, longitudinal],
        TubeGain::Full(w) => vec![w],
    }
}

impl SearchSpace {
    /// The space of a (validated) vehicle file.
    pub fn of(f: &VehicleFile) -> Result<Self, TuneError> {
        let u = [f.inputs.beta_xf, f.inputs.beta_yf, f.inputs.beta_r];
        let mut slots = Vec::new();
        let inputs = block_inputs(&f.tube_gain);
        for (b, w) in blocks(&f.tube_gain).into_iter().enumerate() {
            for index in 0..w.q.len() {
                slots.push(Slot {
                    block: b,
                    input: false,
                    index,
                });
            }
            for index in 0..w.r.len() {
                let (lo, hi) = u[inputs[b][index]];
                if hi > lo {
                    slots.push(Slot {
                        block: b,
                        input: true,
                        index,
                    });
                }
            }
        }
        let space = Self {
            template: f.tube_gain.clone(),
            slots,
        };
        let x0 = space.point_of(&f.tube_gain);
        if let Some(i) = (0..x0.len()).find(|&i| !(x0[i] >= LOG10_LO && x0[i] <= LOG10_HI)) {
            return Err(TuneError::Input(format!(
                "the file's weight {} = {} lies outside the tuner's bounds [1e{LOG10_LO}, \
                 1e{LOG10_HI}]",
                space.slot_name(i),
                10f64.powf(x0[i])
            )));
        }
        Ok(space)
    }

    /// Number of free weights.
    pub fn dim(&self) -> usize {
        self.slots.len()
    }

    /// The free weights.
    pub fn slots(&self) -> &[Slot] {
        &self.slots
    }

    /// A readable name of slot i, e.g. `lateral.q[2]`.
    pub fn slot_name(&self, i: usize) -> String {
        let s = self.slots[i];
        let block = match (&self.template, s.block) {
            (TubeGain::Full(_), _) => "full",
            (_, 0) => "lateral",
            _ => "longitudinal",
        };
        format!("{block}.{}[{}]", if s.input { "r" } else { "q" }, s.index)
    }

    /// The point (log₁₀ of the free weights) of a gain design with this file's layout.
    pub fn point_of(&self, gain: &TubeGain) -> Vec<f64> {
        let bs = blocks(gain);
        self.slots
            .iter()
            .map(|s| {
                let w = bs[s.block];
                (if s.input { w.r[s.index] } else { w.q[s.index] }).log10()
            })
            .collect()
    }

    /// x clamped into the bounds.
    pub fn clamp(&self, x: &[f64]) -> Vec<f64> {
        x.iter().map(|v| v.clamp(LOG10_LO, LOG10_HI)).collect()
    }

    /// Distance of x outside the bounds (∞-norm), 0 inside.
    pub fn excess(&self, x: &[f64]) -> f64 {
        x.iter()
            .map(|v| (LOG10_LO - v).max(v - LOG10_HI).max(0.0))
            .fold(0.0, f64::max)
    }

    /// The gain design at x (clamped into the bounds); the weights the space leaves out keep
    /// the file's values.
    pub fn gain_at(&self, x: &[f64]) -> TubeGain {
        let mut g = self.template.clone();
        let x = self.clamp(x);
        let mut bs = blocks_mut(&mut g);
        for (s, v) in self.slots.iter().zip(&x) {
            let w = &mut bs[s.block];
            let value = 10f64.powf(*v);
            if s.input {
                w.r[s.index] = value;
            } else {
                w.q[s.index] = value;
            }
        }
        g
    }
}
