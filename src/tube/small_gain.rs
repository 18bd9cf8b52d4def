//! The small-gain analysis of Algorithm 1 in radius space (SPEC §9).
//!
//! Write r for the box-hull half-widths of an error set E. One step of Algorithm 1 maps E to
//! A_K E ⊕ W_d ⊕ B(E), and the minimal RPI set of the *linear* system with the disturbance
//! W_d ⊕ B_r has box-hull radii
//!
//! * componentwise: `a + M r`, a = Σ_k |A_K^k G_w| 𝟙, M = Σ_k |A_K^k Γ| J̄, because
//!   B_r = Γ · box(J̄ r) and the support of Σ A_K^k G [−1,1] in ±e_i is Σ_k |A_K^k G| 𝟙;
//! * paper (18): `a + c · L_d ‖r‖₂`, c = Σ_k |A_K^k| 𝟙, because B_r is the cube of half-width
//!   L_d · max_{e ∈ E} ‖e‖₂ ≤ L_d ‖r‖₂.
//!
//! Both maps are monotone. The componentwise one converges from r = 0 iff the spectral radius
//! ρ(M) < 1, to r* = (I − M)⁻¹ a; the paper one iff L_d ‖c‖₂ < 1 (it is then a contraction in
//! ‖·‖₂). That number is the *small-gain margin*. The series are bounded soundly
//! ([`super::series`]), so a and M are upper bounds and r* bounds the true fixed point.

use super::series::abs_series;
use super::TubeError;
use crate::vehicle::{spectral_radius, TubeDesign, STATE_NAMES};
use nalgebra::{DMatrix, DVector};

/// How the nonlinearity is bounded (SPEC §7): the runtime crate's [`BoundMode`], which the
/// set-file check shares (one definition of what each mode means).
pub use tubesynth_runtime::certificate::BoundMode as Mode;

/// The radius recursion and its fixed point.
#[derive(Debug, Clone, PartialEq)]
pub struct SmallGain {
    /// Bounding mode.
    pub mode: Mode,
    /// a: radii of the linear tube (no nonlinear term).
    pub a: DVector<f64>,
    /// M = Σ|A_K^k Γ| J̄ (componentwise mode).
    pub m: DMatrix<f64>,
    /// Σ_k |A_K^k Γ| (componentwise mode), for the diagnostic.
    pub s_gamma: DMatrix<f64>,
    /// c = Σ_k |A_K^k| 𝟙 (paper mode).
    pub c: DVector<f64>,
    /// L_d (paper mode).
    pub lipschitz_d: f64,
    /// J̄ (componentwise mode), for the diagnostic.
    pub jbar: DMatrix<f64>,
    /// ρ(M), or L_d ‖c‖₂: below 1 the recursion converges.
    pub margin: f64,
    /// The fixed point when the margin is below 1.
    pub r_star: Option<DVector<f64>>,
}

/// Iterations of the paper-mode fixed point (a contraction: each gains −log10(margin) digits).
const PAPER_FIXED_POINT_STEPS: usize = 10_000;

impl SmallGain {
    /// The analysis of a design.
    pub fn new(d: &TubeDesign, mode: Mode) -> Result<Self, TubeError> {
        let n = d.ak.nrows();
        let w = abs_series(&d.ak, &d.w_generators, None)?;
        let a = w.plain.column_sum();
        let jbar = d.jbar();
        let (mut m, mut s_gamma, mut c) = (
            DMatrix::zeros(n, n),
            DMatrix::zeros(n, n),
            DVector::zeros(n),
        );
        let margin = match mode {
            Mode::Componentwise => {
                s_gamma = abs_series(&d.ak, &d.gamma, None)?.plain;
                m = &s_gamma * &jbar;
                spectral_radius(&m)
            }
            Mode::Paper => {
                c = abs_series(&d.ak, &DMatrix::identity(n, n), None)?
                    .plain
                    .column_sum();
                d.bounds.lipschitz_d * c.norm()
            }
        };
        let mut sg = Self {
            mode,
            a,
            m,
            s_gamma,
            c,
            lipschitz_d: d.bounds.lipschitz_d,
            jbar,
            margin,
            r_star: None,
        };
        if margin < 1.0 {
            sg.r_star = sg.fixed_point();
        }
        Ok(sg)
    }

    /// One step of the radius recursion.
    pub fn step(&self, r: &DVector<f64>) -> DVector<f64> {
        match self.mode {
            Mode::Componentwise => &self.a + &self.m * r,
            Mode::Paper => &self.a + &self.c * (self.lipschitz_d * r.norm()),
        }
    }

    fn fixed_point(&self) -> Option<DVector<f64>> {
        let n = self.a.len();
        match self.mode {
            Mode::Componentwise => {
                let r = (DMatrix::identity(n, n) - &self.m).lu().solve(&self.a)?;
                // the exact fixed point is ≥ 0; a negative entry means I − M is numerically
                // singular and r would not bound anything
                (r.iter().all(|x| x.is_finite() && *x >= 0.0)).then(|| r.map(|x| x.max(0.0)))
            }
            Mode::Paper => {
                let mut r = self.a.clone();
                for _ in 0..PAPER_FIXED_POINT_STEPS {
                    let next = self.step(&r);
                    let done = (&next - &r).amax() <= 1e-15 * next.amax();
                    r = next;
                    if done {
                        break;
                    }
                }
                Some(r)
            }
        }
    }

    /// A one-paragraph explanation of a failed test: the margin, the states along which the
    /// recursion grows and the Jacobian entries that contribute most, and what to change.
    pub fn diagnosis(&self) -> String {
        match self.mode {
            Mode::Paper => format!(
                "paper bounding (18) cannot converge: small-gain margin L_d·‖Σ|A_K^k|𝟙‖₂ = \
                 {:.4} ≥ 1 (L_d = {:.4}, ‖Σ|A_K^k|𝟙‖₂ = {:.2}); one Lipschitz box on every \
                 component is too coarse here — use `bounding: Componentwise`, or a smaller \
                 envelope or a faster gain",
                self.margin,
                self.lipschitz_d,
                self.c.norm()
            ),
            Mode::Componentwise => {
                let (u, v) = (perron(&self.m.transpose()), perron(&self.m));
                let su = self.s_gamma.transpose() * &u;
                let uv = u.dot(&v).max(f64::MIN_POSITIVE);
                let mut share: Vec<(f64, usize, usize)> = Vec::new();
                for i in 0..self.jbar.nrows() {
                    for j in 0..self.jbar.ncols() {
                        let s = self.jbar[(i, j)] * su[i] * v[j] / uv;
                        if s > 0.0 {
                            share.push((s / self.margin.max(f64::MIN_POSITIVE), i, j));
                        }
                    }
                }
                share.sort_by(|x, y| y.0.total_cmp(&x.0));
                let entries: Vec<String> = share
                    .iter()
                    .take(3)
                    .map(|&(s, i, j)| {
                        format!(
                            "∂g[{}]/∂{} ≤ {:.3} ({:.0}%)",
                            STATE_NAMES[i],
                            STATE_NAMES[j],
                            self.jbar[(i, j)],
                            100.0 * s
                        )
                    })
                    .collect();
                let mut states: Vec<usize> = (0..v.len()).filter(|&i| v[i] > 0.0).collect();
                states.sort_by(|&x, &y| v[y].total_cmp(&v[x]));
                let names: Vec<&str> = states.iter().take(3).map(|&i| STATE_NAMES[i]).collect();
                format!(
                    "small-gain margin ρ(Σ|A_K^k Γ| J̄) = {:.4} ≥ 1: the Lipschitz boxes grow \
                     the tube without limit, mostly along {}; the largest contributions are \
                     {}. Shrink the envelope in the states these entries depend on, make the \
                     tube gain faster on the states named, or reduce the disturbance",
                    self.margin,
                    names.join(", "),
                    entries.join(", ")
                )
            }
        }
    }
}

/// The Perron vector of a nonnegative matrix (power iteration on M + δI, which has the same
/// eigenvectors and converges even for periodic M), normalised to sum 1.
fn perron(m: &DMatrix<f64>) -> DVector<f64> {
    let n = m.nrows();
    let shift = 1e-3 * m.amax().max(f64::MIN_POSITIVE);
    let mut v = DVector::from_element(n, 1.0 / n as f64);
    for _ in 0..10_000 {
        let mut next = m * &v + &v * shift;
        let s = next.sum();
        if s <= 0.0 || !s.is_finite() {
            return v;
        }
        next /= s;
        let done = (&next - &v).amax() < 1e-13;
        v = next;
        if done {
            break;
        }
    }
    v
}
