//! Shared helpers of the integration tests.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use tubesynth::polytope::Polytope;

/// The rows aᵢ·x ≤ bᵢ of a fixture's H-form, as the fixture scripts write them.
#[derive(Debug, Clone, serde::Deserialize)]
pub struct HRows {
    pub a: Vec<Vec<f64>>,
    pub b: Vec<f64>,
}

impl HRows {
    /// (A, b) in `dim` dimensions.
    pub fn matrices(&self, dim: usize) -> (DMatrix<f64>, DVector<f64>) {
        (
            DMatrix::from_fn(self.a.len(), dim, |i, j| self.a[i][j]),
            DVector::from_column_slice(&self.b),
        )
    }
}

/// Deterministic xorshift generator (the tests must not depend on an unseeded RNG).
pub struct Rng(u64);
impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
    pub fn unit_vector(&mut self, n: usize) -> DVector<f64> {
        let v = DVector::from_fn(n, |_, _| self.normal());
        let nr = v.norm();
        v / nr
    }
    /// k points uniform in the unit ball of R^n, as columns.
    pub fn ball(&mut self, n: usize, k: usize) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(n, k);
        for j in 0..k {
            let r = self.uniform().powf(1.0 / n as f64);
            m.set_column(j, &(self.unit_vector(n) * r));
        }
        m
    }
    /// k points on the unit sphere of R^n, as columns.
    pub fn sphere(&mut self, n: usize, k: usize) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(n, k);
        for j in 0..k {
            m.set_column(j, &self.unit_vector(n));
        }
        m
    }
}

/// Every column of `a` is within `tol` (∞-norm) of some column of `b`, and vice versa.
pub fn same_point_sets(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) -> bool {
    let within = |x: &DMatrix<f64>, y: &DMatrix<f64>| {
        x.column_iter()
            .all(|p| y.column_iter().any(|q| (p - q).amax() <= tol))
    };
    a.ncols() == b.ncols() && within(a, b) && within(b, a)
}

/// Rows [a | b] of an H-form as points, for comparing facet sets.
pub fn rows_as_points(a: &DMatrix<f64>, b: &DVector<f64>) -> DMatrix<f64> {
    let (m, n) = a.shape();
    DMatrix::from_fn(n + 1, m, |i, j| if i < n { a[(j, i)] } else { b[j] })
}

pub fn boxed(lo: &[f64], hi: &[f64]) -> Polytope {
    Polytope::boxed(lo, hi).unwrap()
}

pub fn cube(n: usize) -> Polytope {
    boxed(&vec![-1.0; n], &vec![1.0; n])
}

/// The cross-polytope conv{±eᵢ}.
pub fn cross_polytope(n: usize) -> Polytope {
    let mut m = DMatrix::zeros(n, 2 * n);
    for i in 0..n {
        m[(i, 2 * i)] = 1.0;
        m[(i, 2 * i + 1)] = -1.0;
    }
    Polytope::from_points(m).unwrap()
}

pub fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

/// Run the `tubesynth` binary in `dir`: (exit code, stdout, stderr).
pub fn tubesynth_in(dir: &std::path::Path, args: &[&str]) -> (Option<i32>, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_tubesynth"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// An empty directory of this test process under the system's temporary directory.
pub fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("tubesynth-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every `*.json` fixture in `tests/fixtures/<subdir>` (sorted by name), parsed as `T`.
pub fn json_fixtures<T: serde::de::DeserializeOwned>(subdir: &str) -> Vec<T> {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(subdir);
    let mut paths: Vec<std::path::PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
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

/// A small per-step box W that gives the default car a tube (about the paper's W read as a rate).
pub const SMALL_BOX: [f64; 6] = [0.01, 0.01, 0.008, 0.0005, 0.003, 0.003];

/// The default car with another disturbance.
pub fn car_with(d: tubesynth::vehicle::Disturbance) -> tubesynth::vehicle::VehicleFile {
    let mut f =
        tubesynth::vehicle::VehicleFile::parse(tubesynth::vehicle::DEFAULT_VEHICLE).unwrap();
    f.disturbance = d;
    f
}

/// The checked set of the default car with another disturbance.
pub fn set_with(d: tubesynth::vehicle::Disturbance) -> tubesynth_runtime::TubeSet {
    let tf = tubesynth::io::certified_set_file(&car_with(d), &mut |_| {})
        .unwrap()
        .2;
    tubesynth_runtime::TubeSet::from_file(tf).unwrap()
}

/// A zonotope W: a lateral parallelotope with correlated vy_p and yaw_rate, and (with
/// `coupling`) a generator that couples vy_p with vx_p across the gain's blocks, which the
/// engine splits (seven generators); without it, six generators within the blocks.
pub fn zonotope_w(coupling: bool) -> tubesynth::vehicle::Disturbance {
    let g = |v: [f64; 6]| v.to_vec();
    tubesynth::vehicle::Disturbance::Zonotope {
        generators: vec![
            g([0.008, 0.0, 0.006, 0.0, 0.0, 0.0]),
            g([0.005, 0.0, -0.004, 0.0, 0.0, 0.0]),
            g([0.0, 0.0, 0.0002, 0.0005, 0.0, 0.0]),
            g([0.0, 0.0, 0.0, 0.0001, 0.003, 0.0]),
            g([
                if coupling { 0.002 } else { 0.0 },
                0.008,
                0.0,
                0.0,
                0.0,
                0.0,
            ]),
            g([0.0, 0.0, 0.0, 0.0, 0.0, 0.003]),
        ],
    }
}
