//! Tube engine benchmarks: the whole synthesis of the default car, its parts (small gain,
//! Algorithm 1, the certified closing, the certificate re-check), and the linear ε-mRPI of the
//! default car's lateral error dynamics (the case `tools/compare_mrpi.py` times against Python).

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, DVector};
use std::hint::black_box;
use std::time::Instant;
use tubesynth::io::{to_tube_file, verify};
use tubesynth::polytope::Zonotope;
use tubesynth::tube::{
    algorithm1, certified_tube, check, mrpi, settings_of, synthesize, IterationLimits,
    MrpiSettings, SmallGain,
};
use tubesynth::vehicle::{TubeDesign, VehicleFile, DEFAULT_VEHICLE, LAT};

fn bench(c: &mut Criterion) {
    let f = VehicleFile::parse(DEFAULT_VEHICLE).unwrap();
    let settings = settings_of(&f);
    let d = TubeDesign::new(&f).unwrap();
    let sg = SmallGain::new(&d, settings.mode).unwrap();
    c.bench_function("synthesis_default_car", |b| {
        b.iter(|| black_box(synthesize(&f).unwrap().tube.r_bar))
    });
    c.bench_function("small_gain_default_car", |b| {
        b.iter(|| black_box(SmallGain::new(&d, settings.mode).unwrap().margin))
    });
    let limits = IterationLimits {
        epsilon: settings.epsilon,
        max_iterations: settings.max_iterations,
        max_generators: settings.max_generators,
        deadline: None,
    };
    c.bench_function("algorithm1_default_car", |b| {
        b.iter(|| black_box(algorithm1(&d, settings.mode, &limits).unwrap().record.len()))
    });
    c.bench_function("certified_closing_default_car", |b| {
        b.iter(|| {
            black_box(
                certified_tube(&d, &sg, &settings, Instant::now())
                    .unwrap()
                    .r_bar,
            )
        })
    });
    let s = synthesize(&f).unwrap();
    c.bench_function("certificate_check_default_car", |b| {
        b.iter(|| black_box(check(&s.design, &s.tube).unwrap().radius_slack))
    });
    let tf = to_tube_file(&s, &f, 1.0);
    c.bench_function("verify_set_file_default_car", |b| {
        b.iter(|| black_box(verify(&tf).unwrap().matrix_difference))
    });
    let a = DMatrix::from_fn(4, 4, |i, j| d.ak[(LAT[i], LAT[j])]);
    let g = DMatrix::from_fn(4, 4, |i, j| d.w_generators[(LAT[i], LAT[j])]);
    let w = Zonotope::new(DVector::zeros(4), g).unwrap();
    for eps in [1e-3, 1e-5] {
        let st = MrpiSettings {
            epsilon: eps,
            ..MrpiSettings::default()
        };
        c.bench_function(&format!("mrpi_lateral_4d_eps{eps:e}"), |b| {
            b.iter(|| black_box(mrpi(&a, &w, &st).unwrap()))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
