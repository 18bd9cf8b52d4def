//! The closed loop: the model-consistent guarantee, a short Pacejka run, and `simulate` end to
//! end. The long Monte-Carlo runs of `docs/results.md` are `#[ignore]`d: run them with
//! `cargo test --release --test sim_closed_loop -- --ignored`.

mod common;

use std::path::{Path, PathBuf};
use tubesynth::sim::closed_loop::{Context, Controller};
use tubesynth::sim::monte_carlo::{run_trials, ControllerSummary};
use tubesynth::sim::scenario::{Disturbance, PlantChoice};
use tubesynth::sim::Scenario;
use tubesynth_runtime::TubeSet;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn default_set() -> TubeSet {
    TubeSet::load(&repo("sets/gao2014.tube.ron")).unwrap()
}

fn scenario(name: &str) -> Scenario {
    Scenario::load(&repo(&format!("examples/scenarios/{name}.ron"))).unwrap()
}

fn summary(ctx: &Context, c: Controller, trials: usize) -> ControllerSummary {
    let runs = run_trials(ctx, &[c], trials, false, None).unwrap();
    ControllerSummary::of(&runs.iter().collect::<Vec<_>>())
}

#[test]
fn on_the_model_plant_every_guaranteed_step_is_in_the_tube() {
    let mut sc = scenario("paper_7_1_model");
    sc.duration_s = 4.0;
    let ctx = Context::new(sc, default_set()).unwrap();
    assert!(ctx.guarantee_applies());
    let s = summary(&ctx, Controller::Robust, 4);
    assert!(s.guaranteed_steps as f64 >= 0.9 * s.steps as f64, "{s:?}");
    assert_eq!(s.guaranteed_containment, Some(1.0), "{s:?}");
    assert_eq!(
        (s.collisions, s.road_departures, s.fallbacks),
        (0, 0, 0),
        "{s:?}"
    );
}

#[test]
fn replanning_from_the_measurement_keeps_the_guarantee_too() {
    let mut sc = scenario("paper_7_1_model");
    sc.duration_s = 3.0;
    sc.replan_from = tubesynth::sim::scenario::ReplanFrom::Measured;
    let ctx = Context::new(sc, default_set()).unwrap();
    let s = summary(&ctx, Controller::Robust, 2);
    assert_eq!(s.guaranteed_containment, Some(1.0), "{s:?}");
    assert_eq!(s.reanchors, 0, "{s:?}");
}

#[test]
fn an_obstacle_the_mpc_never_sees_is_hit_and_one_it_sees_is_avoided() {
    let mut sc = scenario("paper_7_1");
    sc.duration_s = 3.5;
    sc.disturbance = Disturbance::None;
    sc.obstacles.truncate(1);
    sc.obstacles[0].s_o = 25.0;
    let run = |appear_s: f64| {
        let mut sc = sc.clone();
        sc.obstacles[0].appear_s = appear_s;
        let ctx = Context::new(sc, default_set()).unwrap();
        summary(&ctx, Controller::Robust, 1)
    };
    let (seen, unseen) = (run(0.0), run(100.0));
    assert_eq!(seen.collisions, 0, "{seen:?}");
    assert_eq!(unseen.collisions, 1, "{unseen:?}");
}

#[test]
fn a_disturbance_outside_w_leaves_the_tube_and_the_check_sees_it() {
    let mut sc = scenario("paper_7_1_model");
    sc.duration_s = 4.0;
    sc.disturbance = Disturbance::Uniform(4.0);
    let ctx = Context::new(sc, default_set()).unwrap();
    assert!(!ctx.guarantee_applies());
    let s = summary(&ctx, Controller::Robust, 4);
    assert!(s.tube_containment < 0.99, "{s:?}");
    assert!(s.reanchors > 0, "{s:?}");
    // the monitor sees w leave W: only the re-anchored steps themselves (e = 0) are covered
    assert!(s.void_steps.disturbance_outside > 0, "{s:?}");
    assert!(s.guaranteed_steps <= s.reanchors + 4, "{s:?}");
    assert_eq!(s.guaranteed_containment, Some(1.0), "{s:?}");
    assert_eq!(s.soundness_failures, 0);
}

#[test]
fn the_robust_controller_passes_both_obstacles_on_the_pacejka_plant() {
    let sc = scenario("paper_7_1");
    assert_eq!(sc.plant, PlantChoice::Pacejka);
    let ctx = Context::new(sc, default_set()).unwrap();
    let s = summary(&ctx, Controller::Robust, 2);
    assert_eq!(
        (s.collisions, s.road_departures, s.fallbacks),
        (0, 0, 0),
        "{s:?}"
    );
    assert!(s.min_clearance.unwrap() > 0.05, "{s:?}");
    assert!(s.solve_time_ms.max > 0.0);
}

fn simulate(dir: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let mut all = vec!["simulate"];
    all.extend_from_slice(args);
    common::tubesynth_in(dir, &all)
}

#[test]
fn simulate_writes_the_summary_the_trials_and_the_figures() {
    let d = common::temp_dir("sim-e2e");
    let vehicle = repo("examples/vehicles/gao2014.ron");
    let text = format!(
        r#"(name: "short", vehicle: "{}", obstacles: [(s_o: 25.0, y_o: 0.5, a_o: 4.0, b_o: 1.5)],
            road: (curvature: [(30.0, 0.005)]),
            initial: (speed: 13.8889), disturbance: Uniform(1.0), replan_every: 2,
            mpc: (hp: Some(32), hc: Some(32)), duration_s: 3.0, trials: 5, seed: 3)"#,
        vehicle.display()
    );
    std::fs::write(d.join("short.ron"), text).unwrap();
    let (code, out, err) = simulate(&d, &["short.ron", "--trials", "2", "-o", "res"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("2 trial(s) × 2 controller(s)"), "{out}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("res/summary.json")).unwrap())
            .unwrap();
    for c in ["robust", "nominal"] {
        let s = &summary[c];
        assert_eq!(s["trials"], 2, "{summary}");
        for key in [
            "collisions",
            "road_departures",
            "min_clearance",
            "max_abs_e_y",
            "tube_containment",
            "fallbacks",
        ] {
            assert!(!s[key].is_null(), "{c}.{key} missing: {summary}");
        }
        let t = &s["solve_time_ms"];
        assert!(t["median"].as_f64().unwrap() > 0.0);
        assert!(t["p99"].as_f64().unwrap() <= t["max"].as_f64().unwrap());
    }
    assert_eq!(summary["run"]["steps_per_run"], 60);
    let csv = std::fs::read_to_string(d.join("res/trials.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.lines().nth(1).unwrap().starts_with("0,nominal,"));
    for f in ["trajectory", "states", "inputs", "bundle"] {
        let svg = std::fs::read_to_string(d.join(format!("res/{f}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let texts: Vec<&str> = doc.descendants().filter_map(|n| n.text()).collect();
        assert!(texts.iter().any(|t| t.contains("short")), "{f}: no title");
    }
    let traj = std::fs::read_to_string(d.join("res/trajectory.svg")).unwrap();
    assert!(traj.contains("robust bounds") && traj.contains("obstacle"));
}

#[test]
fn bad_scenarios_fail_in_one_line_and_write_nothing() {
    let d = common::temp_dir("sim-bad");
    let vehicle = repo("examples/vehicles/gao2014.ron");
    let cases = [
        ("syntax.ron", "(name: \"x\", ".to_string(), "syntax.ron"),
        (
            "nan.ron",
            format!(
                r#"(name: "x", vehicle: "{}", initial: (speed: NaN), replan_every: 2, mpc: (), duration_s: 1.0)"#,
                vehicle.display()
            ),
            "initial",
        ),
        (
            "replan.ron",
            format!(
                r#"(name: "x", vehicle: "{}", initial: (speed: 13.0), replan_every: 40, mpc: (), duration_s: 1.0)"#,
                vehicle.display()
            ),
            "replan_every",
        ),
        (
            "novehicle.ron",
            r#"(name: "x", vehicle: "missing.ron", initial: (speed: 13.0), replan_every: 2, mpc: (), duration_s: 1.0)"#
                .to_string(),
            "missing.ron",
        ),
    ];
    for (file, text, needle) in cases {
        std::fs::write(d.join(file), text).unwrap();
        let (code, _, err) = simulate(&d, &[file, "-o", "res"]);
        assert_eq!(code, Some(1), "{file}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{file}: {err}");
        assert!(err.contains(needle), "{file}: {err}");
        assert!(!d.join("res").exists(), "{file} wrote output");
    }
}

// ---- the long runs of docs/results.md ----

/// Robust and nominal summaries of a shipped scenario on its own vehicle's tube.
fn full(name: &str, trials: usize) -> (ControllerSummary, ControllerSummary) {
    let sc = scenario(name);
    let f = tubesynth::vehicle::VehicleFile::parse(
        &std::fs::read_to_string(repo("examples/scenarios").join(&sc.vehicle)).unwrap(),
    )
    .unwrap();
    let s = tubesynth::tube::synthesize(&f).unwrap();
    let tf = tubesynth::io::to_tube_file(&s, &f, 0.0);
    let ctx = Context::new(sc, TubeSet::from_file(tf).unwrap()).unwrap();
    let runs = run_trials(
        &ctx,
        &[Controller::Robust, Controller::Nominal],
        trials,
        false,
        None,
    )
    .unwrap();
    let of = |c| {
        ControllerSummary::of(
            &runs
                .iter()
                .filter(|r| r.controller == c)
                .collect::<Vec<_>>(),
        )
    };
    (of(Controller::Robust), of(Controller::Nominal))
}

#[test]
#[ignore = "Monte-Carlo: 50 trials × 2 controllers, about 25 s"]
fn paper_7_1_fifty_trials_robust_never_collides_or_leaves_the_road() {
    let (robust, nominal) = full("paper_7_1", 50);
    eprintln!("robust {robust:?}\nnominal {nominal:?}");
    assert_eq!(
        (robust.collisions, robust.road_departures),
        (0, 0),
        "{robust:?}"
    );
    assert_eq!(robust.tube_containment, 1.0, "{robust:?}");
}

#[test]
#[ignore = "Monte-Carlo: 20 trials × 2 controllers under random friction"]
fn paper_7_2_twenty_trials_robust_avoids_and_stays_on_the_road() {
    let (robust, _) = full("paper_7_2", 20);
    assert_eq!(
        (robust.collisions, robust.road_departures),
        (0, 0),
        "{robust:?}"
    );
}

#[test]
#[ignore = "the single runs of §8 on snow and ice"]
fn paper_8_single_runs_robust_avoids_every_obstacle() {
    for name in ["paper_8_1_50", "paper_8_1_80", "paper_8_2", "paper_8_3"] {
        let (robust, _) = full(name, 1);
        assert_eq!(
            (robust.collisions, robust.road_departures),
            (0, 0),
            "{name}: {robust:?}"
        );
    }
}

#[test]
#[ignore = "Monte-Carlo: 50 trials on the model plant"]
fn paper_7_1_model_fifty_trials_containment_is_exactly_one() {
    let ctx = Context::new(scenario("paper_7_1_model"), default_set()).unwrap();
    let s = summary(&ctx, Controller::Robust, 50);
    eprintln!("{s:?}");
    assert_eq!(s.guaranteed_containment, Some(1.0), "{s:?}");
}
