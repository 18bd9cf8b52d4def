//! The discrete algebraic Riccati equation (DARE) and the LQR gain of the tube.
//!
//! X = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q is solved by the structure-preserving doubling
//! algorithm (Chu, Fan & Lin 2005): with A₀ = A, G₀ = BR⁻¹Bᵀ, H₀ = Q and W = I + GₖHₖ,
//!
//! ```text
//! Aₖ₊₁ = Aₖ W⁻¹ Aₖ,   Gₖ₊₁ = Gₖ + Aₖ W⁻¹ Gₖ Aₖᵀ,   Hₖ₊₁ = Hₖ + Aₖᵀ Hₖ W⁻¹ Aₖ,
//! ```
//!
//! Hₖ converges quadratically to the stabilising solution when (A, B) is stabilisable and
//! (A, Q^{1/2}) detectable (Q positive definite here). The result is accepted only when the
//! residual is below [`RESIDUAL_TOL`] relative to ‖X‖ and the closed loop A + BK is strictly
//! stable; otherwise a Popov–Belevitch–Hautus test names the unstable mode that B cannot
//! reach, so an unstabilisable pair is an error, never a wrong gain.
//!
//! **Sign convention:** u = K e, K = −(R + BᵀXB)⁻¹BᵀXA, closed loop A_K = A + BK.

use super::VehicleError;
use nalgebra::{Complex, DMatrix};

/// Largest accepted ‖residual‖_F / max(1, ‖X‖_F).
pub const RESIDUAL_TOL: f64 = 1e-9;
/// Doubling steps before giving up (convergence is quadratic: 10–30 are typical).
const MAX_DOUBLINGS: usize = 200;

/// The stabilising solution of the DARE with its gain and diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct DareSolution {
    /// X, symmetric positive semidefinite.
    pub x: DMatrix<f64>,
    /// K = −(R + BᵀXB)⁻¹BᵀXA (u = K e).
    pub k: DMatrix<f64>,
    /// Spectral radius of A + BK (< 1).
    pub rho_closed_loop: f64,
    /// Relative residual of the equation.
    pub residual: f64,
    /// Doubling steps used.
    pub iterations: usize,
}

fn check_shapes(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(), VehicleError> {
    let (n, m) = (a.nrows(), b.ncols());
    let ok = a.is_square()
        && b.nrows() == n
        && q.shape() == (n, n)
        && r.shape() == (m, m)
        && n > 0
        && m > 0;
    if !ok {
        return Err(VehicleError::Dimension(format!(
            "A {:?}, B {:?}, Q {:?}, R {:?}",
            a.shape(),
            b.shape(),
            q.shape(),
            r.shape()
        )));
    }
    if a.iter()
        .chain(b.iter())
        .chain(q.iter())
        .chain(r.iter())
        .any(|x| !x.is_finite())
    {
        return Err(VehicleError::Dimension(
            "non-finite entry in A, B, Q or R".into(),
        ));
    }
    Ok(())
}

/// Spectral radius of a square matrix.
pub fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// The stabilising solution of the DARE for (A, B, Q, R), Q and R symmetric positive definite.
pub fn solve_dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DareSolution, VehicleError> {
    check_shapes(a, b, q, r)?;
    let n = a.nrows();
    let sym = |m: &DMatrix<f64>| (m + m.transpose()) * 0.5;
    let (q, r) = (sym(q), sym(r));
    if q.clone().cholesky().is_none() {
        return Err(VehicleError::Parameter {
            field: "q",
            problem: "must be symmetric positive definite".into(),
        });
    }
    let Some(r_chol) = r.clone().cholesky() else {
        return Err(VehicleError::Parameter {
            field: "r",
            problem: "must be symmetric positive definite".into(),
        });
    };
    let eye = DMatrix::<f64>::identity(n, n);
    let mut ak = a.clone();
    let mut gk = sym(&(b * r_chol.solve(&b.transpose())));
    let mut hk = q.clone();
    let mut converged = None;
    for it in 1..=MAX_DOUBLINGS {
        let w = &eye + &gk * &hk;
        let lu = w.lu();
        let (Some(wa), Some(wg)) = (lu.solve(&ak), lu.solve(&gk)) else {
            break;
        };
        let h_next = sym(&(&hk + ak.transpose() * &hk * &wa));
        let g_next = sym(&(&gk + &ak * &wg * ak.transpose()));
        let a_next = &ak * &wa;
        if !h_next.iter().all(|x| x.is_finite()) {
            break;
        }
        let change = (&h_next - &hk).norm() / h_next.norm().max(1e-300);
        hk = h_next;
        gk = g_next;
        ak = a_next;
        if change <= 1e-15 || ak.norm() <= 1e-300 {
            converged = Some(it);
            break;
        }
    }
    let fail = |why: String| -> VehicleError {
        match unreachable_unstable_mode(a, b) {
            Some(mode) => VehicleError::NotStabilisable(mode),
            None => VehicleError::Riccati(why),
        }
    };
    let Some(iterations) = converged else {
        return Err(fail(format!(
            "no convergence in {MAX_DOUBLINGS} doubling steps"
        )));
    };
    let mut x = hk;
    let Some(mut k) = gain(a, b, &r, &x) else {
        return Err(fail("R + BᵀXB is not positive definite".into()));
    };
    let mut residual = dare_residual(a, b, &q, &x, &k);
    // Newton–Hewer polish: X ← solution of X = A_Kᵀ X A_K + Q + KᵀRK, while the residual falls.
    // It recovers the digits doubling loses when R is ill-conditioned (G = BR⁻¹Bᵀ).
    for _ in 0..3 {
        let Some(xn) = stein(&(a + b * &k), &(&q + k.transpose() * &r * &k)) else {
            break;
        };
        let Some(kn) = gain(a, b, &r, &xn) else { break };
        let rn = dare_residual(a, b, &q, &xn, &kn);
        if rn.is_nan() || rn >= residual {
            break;
        }
        (x, k, residual) = (sym(&xn), kn, rn);
    }
    let rho = spectral_radius(&(a + b * &k));
    if residual > RESIDUAL_TOL || rho.is_nan() || rho >= 1.0 {
        return Err(fail(format!(
            "residual {residual:.1e}, closed-loop spectral radius {rho:.6}"
        )));
    }
    Ok(DareSolution {
        x,
        k,
        rho_closed_loop: rho,
        residual,
        iterations,
    })
}

/// K = −(R + BᵀXB)⁻¹BᵀXA (None if R + BᵀXB is not positive definite).
fn gain(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let s = r + b.transpose() * x * b;
    Some(-s.cholesky()?.solve(&(b.transpose() * x * a)))
}

/// ‖AᵀXA − X + AᵀXBK + Q‖_F / max(1, ‖X‖_F) (with K the gain of X this is the DARE residual).
fn dare_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> f64 {
    (a.transpose() * x * a - x + a.transpose() * x * b * k + q).norm() / x.norm().max(1.0)
}

/// The solution of the Stein equation X = Fᵀ X F + C (F stable), by the Kronecker form
/// (I − Fᵀ ⊗ Fᵀ) vec X = vec C: n² unknowns, fine for the blocks here (n ≤ 8).
fn stein(f: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = f.nrows();
    let ft = f.transpose();
    let m = DMatrix::<f64>::identity(n * n, n * n) - ft.kronecker(&ft);
    let v = m
        .lu()
        .solve(&DMatrix::from_column_slice(n * n, 1, c.as_slice()))?;
    Some(DMatrix::from_column_slice(n, n, v.as_slice()))
}

/// The infinite-horizon discrete LQR gain K (u = K e) for (A, B, Q, R).
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, VehicleError> {
    Ok(solve_dare(a, b, q, r)?.k)
}

/// PBH test: an eigenvalue λ of A with |λ| ≥ 1 at which [A − λI, B] loses rank, described.
fn unreachable_unstable_mode(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Option<String> {
    let n = a.nrows();
    let scale = a.norm().max(b.norm()).max(1e-300);
    for lambda in a.complex_eigenvalues().iter() {
        if lambda.norm() < 1.0 - 1e-12 {
            continue;
        }
        let mut m = DMatrix::<Complex<f64>>::zeros(n, n + b.ncols());
        for i in 0..n {
            for j in 0..n {
                m[(i, j)] = Complex::new(a[(i, j)], 0.0)
                    - if i == j {
                        *lambda
                    } else {
                        Complex::new(0.0, 0.0)
                    };
            }
            for j in 0..b.ncols() {
                m[(i, n + j)] = Complex::new(b[(i, j)], 0.0);
            }
        }
        let smin = m
            .svd(false, false)
            .singular_values
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if smin <= 1e-9 * scale {
            return Some(format!(
                "the mode λ = {:.6}{:+.6}i (|λ| = {:.6}) is not reachable from B",
                lambda.re,
                lambda.im,
                lambda.norm()
            ));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_dare_has_the_closed_form() {
        // x = a²x − a²b²x²/(r + b²x) + q  ⇒  b²x² + (r − a²r − qb²)x − qr = 0
        let (a, b, q, r): (f64, f64, f64, f64) = (1.2, 0.5, 2.0, 0.7);
        let c1 = r - a * a * r - q * b * b;
        let x = (-c1 + (c1 * c1 + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b);
        let s = solve_dare(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            &DMatrix::from_element(1, 1, q),
            &DMatrix::from_element(1, 1, r),
        )
        .unwrap();
        assert!((s.x[(0, 0)] - x).abs() <= 1e-12 * x);
        assert!((s.k[(0, 0)] + b * x * a / (r + b * b * x)).abs() < 1e-12);
        assert!(s.rho_closed_loop < 1.0);
    }

    #[test]
    fn unstabilisable_pairs_are_refused() {
        let a = DMatrix::from_row_slice(2, 2, &[1.5, 0.0, 0.0, 0.5]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let e = solve_dare(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
        assert!(matches!(e, VehicleError::NotStabilisable(_)), "{e}");
        assert!(e.to_string().contains("1.5"), "{e}");
        // a stable uncontrollable mode is fine
        let a = DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, 1.5]);
        assert!(solve_dare(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).is_ok());
        // bad weights
        let e = solve_dare(&a, &b, &DMatrix::zeros(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
        assert!(e.to_string().starts_with("q:"));
    }
}
