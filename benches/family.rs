//! The family goal of [FAMILY]: the paper's car over speeds 10–35 m/s in steps of 2.5 and
//! μ ∈ {0.3, 0.5, 0.8, 1.0}, 44 cells, every member synthesised and verified (no tuning). And
//! the scheduler on speed_sweep's 12 members: building it (every member's QP prepared), a step
//! that keeps the member, and a step that switches.

use clap::Parser;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use tubesynth::family::{build_members, parse_mu, parse_speeds, FamilySettings, DEFAULT_OVERLAP};
use tubesynth::vehicle::{VehicleFile, DEFAULT_VEHICLE};
use tubesynth_runtime::{MpcSettings, Schedule, Scheduler, TubeFamily};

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

/// speed_sweep's family, written by `tubesynth family` into a temporary directory.
fn sweep_family() -> TubeFamily {
    let dir = std::env::temp_dir().join(format!("tubesynth-bench-family-{}", std::process::id()));
    let vehicle = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/vehicles/gao2014.ron");
    let cli = tubesynth::cli::Cli::parse_from([
        "tubesynth",
        "family",
        vehicle,
        "--speeds",
        "12.5:25:2.5",
        "--mu",
        "0.3,0.8",
        "-o",
        dir.to_str().unwrap(),
    ]);
    tubesynth::cli::run(cli, &mut std::io::sink()).unwrap();
    let fam = TubeFamily::load(&dir.join("gao2014.family.ron")).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    fam
}

fn scheduler(c: &mut Criterion) {
    let fam = sweep_family();
    let settings = MpcSettings {
        hp: 32,
        hc: 32,
        ..MpcSettings::default()
    };
    let mut g = c.benchmark_group("scheduler");
    g.sample_size(10);
    g.bench_function("new_12_members_prepared", |b| {
        b.iter(|| black_box(Scheduler::new(fam.clone(), settings.clone()).unwrap()))
    });
    let mut s = Scheduler::new(fam, settings).unwrap();
    let (u, obstacles) = ([0.0; 3], []);
    let at = |vx: f64| [0.0, vx, 0.0, 0.0, 0.0, 0.0];
    g.sample_size(50);
    g.bench_function("step_kept_hp32", |b| {
        let xi = at(13.0);
        let mut xi_bar = xi;
        b.iter(|| {
            let p = s.step(&xi, &mut xi_bar, 0.8, &u, &obstacles, &[]).unwrap();
            black_box(p.plan)
        })
    });
    g.bench_function("step_switching_hp32", |b| {
        // 13.0 is member 12.5's and 15.9 member 15's, each out of the other's range
        b.iter(|| {
            let at_low = s.active_set().is_some_and(|m| m.v_nominal() < 14.0);
            let xi = at(if at_low { 15.9 } else { 13.0 });
            let mut xi_bar = xi;
            let p = s.step(&xi, &mut xi_bar, 0.8, &u, &obstacles, &[]).unwrap();
            assert!(matches!(p.schedule, Schedule::Switched { .. }));
            black_box(p.plan)
        })
    });
    g.finish();
}

criterion_group!(benches, bench, scheduler);
criterion_main!(benches);
