//! The family goal of [FAMILY]: the paper's car over speeds 10–35 m/s in steps of 2.5 and
//! μ ∈ {0.3, 0.5, 0.8, 1.0}, 44 cells, every member synthesised and verified (no tuning).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use tubesynth::family::{build_members, parse_mu, parse_speeds, FamilySettings, DEFAULT_OVERLAP};
use tubesynth::vehicle::{VehicleFile, DEFAULT_VEHICLE};

fn bench(c: &mut Criterion) {
    let f = VehicleFile::parse(DEFAULT_VEHICLE).unwrap();
    let (speeds, step) = parse_speeds("10:35:2.5").unwrap();
    let mu = parse_mu("0.3,0.5,0.8,1.0").unwrap();
    let settings = FamilySettings {
        step,
        overlap: DEFAULT_OVERLAP,
        fixed_yaw_rate: false,
        tune_budget: None,
        seed: 0,
    };
    let mut g = c.benchmark_group("family");
    g.sample_size(10);
    g.bench_function("default_car_44_cells", |b| {
        b.iter(|| {
            let cells = build_members(&f, &speeds, &mu, &settings, &|| {}).unwrap();
            black_box(cells.iter().filter(|c| c.outcome.is_ok()).count())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
