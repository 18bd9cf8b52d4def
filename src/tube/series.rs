//! Sound entrywise bounds of the nonnegative series S = Σ_{k≥0} |L A^k G|.
//!
//! Truncating after s terms alone would give a lower bound. With N = |A^s| (entrywise) and
//! ‖N‖_∞ < 1 we have |A^{s+j} G| ≤ N |A^j G|, so the full series T = Σ_k |A^k G| satisfies
//! T ≤ P + N T with P = Σ_{k<s} |A^k G|, hence T ≤ (I − N)⁻¹ P (a nonnegative inverse, the
//! Neumann series of N). For a left factor, Σ_k |L A^k G| ≤ Σ_{k<s} |L A^k G| + |L A^s| T.
//! s is taken large enough that ‖N‖_∞ ≤ [`SERIES_TAIL`], so the tail adds at most that
//! fraction.

use super::TubeError;
use nalgebra::DMatrix;

/// Largest ‖|A^s|‖_∞ at which the series is cut (relative size of the tail bound).
pub const SERIES_TAIL: f64 = 1e-9;
/// Most terms summed before the closed loop is declared too slow.
pub const MAX_SERIES_TERMS: usize = 1_000_000;

/// Upper bounds of Σ_k |A^k G| and, when `left` is given, of Σ_k |L A^k G|.
#[derive(Debug, Clone, PartialEq)]
pub struct AbsSeries {
    /// Bound of Σ_k |A^k G|.
    pub plain: DMatrix<f64>,
    /// Bound of Σ_k |L A^k G| (empty when no left factor was given).
    pub left: DMatrix<f64>,
    /// Terms summed explicitly.
    pub terms: usize,
}

/// The series bounds for a Schur-stable `a`.
pub fn abs_series(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    left: Option<&DMatrix<f64>>,
) -> Result<AbsSeries, TubeError> {
    let n = a.nrows();
    if a.ncols() != n || g.nrows() != n || left.is_some_and(|l| l.ncols() != n) {
        return Err(TubeError::Input(
            "series: A must be square and G, L conformable".into(),
        ));
    }
    let rho = crate::vehicle::spectral_radius(a);
    if !rho.is_finite() || rho >= 1.0 {
        return Err(TubeError::Unstable(rho));
    }
    let mut power = DMatrix::<f64>::identity(n, n);
    let mut plain = DMatrix::<f64>::zeros(n, g.ncols());
    let mut with_left = left.map(|l| DMatrix::<f64>::zeros(l.nrows(), g.ncols()));
    let mut terms = 0;
    loop {
        let pg = &power * g;
        plain += pg.abs();
        if let (Some(l), Some(acc)) = (left, with_left.as_mut()) {
            *acc += (l * &pg).abs();
        }
        power = a * &power;
        terms += 1;
        if power.abs().row_sum().max() <= SERIES_TAIL {
            break;
        }
        if terms >= MAX_SERIES_TERMS {
            return Err(TubeError::Limit(format!(
                "series Σ|A_K^k|: ‖A_K^k‖ still above {SERIES_TAIL:e} after {terms} terms \
                 (spectral radius {rho:.9}); the closed loop is too slow"
            )));
        }
    }
    let nabs = power.abs();
    let inv = (DMatrix::<f64>::identity(n, n) - &nabs)
        .try_inverse()
        .ok_or_else(|| TubeError::Input("series: I − |A^s| is singular".into()))?;
    // the Neumann inverse is entrywise ≥ 0; clamp rounding noise so the bound stays an upper one
    let plain = inv.map(|x| x.max(0.0)) * plain;
    let left = match (left, with_left) {
        (Some(l), Some(acc)) => acc + (l * &power).abs() * &plain,
        _ => DMatrix::zeros(0, g.ncols()),
    };
    Ok(AbsSeries { plain, left, terms })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_series_is_bounded_tightly() {
        let a = DMatrix::from_element(1, 1, -0.9);
        let g = DMatrix::from_element(1, 1, 2.0);
        let l = DMatrix::from_element(1, 1, 3.0);
        let s = abs_series(&a, &g, Some(&l)).unwrap();
        let exact = 2.0 / (1.0 - 0.9);
        // an upper bound up to rounding (1e-14), and tight to the tail bound
        let within = |x: f64, e: f64| x >= e * (1.0 - 1e-14) && x <= e * (1.0 + 1e-8);
        assert!(within(s.plain[(0, 0)], exact), "{}", s.plain[(0, 0)]);
        assert!(within(s.left[(0, 0)], 3.0 * exact), "{}", s.left[(0, 0)]);
    }

    #[test]
    fn unstable_loop_is_refused() {
        let a = DMatrix::from_element(1, 1, 1.0);
        let g = DMatrix::from_element(1, 1, 1.0);
        assert!(matches!(
            abs_series(&a, &g, None),
            Err(TubeError::Unstable(_))
        ));
    }
}
