//! Sound bounds on the nonlinearity g over the envelope Ξ (SPEC §7).
//!
//! **Componentwise.** J̄ ≥ 0 with J̄ᵢⱼ ≥ sup_Ξ |∂gᵢ/∂ξⱼ|. Each non-zero entry of ∂g/∂ξ
//! (see [`super::BicycleModel::jacobian_g`]) is a product of functions of *separate* interval
//! variables, each monotone, so its supremum over the box is attained at interval end points
//! and is computed in closed form:
//!
//! | entry | expression | supremum |
//! |---|---|---|
//! | (0,1), (1,0) | ∓ψ̇ | max \|ψ̇\| over the (vy, ψ̇) polygon |
//! | (0,2), (4,3) | −Δv, Δv | max \|vx − v̄\| |
//! | (1,2) | vy − 2pψ̇ | max over the vertices of the (vy, ψ̇) polygon |
//! | (2,0) | −c Δv/(v̄ vx) | (c/v̄) max \|1 − v̄/vx\| |
//! | (2,2) | c(p+b) Δv/(v̄ vx) | (c(p+b)/v̄) max \|1 − v̄/vx\| |
//! | (2,1) | −c α / vx² | c max\|α\| / v_min², α = vy − (p+b)ψ̇ over the box ∩ slip bound |
//! | (4,1) | e_psi | max \|e_psi\| |
//!
//! with c = 2bC_α/I_z and Δv = vx − v̄. The (vy, ψ̇) polygon is the box intersected with the
//! slip slab |vy − (p+b)ψ̇| ≤ tan(α_max) v_min; a linear function's largest modulus on it is
//! attained at a vertex. Its vertices are found directly: every vertex is the crossing of two of
//! the six boundary lines (a box side with another box side or with a slab side — the two slab
//! sides are parallel), so the twelve crossings that satisfy all six inequalities (to
//! [`VERTEX_TOLERANCE`], far above their rounding) contain every vertex; a crossing kept by the
//! tolerance but just outside only raises the maximum, so the bound stays sound. Every value is enlarged by [`ROUNDING_MARGIN`] to cover
//! floating-point rounding, so the bound is sound, and it is tight (attained on Ξ's boundary).
//! By the mean-value theorem on the convex Ξ, |g(ξ) − g(ξ̄)| ≤ J̄ |ξ − ξ̄| componentwise, and
//! |Γ(g(ξ) − g(ξ̄))| ≤ |Γ| J̄ |ξ − ξ̄|.
//!
//! **Paper (18).** One Lipschitz constant L ≥ sup_Ξ ‖∂g/∂ξ‖₂: since |J| ≤ J̄ entrywise,
//! ‖J‖₂ ≤ ‖ |J| ‖₂ ≤ ‖J̄‖₂, so L = ‖J̄‖₂ is sound; likewise L_d = ‖ |Γ| J̄ ‖₂ ≥ Lip(Γg).

use super::{BicycleModel, Envelope, VehicleError};
use nalgebra::SMatrix;

/// Relative enlargement of each analytic supremum against rounding.
pub const ROUNDING_MARGIN: f64 = 1e-12;
/// Relative tolerance with which a crossing of two boundary lines must satisfy the polygon's
/// inequalities to count as a vertex (crossings are computed to a few unit roundoffs).
pub const VERTEX_TOLERANCE: f64 = 1e-12;

/// The bounds of g over an envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearityBounds {
    /// J̄ ≥ sup |∂g/∂ξ| entrywise.
    pub jbar: SMatrix<f64, 6, 6>,
    /// |Γ| J̄: componentwise bound of the discrete nonlinearity.
    pub jbar_d: SMatrix<f64, 6, 6>,
    /// L ≥ sup ‖∂g/∂ξ‖₂.
    pub lipschitz: f64,
    /// L_d ≥ Lipschitz constant of Γ g.
    pub lipschitz_d: f64,
}

/// `x ≤ b` up to [`VERTEX_TOLERANCE`] relative to the magnitudes involved.
fn below(x: f64, b: f64, scale: f64) -> bool {
    x <= b + VERTEX_TOLERANCE * (x.abs() + b.abs() + scale)
}

/// Vertices of {(vy, ψ̇) : box, |vy − k ψ̇| ≤ slip bound} (k > 0), as the feasible crossings
/// of its boundary lines.
fn lateral_polygon(env: &Envelope, k: f64) -> Result<Vec<(f64, f64)>, VehicleError> {
    let sb = env.slip_bound();
    let (v_lo, v_hi, r_lo, r_hi) = (env.lo[0], env.hi[0], env.lo[2], env.hi[2]);
    let mut crossings = Vec::with_capacity(12);
    for vy in [v_lo, v_hi] {
        for r in [r_lo, r_hi] {
            crossings.push((vy, r));
        }
        for c in [sb, -sb] {
            crossings.push((vy, (vy - c) / k));
        }
    }
    for r in [r_lo, r_hi] {
        for c in [sb, -sb] {
            crossings.push((k * r + c, r));
        }
    }
    let inside = |&(vy, r): &(f64, f64)| {
        let slip = vy - k * r;
        let slip_scale = vy.abs() + (k * r).abs();
        below(vy, v_hi, 0.0)
            && below(v_lo, vy, 0.0)
            && below(r, r_hi, 0.0)
            && below(r_lo, r, 0.0)
            && below(slip.abs(), sb, slip_scale)
    };
    let v: Vec<(f64, f64)> = crossings.into_iter().filter(inside).collect();
    if v.is_empty() {
        return Err(VehicleError::Parameter {
            field: "envelope",
            problem: "the slip bound excludes every (vy_p, yaw_rate) of the box".into(),
        });
    }
    Ok(v)
}

fn max_abs(lo: f64, hi: f64) -> f64 {
    lo.abs().max(hi.abs())
}

/// J̄, |Γ|J̄, L and L_d of `model` over `env`, with Γ of the discretisation.
pub fn nonlinearity_bounds(
    model: &BicycleModel,
    env: &Envelope,
    gamma: &SMatrix<f64, 6, 6>,
) -> Result<NonlinearityBounds, VehicleError> {
    env.validate()?;
    let (p, b, v) = (model.params.p(), model.params.b, model.v_nominal);
    let c = 2.0 * b * model.params.cornering_stiffness / model.params.yaw_inertia;
    let (lo, hi) = (&env.lo, &env.hi);
    // (vy_p, ψ̇) range over the polygon box ∩ {|vy − (p+b)ψ̇| ≤ slip bound}: linear
    // functions of them take their extreme values at its vertices
    let poly = lateral_polygon(env, p + b)?;
    let sup_lin = |cv: f64, cr: f64| {
        poly.iter()
            .map(|&(vy, r)| (cv * vy + cr * r).abs())
            .fold(0.0, f64::max)
    };
    let r = sup_lin(0.0, 1.0);
    let dv = max_abs(lo[1] - v, hi[1] - v);
    let rel = max_abs(1.0 - v / lo[1], 1.0 - v / hi[1]);
    let alpha = sup_lin(1.0, -(p + b));
    let mut j = SMatrix::<f64, 6, 6>::zeros();
    j[(0, 1)] = r;
    j[(0, 2)] = dv;
    j[(1, 0)] = r;
    j[(1, 2)] = sup_lin(1.0, -2.0 * p);
    j[(2, 0)] = c / v * rel;
    j[(2, 1)] = c * alpha / (lo[1] * lo[1]);
    j[(2, 2)] = c * (p + b) / v * rel;
    j[(4, 1)] = max_abs(lo[3], hi[3]);
    j[(4, 3)] = dv;
    j *= 1.0 + ROUNDING_MARGIN;
    let jbar_d = gamma.abs() * j * (1.0 + ROUNDING_MARGIN);
    let norm2 = |m: &SMatrix<f64, 6, 6>| m.singular_values().max() * (1.0 + ROUNDING_MARGIN);
    Ok(NonlinearityBounds {
        jbar: j,
        jbar_d,
        lipschitz: norm2(&j),
        lipschitz_d: norm2(&jbar_d),
    })
}
