//! `tubesynth tune` and the tuner library: improvement, outputs that verify, the report's keys,
//! the verdict of a hopeless file, determinism, and the choice rules.

mod common;

use common::{temp_dir, tubesynth_in};
use tubesynth::tube::scaled_disturbance;
use tubesynth::tune::{
    evaluate, pareto_front, select, tune, tuned_vehicle, tuned_vehicle_text, Evaluation, Figures,
    Optimiser, Outcome, SearchSpace, Trial, TuneSettings, LOG10_HI, TIE_REL,
};
use tubesynth::vehicle::{VehicleFile, DEFAULT_VEHICLE};
use tubesynth_runtime::TubeSet;

fn default_file() -> VehicleFile {
    VehicleFile::parse(DEFAULT_VEHICLE).unwrap()
}

fn write_vehicle(dir: &std::path::Path, name: &str, f: &VehicleFile) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(
        &p,
        ron::ser::to_string_pretty(f, Default::default()).unwrap(),
    )
    .unwrap();
    p
}

#[test]
fn a_short_tune_of_the_default_car_improves_kappa_and_its_outputs_verify() {
    let dir = temp_dir("tune-default");
    write_vehicle(&dir, "car.ron", &default_file());
    let (code, out, err) = tubesynth_in(
        &dir,
        &[
            "tune", "car.ron", "--budget", "120", "--report", "r.json", "--pareto", "p.svg",
        ],
    );
    assert_eq!(code, Some(0), "{out}\n{err}");
    // the tuned vehicle file synthesises on its own, and its set file loads through the check
    let tuned = std::fs::read_to_string(dir.join("car.tuned.ron")).unwrap();
    assert!(tuned.starts_with("// gao2014_tuned:"), "{tuned}");
    assert!(tuned.contains("// command: tubesynth tune car.ron --budget 120 --seed 0"));
    let f = VehicleFile::parse(&tuned).unwrap();
    assert_eq!(f.envelope, default_file().envelope);
    assert_eq!(f.disturbance, default_file().disturbance);
    assert_eq!(f.inputs, default_file().inputs);
    assert_eq!(f.input_rates, default_file().input_rates);
    let set = TubeSet::load(&dir.join("gao2014_tuned.tube.json")).unwrap();
    TubeSet::load(&dir.join("gao2014_tuned.tube.ron")).unwrap();
    let (code, out, err) = tubesynth_in(&dir, &["verify", "gao2014_tuned.tube.ron"]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("r.json")).unwrap()).unwrap();
    let before = report["before"]["margin"].as_f64().unwrap();
    let after = report["after"]["margin"].as_f64().unwrap();
    assert!((before - 3.1004).abs() < 1e-3, "{before}");
    assert!(after >= before, "{after} < {before}");
    assert!(report["certified"].as_bool().unwrap());
    // the set file's own margin is the tuned one
    assert!((set.file().synthesis.disturbance_margin - after).abs() <= 1e-9 * after);
    let svg = std::fs::read_to_string(dir.join("p.svg")).unwrap();
    roxmltree::Document::parse(&svg).unwrap();
    assert!(svg.contains("Pareto front") && svg.contains("chosen"));
}

#[test]
fn the_report_has_every_key() {
    let dir = temp_dir("tune-report");
    write_vehicle(&dir, "car.ron", &default_file());
    let (code, out, err) = tubesynth_in(
        &dir,
        &[
            "tune",
            "car.ron",
            "--budget",
            "40",
            "--report",
            "r.json",
            "-o",
            "out/t.ron",
        ],
    );
    assert_eq!(code, Some(0), "{out}\n{err}");
    assert!(dir.join("out/t.ron").is_file());
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("r.json")).unwrap()).unwrap();
    for key in [
        "vehicle",
        "objective",
        "before",
        "after",
        "evaluations",
        "seconds",
        "seed",
        "certified",
    ] {
        assert!(r.get(key).is_some(), "missing {key}: {r}");
    }
    assert_eq!(r["objective"], "margin");
    let n = r["evaluations"].as_u64().unwrap();
    assert!(n <= 40 && n > 30, "{n}");
    for d in ["before", "after"] {
        for key in [
            "margin",
            "small_gain",
            "y_z",
            "s_z",
            "input_share",
            "binding",
            "weights",
        ] {
            assert!(r[d].get(key).is_some(), "missing {d}.{key}: {r}");
        }
        assert_eq!(r[d]["input_share"].as_array().unwrap().len(), 3);
        assert_eq!(r[d]["weights"]["lateral"]["q"].as_array().unwrap().len(), 4);
        assert_eq!(
            r[d]["weights"]["longitudinal"]["r"]
                .as_array()
                .unwrap()
                .len(),
            2
        );
    }
}

#[test]
fn a_hopeless_file_fails_in_one_line_and_reports_certified_false() {
    let dir = temp_dir("tune-hopeless");
    write_vehicle(
        &dir,
        "big_w.ron",
        &scaled_disturbance(&default_file(), 10.0),
    );
    let (code, out, err) = tubesynth_in(
        &dir,
        &["tune", "big_w.ron", "--budget", "60", "--report", "r.json"],
    );
    assert_eq!(code, Some(1), "{out}\n{err}");
    let line = err.trim();
    assert_eq!(line.lines().count(), 1, "{err}");
    assert!(
        line.contains("no weights certify at the file's W: best κ* = 0.")
            && line.contains("binds")
            && line.contains("lateral q ["),
        "{line}"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("r.json")).unwrap()).unwrap();
    assert_eq!(r["certified"], false);
    assert!(r["after"]["margin"].as_f64().unwrap() < 1.0);
    // no tube, no tuned file
    let written: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert!(
        written.iter().all(|n| n == "big_w.ron" || n == "r.json"),
        "{written:?}"
    );
}

#[test]
fn the_same_seed_gives_the_same_result_with_every_optimiser() {
    let f = default_file();
    for optimiser in [
        Optimiser::NelderMead,
        Optimiser::ParticleSwarm,
        Optimiser::Hybrid,
    ] {
        let settings = TuneSettings {
            optimiser,
            budget: 90,
            seed: 7,
            ..TuneSettings::default()
        };
        let a = tune(&f, &settings, &|_| {}).unwrap();
        let b = tune(&f, &settings, &|_| {}).unwrap();
        assert_eq!(a.trials, b.trials, "{optimiser:?}");
        assert_eq!(a.after, b.after);
        assert!(
            a.evaluations <= 90 && a.evaluations > 60,
            "{}",
            a.evaluations
        );
        let c = tune(
            &f,
            &TuneSettings {
                seed: 8,
                ..settings
            },
            &|_| {},
        )
        .unwrap();
        assert_ne!(a.trials, c.trials, "{optimiser:?}: the seed must matter");
    }
}

#[test]
fn the_tuned_file_reads_back_and_keeps_the_specification() {
    let f = default_file();
    let before = evaluate(&f, &f.tube_gain, None).unwrap();
    let space = SearchSpace::of(&f).unwrap();
    let x: Vec<f64> = space
        .point_of(&f.tube_gain)
        .iter()
        .map(|v| v + 0.3)
        .collect();
    let after = evaluate(&f, &space.gain_at(&x), None).unwrap();
    let tuned = tuned_vehicle(&f, &after);
    let text = tuned_vehicle_text(&f, &tuned, &before, &after, "tubesynth tune x.ron").unwrap();
    assert_eq!(VehicleFile::parse(&text).unwrap(), tuned);
    assert_eq!(tuned.name, "gao2014_tuned");
    // a point outside the bounds is clamped, and a held input's weight is not searched
    assert!(space.gain_at(&vec![9.0; space.dim()]) == space.gain_at(&vec![LOG10_HI; space.dim()]));
    let mut snow = f.clone();
    snow.inputs.beta_r = (0.0, 0.0);
    assert_eq!(SearchSpace::of(&snow).unwrap().dim(), space.dim() - 1);
}

#[test]
fn a_small_gain_failure_ranks_below_every_tube_and_by_its_rho() {
    // the paper's car at 5 m/s on snow: the shipped weights give ρ(M) ≈ 1.09 (docs/tuning.md)
    let mut slow = default_file();
    slow.v_nominal = 5.0;
    slow.vehicle.mu = 0.2;
    slow.envelope.vx_p = (4.0, 6.0);
    slow.envelope.yaw_rate = (-0.2 * 9.81 / 5.0, 0.2 * 9.81 / 5.0);
    let diverging = evaluate(&slow, &slow.tube_gain, None).unwrap();
    let rho = match diverging.outcome {
        Outcome::SmallGain(rho) => rho,
        ref o => panic!("expected a small-gain failure, got {o:?}"),
    };
    assert!(rho >= 1.0 && (diverging.cost() - rho).abs() < 1e-12);
    // a very soft lateral gain: its closing runs out of terms — ranked between the two
    let f = default_file();
    let space = SearchSpace::of(&f).unwrap();
    let mut x = space.point_of(&f.tube_gain);
    for (i, s) in space.slots().iter().enumerate() {
        if s.block == 0 {
            x[i] = if s.input { 4.0 } else { -3.0 };
        }
    }
    let soft = evaluate(&f, &space.gain_at(&x), None).unwrap();
    assert!(
        matches!(soft.outcome, Outcome::Failed(ref m) if m.contains("term limit")),
        "{soft:?}"
    );
    let stock = evaluate(&f, &f.tube_gain, None).unwrap();
    let infeasible = evaluate(&scaled_disturbance(&f, 10.0), &f.tube_gain, None).unwrap();
    assert!(infeasible.margin() < 1.0);
    assert!(stock.cost() < infeasible.cost());
    assert!(infeasible.cost() < soft.cost() && soft.cost() < diverging.cost());
}

fn trial(margin: f64, y_z: f64) -> Trial {
    let f = default_file();
    Trial {
        x: vec![],
        eval: Evaluation {
            gain: f.tube_gain,
            outcome: Outcome::Margin(Figures {
                margin,
                objective: margin,
                small_gain: 0.5,
                y_z,
                s_z: 0.1,
                input_share: [0.1, y_z, 0.1],
                binding: "input beta_yf".into(),
            }),
        },
    }
}

#[test]
fn near_ties_go_to_the_smallest_lateral_tube_and_the_front_is_non_dominated() {
    let trials = vec![
        trial(4.0, 0.5),
        trial(4.0 * (1.0 - TIE_REL / 2.0), 0.3),
        trial(4.0 * (1.0 - 2.0 * TIE_REL), 0.1),
        Trial {
            x: vec![],
            eval: Evaluation {
                gain: default_file().tube_gain,
                outcome: Outcome::SmallGain(1.2),
            },
        },
    ];
    assert_eq!(select(&trials), Some(1));
    assert_eq!(select(&trials[3..]), Some(0));
    // share = y_z here, so the point with the smallest y_z dominates the others
    assert_eq!(pareto_front(&trials), vec![2]);
}

#[test]
fn bad_settings_are_refused_in_one_line() {
    let dir = temp_dir("tune-bad");
    write_vehicle(&dir, "car.ron", &default_file());
    for (args, needle) in [
        (
            vec!["tune", "car.ron", "--budget", "3"],
            "--budget 3 is too small",
        ),
        (
            vec!["tune", "car.ron", "--time-limit", "0"],
            "--time-limit must be a positive number",
        ),
        (vec!["tune", "missing.ron"], "missing.ron: cannot read"),
    ] {
        let (code, out, err) = tubesynth_in(&dir, &args);
        assert_eq!(code, Some(1), "{args:?}: {out}\n{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

#[test]
fn a_time_limit_stops_the_search_early() {
    let f = default_file();
    let settings = TuneSettings {
        budget: 1_000_000,
        time_limit: Some(std::time::Duration::from_millis(300)),
        ..TuneSettings::default()
    };
    let t0 = std::time::Instant::now();
    let r = tune(&f, &settings, &|_| {}).unwrap();
    assert!(t0.elapsed().as_secs_f64() < 5.0);
    assert_eq!(r.stop, tubesynth::tune::StopReason::TimeLimit);
    assert!(r.evaluations < 1_000_000 && r.after.margin() >= r.before.margin());
}

#[test]
fn a_y_z_cap_is_one_more_constraint_of_the_objective() {
    let f = default_file();
    let cap = 0.234;
    let stock = evaluate(&f, &f.tube_gain, Some(cap)).unwrap();
    let fig = stock.figures().unwrap();
    // y_Z(κ) = κ y_Z(1) ≤ cap: the stock design (y_Z 0.2332) may grow W by cap / y_Z only
    assert!((fig.objective - cap / fig.y_z).abs() < 1e-12 && fig.objective < fig.margin);
    assert_eq!(fig.binding, tubesynth::tune::Y_CAP_BINDING);
    let settings = TuneSettings {
        budget: 120,
        max_y_z: Some(cap),
        ..TuneSettings::default()
    };
    let r = tune(&f, &settings, &|_| {}).unwrap();
    let after = r.after.figures().unwrap();
    assert!(r.after.objective() > stock.objective());
    assert!(after.objective <= after.margin && after.objective * after.y_z <= cap * (1.0 + 1e-12));
    let bad = TuneSettings {
        max_y_z: Some(-1.0),
        ..settings
    };
    assert!(tune(&f, &bad, &|_| {})
        .unwrap_err()
        .to_string()
        .contains("--max-y-z must be a positive number"));
}

#[test]
fn the_shipped_tuned_snow_file_keeps_its_figures() {
    // examples/vehicles/gao2014_snow80_throttle.tuned.ron (docs/tuning.md, docs/results.md):
    // the specification is the original's, and the tuned weights give the documented tube
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/vehicles");
    let read =
        |n: &str| VehicleFile::parse(&std::fs::read_to_string(root.join(n)).unwrap()).unwrap();
    let original = read("gao2014_snow80_throttle.ron");
    let tuned = read("gao2014_snow80_throttle.tuned.ron");
    assert_eq!(tuned.envelope, original.envelope);
    assert_eq!(tuned.inputs, original.inputs);
    assert_eq!(tuned.input_rates, original.input_rates);
    assert_eq!(tuned.disturbance, original.disturbance);
    assert_eq!(tuned.vehicle, original.vehicle);
    let before = evaluate(&original, &original.tube_gain, None).unwrap();
    let after = evaluate(&tuned, &tuned.tube_gain, None).unwrap();
    let (b, a) = (before.figures().unwrap(), after.figures().unwrap());
    assert!(
        (b.margin - 1.426).abs() < 1e-3 && b.binding == "envelope yaw_rate",
        "{b:?}"
    );
    assert!(
        (a.margin - 1.884).abs() < 1e-3 && (a.y_z - 0.186).abs() < 1e-3,
        "{a:?}"
    );
    assert!(a.margin * a.y_z <= 0.36);
    tubesynth::tube::synthesize(&tuned).unwrap();
}
