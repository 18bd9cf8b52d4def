//! `identify`: W recovered from synthetic logs with a known W, the scenario bound, refused logs,
//! and `simulate --log` followed by `identify`.

mod common;

use common::{temp_dir, tubesynth_in};
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};
use tubesynth::identify::synthetic::{synthetic_log, SyntheticLog};
use tubesynth::identify::{identify, read_logs, Form, IdentifySettings, LogSettings};
use tubesynth::vehicle::{Disturbance, VehicleFile, DEFAULT_VEHICLE};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn car() -> VehicleFile {
    VehicleFile::parse(DEFAULT_VEHICLE).unwrap()
}

/// Write a synthetic log with W = G [−1, 1]^m and identify it.
fn identified(tag: &str, g: DMatrix<f64>, form: Form) -> tubesynth::identify::Identification {
    let f = car();
    let spec = SyntheticLog {
        trials: 24,
        steps: 400,
        w_generators: g,
        excitation: 0.02,
        seed: 7,
    };
    let d = temp_dir(tag);
    let path = d.join("log.csv");
    std::fs::write(&path, synthetic_log(&f, &spec).unwrap()).unwrap();
    let logs = read_logs(
        &[path.as_path()],
        &LogSettings {
            ts: f.ts,
            skip_bad_rows: false,
        },
    )
    .unwrap();
    let settings = IdentifySettings {
        form,
        holdout: 0.25,
        ..IdentifySettings::default()
    };
    let id = identify(&f, &logs, &settings).unwrap();
    std::fs::remove_dir_all(&d).ok();
    id
}

#[test]
fn a_known_box_is_recovered_within_sampling_tolerance() {
    let w = [0.01, 0.02, 0.005, 0.001, 0.002, 0.003];
    let id = identified(
        "id-box",
        DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&w)),
        Form::Box,
    );
    let r = &id.report;
    // ~7000 uniform samples per state: the largest lies within 0.2 % of the bound but for a
    // chance of e^−14
    for (i, (&got, &want)) in id.fitted.scales.iter().zip(&w).enumerate() {
        assert!(got <= want * (1.0 + 1e-9), "state {i}: {got} > {want}");
        assert!(got >= want * 0.998, "state {i}: {got} ≪ {want}");
    }
    assert_eq!(r.coverage_train, 1.0);
    assert!(r.residuals.0 > 6000, "{:?}", r.residuals);
    // a hold-out from the same W is nearly all inside
    assert!(
        r.coverage_holdout.unwrap() > 0.995,
        "{:?}",
        r.coverage_holdout
    );
    // ε over 18 independent trials at β = 1e-3 with d = 6: what the bound gives, no more
    let eps = r.epsilon.unwrap();
    assert!(eps > 0.3 && eps < 1.0, "{eps}");
    assert!(matches!(id.vehicle.disturbance, Disturbance::PerStep(_)));
    assert!(r.margin.kappa.is_some());
}

#[test]
fn a_rotated_parallelotope_is_smaller_as_a_zonotope_than_as_a_box() {
    // lateral errors along two oblique directions: vy_p and yaw_rate move together
    let mut g = DMatrix::zeros(6, 6);
    let lat = [0usize, 2, 3, 4];
    let t = [
        [0.010, 0.006, 0.0, 0.0],
        [0.008, -0.004, 0.0, 0.0],
        [0.0, 0.0002, 0.0005, 0.0],
        [0.0, 0.0, 0.0001, 0.002],
    ];
    for (r, &i) in lat.iter().enumerate() {
        for (c, &j) in lat.iter().enumerate() {
            g[(i, j)] = t[r][c];
        }
    }
    g[(1, 1)] = 0.01;
    g[(5, 1)] = 0.004;
    g[(5, 5)] = 0.002;
    let z = identified("id-zono", g, Form::Zonotope);
    let r = &z.report;
    assert_eq!(r.coverage_train, 1.0);
    assert!(r.volume_ratio_to_box < 0.6, "{}", r.volume_ratio_to_box);
    let Disturbance::Zonotope { generators } = &z.vehicle.disturbance else {
        panic!("{:?}", z.vehicle.disturbance)
    };
    assert_eq!(generators.len(), 6);
    // per block: no generator couples the lateral and longitudinal states
    for gen in generators {
        let lat_part = [0, 2, 3, 4].iter().any(|&i| gen[i] != 0.0);
        let lon_part = [1, 5].iter().any(|&i| gen[i] != 0.0);
        assert!(!(lat_part && lon_part), "{gen:?}");
    }
    // the directions came from a quarter of the training trials, which ε does not count
    assert!(r.direction_trials >= 1);
    assert_eq!(
        r.confidence_by_unit[0].samples + r.direction_trials,
        r.trials.0
    );
}

#[test]
fn a_rate_fit_reads_the_disturbance_back_through_gamma() {
    let f = car();
    let design = tubesynth::vehicle::TubeDesign::new(&f).unwrap();
    let w = [0.2, 0.2, 0.2, 0.005, 0.05, 0.05];
    let g = &design.gamma * DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&w));
    let id = identified("id-rate", g, Form::Rate);
    for (i, (&got, &want)) in id.fitted.scales.iter().zip(&w).enumerate() {
        assert!(
            got <= want * (1.0 + 1e-7) && got >= want * 0.99,
            "{i}: {got}"
        );
    }
}

fn header() -> &'static str {
    "t,vy_p,vx_p,yaw_rate,e_psi,e_y,s,beta_xf,beta_yf,beta_r"
}

fn row(t: f64, vx: f64) -> String {
    format!("{t},0,{vx},0,0,0,{},0,0,0", vx * t)
}

fn log_of(rows: &[String]) -> String {
    format!("{}\n{}\n", header(), rows.join("\n"))
}

fn good_rows(n: usize) -> Vec<String> {
    (0..n).map(|k| row(0.05 * k as f64, 13.8889)).collect()
}

fn run_identify(d: &Path, log: &str, extra: &[&str]) -> (Option<i32>, String, String) {
    std::fs::write(d.join("log.csv"), log).unwrap();
    let vehicle = repo("examples/vehicles/gao2014.ron");
    let mut args = vec![
        "identify",
        vehicle.to_str().unwrap(),
        "log.csv",
        "-o",
        "out.ron",
    ];
    args.extend_from_slice(extra);
    tubesynth_in(d, &args)
}

#[test]
fn bad_logs_are_refused_in_one_line_naming_the_place() {
    let d = temp_dir("id-bad");
    let refused = |log: String, expect: &str| {
        let (code, _, err) = run_identify(&d, &log, &[]);
        assert_eq!(code, Some(1), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("tubesynth: log.csv"), "{err}");
        assert!(err.contains(expect), "{expect}: {err}");
        assert!(!d.join("out.ron").exists(), "nothing is written");
    };
    // a missing column
    let missing = format!(
        "t,vy_p,vx_p,yaw_rate,e_psi,e_y,s,beta_xf,beta_yf\n{}\n",
        (0..5)
            .map(|k| format!("{},0,13.9,0,0,0,0,0,0", 0.05 * k as f64))
            .collect::<Vec<_>>()
            .join("\n")
    );
    refused(missing, "missing column `beta_r`");
    // a NaN: file, line and column
    let mut rows = good_rows(8);
    rows[3] = "0.15,0,NaN,0,0,0,2.08,0,0,0".into();
    refused(log_of(&rows), "line 5, column vx_p: is NaN");
    // a wrong Ts: rows 0.03 s apart for a 0.05 s tube
    let wrong: Vec<String> = (0..8).map(|k| row(0.03 * k as f64, 13.8889)).collect();
    refused(log_of(&wrong), "rows are 0.03 s apart");
    // a t that does not increase
    let mut rows = good_rows(8);
    rows[4] = row(0.15, 13.8889);
    refused(
        log_of(&rows),
        "line 6, column t: t = 0.15 does not increase",
    );
    // an empty log
    refused(format!("{}\n", header()), "no data rows");
    // entirely outside the envelope (vx_p 30 m/s; Ξ has 12.9–14.9)
    let fast: Vec<String> = (0..8).map(|k| row(0.05 * k as f64, 30.0)).collect();
    refused(log_of(&fast), "none of the 7 samples lies in the envelope");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn skip_bad_rows_turns_a_nan_and_a_repeated_t_into_counted_splits() {
    let d = temp_dir("id-skip");
    let mut rows = good_rows(40);
    rows[10] = "0.5,0,NaN,0,0,0,6.9,0,0,0".into();
    rows[20] = row(0.95, 13.8889); // t = 1.0 expected; 0.95 repeats the previous row's
    let report = d.join("r.json");
    let (code, out, err) = run_identify(
        &d,
        &log_of(&rows),
        &["--skip-bad-rows", "--report", report.to_str().unwrap()],
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("wrote out.ron"), "{out}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let log = &r["logs"][0];
    assert_eq!(log["bad_rows"], 2, "{log}");
    assert_eq!(log["splits"], 2, "{log}");
    // 40 rows, 2 dropped, 3 segments: 38 − 3 residuals
    assert_eq!(log["residuals"], 35, "{log}");
    // the identified file reads back with the original comments and the new W only
    let text = std::fs::read_to_string(d.join("out.ron")).unwrap();
    assert!(text.starts_with("// The paper's simulation car"));
    let back = VehicleFile::parse(&text).unwrap();
    let mut expect = VehicleFile::parse(
        &std::fs::read_to_string(repo("examples/vehicles/gao2014.ron")).unwrap(),
    )
    .unwrap();
    expect.disturbance = back.disturbance.clone();
    assert_eq!(back, expect);
    assert!(matches!(back.disturbance, Disturbance::PerStep(_)));
    std::fs::remove_dir_all(&d).ok();
}

/// `examples/scenarios/<name>.ron` as `dir/sc.ron`, its vehicle path made absolute and each
/// `(from, to)` replaced (each must occur).
fn scenario_in(dir: &Path, name: &str, edits: &[(&str, &str)]) {
    let mut text = std::fs::read_to_string(repo(&format!("examples/scenarios/{name}.ron")))
        .unwrap()
        .replace(
            "\"../vehicles/gao2014.ron\"",
            &format!("{:?}", repo("examples/vehicles/gao2014.ron")),
        );
    for (from, to) in edits {
        assert!(text.contains(from), "{name}: no {from:?}");
        text = text.replace(from, to);
    }
    std::fs::write(dir.join("sc.ron"), text).unwrap();
}

#[test]
fn simulate_log_then_identify_round_trips_on_the_model_plant() {
    // paper_7_1 on f_d with w uniform in W_d = Γ box(w_max): the rate fit must find w_max
    let d = temp_dir("id-roundtrip");
    scenario_in(&d, "paper_7_1_model", &[("trials: 50", "trials: 12")]);
    let (code, out, err) = tubesynth_in(
        &d,
        &[
            "simulate",
            "sc.ron",
            "--controller",
            "robust",
            "-o",
            "run",
            "--log",
            "logs",
        ],
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("wrote 12 logs into logs"), "{out}");
    let logs: Vec<String> = (0..12).map(|i| format!("logs/robust-{i:04}.csv")).collect();
    let vehicle = repo("examples/vehicles/gao2014.ron");
    let mut args = vec![
        "identify",
        vehicle.to_str().unwrap(),
        "--form",
        "rate",
        "-o",
        "id.ron",
        "--report",
        "id.json",
    ];
    args.extend(logs.iter().map(String::as_str));
    let (code, out, err) = tubesynth_in(&d, &args);
    assert_eq!(code, Some(0), "{err}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("id.json")).unwrap()).unwrap();
    let w_max = [0.2, 0.2, 0.2, 0.005, 0.05, 0.05];
    let got: Vec<f64> = r["w"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for i in 0..6 {
        // inside the true W (to rounding of the logged digits), and close to its edge
        assert!(got[i] <= w_max[i] * (1.0 + 1e-6), "{i}: {got:?}\n{out}");
        assert!(got[i] >= w_max[i] * 0.97, "{i}: {got:?}\n{out}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_familys_template_w_is_read_back_from_its_own_runs_on_the_model() {
    // speed_sweep on f_d: each member's plant is its own f_d and w is drawn in its W_d =
    // Γ_j box(w_max); identified over the grid, the rate fit finds w_max again (a little more
    // where the identification's choice of member differs from the scheduler's, in overlaps)
    let d = temp_dir("id-family");
    scenario_in(
        &d,
        "speed_sweep",
        &[
            ("trials: 10", "trials: 2"),
            ("controller: All", "controller: Family"),
        ],
    );
    let (code, _, err) = tubesynth_in(&d, &["simulate", "sc.ron", "-o", "run", "--log", "logs"]);
    assert_eq!(code, Some(0), "{err}");
    let vehicle = repo("examples/vehicles/gao2014.ron");
    let (code, out, err) = tubesynth_in(
        &d,
        &[
            "identify",
            vehicle.to_str().unwrap(),
            "logs/family-0000.csv",
            "logs/family-0001.csv",
            "--family-speeds",
            "12.5:25:2.5",
            "--family-mu",
            "0.3,0.8",
            "--form",
            "rate",
            "-o",
            "id.ron",
            "--report",
            "id.json",
        ],
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("member gao2014_v25_mu0p8: κ* ="), "{out}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("id.json")).unwrap()).unwrap();
    assert_eq!(r["coverage_train"], 1.0);
    assert_eq!(r["members"].as_array().unwrap().len(), 12);
    let w_max = [0.2, 0.2, 0.2, 0.005, 0.05, 0.05];
    for (i, want) in w_max.iter().enumerate() {
        let got = r["w"][i].as_f64().unwrap();
        assert!(
            got >= 0.97 * want && got <= 1.15 * want,
            "{i}: {got} vs {want}\n{out}"
        );
    }
    // a log without the estimate cannot be assigned to members
    let text = std::fs::read_to_string(d.join("logs/family-0000.csv")).unwrap();
    let stripped: String = text
        .lines()
        .map(|l| l.rsplitn(4, ',').nth(3).unwrap_or(l).to_string() + "\n")
        .collect();
    std::fs::write(d.join("no_mu_hat.csv"), stripped).unwrap();
    let (code, _, err) = tubesynth_in(
        &d,
        &[
            "identify",
            vehicle.to_str().unwrap(),
            "no_mu_hat.csv",
            "--family-speeds",
            "12.5:25:2.5",
            "--family-mu",
            "0.3,0.8",
        ],
    );
    assert_eq!(code, Some(1));
    assert!(
        err.contains("no_mu_hat.csv: a family's samples") && err.contains("mu_hat"),
        "{err}"
    );
    std::fs::remove_dir_all(&d).ok();
}
