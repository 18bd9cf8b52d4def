//! The run-time monitor against independent references: its gauge against an injected w, its
//! e ∈ Z against the polytope library's own LP, its status on f_d with w inside W, and — in the
//! long runs (`cargo test --release --test monitor -- --ignored`) — containment among the
//! guaranteed steps of the Pacejka scenarios.

mod common;

use common::{set_with, zonotope_w, Rng, SMALL_BOX};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use tubesynth::polytope::Zonotope;
use tubesynth::sim::closed_loop::{Context, Controller};
use tubesynth::sim::monte_carlo::{run_trials, ControllerSummary};
use tubesynth::sim::Scenario;
use tubesynth::vehicle::Disturbance;
use tubesynth_runtime::model::{Input, State};
use tubesynth_runtime::monitor::{
    Monitor, MonitorSettings, MonitorStatus, StepObservation, VoidReason,
};
use tubesynth_runtime::TubeSet;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn default_set() -> TubeSet {
    TubeSet::load(&repo("sets/gao2014.tube.ron")).unwrap()
}

/// A step from ξ on f_d with w = G c added, planned from ξ̄ = ξ (re-anchored) or from the
/// previous nominal.
fn step(set: &TubeSet, xi: [f64; 6], c: &[f64], reanchored: bool) -> StepObservation {
    let g = &set.file().disturbance.generators;
    let next = set.model().step(&State::from(xi), &Input::zeros(), 0.0);
    let w: [f64; 6] = std::array::from_fn(|i| (0..c.len()).map(|j| g[i][j] * c[j]).sum());
    StepObservation {
        xi,
        u: [0.0; 3],
        xi_next: std::array::from_fn(|i| next[i] + w[i]),
        xi_bar: xi,
        u_bar: [0.0; 3],
        slack: 0.0,
        psi_dot_d: 0.0,
        reanchored,
    }
}

#[test]
fn w_just_outside_w_voids_the_step_naming_the_state_and_its_gauge() {
    let box_w = SMALL_BOX;
    for (set, name) in [
        (default_set(), "rate (a parallelotope)"),
        (set_with(Disturbance::PerStep(box_w.to_vec())), "box"),
    ] {
        for state in 0..6 {
            let mut m = Monitor::new(&set, MonitorSettings::default()).unwrap();
            assert!(m.exact_gauge(), "{name}");
            let xi = [0.0, set.v_nominal(), 0.0, 0.0, 0.0, 0.0];
            // inside: still guaranteed
            let mut c = vec![0.0; 6];
            c[state] = 0.999;
            let v = m.observe(&step(&set, xi, &c, true)).unwrap();
            assert!(
                v.guaranteed && v.status.is_guaranteed(),
                "{name} {state}: {v:?}"
            );
            assert!(
                (v.gauge.value - 0.999).abs() < 1e-9,
                "{name}: {}",
                v.gauge.value
            );
            // just outside in one state
            for scale in [1.000_01, 1.35] {
                let mut m = Monitor::new(&set, MonitorSettings::default()).unwrap();
                c[state] = scale;
                let v = m.observe(&step(&set, xi, &c, true)).unwrap();
                let MonitorStatus::Void { since, reason } = v.status else {
                    panic!("{name} {state}: {v:?}")
                };
                let VoidReason::DisturbanceOutside { state: s, gauge } = reason else {
                    panic!("{name} {state}: {reason:?}")
                };
                assert_eq!((since, s), (0, state), "{name}");
                assert!(
                    (gauge - scale).abs() < 1e-9,
                    "{name} {state}: {gauge} vs {scale}"
                );
                assert!(v.guaranteed, "e_0 itself was covered");
                // the next step is not covered; a re-anchoring restores the guarantee
                let v = m.observe(&step(&set, xi, &[0.0; 6], false)).unwrap();
                assert!(!v.guaranteed);
                let v = m.observe(&step(&set, xi, &[0.0; 6], true)).unwrap();
                assert!(v.guaranteed && v.status.is_guaranteed(), "{v:?}");
                assert_eq!(m.stats().reason_counts[5], 1);
            }
        }
    }
}

#[test]
fn a_general_zonotope_w_is_gauged_by_its_lp() {
    // a generator coupling the blocks is split: seven generators, no basis
    let set = set_with(zonotope_w(true));
    let mut m = Monitor::new(&set, MonitorSettings::default()).unwrap();
    assert!(!m.exact_gauge());
    let xi = [0.0, set.v_nominal(), 0.0, 0.0, 0.0, 0.0];
    // every generator at 0.6 of its extent: the gauge is at most 0.6 (the LP may find less)
    let v = m.observe(&step(&set, xi, &[0.6; 7], true)).unwrap();
    assert!(
        v.gauge.value <= 0.6 + 1e-9 && v.status.is_guaranteed(),
        "{v:?}"
    );
    // the longitudinal part of the split generator alone, scaled to 1.2: outside, in vx_p
    let mut c = [0.0; 7];
    c[5] = 1.2;
    let v = m.observe(&step(&set, xi, &c, true)).unwrap();
    assert!((v.gauge.value - 1.2).abs() < 1e-7, "{v:?}");
    assert_eq!(v.gauge.state, 1);
}

#[test]
fn the_monitors_e_in_z_equals_the_exact_test_near_the_boundary() {
    let set = default_set();
    let blocks: Vec<(Vec<usize>, Zonotope)> = set
        .file()
        .tube
        .blocks
        .iter()
        .map(|b| {
            let m = b.generators[0].len();
            let g = DMatrix::from_fn(b.states.len(), m, |i, j| b.generators[i][j]);
            (
                b.states.clone(),
                Zonotope::new(DVector::from_column_slice(&b.center), g).unwrap(),
            )
        })
        .collect();
    // the polytope library's own LP: the gauge of e in Z (the largest block margin)
    let gauge = |e: &[f64; 6]| -> f64 {
        blocks
            .iter()
            .map(|(s, z)| {
                let x = DVector::from_fn(s.len(), |i, _| e[s[i]]);
                z.membership_margin(&x).unwrap().unwrap_or(f64::INFINITY)
            })
            .fold(0.0, f64::max)
    };
    // 500 directions, each at twenty scales around its boundary point: the gauge is positively
    // homogeneous, so d/t·(1 + δ) has gauge 1 + δ and the reference verdict is δ < 0
    let (n_dirs, per_dir) = (500, 20);
    let mut rng = Rng::new(2025);
    let r = set.file().tube.box_radius.clone();
    let dirs: Vec<([f64; 6], Vec<f64>)> = (0..n_dirs)
        .map(|_| {
            let d = rng.unit_vector(6);
            let deltas = (0..per_dir)
                .map(|_| {
                    // near the boundary, but not within the LPs' tolerance of it
                    let mut delta: f64 = 0.0;
                    while delta.abs() < 1e-5 {
                        delta = 0.04 * (rng.uniform() - 0.5);
                    }
                    delta
                })
                .collect();
            (std::array::from_fn(|i| d[i] * r[i]), deltas)
        })
        .collect();
    let membership = set.membership().unwrap();
    let disagreements: Vec<String> = dirs
        .par_chunks(n_dirs / 8)
        .flat_map_iter(|chunk| {
            let mut m = Monitor::new(&set, MonitorSettings::default()).unwrap();
            let mut out = Vec::new();
            for (d, deltas) in chunk {
                let t = gauge(d);
                for (k, delta) in deltas.iter().enumerate() {
                    let e: [f64; 6] = std::array::from_fn(|i| d[i] / t * (1.0 + delta));
                    let reference = *delta < 0.0;
                    let monitor = m.contains(&e).unwrap();
                    // the simulator's call (a fresh LP each time) on every fifth point
                    let simulator = if k % 5 == 0 {
                        membership.contains(&e).unwrap()
                    } else {
                        monitor
                    };
                    if monitor != reference || simulator != monitor {
                        out.push(format!(
                            "{e:?} (δ = {delta}): monitor {monitor}, simulator {simulator}"
                        ));
                    }
                }
            }
            out
        })
        .collect();
    let n = n_dirs * per_dir;
    assert!(
        disagreements.is_empty(),
        "{} of {n}: {:?}",
        disagreements.len(),
        &disagreements[..disagreements.len().min(3)]
    );
}

#[test]
fn on_f_d_with_w_inside_w_nothing_but_slack_voids_a_step() {
    let sc = Scenario::load(&repo("examples/scenarios/paper_7_1_model.ron")).unwrap();
    let trials = sc.trials;
    assert_eq!(trials, 50);
    let ctx = Context::new(sc, default_set()).unwrap();
    let runs = run_trials(&ctx, &[Controller::Robust], trials, false, None).unwrap();
    let s = ControllerSummary::of(&runs.iter().collect::<Vec<_>>());
    let v = s.void_steps;
    assert_eq!(
        (
            v.nominal_outside_tightened,
            v.outside_envelope,
            v.input_clipped,
            v.disturbance_outside,
            v.nominal_off_model,
            v.no_member,
            v.error_outside_z
        ),
        (0, 0, 0, 0, 0, 0, 0),
        "{v:?}"
    );
    assert_eq!(s.soundness_failures, 0);
    assert_eq!(s.guaranteed_containment, Some(1.0));
    // every step not voided by slack is covered
    assert!(s.guaranteed_steps > 0, "{s:?}");
    let max: f64 = [
        s.max_gauge.vy_p,
        s.max_gauge.vx_p,
        s.max_gauge.yaw_rate,
        s.max_gauge.e_psi,
    ]
    .into_iter()
    .fold(0.0, f64::max);
    assert!(max <= 1.0 + 1e-9 && max > 0.9, "{:?}", s.max_gauge);
}

/// The Pacejka scenarios: whatever w does, the steps the monitor covers are in Z (with
/// `--monitor-restart`, every step after a confirmed e ∈ Z whose conditions held is covered: the
/// one-step induction tested wherever it applies).
fn pacejka_soundness(name: &str, restart: bool) -> String {
    let path = repo(&format!("examples/scenarios/{name}.ron"));
    let d = common::temp_dir(&format!("monitor-{name}-{restart}"));
    let mut args = vec![
        "simulate",
        path.to_str().unwrap(),
        "-o",
        d.to_str().unwrap(),
    ];
    if restart {
        args.push("--monitor-restart");
    }
    let (code, _, err) = common::tubesynth_in(&d, &args);
    assert_eq!(code, Some(0), "{name}: {err}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    let mut line = format!("{name} (restart {restart}):");
    for c in ["robust", "family"] {
        if s[c].is_null() {
            continue;
        }
        assert_eq!(s[c]["soundness_failures"], 0, "{name} {c}");
        let g = &s[c]["guaranteed_containment"];
        assert!(g.is_null() || g.as_f64() == Some(1.0), "{name} {c}: {g}");
        line += &format!(
            " {c} {} of {} steps guaranteed;",
            s[c]["guaranteed_steps"], s[c]["steps"]
        );
    }
    std::fs::remove_dir_all(&d).ok();
    line
}

#[test]
#[ignore]
fn pacejka_runs_have_containment_one_among_guaranteed_steps() {
    for name in [
        "paper_7_1",
        "paper_7_2",
        "paper_8_1_50",
        "paper_8_1_80_tuned",
        "paper_8_2",
        "paper_8_3",
        "speed_sweep_pacejka",
        "speed_sweep",
        "paper_7_1_identified",
        "paper_7_2_identified",
    ] {
        for restart in [false, true] {
            eprintln!("{}", pacejka_soundness(name, restart));
        }
    }
}
