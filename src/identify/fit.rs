//! The three forms of W fitted to residuals (SPEC §15). Each is W = {T c : |c_i| ≤ w_i} for an
//! invertible basis T, and the fit is w_i = max_k |(T⁻¹ e_k)_i| — the smallest W of that shape
//! holding every residual:
//!
//! * `box` (T = I): `PerStep(w)`, the paper's form;
//! * `rate` (T = Γ): `Rate(w)`, W_d = Γ box(w), comparable with the paper's numbers read as a
//!   rate;
//! * `zonotope`: a parallelotope whose directions follow the residuals' correlations, chosen per
//!   block of the gain (so that the engine's split loses nothing) as the basis of smallest
//!   volume |det T| Π 2w_i among four candidates: the box axes, the principal axes of the
//!   correlation matrix (scaled back by the standard deviations), those of the covariance, and
//!   Γ's columns. The box axes are among them, so its volume is never above the box's.

use super::residuals::Residuals;
use crate::vehicle::{Disturbance, TubeDesign};
use nalgebra::{DMatrix, SMatrix, SVector};
use rayon::prelude::*;

/// A basis whose determinant is below this fraction of the product of its column norms is
/// taken as singular and not used.
pub const SINGULAR_BASIS: f64 = 1e-10;

/// The shape of W.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Form {
    /// `PerStep(w)`: |w_i| ≤ max |e_i|.
    Box,
    /// `Rate(w)`: the smallest rate W with Γ box(w) holding every residual.
    Rate,
    /// `Zonotope(generators)`: a parallelotope aligned with the residuals' correlations.
    Zonotope,
}

impl Form {
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Box => "box",
            Self::Rate => "rate",
            Self::Zonotope => "zonotope",
        }
    }
}

type M6 = SMatrix<f64, 6, 6>;

/// A fitted W = {T c : |c_i| ≤ w_i}.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedW {
    /// The form.
    pub form: Form,
    /// T (columns are the directions).
    pub basis: M6,
    /// T⁻¹.
    pub inverse: M6,
    /// The scales w.
    pub scales: [f64; 6],
}

impl FittedW {
    /// The fit of `form` on the residuals `e[i]` for i in `use_`, with the given basis.
    pub fn fit(form: Form, basis: M6, e: &[[f64; 6]], use_: &[usize]) -> Option<Self> {
        let inverse = basis.try_inverse()?;
        let scales = max_coefficients(&inverse, e, use_);
        Some(Self {
            form,
            basis,
            inverse,
            scales,
        })
    }

    /// The smallest λ ≥ 0 with e ∈ λW: max_i |(T⁻¹e)_i| / w_i (0/0 = 0, x/0 = ∞).
    pub fn gauge(&self, e: &[f64; 6]) -> f64 {
        let c = self.inverse * SVector::<f64, 6>::from(*e);
        (0..6).fold(0.0f64, |g, i| {
            let r = if c[i] == 0.0 {
                0.0
            } else {
                c[i].abs() / self.scales[i]
            };
            g.max(r)
        })
    }

    /// The same directions with scales refitted on `use_`.
    pub fn refit(&self, e: &[[f64; 6]], use_: &[usize]) -> Self {
        Self {
            scales: max_coefficients(&self.inverse, e, use_),
            ..self.clone()
        }
    }

    /// The vehicle-file disturbance.
    pub fn disturbance(&self) -> Disturbance {
        match self.form {
            Form::Box => Disturbance::PerStep(self.scales.to_vec()),
            Form::Rate => Disturbance::Rate(self.scales.to_vec()),
            Form::Zonotope => Disturbance::Zonotope {
                generators: (0..6)
                    .filter(|&j| self.scales[j] > 0.0)
                    .map(|j| {
                        (0..6)
                            .map(|i| self.basis[(i, j)] * self.scales[j])
                            .collect()
                    })
                    .collect(),
            },
        }
    }

    /// Lebesgue volume |det T| Π 2 w_i.
    pub fn volume(&self) -> f64 {
        self.basis.determinant().abs() * self.scales.iter().map(|w| 2.0 * w).product::<f64>()
    }

    /// The generators T diag(w) (6 × 6, columns).
    pub fn generators(&self) -> DMatrix<f64> {
        DMatrix::from_fn(6, 6, |i, j| self.basis[(i, j)] * self.scales[j])
    }
}

/// max_k |(inv · e_k)_i| over k in `use_`, per i (in parallel).
fn max_coefficients(inv: &M6, e: &[[f64; 6]], use_: &[usize]) -> [f64; 6] {
    use_.par_iter()
        .fold(
            || [0.0f64; 6],
            |mut m, &k| {
                let c = inv * SVector::<f64, 6>::from(e[k]);
                for i in 0..6 {
                    m[i] = m[i].max(c[i].abs());
                }
                m
            },
        )
        .reduce(|| [0.0; 6], |a, b| std::array::from_fn(|i| a[i].max(b[i])))
}

/// The basis of a form: I, Γ, or (zonotope) the smallest-volume candidate per block, chosen on
/// the residuals `direction` (a part of the training set independent of the one the confidence
/// is claimed on).
pub fn basis(form: Form, design: &TubeDesign, res: &Residuals, direction: &[usize]) -> M6 {
    let gamma = M6::from_fn(|i, j| design.gamma[(i, j)]);
    match form {
        Form::Box => M6::identity(),
        Form::Rate => gamma,
        Form::Zonotope => {
            let mut t = M6::zeros();
            for b in &design.blocks {
                let tb = block_basis(&b.states, &gamma, res, direction);
                for (i, &si) in b.states.iter().enumerate() {
                    for (j, &sj) in b.states.iter().enumerate() {
                        t[(si, sj)] = tb[(i, j)];
                    }
                }
            }
            t
        }
    }
}

/// Mean and covariance of the residuals `use_` (6 × 6).
pub fn moments(e: &[[f64; 6]], use_: &[usize]) -> ([f64; 6], M6) {
    let n = use_.len().max(1) as f64;
    let sum = use_.iter().fold([0.0; 6], |mut s, &k| {
        for i in 0..6 {
            s[i] += e[k][i];
        }
        s
    });
    let mean: [f64; 6] = std::array::from_fn(|i| sum[i] / n);
    let mut cov = use_
        .par_iter()
        .fold(M6::zeros, |mut c, &k| {
            let d = SVector::<f64, 6>::from_fn(|i, _| e[k][i] - mean[i]);
            c += d * d.transpose();
            c
        })
        .reduce(M6::zeros, |a, b| a + b);
    cov /= (use_.len().saturating_sub(1)).max(1) as f64;
    (mean, cov)
}

fn block_basis(states: &[usize], gamma: &M6, res: &Residuals, use_: &[usize]) -> DMatrix<f64> {
    let nb = states.len();
    let (_, cov) = moments(&res.e, use_);
    let cov_b = DMatrix::from_fn(nb, nb, |i, j| cov[(states[i], states[j])]);
    let sd: Vec<f64> = (0..nb)
        .map(|i| cov_b[(i, i)].sqrt())
        .map(|s| if s > 0.0 { s } else { 1.0 })
        .collect();
    let corr = DMatrix::from_fn(nb, nb, |i, j| cov_b[(i, j)] / (sd[i] * sd[j]));
    let principal_corr = {
        let v = corr.symmetric_eigen().eigenvectors;
        DMatrix::from_fn(nb, nb, |i, j| sd[i] * v[(i, j)])
    };
    let candidates = [
        DMatrix::identity(nb, nb),
        principal_corr,
        cov_b.symmetric_eigen().eigenvectors,
        DMatrix::from_fn(nb, nb, |i, j| gamma[(states[i], states[j])]),
    ];
    let volume = |t: &DMatrix<f64>| -> Option<f64> {
        let norms: f64 = t.column_iter().map(|c| c.norm()).product();
        let det = t.determinant().abs();
        if det.is_nan() || det <= SINGULAR_BASIS * norms {
            return None;
        }
        let inv = t.clone().try_inverse()?;
        let w = use_
            .par_iter()
            .fold(
                || [0.0f64; 6],
                |mut w, &k| {
                    for (i, wi) in w.iter_mut().enumerate().take(nb) {
                        let c: f64 = (0..nb).map(|j| inv[(i, j)] * res.e[k][states[j]]).sum();
                        *wi = wi.max(c.abs());
                    }
                    w
                },
            )
            .reduce(|| [0.0; 6], |a, b| std::array::from_fn(|i| a[i].max(b[i])));
        let w = &w[..nb];
        Some(det * w.iter().map(|x| 2.0 * x).product::<f64>())
    };
    let mut best = (f64::INFINITY, DMatrix::identity(nb, nb));
    for t in candidates {
        // unit columns: the scales then carry the units
        let t = DMatrix::from_columns(&t.column_iter().map(|c| c.normalize()).collect::<Vec<_>>());
        if let Some(v) = volume(&t) {
            if v < best.0 {
                best = (v, t);
            }
        }
    }
    best.1
}

/// The `k` residuals of `use_` with the largest gauge in `w` (ties by position).
pub fn largest(w: &FittedW, e: &[[f64; 6]], use_: &[usize], k: usize) -> Vec<usize> {
    if k == 0 {
        return Vec::new();
    }
    let mut g: Vec<(f64, usize)> = use_.par_iter().map(|&i| (w.gauge(&e[i]), i)).collect();
    let k = k.min(g.len());
    g.select_nth_unstable_by(k - 1, |a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut out: Vec<usize> = g[..k].iter().map(|x| x.1).collect();
    out.sort_unstable();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_holds_every_residual_and_the_gauge_is_exact() {
        let e: Vec<[f64; 6]> = (0..50)
            .map(|k| {
                let x = (k as f64 * 0.37).sin();
                [x, 2.0 * x, -x, 0.0, 0.5 * x, 0.1]
            })
            .collect();
        let all: Vec<usize> = (0..e.len()).collect();
        let w = FittedW::fit(Form::Box, M6::identity(), &e, &all).unwrap();
        assert!(e.iter().all(|x| w.gauge(x) <= 1.0));
        let top = largest(&w, &e, &all, 1)[0];
        assert_eq!(w.gauge(&e[top]), 1.0);
        assert_eq!(w.scales[3], 0.0);
        assert_eq!(w.gauge(&[0.0, 0.0, 0.0, 1e-3, 0.0, 0.0]), f64::INFINITY);
        match w.disturbance() {
            Disturbance::PerStep(s) => assert_eq!(s[5], 0.1),
            d => panic!("{d:?}"),
        }
    }
}
