//! Vehicle files: the shipped ones load and give a stabilising tube gain; every deliberately
//! broken one under `tests/fixtures/bad_vehicles/` gives its one-line error; the `model` CLI.

use std::path::PathBuf;
use std::process::Command;
use tubesynth::vehicle::{Disturbance, VehicleFile, DEFAULT_VEHICLE};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn shipped_vehicle_files_load() {
    for name in ["gao2014", "gao2014_snow", "gao2014_ice"] {
        let text =
            std::fs::read_to_string(root().join(format!("examples/vehicles/{name}.ron"))).unwrap();
        let f = VehicleFile::parse(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(f.name, name);
        assert!(
            matches!(f.disturbance, Disturbance::Rate(_)),
            "{name}: the Rate reading is the default (SPEC §6)"
        );
        let model = f.model().unwrap();
        assert_eq!(model.v_nominal, f.v_nominal);
    }
    let snow = VehicleFile::parse(
        &std::fs::read_to_string(root().join("examples/vehicles/gao2014_snow.ron")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        (snow.inputs.beta_xf.1, snow.inputs.beta_r),
        (0.0, (0.0, 0.0)),
        "no throttle"
    );
    assert_eq!(snow.vehicle.mu, 0.3);
    // the built-in default is the shipped gao2014 file
    let builtin = VehicleFile::parse(DEFAULT_VEHICLE).unwrap();
    assert_eq!(builtin.name, "gao2014");
    assert_eq!(builtin.vehicle.mu, 0.5);
    assert_eq!(builtin.ts, 0.05);
}

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tubesynth"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn broken_vehicle_files_give_one_clear_line() {
    let dir = root().join("tests/fixtures/bad_vehicles");
    let expected: std::collections::BTreeMap<String, String> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("expected.json")).unwrap()).unwrap();
    assert!(expected.len() >= 10);
    for (name, message) in &expected {
        let path = dir.join(format!("{name}.ron"));
        let text = std::fs::read_to_string(&path).unwrap();
        let err = VehicleFile::parse(&text).expect_err(name).to_string();
        assert!(err.contains(message.as_str()), "{name}: {err}");
        assert!(
            err.starts_with("line "),
            "{name}: the message gives the line and column: {err}"
        );
        let rel = format!("tests/fixtures/bad_vehicles/{name}.ron");
        let (ok, _, stderr) = run(&["model", &rel]);
        assert!(!ok, "{name}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{name}: {stderr}");
        assert!(
            stderr.contains(&rel) && stderr.contains(message.as_str()),
            "{name}: {stderr}"
        );
    }
}

#[test]
fn model_cli_prints_and_writes_the_derived_quantities() {
    let (ok, out, err) = run(&["model", "examples/vehicles/gao2014.ron"]);
    assert!(ok, "{err}");
    for key in [
        "p = 1.109673 m",
        "Fzf =",
        "A =",
        "B =",
        "Ad =",
        "Bd =",
        "Gamma =",
        "K =",
        "Jbar =",
        "closed-loop spectral radius: lateral",
        "L = ",
        "small-gain margin",
    ] {
        assert!(out.contains(key), "missing {key:?} in\n{out}");
    }
    let json = std::env::temp_dir().join(format!("tubesynth-model-{}.json", std::process::id()));
    let (ok, _, err) = run(&["model", "--json", json.to_str().unwrap()]);
    assert!(ok, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["name"], "gao2014");
    assert_eq!(v["k"].as_array().unwrap().len(), 3);
    assert_eq!(v["ad"].as_array().unwrap().len(), 6);
    for key in [
        "rho_lateral",
        "rho_longitudinal",
        "lipschitz",
        "lipschitz_d",
        "small_gain_margin",
    ] {
        let x = v[key].as_f64().unwrap();
        assert!(x.is_finite() && x > 0.0, "{key} = {x}");
    }
    assert!(
        v["rho_lateral"].as_f64().unwrap() < 1.0 && v["rho_longitudinal"].as_f64().unwrap() < 1.0
    );
    // the gain only acts within each block: K[β_yf] on the lateral states only
    let k = &v["k"];
    for &j in &[1usize, 5] {
        assert_eq!(k[1][j].as_f64().unwrap(), 0.0);
    }
    let _ = std::fs::remove_file(&json);
    let (ok, _, err) = run(&["model", "missing.ron"]);
    assert!(!ok && err.contains("missing.ron: cannot read"), "{err}");
}
