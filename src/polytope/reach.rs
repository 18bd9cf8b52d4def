//! One-step reach sets of a linear system x⁺ = A x + B u + w:
//! `reach(S, A, W) = A S ⊕ W` and `reach_with_input(S, A, B, U, W) = A S ⊕ B U ⊕ W`,
//! for polytopes (V-form) and zonotopes (exact generator algebra).

use super::error::Result;
use super::polytope::Polytope;
use super::zonotope::Zonotope;
use nalgebra::DMatrix;

/// A S ⊕ W for polytopes.
pub fn reach(s: &Polytope, a: &DMatrix<f64>, w: &Polytope) -> Result<Polytope> {
    s.linear_map(a)?.minkowski_sum(w)
}

/// A S ⊕ B U ⊕ W for polytopes.
pub fn reach_with_input(
    s: &Polytope,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    u: &Polytope,
    w: &Polytope,
) -> Result<Polytope> {
    reach(s, a, w)?.minkowski_sum(&u.linear_map(b)?)
}

/// A S ⊕ W for zonotopes.
pub fn reach_zonotope(s: &Zonotope, a: &DMatrix<f64>, w: &Zonotope) -> Result<Zonotope> {
    s.linear_map(a)?.minkowski_sum(w)
}

/// A S ⊕ B U ⊕ W for zonotopes.
pub fn reach_zonotope_with_input(
    s: &Zonotope,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    u: &Zonotope,
    w: &Zonotope,
) -> Result<Zonotope> {
    reach_zonotope(s, a, w)?.minkowski_sum(&u.linear_map(b)?)
}
