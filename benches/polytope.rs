//! Polytope benchmarks on seeded inputs (the cases of the [POLY] issue). The peer timings
//! (Qhull, cddlib) on the same kinds of input come from `tools/compare_polytope.py`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::{DMatrix, DVector};
use std::hint::black_box;
use tubesynth::polytope::{simplify, HRep, Polytope, SimplifySettings};

struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
    fn unit(&mut self, n: usize) -> DVector<f64> {
        let v = DVector::from_fn(n, |_, _| self.normal());
        let nr = v.norm();
        v / nr
    }
    fn points(&mut self, n: usize, k: usize, sphere: bool) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(n, k);
        for j in 0..k {
            let r = if sphere {
                1.0
            } else {
                self.uniform().powf(1.0 / n as f64)
            };
            m.set_column(j, &(self.unit(n) * r));
        }
        m
    }
}

fn tangent_planes(rng: &mut Rng, n: usize, m: usize) -> HRep {
    let a = DMatrix::from_fn(m, n, |_, _| 0.0);
    let mut a = a;
    for i in 0..m {
        a.set_row(i, &rng.unit(n).transpose());
    }
    HRep::new(a, DVector::from_element(m, 1.0)).unwrap()
}

fn hulls(c: &mut Criterion) {
    let mut g = c.benchmark_group("hull");
    g.sample_size(10);
    for n in [2, 3, 4, 6] {
        for k in [1_000, 10_000] {
            for sphere in [false, true] {
                if n == 6 && k == 10_000 && sphere {
                    continue; // ~30 s per hull for us and for Qhull; see docs/performance.md
                }
                let pts = Rng(7 + n as u64 * 31 + k as u64).points(n, k, sphere);
                let name = format!("{}d_{}_{}", n, k, if sphere { "sphere" } else { "ball" });
                g.bench_function(BenchmarkId::from_parameter(name), |b| {
                    b.iter(|| {
                        let p = Polytope::from_points(pts.clone()).unwrap();
                        black_box(p.canonical().unwrap().h.n_ineq())
                    })
                });
            }
        }
    }
    g.finish();
}

/// The exact vertex enumeration of an H-set: its vertex count.
fn vertex_count(h: &HRep) -> usize {
    Polytope::from_hrep(h.clone())
        .canonical()
        .unwrap()
        .vertices
        .ncols()
}

fn vertex_enumeration(c: &mut Criterion) {
    let mut g = c.benchmark_group("vertex_enum_4d");
    for m in [20, 100, 400] {
        let h = tangent_planes(&mut Rng(99 + m as u64), 4, m);
        g.bench_function(BenchmarkId::from_parameter(m), |b| {
            b.iter(|| black_box(vertex_count(&h)))
        });
    }
    g.finish();
}

fn minkowski_and_pontryagin(c: &mut Criterion) {
    let mut rng = Rng(2024);
    let p = Polytope::from_points(rng.points(4, 50, true)).unwrap();
    let q = Polytope::from_points(rng.points(4, 50, true)).unwrap();
    p.canonical().unwrap();
    q.canonical().unwrap();
    c.bench_function("minkowski_4d_50x50", |b| {
        b.iter(|| black_box(p.minkowski_sum(&q).unwrap().canonical().unwrap().h.n_ineq()))
    });
    let big = Polytope::from_hrep(tangent_planes(&mut rng, 4, 100));
    big.canonical().unwrap();
    let w = Polytope::boxed(&[-0.05; 4], &[0.05; 4]).unwrap();
    c.bench_function("pontryagin_4d_100_facets_by_box", |b| {
        b.iter(|| {
            black_box(
                big.pontryagin_diff(&w)
                    .unwrap()
                    .canonical()
                    .unwrap()
                    .h
                    .n_ineq(),
            )
        })
    });
}

/// The rows of a 9-digit rounded fixture (`tests/fixtures/rounded/`).
fn rounded_rows(name: &str) -> HRep {
    let path = format!("tests/fixtures/rounded/{name}.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("fixture")).expect("json");
    let a: Vec<Vec<f64>> = serde_json::from_value(v["h"]["a"].clone()).expect("rows");
    let b: Vec<f64> = serde_json::from_value(v["h"]["b"].clone()).expect("offsets");
    let n = a[0].len();
    HRep::new(
        DMatrix::from_fn(a.len(), n, |i, j| a[i][j]),
        DVector::from_vec(b),
    )
    .expect("an H-set")
}

/// Rounded rows: the exact walk, and `simplify` at 1e-6 (the peers: `tools/compare_polytope.py
/// --only rounded` and `tools/compare_simplify.py`).
fn rounded(c: &mut Criterion) {
    let mut g = c.benchmark_group("rounded");
    for name in ["rounded_4d_24pts_4013", "rounded_6d_9pts_6013"] {
        let h = rounded_rows(name);
        g.bench_function(BenchmarkId::new("exact", name), |b| {
            b.iter(|| black_box(vertex_count(&h)))
        });
        g.bench_function(BenchmarkId::new("simplify_1e-6", name), |b| {
            b.iter(|| {
                black_box(
                    simplify(&h, &SimplifySettings::default())
                        .unwrap()
                        .vertices
                        .ncols(),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    hulls,
    vertex_enumeration,
    minkowski_and_pontryagin,
    rounded
);
criterion_main!(benches);
