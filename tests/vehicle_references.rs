//! The matrix exponential and the DARE solver against SciPy (`expm`, `solve_discrete_are`);
//! fixtures from `tools/gen_model_fixtures.py`, no Python needed here.

use nalgebra::DMatrix;
use serde::Deserialize;
use tubesynth::vehicle::{expm, solve_dare, VehicleError};

fn m(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let c = rows.first().map_or(0, |r| r.len());
    DMatrix::from_fn(rows.len(), c, |i, j| rows[i][j])
}

fn load<T: for<'de> Deserialize<'de>>(name: &str) -> T {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/model")
        .join(name);
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap()
}

#[derive(Deserialize)]
struct ExpmCase {
    name: String,
    a: Vec<Vec<f64>>,
    expm: Vec<Vec<f64>>,
}
#[derive(Deserialize)]
struct ExpmFile {
    cases: Vec<ExpmCase>,
}

#[test]
fn expm_matches_scipy_to_1e_12() {
    let f: ExpmFile = load("expm.json");
    assert!(f.cases.len() >= 20);
    let mut worst: f64 = 0.0;
    for c in &f.cases {
        let (a, want) = (m(&c.a), m(&c.expm));
        let got = expm(&a);
        let err = (&got - &want).norm() / want.norm().max(1e-300);
        assert!(err <= 1e-12, "{}: relative error {err:.2e}", c.name);
        worst = worst.max(err);
    }
    eprintln!(
        "expm: worst relative error {worst:.2e} over {} cases",
        f.cases.len()
    );
}

#[derive(Deserialize)]
struct DareCase {
    name: String,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    q: Vec<Vec<f64>>,
    r: Vec<Vec<f64>>,
    x: Option<Vec<Vec<f64>>>,
    k: Option<Vec<Vec<f64>>>,
}
#[derive(Deserialize)]
struct DareFile {
    cases: Vec<DareCase>,
    unstabilisable: Vec<DareCase>,
}

#[test]
fn dare_matches_scipy_to_1e_9() {
    let f: DareFile = load("dare.json");
    assert!(f.cases.len() >= 20);
    let (mut wx, mut wk): (f64, f64) = (0.0, 0.0);
    for c in &f.cases {
        let s = solve_dare(&m(&c.a), &m(&c.b), &m(&c.q), &m(&c.r))
            .unwrap_or_else(|e| panic!("{}: {e}", c.name));
        let (x, k) = (m(c.x.as_ref().unwrap()), m(c.k.as_ref().unwrap()));
        let ex = (&s.x - &x).norm() / x.norm();
        let ek = (&s.k - &k).norm() / k.norm().max(1e-300);
        assert!(ex <= 1e-9, "{}: X relative error {ex:.2e}", c.name);
        assert!(ek <= 1e-9, "{}: K relative error {ek:.2e}", c.name);
        assert!(s.rho_closed_loop < 1.0);
        (wx, wk) = (wx.max(ex), wk.max(ek));
    }
    eprintln!(
        "dare: worst relative error X {wx:.2e}, K {wk:.2e} over {} cases",
        f.cases.len()
    );
    assert!(f.unstabilisable.len() >= 3);
    for c in &f.unstabilisable {
        match solve_dare(&m(&c.a), &m(&c.b), &m(&c.q), &m(&c.r)) {
            Err(VehicleError::NotStabilisable(why)) => {
                assert!(why.contains("not reachable"), "{}: {why}", c.name)
            }
            other => panic!("{}: expected NotStabilisable, got {other:?}", c.name),
        }
    }
}
