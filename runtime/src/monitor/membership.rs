//! Exact membership e ∈ Z (SPEC §11: the box radii or an H outer bound are only necessary
//! conditions and miss real exits). The simulator's containment figures and the monitor use
//! this one test.
//!
//! Z is the product of its blocks' zonotopes Z_b = c_b + G_b [−1, 1]^m. Per block, in order of
//! cost, each test deciding only when it is sure:
//!
//! 1. outside the box hull → out (the hull is tight per axis);
//! 2. outside a row of the set file's H outer bound (exact support values of Z) → out;
//! 3. inside the inscribed box t*·R (found once from the LP margins of the box's 2ⁿ corners; a
//!    box is the hull of its corners) → in;
//! 4. the least-norm coefficients λ = G⁺(e − c) have ‖λ‖∞ < 1 → in (λ solves G λ = e − c);
//! 5. otherwise the gauge γ = min ‖λ‖∞ s.t. G λ = e − c, bracketed by facets of Z's polar
//!    generated on demand ([`super::polar`]) until the bracket lies on one side of
//!    1 + [`MEMBERSHIP_TOL`]; should that give up, the same gauge by Clarabel's LP.
//!
//! Every test bounds γ, so the verdict is "γ ≤ 1 + MEMBERSHIP_TOL" whichever decides; the cheap
//! ones only spare the others. The H bound is tested only when the block tests are
//! inconclusive.

use super::linf::LinfLp;
use super::polar::{PolarGauge, PolarOutcome};
use crate::schema::HRows;
use crate::TubeSet;
use nalgebra::{DMatrix, DVector};

/// Relative tolerance on the gauge (the LP is solved to about 1e-11).
pub const MEMBERSHIP_TOL: f64 = 1e-9;

/// The inscribed box is shrunk by this factor below the LP's value, and the least-norm test
/// asks for ‖λ‖∞ below 1 by this much, so that rounding can never turn an outside point into
/// an "inside" verdict.
const INNER_SAFETY: f64 = 1.0 - 1e-6;

#[derive(Debug, Clone)]
struct Block {
    name: String,
    states: Vec<usize>,
    center: DVector<f64>,
    g: DMatrix<f64>,
    radius: DVector<f64>,
    inner: f64,
    /// G⁺ = Gᵀ(GGᵀ)⁻¹ (m × n), the least-norm solution map.
    least_norm: DMatrix<f64>,
    /// The polar-facet gauge (its row buffer is cloned for each [`TubeMembership::contains`]).
    polar: Option<PolarGauge>,
}

/// Z, ready for many membership queries.
#[derive(Debug, Clone)]
pub struct TubeMembership {
    blocks: Vec<Block>,
    outer: HRows,
}

/// Per block a polar-facet workspace and an LP, for callers that test many points without
/// allocating.
#[derive(Debug)]
pub struct MembershipWorkspace {
    polar: Vec<Option<PolarGauge>>,
    lps: Vec<LinfLp>,
}

/// The gauge of a block's point when the cheap tests cannot decide (block index, e − c).
type BlockGauge<'a> = dyn FnMut(usize, &[f64]) -> Result<Option<f64>, String> + 'a;

/// What the cheap tests of a block decided.
enum Cheap {
    In,
    Out,
    Undecided,
}

impl TubeMembership {
    /// From a checked set's tube blocks and its H outer bound.
    pub fn new(set: &TubeSet) -> Result<Self, String> {
        let mut blocks = Vec::new();
        for b in &set.file().tube.blocks {
            let n = b.states.len();
            let m = b.generators.first().map_or(0, |r| r.len());
            let g = DMatrix::from_fn(n, m, |i, j| b.generators[i][j]);
            let center = DVector::from_column_slice(&b.center);
            let radius = g.abs().column_sum();
            let gram = &g * g.transpose();
            let least_norm = g.transpose()
                * gram
                    .try_inverse()
                    .ok_or_else(|| format!("tube block {}: Z is flat", b.name))?;
            let mut polar = PolarGauge::new(&g);
            let mut lp: Option<LinfLp> = None;
            let mut worst = 0.0f64;
            for corner in 0..(1usize << n) {
                let v: Vec<f64> = (0..n)
                    .map(|i| {
                        if corner >> i & 1 == 1 {
                            radius[i]
                        } else {
                            -radius[i]
                        }
                    })
                    .collect();
                let tight = |l: f64, u: f64| u - l <= 1e-12 * u;
                let t = match polar.as_mut().map(|p| p.query(&v, &tight)) {
                    Some(PolarOutcome::Bounds { upper, .. }) => upper,
                    _ => {
                        if lp.is_none() {
                            lp = Some(
                                LinfLp::new(&g)
                                    .map_err(|e| format!("tube block {}: {e}", b.name))?,
                            );
                        }
                        lp.as_mut()
                            .and_then(|lp| lp.gauge(&v))
                            .map_or(f64::INFINITY, |(t, _)| t)
                    }
                };
                worst = worst.max(t);
            }
            let inner = if worst.is_finite() && worst > 0.0 {
                INNER_SAFETY / worst
            } else {
                0.0
            };
            blocks.push(Block {
                name: b.name.clone(),
                states: b.states.clone(),
                center,
                g,
                radius,
                inner,
                least_norm,
                polar,
            });
        }
        Ok(Self {
            blocks,
            outer: set.file().tube.h.clone(),
        })
    }

    /// LP workspaces for [`TubeMembership::contains_in`].
    pub fn workspace(&self) -> Result<MembershipWorkspace, String> {
        let lps = self
            .blocks
            .iter()
            .map(|b| LinfLp::new(&b.g).map_err(|e| format!("tube block {}: {e}", b.name)))
            .collect::<Result<_, _>>()?;
        Ok(MembershipWorkspace {
            polar: self.blocks.iter().map(|b| b.polar.clone()).collect(),
            lps,
        })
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
                    worst = worst.max((e[s] - b.center[i]).abs() / b.radius[i]);
                }
            }
        }
        worst
    }

    fn cheap(&self, b: &Block, e: &[f64; 6]) -> Cheap {
        let d = |i: usize| e[b.states[i]] - b.center[i];
        let n = b.states.len();
        if (0..n).any(|i| d(i).abs() > b.radius[i] * (1.0 + MEMBERSHIP_TOL)) {
            return Cheap::Out;
        }
        if (0..n).all(|i| d(i).abs() <= b.inner * b.radius[i]) {
            return Cheap::In;
        }
        let mut worst = 0.0f64;
        for j in 0..b.least_norm.nrows() {
            let l: f64 = (0..n).map(|i| b.least_norm[(j, i)] * d(i)).sum();
            worst = worst.max(l.abs());
        }
        if worst <= INNER_SAFETY {
            Cheap::In
        } else {
            Cheap::Undecided
        }
    }

    /// Is e outside a row of the H outer bound?
    fn outside_outer(&self, e: &[f64; 6]) -> bool {
        self.outer.a.iter().zip(&self.outer.b).any(|(a, &b)| {
            let ae: f64 = a.iter().zip(e).map(|(p, q)| p * q).sum();
            ae > b + MEMBERSHIP_TOL * b.abs()
        })
    }

    fn decide(&self, e: &[f64; 6], lp: &mut BlockGauge) -> Result<bool, String> {
        // the blocks partition the six states: at most six
        let mut undecided = [false; 6];
        for (k, b) in self.blocks.iter().enumerate() {
            match self.cheap(b, e) {
                Cheap::Out => return Ok(false),
                Cheap::In => {}
                Cheap::Undecided => undecided[k] = true,
            }
        }
        if !undecided.iter().any(|u| *u) {
            return Ok(true);
        }
        if self.outside_outer(e) {
            return Ok(false);
        }
        for (k, b) in self.blocks.iter().enumerate() {
            if !undecided[k] {
                continue;
            }
            let mut d = [0.0; 6];
            for (i, &s) in b.states.iter().enumerate() {
                d[i] = e[s] - b.center[i];
            }
            let t = lp(k, &d[..b.states.len()])?;
            if !t.is_some_and(|t| t <= 1.0 + MEMBERSHIP_TOL) {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Is the error e = ξ − ξ̄ in Z? (A workspace is made for a block the cheap tests cannot
    /// decide.)
    pub fn contains(&self, e: &[f64; 6]) -> Result<bool, String> {
        self.decide(e, &mut |k, d| {
            let mut polar = self.blocks[k].polar.clone();
            if let Some(t) = polar.as_mut().and_then(|p| polar_verdict(p, d)) {
                return Ok(Some(t));
            }
            let mut lp = LinfLp::new(&self.blocks[k].g)?;
            Ok(lp.gauge(d).map(|(t, _)| t))
        })
    }

    /// [`TubeMembership::contains`], with the work done in `ws` (no allocation by this crate).
    pub fn contains_in(&self, e: &[f64; 6], ws: &mut MembershipWorkspace) -> Result<bool, String> {
        self.decide(e, &mut |k, d| {
            if let Some(t) = ws.polar[k].as_mut().and_then(|p| polar_verdict(p, d)) {
                return Ok(Some(t));
            }
            Ok(ws.lps[k].gauge(d).map(|(t, _)| t))
        })
    }
}

/// A stand-in for the gauge that is on the right side of 1 + [`MEMBERSHIP_TOL`]: the bracket's
/// upper end when it is below, its lower end when it is above (`None`: the method gave up).
fn polar_verdict(p: &mut PolarGauge, d: &[f64]) -> Option<f64> {
    let limit = 1.0 + MEMBERSHIP_TOL;
    let decided = |l: f64, u: f64| u <= limit || l > limit;
    match p.query(d, &decided) {
        PolarOutcome::Bounds { upper, .. } if upper <= limit => Some(upper),
        PolarOutcome::Bounds { lower, .. } if lower > limit => Some(lower),
        // converged in between: the bracket is within rounding of the limit
        PolarOutcome::Bounds { upper, .. } => Some(upper),
        PolarOutcome::GaveUp => None,
    }
}
