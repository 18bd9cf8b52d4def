//! One `Monitor::observe` step on the shipped set (W_d = Γ box(w_max), a parallelotope: the
//! exact gauge is ‖T⁻¹w‖∞ scaled): a typical step, whose e the cheap tests place in Z, and a
//! step whose e lies 0.1 % inside Z's boundary, decided by the polar-facet gauge. The goal is
//! ≤ 5 µs per typical step (docs/performance.md); the monitor's construction is timed too, and
//! the lateral block's gauge at that point by the polar facets and by the Clarabel LP they spare.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;
use tubesynth_runtime::model::{Input, State};
use tubesynth_runtime::monitor::{
    LinfLp, Monitor, MonitorSettings, PolarGauge, PolarOutcome, StepObservation,
};
use tubesynth_runtime::TubeSet;

/// A step from ξ̄ + e on f_d with w = G c added (c ∈ [−1, 1]^6), without re-anchoring.
fn observation(set: &TubeSet, e: [f64; 6], c: [f64; 6]) -> StepObservation {
    let xi_bar = [0.0, set.v_nominal(), 0.0, 0.0, 0.0, 10.0];
    let xi: [f64; 6] = std::array::from_fn(|i| xi_bar[i] + e[i]);
    let u_bar = [0.0; 3];
    let k = set.k();
    let u: [f64; 3] = std::array::from_fn(|j| (0..6).map(|i| k[(j, i)] * e[i]).sum());
    let g = &set.file().disturbance.generators;
    let next = set.model().step(&State::from(xi), &Input::from(u), 0.0);
    StepObservation {
        xi,
        u,
        xi_next: std::array::from_fn(|i| next[i] + (0..6).map(|j| g[i][j] * c[j]).sum::<f64>()),
        xi_bar,
        u_bar,
        slack: 0.0,
        psi_dot_d: 0.0,
        reanchored: false,
    }
}

fn bench(c: &mut Criterion) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.json");
    let set = TubeSet::load(&p).expect("the shipped set loads");
    set.membership().expect("Z is usable");
    let r = set.file().tube.box_radius.clone();
    let typical = observation(
        &set,
        std::array::from_fn(|i| 0.2 * r[i] * if i % 2 == 0 { 1.0 } else { -1.0 }),
        [0.5, -0.3, 0.8, -0.9, 0.1, 0.6],
    );
    // a corner direction scaled to 0.999 of its gauge in Z (found with the exact test)
    let mut m = Monitor::new(&set, MonitorSettings::default()).expect("a monitor");
    let d: [f64; 6] = std::array::from_fn(|i| r[i] * [0.7, -0.4, 0.9, 0.2, -0.8, 0.5][i]);
    let (mut lo, mut hi) = (0.0, 2.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if m.contains(&d.map(|x| x * mid)).expect("the test runs") {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let near = observation(&set, d.map(|x| x * lo * 0.999), [0.0; 6]);
    let lat = &set.file().tube.blocks[0];
    let g = nalgebra::DMatrix::from_fn(4, lat.generators[0].len(), |i, j| lat.generators[i][j]);
    let x: Vec<f64> = lat.states.iter().map(|&s| d[s] * lo * 0.999).collect();
    let mut polar = PolarGauge::new(&g).expect("a lateral block");
    let tight = |l: f64, u: f64| u - l <= 1e-10 * u;
    c.bench_function("gauge_lateral_block_polar_facets", |b| {
        b.iter(|| match polar.query(&x, &tight) {
            PolarOutcome::Bounds { upper, .. } => black_box(upper),
            PolarOutcome::GaveUp => panic!("the polar gauge gave up"),
        })
    });
    let mut lp = LinfLp::new(&g).expect("a lateral block");
    c.bench_function("gauge_lateral_block_clarabel_lp", |b| {
        b.iter(|| black_box(lp.gauge(&x).expect("solved").0))
    });
    c.bench_function("monitor_new_shipped_set", |b| {
        b.iter(|| black_box(Monitor::new(&set, MonitorSettings::default()).expect("a monitor")))
    });
    for (name, obs) in [("typical", typical), ("near_boundary", near)] {
        let mut m = Monitor::new(&set, MonitorSettings::default()).expect("a monitor");
        // alternate two error values so that the cached answer is never reused
        let mut other = obs;
        other.xi[0] += 1e-12;
        let mut flip = false;
        c.bench_function(&format!("monitor_observe_{name}"), |b| {
            b.iter(|| {
                flip = !flip;
                black_box(
                    m.observe(if flip { &obs } else { &other })
                        .expect("observed")
                        .in_z,
                )
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
