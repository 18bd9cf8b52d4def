//! The linear ε-mRPI set: an outer approximation of the minimal robust positively invariant set
//! F_∞ = ⊕_{i≥0} A^i W of e⁺ = A e + w, w ∈ W, within ε of it in the ∞-norm.
//!
//! The closing of [`super::rakovic`] with the acceptance test α(1−α)⁻¹ maxⱼ h_{F_s}(±eⱼ) ≤ ε:
//! then F(α,s) ⊆ F_∞ ⊕ α(1−α)⁻¹F_s ⊆ F_∞ ⊕ ε B_∞. A W with a centre c ≠ 0 is centred
//! first: the series of c ⊕ W₀ is (I − A)⁻¹c ⊕ the series of W₀, and the same shift keeps
//! F(α, s) invariant.

use super::rakovic::{close, Closing, ClosingLimits, ClosingOutcome};
use super::TubeError;
use crate::polytope::Zonotope;
use nalgebra::DMatrix;
use nalgebra::DVector;

/// Settings of [`mrpi`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MrpiSettings {
    /// Accuracy ε in the ∞-norm (absolute, in the units of the state).
    pub epsilon: f64,
    /// Largest number of terms s.
    pub max_terms: usize,
    /// Largest generator count of the result.
    pub max_generators: usize,
}

impl Default for MrpiSettings {
    fn default() -> Self {
        Self {
            epsilon: 1e-3,
            max_terms: 100_000,
            max_generators: 1_000_000,
        }
    }
}

impl MrpiSettings {
    /// Checks ε > 0 (finite) and positive limits.
    pub fn validate(&self) -> Result<(), TubeError> {
        if !(self.epsilon.is_finite() && self.epsilon > 0.0) {
            return Err(TubeError::Input(format!(
                "epsilon must be a positive number, is {}",
                self.epsilon
            )));
        }
        if self.max_terms == 0 || self.max_generators == 0 {
            return Err(TubeError::Input("limits must be positive".into()));
        }
        Ok(())
    }
}

/// The ε-mRPI set F(α, s) (shifted by (I − A)⁻¹c) with its s and α.
#[derive(Debug, Clone, PartialEq)]
pub struct Mrpi {
    /// The set.
    pub z: Zonotope,
    /// Terms s.
    pub s: usize,
    /// Factor α.
    pub alpha: f64,
    /// The guaranteed ∞-norm distance bound α(1−α)⁻¹ maxⱼ h_{F_s}(±eⱼ) ≤ ε.
    pub error_bound: f64,
}

/// How [`mrpi`] ended.
#[derive(Debug, Clone, PartialEq)]
pub enum MrpiOutcome {
    /// Found.
    Done(Mrpi),
    /// A limit was hit first.
    Limit(String),
}

/// The ε-mRPI set of (A, W) for a Schur-stable A and a full-dimensional zonotope W.
pub fn mrpi(
    a: &DMatrix<f64>,
    w: &Zonotope,
    settings: &MrpiSettings,
) -> Result<MrpiOutcome, TubeError> {
    settings.validate()?;
    let n = w.dim();
    if a.nrows() != n || a.ncols() != n {
        return Err(TubeError::Input(format!(
            "A is {}×{}, W has dimension {n}",
            a.nrows(),
            a.ncols()
        )));
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(TubeError::Input("A has a non-finite entry".into()));
    }
    let rho = crate::vehicle::spectral_radius(a);
    if rho >= 1.0 {
        return Err(TubeError::Unstable(rho));
    }
    let eps = settings.epsilon;
    let accept = |radii: &DVector<f64>, alpha: f64| alpha / (1.0 - alpha) * radii.max() <= eps;
    let limits = ClosingLimits {
        max_terms: settings.max_terms,
        max_generators: settings.max_generators,
        deadline: None,
    };
    let outcome = close(a, &w.generators().clone(), &accept, &limits)?;
    let Closing { s, alpha, z } = match outcome {
        ClosingOutcome::Closed(c) => c,
        ClosingOutcome::Limit(m) => return Ok(MrpiOutcome::Limit(m)),
    };
    let shift = (DMatrix::identity(n, n) - a)
        .lu()
        .solve(w.center())
        .ok_or_else(|| TubeError::Input("I − A is singular".into()))?;
    let f_s_radii = z.interval_radius() * (1.0 - alpha);
    let error_bound = alpha / (1.0 - alpha) * f_s_radii.max();
    Ok(MrpiOutcome::Done(Mrpi {
        z: z.translate(&shift)?,
        s,
        alpha,
        error_bound,
    }))
}

/// The ε-mRPI set of (A, W) for a polytope W with 0 in its interior, as an explicit polytope:
/// α_s = maxᵢ h_W((A^s)ᵀaᵢ)/bᵢ over W's facets, h_{F_s}(d) = Σ_{i<s} h_W((A^i)ᵀd) over its
/// vertices, and F_s = ⊕_{i<s} A^i W by explicit Minkowski sums (so `max_vertices` bounds the
/// growth; in 3-D and above prefer a zonotope W).
pub fn mrpi_polytope(
    a: &DMatrix<f64>,
    w: &crate::polytope::Polytope,
    settings: &MrpiSettings,
    max_vertices: usize,
) -> Result<MrpiPolytopeOutcome, TubeError> {
    settings.validate()?;
    let n = w.dim();
    if a.nrows() != n || a.ncols() != n || a.iter().any(|x| !x.is_finite()) {
        return Err(TubeError::Input(format!(
            "A must be a finite {n}×{n} matrix for a {n}-D W"
        )));
    }
    let rho = crate::vehicle::spectral_radius(a);
    if rho >= 1.0 {
        return Err(TubeError::Unstable(rho));
    }
    let c = w.canonical()?;
    if c.h.n_eq() > 0 || c.h.b.iter().any(|&b| b <= 0.0) {
        return Err(TubeError::Input(
            "W must contain the origin in its interior (every facet offset > 0)".into(),
        ));
    }
    let v = &c.vertices;
    let support = |d: &DMatrix<f64>| -> DVector<f64> {
        // rows of d are directions; h_W(dᵢ) = max over vertices
        let p = d * v;
        DVector::from_fn(d.nrows(), |i, _| p.row(i).max())
    };
    let facets = c.h.a.clone();
    let mut axes = DMatrix::<f64>::zeros(2 * n, n);
    for i in 0..n {
        axes[(i, i)] = 1.0;
        axes[(n + i, i)] = -1.0;
    }
    let mut power = DMatrix::<f64>::identity(n, n);
    let mut h_fs = DVector::<f64>::zeros(2 * n);
    for s in 1..=settings.max_terms {
        h_fs += support(&(&axes * &power));
        power = a * &power;
        let hs = support(&(&facets * &power));
        let alpha = (0..hs.len()).map(|i| hs[i] / c.h.b[i]).fold(0.0, f64::max)
            * (1.0 + super::rakovic::ALPHA_MARGIN);
        let error_bound = alpha / (1.0 - alpha) * h_fs.max();
        if alpha < 1.0 && error_bound <= settings.epsilon {
            // refuse at once what cannot fit: the normal fan of a sum of s polytopes with E
            // edge directions each refines an arrangement of s·E hyperplanes through 0, so
            // the sum has at most 2 Σ_{j<n} C(sE − 1, j) vertices (Zaslavsky's bound; exact for
            // generic zonotopes, the usual growth of these sums)
            let e = crate::polytope::zonotope_detect::edge_directions(w)?;
            let bound = sum_vertex_bound(n, s * e);
            if bound > max_vertices as u128 {
                return Ok(MrpiPolytopeOutcome::Limit(format!(
                    "F_s (s = {s} terms of a W with {e} edge directions) can have up to {bound} \
                     vertices, above the limit {max_vertices}; give W as a zonotope (`z`), or use \
                     --method implicit"
                )));
            }
            let mut f = w.clone();
            let mut term = DMatrix::<f64>::identity(n, n);
            for _ in 1..s {
                term = a * &term;
                f = f.minkowski_sum(&w.linear_map(&term)?)?;
                let nv = f.vertices()?.ncols();
                if nv > max_vertices {
                    return Ok(MrpiPolytopeOutcome::Limit(format!(
                        "F_s has {nv} vertices, above the limit {max_vertices}; use a zonotope W"
                    )));
                }
            }
            let z = f.scale_by(1.0 / (1.0 - alpha))?;
            return Ok(MrpiPolytopeOutcome::Done {
                set: Box::new(z),
                s,
                alpha,
                error_bound,
            });
        }
    }
    Ok(MrpiPolytopeOutcome::Limit(format!(
        "term limit {} reached",
        settings.max_terms
    )))
}

/// 2 Σ_{j<n} C(m − 1, j): the most regions of an arrangement of m hyperplanes through the
/// origin of Rⁿ, so the most vertices of a Minkowski sum whose summands have m edge directions.
pub fn sum_vertex_bound(n: usize, m: usize) -> u128 {
    if m == 0 {
        return 1;
    }
    let mut total: u128 = 0;
    let mut binom: u128 = 1; // C(m − 1, 0)
    for j in 0..n.min(m) {
        total = total.saturating_add(binom);
        binom = binom.saturating_mul((m - 1 - j) as u128) / (j as u128 + 1);
    }
    total.saturating_mul(2)
}

/// How [`mrpi_polytope`] ended.
#[derive(Debug, Clone)]
pub enum MrpiPolytopeOutcome {
    /// Found.
    Done {
        /// F(α, s).
        set: Box<crate::polytope::Polytope>,
        /// Terms.
        s: usize,
        /// Factor.
        alpha: f64,
        /// ∞-norm distance bound to the mRPI set.
        error_bound: f64,
    },
    /// A limit was hit first.
    Limit(String),
}
