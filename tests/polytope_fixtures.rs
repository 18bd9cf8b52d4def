//! Comparison with references computed by others: Qhull (via SciPy) for facet enumeration
//! and cddlib (exact arithmetic, via pycddlib) for vertex enumeration. The fixtures are made by
//! `tools/gen_polytope_fixtures.py`; this test needs no Python.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;
use tubesynth::polytope::{HRep, Polytope};

#[derive(Deserialize)]
struct Fixture {
    name: String,
    kind: String,
    dim: usize,
    points: Option<Vec<Vec<f64>>>,
    h: Option<common::HRows>,
    vertices: Vec<Vec<f64>>,
    facets: Option<common::HRows>,
    irredundant_rows: Option<Vec<usize>>,
    volume: f64,
}

fn columns(n: usize, rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(n, rows.len(), |i, j| rows[j][i])
}

fn unit_rows(h: &common::HRows, n: usize) -> (DMatrix<f64>, DVector<f64>) {
    let (mut a, mut b) = h.matrices(n);
    for i in 0..a.nrows() {
        let nr = a.row(i).norm();
        a.row_mut(i).scale_mut(1.0 / nr);
        b[i] /= nr;
    }
    (a, b)
}

fn fixtures() -> Vec<Fixture> {
    json_fixtures("")
}

/// The fixtures of one kind (at least `min` of them).
fn of_kind(all: &[Fixture], kind: &str, min: usize) -> Vec<usize> {
    let idx: Vec<usize> = (0..all.len()).filter(|&i| all[i].kind == kind).collect();
    assert!(
        idx.len() >= min,
        "expected the {kind} fixtures, found {}",
        idx.len()
    );
    idx
}

/// Our canonical form of `p` against the fixture: vertex set, facet rows (unit rows `ra, rb`)
/// and volume, with the vertex and facet tolerances relative to the vertex scale.
fn check(f: &Fixture, p: &Polytope, ra: &DMatrix<f64>, rb: &DVector<f64>, vtol: f64, ftol: f64) {
    let c = p.canonical().unwrap_or_else(|e| panic!("{}: {e}", f.name));
    let scale = c.vertices.amax().max(1e-300);
    let reference_v = columns(f.dim, &f.vertices);
    assert_eq!(
        c.vertices.ncols(),
        reference_v.ncols(),
        "{}: vertex count",
        f.name
    );
    assert!(
        same_point_sets(&c.vertices, &reference_v, vtol * scale),
        "{}: vertices differ",
        f.name
    );
    assert_eq!(c.h.n_ineq(), ra.nrows(), "{}: facet count", f.name);
    assert!(
        same_point_sets(
            &rows_as_points(&c.h.a, &c.h.b),
            &rows_as_points(ra, rb),
            ftol * scale.max(1.0)
        ),
        "{}: facets differ",
        f.name
    );
    let (ours, reference) = (p.volume().unwrap(), f.volume);
    assert!(
        (ours - reference).abs() <= 1e-9 * reference.abs().max(1e-300),
        "{}: volume {ours} vs reference {reference}",
        f.name
    );
}

#[test]
fn facet_enumeration_matches_qhull() {
    let all = fixtures();
    for i in of_kind(&all, "hull", 15) {
        let f = &all[i];
        let p = Polytope::from_rows(f.dim, f.points.as_ref().unwrap()).unwrap();
        let (ra, rb) = unit_rows(f.facets.as_ref().unwrap(), f.dim);
        check(f, &p, &ra, &rb, 1e-12, 1e-9);
    }
}

#[test]
fn vertex_enumeration_matches_cddlib() {
    let all = fixtures();
    for i in of_kind(&all, "vertex_enum", 15) {
        let f = &all[i];
        let (n, h) = (f.dim, f.h.as_ref().unwrap());
        let (a, b) = h.matrices(n);
        let hr = HRep::new(a, b).unwrap();
        let p = Polytope::from_hrep(hr);
        // the minimal H-form is exactly the reference's irredundant rows, normalised
        let (ua, ub) = unit_rows(h, n);
        let idx = f.irredundant_rows.as_ref().unwrap();
        let ra = DMatrix::from_fn(idx.len(), n, |i, j| ua[(idx[i], j)]);
        let rb = DVector::from_fn(idx.len(), |i, _| ub[idx[i]]);
        check(f, &p, &ra, &rb, 1e-9, 1e-12);
    }
}
