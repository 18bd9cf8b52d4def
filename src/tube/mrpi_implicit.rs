//! The ε-mRPI set for a polytope W that is not a zonotope, without building F_s: its support
//! function is evaluated implicitly, and the result is the H-polytope of template directions
//!
//!   O = {x : dₖ·x ≤ (1 − α)⁻¹ Σ_{i<s} h_W((A^i)ᵀ dₖ)},  k = 1..T,
//!
//! for unit templates dₖ: the axes ±eⱼ, W's facet normals and `extra` seeded random
//! directions. O is the template hull of the Raković set F(α, s) = (1 − α)⁻¹ F_s, so
//!
//! * O ⊇ F(α, s) ⊇ F_∞ (an outer approximation of the minimal RPI set), and
//! * in every template direction h_O(dₖ) ≤ h_{F_∞}(dₖ) + α(1 − α)⁻¹ h_{F_s}(dₖ) ≤ h_{F_∞}(dₖ) + ε:
//!   the ε guarantee holds direction by direction (in particular for O's box hull), not as a
//!   Hausdorff distance in between the templates.
//!
//! O is robust positively invariant itself only if A O ⊕ W ⊆ O, which the template hull of an
//! RPI set need not satisfy; [`mrpi_implicit`] checks it row by row (h_O(Aᵀdₖ) + h_W(dₖ) ≤ cₖ)
//! and reports the smallest slack, so a user knows which of the two claims the set carries.
//! The cost is O(s·T·n·v) for v vertices of W, with no growth in the size of the result.

use super::rakovic::ALPHA_MARGIN;
use super::TubeError;
use crate::polytope::{HRep, Polytope};
use nalgebra::{DMatrix, DVector};

/// The result of [`mrpi_implicit`].
#[derive(Debug, Clone)]
pub struct ImplicitMrpi {
    /// The template hull O of F(α, s).
    pub set: Polytope,
    /// Terms s.
    pub s: usize,
    /// Factor α.
    pub alpha: f64,
    /// The largest α(1 − α)⁻¹ h_{F_s}(dₖ) over the templates: O's excess over F_∞ in them.
    pub error_bound: f64,
    /// Number of template directions.
    pub templates: usize,
    /// min over rows of cₖ − h_O(Aᵀdₖ) − h_W(dₖ): O is RPI iff it is ≥ 0.
    pub invariance_slack: f64,
}

/// ε-mRPI template hull for a Schur-stable A and a full-dimensional polytope W with 0 inside.
pub fn mrpi_implicit(
    a: &DMatrix<f64>,
    w: &Polytope,
    epsilon: f64,
    max_terms: usize,
    extra: usize,
    seed: u64,
) -> Result<Option<ImplicitMrpi>, TubeError> {
    let n = w.dim();
    let c = w.canonical()?;
    if c.h.n_eq() > 0 || c.h.b.iter().any(|&b| b <= 0.0) {
        return Err(TubeError::Input(
            "W must contain the origin in its interior (every facet offset > 0)".into(),
        ));
    }
    let verts = &c.vertices;
    let support = |d: &DMatrix<f64>| -> DVector<f64> {
        let p = d * verts;
        DVector::from_fn(d.nrows(), |i, _| p.row(i).max())
    };
    let templates = template_directions(n, &c.h.a, extra, seed);
    let t = templates.nrows();
    let facets = c.h.a.clone();
    let mut power = DMatrix::<f64>::identity(n, n);
    let mut h_fs = DVector::<f64>::zeros(t);
    for s in 1..=max_terms {
        h_fs += support(&(&templates * &power));
        power = a * &power;
        let hs = support(&(&facets * &power));
        let alpha =
            (0..hs.len()).map(|i| hs[i] / c.h.b[i]).fold(0.0, f64::max) * (1.0 + ALPHA_MARGIN);
        if alpha >= 1.0 {
            continue;
        }
        let error_bound = alpha / (1.0 - alpha) * h_fs.max();
        if error_bound > epsilon {
            continue;
        }
        let offsets = &h_fs / (1.0 - alpha);
        let set = Polytope::from_hrep(HRep::new(templates.clone(), offsets.clone())?);
        // is O itself invariant? h_O(Aᵀdₖ) + h_W(dₖ) ≤ cₖ, with O's vertices
        let ov = set.vertices()?;
        let image = &templates * a * ov;
        let hw = support(&templates);
        let invariance_slack = (0..t)
            .map(|k| offsets[k] - image.row(k).max() - hw[k])
            .fold(f64::INFINITY, f64::min);
        return Ok(Some(ImplicitMrpi {
            set,
            s,
            alpha,
            error_bound,
            templates: t,
            invariance_slack,
        }));
    }
    Ok(None)
}

/// The unit templates: ±eⱼ, W's facet normals (and their negatives), and `extra` seeded
/// directions uniform on the sphere (SplitMix64 and Box–Muller, fixed across versions).
pub fn template_directions(
    n: usize,
    facets: &DMatrix<f64>,
    extra: usize,
    seed: u64,
) -> DMatrix<f64> {
    let mut rows: Vec<DVector<f64>> = Vec::new();
    let mut push = |d: DVector<f64>| {
        let d = d.normalize();
        if !rows.iter().any(|r| (r - &d).amax() <= 1e-12) {
            rows.push(d);
        }
    };
    for j in 0..n {
        for s in [1.0, -1.0] {
            let mut e = DVector::zeros(n);
            e[j] = s;
            push(e);
        }
    }
    for i in 0..facets.nrows() {
        let r = facets.row(i).transpose();
        push(r.clone());
        push(-r);
    }
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..extra {
        let d = DVector::from_fn(n, |_, _| {
            let (u1, u2) = (next().max(1e-300), next());
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        });
        push(d);
    }
    DMatrix::from_fn(rows.len(), n, |i, j| rows[i][j])
}
