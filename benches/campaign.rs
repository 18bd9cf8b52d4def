//! `tubesynth merge` of a 10⁵-trial campaign held in 1 000 parts of 100 trials (both
//! controllers): reading, checking and merging the parts, and writing `summary.json` and
//! `trials.csv`. The goal is ≤ 5 s (docs/campaigns.md). The parts are one real shard of
//! `campaign_7_1` (4 trials run here) replicated to 100 trials each: the merge does the same
//! work whatever the trials' outcomes.

use clap::Parser;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use tubesynth::campaign::merge::merge_parts;
use tubesynth::campaign::{Part, TrialRange};
use tubesynth::cli::{run, Cli};

const PARTS: usize = 1000;
const PER_PART: usize = 100;

fn parts(dir: &Path) -> Vec<PathBuf> {
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/campaign_7_1.ron");
    let seed_dir = dir.join("seed");
    let trials = (PARTS * PER_PART).to_string();
    let cli = Cli::parse_from([
        "tubesynth",
        "simulate",
        scenario.to_str().unwrap(),
        "--trials",
        &trials,
        "--trial-range",
        "0..4",
        "-o",
        seed_dir.to_str().unwrap(),
    ]);
    run(cli, &mut std::io::sink()).unwrap();
    let seed =
        Part::read(&seed_dir.join(Part::file_name(TrialRange { start: 0, end: 4 }))).unwrap();
    let mut part = seed.clone();
    for t in part.tallies.values_mut() {
        let one = t.clone();
        for _ in 1..PER_PART / 4 {
            t.merge(&one);
        }
    }
    part.trials_csv = seed.trials_csv.repeat(PER_PART / 4);
    let out = dir.join("parts");
    (0..PARTS)
        .map(|k| {
            part.trials = TrialRange {
                start: k * PER_PART,
                end: (k + 1) * PER_PART,
            };
            part.write(&out).unwrap().0
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("tubesynth-bench-campaign-{}", std::process::id()));
    let paths = parts(&dir);
    let bytes: u64 = paths.iter().map(|p| p.metadata().unwrap().len()).sum();
    eprintln!(
        "{PARTS} parts, {:.1} MB, {:.0} bytes per trial",
        bytes as f64 / 1e6,
        bytes as f64 / (PARTS * PER_PART) as f64
    );
    let mut g = c.benchmark_group("merge_1000_parts_100k_trials");
    g.sample_size(10);
    g.bench_function("merge_and_write", |b| {
        b.iter(|| {
            let m = merge_parts(&paths, true).unwrap();
            black_box(m.write(&dir.join("merged")).unwrap());
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
