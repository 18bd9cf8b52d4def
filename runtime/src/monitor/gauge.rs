//! The gauge of a measured disturbance in the certified W_d: the smallest λ ≥ 0 with
//! w ∈ λ W_d (SPEC §15). w ∈ W_d exactly when it is ≤ 1.
//!
//! W_d = G [−1, 1]^m as the set file stores it (the generators the certificate was checked
//! with). With a basis, G = T diag(s) for an invertible T, the gauge is max_j |(T⁻¹w)_j| / s_j,
//! exact and allocation-free:
//!
//! * `PerStep`: T = I, s = w_max (a zero s_j with w_j ≠ 0 gives an infinite gauge);
//! * `Rate`: T = Γ, s = w_max;
//! * `Zonotope` with six generators that are invertible: T = G, s = 1.
//!
//! Any other zonotope (more generators, e.g. after a block split) takes the LP
//! min ‖c‖∞ s.t. G c = w ([`super::linf`]). Each generator is attributed to a state — its own
//! for a box or a rate, otherwise the state in which it spans the largest share of W_d's box
//! hull — so that a gauge can be reported per state and the state driving it named.

use super::linf::LinfLp;
use crate::schema::Reading;
use crate::TubeSet;
use nalgebra::{DMatrix, SMatrix, SVector};

type M6 = SMatrix<f64, 6, 6>;

/// A basis whose smallest singular value is below this fraction of its largest is not inverted:
/// the LP is used instead.
pub const BASIS_CONDITION: f64 = 1e-12;

// the basis is the hot path (an inline 6 × 6 inverse); the LP is boxed
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Kind {
    Basis { inv: M6, scales: [f64; 6] },
    Lp { lp: Box<LinfLp>, m: usize },
}

/// The gauge of w in a set's W_d.
#[derive(Debug)]
pub struct DisturbanceGauge {
    kind: Kind,
    /// The state each generator is attributed to.
    state_of: Vec<usize>,
}

/// One gauge evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gauge {
    /// The smallest λ with w ∈ λ W_d (∞ when w is not in W_d's span).
    pub value: f64,
    /// The state driving it.
    pub state: usize,
    /// Per state, the largest |c_j| / s_j of the generators attributed to it.
    pub by_state: [f64; 6],
}

fn ratio(c: f64, s: f64) -> f64 {
    if c == 0.0 {
        0.0
    } else {
        c.abs() / s
    }
}

impl DisturbanceGauge {
    /// From a checked set's disturbance record.
    pub fn new(set: &TubeSet) -> Result<Self, String> {
        let d = &set.file().disturbance;
        let reading = Reading::from_name(&d.reading)
            .ok_or_else(|| format!("disturbance.reading {:?}", d.reading))?;
        let m = d.generators.first().map_or(0, Vec::len);
        let g = DMatrix::from_fn(6, m, |i, j| d.generators[i][j]);
        let radius = g.abs().column_sum();
        let dominant = |j: usize| {
            (0..6).fold(0, |best, i| {
                let share = |i: usize| {
                    if radius[i] > 0.0 {
                        g[(i, j)].abs() / radius[i]
                    } else {
                        0.0
                    }
                };
                if share(i) > share(best) {
                    i
                } else {
                    best
                }
            })
        };
        let w: [f64; 6] = std::array::from_fn(|i| d.w_max[i]);
        let basis = match reading {
            Reading::PerStep => Some((M6::identity(), w, (0..6).collect::<Vec<_>>())),
            Reading::Rate => Some((set.model().gamma, w, (0..6).collect())),
            Reading::Zonotope if m == 6 => {
                let t = M6::from_fn(|i, j| g[(i, j)]);
                let sv = t.singular_values();
                (sv.min() > BASIS_CONDITION * sv.max())
                    .then(|| (t, [1.0; 6], (0..6).map(dominant).collect()))
            }
            Reading::Zonotope => None,
        };
        Ok(match basis {
            Some((t, scales, state_of)) => Self {
                kind: Kind::Basis {
                    inv: t.try_inverse().ok_or("the disturbance basis is singular")?,
                    scales,
                },
                state_of,
            },
            None => Self {
                kind: Kind::Lp {
                    lp: Box::new(LinfLp::new(&g)?),
                    m,
                },
                state_of: (0..m).map(dominant).collect(),
            },
        })
    }

    /// Whether the gauge is exact arithmetic on a basis (no LP).
    pub fn is_basis(&self) -> bool {
        matches!(self.kind, Kind::Basis { .. })
    }

    /// The gauge of `w`.
    pub fn gauge(&mut self, w: &[f64; 6]) -> Gauge {
        let mut by_state = [0.0f64; 6];
        let (mut value, mut state) = (0.0f64, 0usize);
        let mut take = |j: usize, r: f64, state_of: &[usize]| {
            let s = state_of[j];
            by_state[s] = by_state[s].max(r);
            if r > value {
                value = r;
                state = s;
            }
        };
        match &mut self.kind {
            Kind::Basis { inv, scales } => {
                let c = *inv * SVector::<f64, 6>::from(*w);
                for j in 0..6 {
                    take(j, ratio(c[j], scales[j]), &self.state_of);
                }
            }
            Kind::Lp { lp, m } => match lp.gauge(w) {
                Some(_) => {
                    for j in 0..*m {
                        take(j, lp.coefficients()[j].abs(), &self.state_of);
                    }
                }
                None => {
                    // not in the span of W_d: outside every scaling of it
                    let i = (0..6).fold(0, |a, i| if w[i].abs() > w[a].abs() { i } else { a });
                    return Gauge {
                        value: f64::INFINITY,
                        state: i,
                        by_state: std::array::from_fn(|k| if k == i { f64::INFINITY } else { 0.0 }),
                    };
                }
            },
        }
        Gauge {
            value,
            state,
            by_state,
        }
    }
}
