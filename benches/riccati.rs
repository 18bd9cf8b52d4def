//! DARE / LQR benchmarks: the tube's two blocks of the paper's car and a random 6-D system.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;
use std::hint::black_box;
use tubesynth::vehicle::{
    discretise, solve_dare, BicycleModel, VehicleParams, LAT, LAT_INPUT, LON, LON_INPUTS,
};

fn block(m: &DMatrix<f64>, rows: &[usize], cols: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

fn bench(c: &mut Criterion) {
    let model = BicycleModel::new(VehicleParams::gao2014(0.5), 50.0 / 3.6).unwrap();
    let d = discretise(&model, 0.05).unwrap();
    let (ad, bd) = (
        DMatrix::from_fn(6, 6, |i, j| d.ad[(i, j)]),
        DMatrix::from_fn(6, 3, |i, j| d.bd[(i, j)]),
    );
    let (al, bl) = (block(&ad, &LAT, &LAT), block(&bd, &LAT, &LAT_INPUT));
    let (ao, bo) = (block(&ad, &LON, &LON), block(&bd, &LON, &LON_INPUTS));
    c.bench_function("dare_lateral_4x4", |b| {
        b.iter(|| {
            black_box(
                solve_dare(&al, &bl, &DMatrix::identity(4, 4), &DMatrix::identity(1, 1))
                    .unwrap()
                    .k,
            )
        })
    });
    c.bench_function("dare_longitudinal_2x2", |b| {
        b.iter(|| {
            black_box(
                solve_dare(&ao, &bo, &DMatrix::identity(2, 2), &DMatrix::identity(2, 2))
                    .unwrap()
                    .k,
            )
        })
    });
    c.bench_function("dare_full_6x6", |b| {
        b.iter(|| {
            black_box(
                solve_dare(&ad, &bd, &DMatrix::identity(6, 6), &DMatrix::identity(3, 3))
                    .unwrap()
                    .k,
            )
        })
    });
    c.bench_function("discretise_12x12_expm", |b| {
        b.iter(|| black_box(discretise(&model, 0.05).unwrap().ad))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
