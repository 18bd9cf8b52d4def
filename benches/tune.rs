//! Tuner benchmarks: one evaluation of a weight design (the certified path and κ* in closed
//! form) against κ* by bisection on full syntheses, and a whole 200-evaluation tune of the
//! default car with each optimiser. The 2000-evaluation figure of docs/tuning.md is the
//! `tubesynth tune` command itself, timed with /usr/bin/time.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use tubesynth::tube::bisection_margin;
use tubesynth::tune::{evaluate, tune, Optimiser, TuneSettings};
use tubesynth::vehicle::{VehicleFile, DEFAULT_VEHICLE};

fn bench(c: &mut Criterion) {
    let f = VehicleFile::parse(DEFAULT_VEHICLE).unwrap();
    c.bench_function("tune_evaluate_closed_form_default_car", |b| {
        b.iter(|| black_box(evaluate(&f, &f.tube_gain, None).unwrap().margin()))
    });
    c.bench_function("tune_margin_bisection_default_car", |b| {
        b.iter(|| black_box(bisection_margin(&f, &mut |_| {}).unwrap()))
    });
    let mut g = c.benchmark_group("tune_200_default_car");
    g.sample_size(10);
    for o in [
        Optimiser::NelderMead,
        Optimiser::ParticleSwarm,
        Optimiser::Hybrid,
    ] {
        let s = TuneSettings {
            optimiser: o,
            budget: 200,
            ..TuneSettings::default()
        };
        g.bench_function(o.name(), |b| {
            b.iter(|| black_box(tune(&f, &s, &|_| {}).unwrap().after.margin()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
