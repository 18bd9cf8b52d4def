//! Comparison with references computed by others: Qhull (via SciPy) for facet enumeration
//! and cddlib (exact arithmetic, via pycddlib) for vertex enumeration. The fixtures are made by
//! `tools/gen_polytope_fixtures.py`; this test needs no Python.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;
use std::path::PathBuf;
use tubesynth::polytope::{HRep, Polytope};

#[derive(Deserialize)]
struct H {
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
}

#[derive(Deserialize)]
struct Fixture {
    name: String,
    kind: String,
    dim: usize,
    points: Option<Vec<Vec<f64>>>,
    h: Option<H>,
    vertices: Vec<Vec<f64>>,
    facets: Option<H>,
    irredundant_rows: Option<Vec<usize>>,
    volume: f64,
}

fn columns(n: usize, rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(n, rows.len(), |i, j| rows[j][i])
}

fn unit_rows(h: &H, n: usize) -> (DMatrix<f64>, DVector<f64>) {
    let mut a = DMatrix::from_fn(h.a.len(), n, |i, j| h.a[i][j]);
    let mut b = DVector::from_column_slice(&h.b);
    for i in 0..a.nrows() {
        let nr = a.row(i).norm();
        a.row_mut(i).scale_mut(1.0 / nr);
        b[i] /= nr;
    }
    (a, b)
}

fn fixtures() -> Vec<Fixture> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/fixtures exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            serde_json::from_str(&std::fs::read_to_string(p).unwrap())
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        })
        .collect()
}

fn check_volume(name: &str, ours: f64, reference: f64) {
    assert!(
        (ours - reference).abs() <= 1e-9 * reference.abs().max(1e-300),
        "{name}: volume {ours} vs reference {reference}"
    );
}

#[test]
fn facet_enumeration_matches_qhull() {
    let all = fixtures();
    let hulls: Vec<&Fixture> = all.iter().filter(|f| f.kind == "hull").collect();
    assert!(
        hulls.len() >= 15,
        "expected the hull fixtures, found {}",
        hulls.len()
    );
    for f in hulls {
        let n = f.dim;
        let p = Polytope::from_rows(n, f.points.as_ref().unwrap()).unwrap();
        let c = p.canonical().unwrap_or_else(|e| panic!("{}: {e}", f.name));
        let scale = c.vertices.amax().max(1.0);
        let reference_v = columns(n, &f.vertices);
        assert_eq!(
            c.vertices.ncols(),
            reference_v.ncols(),
            "{}: vertex count",
            f.name
        );
        assert!(
            same_point_sets(&c.vertices, &reference_v, 1e-12 * scale),
            "{}: vertices differ",
            f.name
        );
        let (ra, rb) = unit_rows(f.facets.as_ref().unwrap(), n);
        assert_eq!(c.h.n_ineq(), ra.nrows(), "{}: facet count", f.name);
        assert!(
            same_point_sets(
                &rows_as_points(&c.h.a, &c.h.b),
                &rows_as_points(&ra, &rb),
                1e-9 * scale
            ),
            "{}: facets differ",
            f.name
        );
        check_volume(&f.name, p.volume().unwrap(), f.volume);
    }
}

#[test]
fn vertex_enumeration_matches_cddlib() {
    let all = fixtures();
    let cases: Vec<&Fixture> = all.iter().filter(|f| f.kind == "vertex_enum").collect();
    assert!(
        cases.len() >= 15,
        "expected the vertex-enumeration fixtures, found {}",
        cases.len()
    );
    for f in cases {
        let n = f.dim;
        let h = f.h.as_ref().unwrap();
        let hr = HRep::new(
            DMatrix::from_fn(h.a.len(), n, |i, j| h.a[i][j]),
            DVector::from_column_slice(&h.b),
        )
        .unwrap();
        let p = Polytope::from_hrep(hr);
        let c = p.canonical().unwrap_or_else(|e| panic!("{}: {e}", f.name));
        let scale = c.vertices.amax().max(1e-300);
        let reference_v = columns(n, &f.vertices);
        assert_eq!(
            c.vertices.ncols(),
            reference_v.ncols(),
            "{}: vertex count",
            f.name
        );
        assert!(
            same_point_sets(&c.vertices, &reference_v, 1e-9 * scale),
            "{}: vertices differ",
            f.name
        );
        // the minimal H-form is exactly the reference's irredundant rows, normalised
        let (ua, ub) = unit_rows(h, n);
        let idx = f.irredundant_rows.as_ref().unwrap();
        let ra = DMatrix::from_fn(idx.len(), n, |i, j| ua[(idx[i], j)]);
        let rb = DVector::from_fn(idx.len(), |i, _| ub[idx[i]]);
        assert_eq!(c.h.n_ineq(), idx.len(), "{}: facet count", f.name);
        assert!(
            same_point_sets(
                &rows_as_points(&c.h.a, &c.h.b),
                &rows_as_points(&ra, &rb),
                1e-12 * scale.max(1.0)
            ),
            "{}: facets differ",
            f.name
        );
        check_volume(&f.name, p.volume().unwrap(), f.volume);
    }
}
