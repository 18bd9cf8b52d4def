//! H-forms whose numbers were printed with 9 significant digits: the facets of random hulls in
//! 3-D to 6-D, as Qhull gives them, rounded. References: the exact vertex set of the rounded
//! rows, by cddlib in rational arithmetic (`tools/gen_rounded_fixtures.py`). This test needs
//! no Python.
//!
//! Every case must answer, and the answer must meet the two-sided bound of `docs/polytope.md`:
//! every returned vertex within δ of an exact one and every exact vertex within δ of a returned
//! one, δ = [`VENUM_DELTA`]·scale. The operations built on the conversion must answer too.

mod common;

use nalgebra::DVector;
use serde::Deserialize;
use tubesynth::polytope::tolerance::VENUM_DELTA;
use tubesynth::polytope::{HRep, Polytope};

#[derive(Deserialize)]
struct Fixture {
    name: String,
    dim: usize,
    digits: u32,
    h: common::HRows,
    vertices: Vec<Vec<f64>>,
    scale: f64,
    /// The largest width of the set along an axis.
    extent: f64,
}

fn fixtures() -> Vec<Fixture> {
    common::json_fixtures("rounded")
}

fn polytope(f: &Fixture) -> Polytope {
    let (a, b) = f.h.matrices(f.dim);
    Polytope::from_hrep(HRep::new(a, b).unwrap())
}

/// The largest distance from a point of `from` to its nearest point of `to` (Euclidean).
fn one_sided(from: &[DVector<f64>], to: &[DVector<f64>]) -> f64 {
    from.iter()
        .map(|p| {
            to.iter()
                .map(|q| (p - q).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

#[test]
fn rounded_facets_convert_within_the_two_sided_bound() {
    let all = fixtures();
    assert!(all.len() >= 4 * 23, "fixtures missing: {}", all.len());
    let mut per_dim = [0usize; 7];
    let mut worst = 0.0_f64;
    let mut failures = Vec::new();
    for f in &all {
        let p = polytope(f);
        let v = match p.vertices() {
            Ok(v) => v.clone(),
            Err(e) => {
                failures.push(format!("{}: {e}", f.name));
                continue;
            }
        };
        let ours: Vec<DVector<f64>> = v.column_iter().map(|c| c.into_owned()).collect();
        let exact: Vec<DVector<f64>> = f
            .vertices
            .iter()
            .map(|r| DVector::from_column_slice(r))
            .collect();
        // rounded rows: the exact vertex set, two-sided; full precision: every returned vertex
        // is exact, and every exact vertex lies within δ of the returned set's hull (rows that
        // meet within the resolution leave exact vertices on the faces, which are not returned)
        let d = if f.digits == 9 {
            one_sided(&ours, &exact).max(one_sided(&exact, &ours)) / f.scale
        } else {
            let hull = Polytope::from_points(v.clone()).unwrap();
            let h = hull.hrep().unwrap();
            let outside = exact
                .iter()
                .map(|x| (&h.a * x - &h.b).max())
                .fold(0.0_f64, f64::max);
            one_sided(&ours, &exact).max(outside) / f.scale
        };
        worst = worst.max(d);
        if d > VENUM_DELTA {
            failures.push(format!(
                "{}: Hausdorff distance to the exact vertices {d:.2e}·scale ({} vs {} vertices)",
                f.name,
                ours.len(),
                exact.len()
            ));
        }
        if f.digits == 9 {
            per_dim[f.dim] += 1;
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    for (n, &count) in per_dim.iter().enumerate().skip(3) {
        assert!(count >= 20, "{count} rounded cases in {n}-D");
    }
    eprintln!("worst two-sided distance: {worst:.2e}·scale");
}

#[test]
fn operations_built_on_the_conversion_answer() {
    for f in fixtures().iter().filter(|f| f.digits == 9).step_by(3) {
        let p = polytope(f);
        let n = f.dim;
        // a box well inside the inscribed ball, so the difference is not empty
        let w = p.chebyshev().unwrap().radius / (2.0 * (n as f64).sqrt());
        let small = Polytope::boxed(&vec![-w; n], &vec![w; n]).unwrap();
        let tight = p
            .pontryagin_diff(&small)
            .unwrap_or_else(|e| panic!("{}: pontryagin: {e}", f.name));
        let tv = tight.vertices().map(|v| v.ncols());
        assert!(matches!(tv, Ok(k) if k > n), "{}: P ⊖ B: {tv:?}", f.name);
        let shifted = p
            .translate(&DVector::from_element(n, 0.05 * f.extent))
            .unwrap();
        let cap = p
            .intersect(&shifted)
            .unwrap_or_else(|e| panic!("{}: intersection: {e}", f.name));
        assert!(cap.vertices().is_ok(), "{}: P ∩ (P + t)", f.name);
        let union = p
            .hull_union(&shifted)
            .unwrap_or_else(|e| panic!("{}: hull of the union: {e}", f.name));
        assert!(
            union.hrep().is_ok(),
            "{}: hull(P ∪ (P + t)): {:?}",
            f.name,
            union.hrep().err()
        );
        let proj = p
            .project(&[0, 1])
            .unwrap_or_else(|e| panic!("{}: projection: {e}", f.name));
        assert!(proj.vertices().is_ok(), "{}: projection", f.name);
    }
}
