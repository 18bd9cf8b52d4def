//! The default job until the tube engine lands: a short tour of the polytope algebra on the
//! shapes the engine will use (disturbance boxes, a contracting error map, tightening).

use super::CliError;
use crate::polytope::{reach_zonotope, Polytope, PolytopeError, Zonotope, ZonotopeLimits};
use nalgebra::DMatrix;

fn op<T>(what: &str, r: Result<T, PolytopeError>) -> Result<T, CliError> {
    r.map_err(|source| CliError::op(what, source))
}

/// Print the demonstration.
pub fn run(out: &mut dyn std::io::Write) -> Result<(), CliError> {
    writeln!(
        out,
        "tubesynth {} — polytope algebra demonstration",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(
        out,
        "(the tube engine of the later releases will replace this default job)"
    )?;
    // a lightly damped, contracting 2-D error map and a box disturbance, iterated as zonotopes
    let a = DMatrix::from_row_slice(2, 2, &[0.95, 0.10, -0.10, 0.90]);
    let w = op(
        "disturbance",
        Zonotope::from_box(&[0.0, 0.0], &[0.05, 0.02]),
    )?;
    let mut omega = Zonotope::point(nalgebra::DVector::zeros(2));
    for _ in 0..40 {
        omega = op("reach", reach_zonotope(&omega, &a, &w))?;
    }
    let r = omega.interval_radius();
    writeln!(
        out,
        "Ω₄₀ = A Ω₃₉ ⊕ W: {} generators, box radii [{:.4}, {:.4}]",
        omega.n_generators(),
        r[0],
        r[1]
    )?;
    let poly = op("convert", omega.to_polytope(&ZonotopeLimits::default()))?;
    let c = op("convert", poly.canonical())?;
    writeln!(
        out,
        "exact polygon: {} facets, {} vertices, area {:.5}",
        c.h.n_ineq(),
        c.vertices.ncols(),
        op("volume", poly.volume())?
    )?;
    let reduced = op("reduce", omega.reduce_girard(4))?;
    writeln!(
        out,
        "Girard reduction to order 4: {} generators, Hausdorff bound {:.2e}",
        reduced.zonotope.n_generators(),
        reduced.hausdorff_bound
    )?;
    // tighten a state box by the set
    let xi = op("box", Polytope::boxed(&[-2.0, -1.0], &[2.0, 1.0]))?;
    let tight = op("pontryagin", xi.pontryagin_diff(&poly))?;
    if op("pontryagin", tight.is_empty())? {
        writeln!(out, "Ξ ⊖ Ω is empty: the set does not fit in Ξ")?;
        return Ok(());
    }
    let (lo, hi) = op("box hull", tight.box_hull())?;
    writeln!(
        out,
        "Ξ ⊖ Ω: x₀ ∈ [{:.4}, {:.4}], x₁ ∈ [{:.4}, {:.4}]",
        lo[0], hi[0], lo[1], hi[1]
    )?;
    let back = op("minkowski", tight.minkowski_sum(&poly))?;
    writeln!(
        out,
        "(Ξ ⊖ Ω) ⊕ Ω ⊆ Ξ: {}",
        op("contains", xi.contains(&back))?
    )?;
    writeln!(out, "try: tubesynth poly --help")?;
    Ok(())
}
