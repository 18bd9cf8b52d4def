//! `identify` on a 1 000 000-row log (100 trials of 10 000 steps, 14 h at 20 Hz, 208 MB of CSV)
//! of the default car with W = Γ box(w_max): reading and parsing the log, and the whole
//! identification (residuals, fit, confidence, statistics, κ*) for each form. The goal is the
//! two together in ≤ 2 s on 2 cores (docs/performance.md); the CLI's wall time and peak memory
//! are measured with /usr/bin/time -v on the same file.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, DVector};
use std::hint::black_box;
use tubesynth::identify::synthetic::{synthetic_log, SyntheticLog};
use tubesynth::identify::{identify, read_logs, Form, IdentifySettings, LogSettings};
use tubesynth::vehicle::{TubeDesign, VehicleFile, DEFAULT_VEHICLE};

fn bench(c: &mut Criterion) {
    let f = VehicleFile::parse(DEFAULT_VEHICLE).unwrap();
    let design = TubeDesign::new(&f).unwrap();
    let w = DVector::from_column_slice(&[0.2, 0.2, 0.2, 0.005, 0.05, 0.05]);
    let spec = SyntheticLog {
        trials: 100,
        steps: 10_000,
        w_generators: &design.gamma * DMatrix::from_diagonal(&w),
        excitation: 0.02,
        seed: 1,
    };
    let path = std::env::temp_dir().join(format!("tubesynth-bench-{}.csv", std::process::id()));
    std::fs::write(&path, synthetic_log(&f, &spec).unwrap()).unwrap();
    let settings = LogSettings {
        ts: f.ts,
        skip_bad_rows: false,
    };
    let mut g = c.benchmark_group("identify_1m_rows");
    g.sample_size(10);
    g.bench_function("read_logs", |b| {
        b.iter(|| black_box(read_logs(&[path.as_path()], &settings).unwrap().rows[0].len()))
    });
    let logs = read_logs(&[path.as_path()], &settings).unwrap();
    for form in [Form::Box, Form::Rate, Form::Zonotope] {
        let s = IdentifySettings {
            form,
            holdout: 0.2,
            ..IdentifySettings::default()
        };
        g.bench_function(format!("identify_{}", form.name()), |b| {
            b.iter(|| black_box(identify(&f, &logs, &s).unwrap().report.coverage_train))
        });
    }
    g.finish();
    std::fs::remove_file(&path).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
