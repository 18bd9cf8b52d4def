//! Loading the shipped set with the whole certificate check (`TubeSet::load`, what a
//! controller does at start-up), in both formats, and its two parts: reading and validating
//! the file (`TubeFile::load`, the schema only) and the check alone (`check_file` on a parsed
//! file). Results in `docs/performance.md`; the goal is under 50 ms.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;
use tubesynth_runtime::certificate::check_file;
use tubesynth_runtime::{SchemaFile, TubeFile, TubeSet};

fn bench(c: &mut Criterion) {
    for ext in ["json", "ron"] {
        let p =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../sets/gao2014.tube.{ext}"));
        c.bench_function(&format!("tube_set_load_checked_{ext}"), |b| {
            b.iter(|| black_box(TubeSet::load(&p).expect("the shipped set loads").s_z()))
        });
        c.bench_function(&format!("tube_file_load_schema_only_{ext}"), |b| {
            b.iter(|| black_box(TubeFile::load(&p).expect("the shipped set parses").tube.s_z))
        });
    }
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.json");
    let file = TubeFile::load(&p).expect("the shipped set parses");
    c.bench_function("certificate_check_file", |b| {
        b.iter(|| {
            black_box(
                check_file(&file)
                    .expect("the shipped set checks")
                    .matrix_difference,
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
